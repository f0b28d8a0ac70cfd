"""How often and at what cost KernelRidge.fit's progress hook is called in a fit without CV.

Fits exact KRR (rbfs) on n simulated samples of a 3-DOF robot, once without a
progress callback and once with one that records the time of each call (in
this order, then again in the other order: the medians of the ratios are
reported, the machine being shared). Prints the calls, the largest interval
between two calls (the start and end of the fit included: the longest time a
Ctrl-C waits) and the hooked / plain fit-time ratio.

    PYTHONPATH=build/python /usr/bin/python3 bench/fit_progress.py [n] [repeats]
"""

import os
import statistics
import sys
import time

import dynkern


def fit_seconds(sim, progress):
    est = dynkern.KernelRidge(kernel="rbfs", sigma=2.0, lam=1e-3, cv=0)
    t0 = time.monotonic()
    est.fit(sim.X, sim.tau, progress=progress)
    return t0, time.monotonic()


def main():
    n = int(sys.argv[1]) if len(sys.argv) > 1 else 20000
    repeats = int(sys.argv[2]) if len(sys.argv) > 2 else 1
    sim = dynkern.simulate(dynkern.Robot.random(3, seed=1), n, seed=1)
    ratios, gaps, counts = [], [], []
    for r in range(repeats):
        for hooked_first in (True, False):
            stamps = []
            times = {}
            for hooked in ((True, False) if hooked_first else (False, True)):
                hook = (lambda done, total: stamps.append((time.monotonic(), done, total))) if hooked else None
                t0, t1 = fit_seconds(sim, hook)
                times[hooked] = t1 - t0
                if hooked:
                    edges = [(t0, "start", "")] + stamps + [(t1, "end", "")]
                    gap, at = max((b[0] - a[0], (a[1:], b[1:])) for a, b in zip(edges, edges[1:]))
                    gaps.append(gap)
                    counts.append(len(stamps))
                    print(f"  largest interval {gap:.3f} s between the calls (done, total) {at[0]} and {at[1]}")
            ratios.append(times[True] / times[False])
            print(f"n = {n}: plain {times[False]:.2f} s, hooked {times[True]:.2f} s, {counts[-1]} calls, "
                  f"largest interval {gaps[-1]:.3f} s", flush=True)
    print(f"n = {n}, threads {os.cpu_count()}: median hooked/plain {statistics.median(ratios):.3f}; "
          f"calls {statistics.median(counts):.0f}; largest interval between calls {max(gaps):.3f} s; "
          f"load {os.getloadavg()[0]:.2f}")


if __name__ == "__main__":
    main()
