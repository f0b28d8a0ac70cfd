#!/usr/bin/python3
"""scikit-learn's rbf_kernel on 5000 x 21 random data: the reference for
BM_Kernels_Gram (docs/performance.md, "Kernel matrices").

Usage: /usr/bin/python3 bench/sklearn_gram.py [--n 5000] [--d 21] [--runs 7]
Prints the median and all run times, and the BLAS threadpool in use.
"""
import argparse
import statistics
import time

import numpy as np
from sklearn.metrics.pairwise import rbf_kernel

try:
    from threadpoolctl import threadpool_info
except ImportError:  # pragma: no cover - threadpoolctl ships with Debian's sklearn
    threadpool_info = None


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--n", type=int, default=5000)
    parser.add_argument("--d", type=int, default=21)
    parser.add_argument("--runs", type=int, default=7)
    parser.add_argument("--sigma", type=float, default=3.0)
    args = parser.parse_args()

    rng = np.random.default_rng(42)
    X = rng.uniform(-1.0, 1.0, size=(args.n, args.d))
    gamma = 1.0 / (2.0 * args.sigma)  # exp(-|x-y|^2 / (2 sigma)), SPEC eq. (25)
    rbf_kernel(X, gamma=gamma)  # warm-up
    times = []
    for _ in range(args.runs):
        t0 = time.perf_counter()
        K = rbf_kernel(X, gamma=gamma)
        times.append(time.perf_counter() - t0)
    assert K.shape == (args.n, args.n)
    if threadpool_info is not None:
        for pool in threadpool_info():
            print(f"threadpool: {pool.get('internal_api')} {pool.get('version')} "
                  f"threads={pool.get('num_threads')} arch={pool.get('architecture')}")
    print(f"sklearn rbf_kernel n={args.n} d={args.d}: median {statistics.median(times) * 1e3:.1f} ms "
          f"over {args.runs} runs (" + ", ".join(f"{t * 1e3:.1f}" for t in times) + " ms)")


if __name__ == "__main__":
    main()
