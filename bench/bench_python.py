#!/usr/bin/env python3
"""Benchmarks of the Python module (docs/python.md, "Speed").

1. Python overhead of one Predictor.predict call above the same C++ call
   (Predictor::predict in a C++ loop, timed inside the module): goal <= 2 us.
2. Overhead of a batch Model.predict / KernelRidge.predict of 10^4 rows above
   the C++ Model::predict on the same (Fortran-ordered) matrix: goal <= 2 %.
3. dynkern.KernelRidge(kernel="rbf") against sklearn.kernel_ridge.KernelRidge
   at n = 5000 in the same process: fit and predict times, their ratio, and
   how far the predictions differ.
4. The same on general data (SPEC 9): scikit-learn's diabetes set (442 x 10,
   one target), a fixed fit and a 3-fold grid search over 4 sigma x 4 lambda
   (dynkern's cv=3 against GridSearchCV), with the choices of both.

Every figure is the median of --repeats runs; timings are only compared within
one run (the machine is shared). Run from the repository root:

    PYTHONPATH=build/python /usr/bin/python3 bench/bench_python.py --update docs/python.md

which prints the table and replaces the block between the markers
"<!-- bench_python begin -->" and "<!-- bench_python end -->" in that file.
"""

import argparse
import os
import statistics
import subprocess
import time

import dynkern  # first: OMP_WAIT_POLICY=PASSIVE before scikit-learn loads libgomp
import numpy as np
from dynkern._dynkern import _testing
from sklearn.datasets import load_diabetes
from sklearn.kernel_ridge import KernelRidge as SkKernelRidge
from sklearn.model_selection import GridSearchCV, PredefinedSplit

BEGIN, END = "<!-- bench_python begin -->", "<!-- bench_python end -->"


def median_time(f, repeats):
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        f()
        times.append(time.perf_counter() - t0)
    return statistics.median(times)


def predictor_overhead(model, X, repeats, block=100):
    """Seconds per call: (C++ loop, Python loop, Python loop writing into `out`), medians over short paired blocks.

    The blocks are short (`block` calls, well under a scheduler time slice for small models) and the C++ and
    Python loops alternate, so that preemption on a shared machine hits few blocks and both sides alike.
    """
    p = dynkern.Predictor(model)
    out = np.empty(model.dof)
    cxx, py, py_out = [], [], []
    for _ in range(repeats):
        for start in range(0, X.shape[0] - block + 1, block):
            rows = [np.ascontiguousarray(x) for x in X[start:start + block]]
            cxx.append(_testing.predictor_seconds(p, X[start:start + block], 1))
            t0 = time.perf_counter()
            for x in rows:
                p.predict(x)
            py.append((time.perf_counter() - t0) / block)
            t0 = time.perf_counter()
            for x in rows:
                p.predict(x, out)
            py_out.append((time.perf_counter() - t0) / block)
    return statistics.median(cxx), statistics.median(py), statistics.median(py_out)


def batch_overhead(est, X, repeats):
    """Seconds of one batch prediction: (C++ Model::predict, Model.predict, KernelRidge.predict)."""
    cxx, py, sk = [], [], []
    for _ in range(repeats):  # interleaved, so that load changes hit all three alike
        cxx.append(_testing.batch_predict_seconds(est.model_, X))
        py.append(median_time(lambda: est.model_.predict(X), 1))
        sk.append(median_time(lambda: est.predict(X), 1))
    return statistics.median(cxx), statistics.median(py), statistics.median(sk)


def against_sklearn(train, test, sigma, lam, repeats):
    ours = dynkern.KernelRidge(kernel="rbf", sigma=sigma, lam=lam, cv=0)
    theirs = SkKernelRidge(kernel="rbf", gamma=1.0 / (2.0 * sigma), alpha=lam)
    fit = {"dynkern": [], "scikit-learn": []}
    predict = {"dynkern": [], "scikit-learn": []}
    for _ in range(repeats):
        for name, est in (("dynkern", ours), ("scikit-learn", theirs)):
            fit[name].append(median_time(lambda: est.fit(train.X, train.tau), 1))
            predict[name].append(median_time(lambda: est.predict(test.X), 1))
    a, b = ours.predict(test.X), theirs.predict(test.X)
    gap = float(np.abs(a - b).max() / np.abs(b).max())
    return ({k: statistics.median(v) for k, v in fit.items()}, {k: statistics.median(v) for k, v in predict.items()},
            gap)


def against_sklearn_general(repeats):
    """Diabetes (442 x 10): seconds of a fixed fit + predict and of a 3-fold search, per library; the gap and choices."""
    X, y = load_diabetes(return_X_y=True)
    sigma, lam = 0.05, 1e-2
    sigmas, lams = [0.01, 0.03, 0.1, 0.3], [1e-4, 1e-3, 1e-2, 1e-1]
    ours = dynkern.KernelRidge(kernel="rbf", sigma=sigma, lam=lam, cv=0)
    theirs = SkKernelRidge(kernel="rbf", gamma=1.0 / (2.0 * sigma), alpha=lam)
    our_cv = dynkern.KernelRidge(kernel="rbf", cv=3, cv_split="contiguous", sigma_grid=sigmas, lambda_grid=lams,
                                 scale_inputs=False)
    folds = our_cv.fit(X, y).cv_results_["folds"]  # GridSearchCV on exactly dynkern's folds
    their_cv = GridSearchCV(SkKernelRidge(kernel="rbf"),
                            {"gamma": [1.0 / (2.0 * s) for s in sigmas], "alpha": lams}, cv=PredefinedSplit(folds),
                            scoring="neg_mean_squared_error")
    times = {k: [] for k in ("fit dynkern", "fit scikit-learn", "cv dynkern", "cv scikit-learn")}
    for _ in range(repeats):
        times["fit dynkern"].append(median_time(lambda: ours.fit(X, y).predict(X), 1))
        times["fit scikit-learn"].append(median_time(lambda: theirs.fit(X, y).predict(X), 1))
        times["cv dynkern"].append(median_time(lambda: our_cv.fit(X, y), 1))
        times["cv scikit-learn"].append(median_time(lambda: their_cv.fit(X, y), 1))
    a, b = ours.predict(X), theirs.predict(X)
    gap = float(np.abs(a - b).max() / np.abs(b).max())
    best = their_cv.best_params_
    choices = (f"dynkern chose sigma = {our_cv.sigma_[0]:g}, lambda = {our_cv.lambda_[0]:g}; GridSearchCV "
               f"sigma = {1.0 / (2.0 * best['gamma']):g}, lambda = {best['alpha']:g}")
    return {k: statistics.median(v) for k, v in times.items()}, gap, choices


def run(args):
    robot = dynkern.Robot.random(3, seed=7)
    train = dynkern.simulate(robot, args.n, seed=1, friction=True, normalize=True, noise=0.05)
    test = dynkern.simulate(train.robot, args.batch, seed=2, friction=True, normalize=True)
    est = dynkern.KernelRidge(kernel="rbfs", sigma=8.0, lam=1e-3, cv=0).fit(train.X, train.tau)
    X = np.asfortranarray(test.X)

    cxx, py, py_out = predictor_overhead(est.model_, X[: args.calls], args.repeats)
    # a small model, whose C++ call is short enough that the difference is not lost in the noise of a shared machine
    small = dynkern.KernelRidge(kernel="rbfs", sigma=8.0, lam=1e-3, cv=0).fit(train.X[:50], train.tau[:50])
    s_cxx, s_py, s_py_out = predictor_overhead(small.model_, X[: args.calls], args.repeats)
    b_cxx, b_py, b_est = batch_overhead(est, X, args.repeats)
    fit, predict, gap = against_sklearn(train, test, 8.0, 1e-3, args.sk_repeats)
    general, general_gap, choices = against_sklearn_general(args.repeats)

    load = os.getloadavg()[0]
    commit = subprocess.run(["git", "rev-parse", "--short", "HEAD"], capture_output=True, text=True).stdout.strip()
    us = 1e6
    lines = [
        f"Measured by `bench/bench_python.py` (commit {commit}, {os.cpu_count()} cores, load average {load:.1f}, "
        f"{dynkern.num_threads()} threads; medians of {args.repeats} runs — of blocks of 100 calls for `Predictor` — "
        f"and of {args.sk_repeats} for the comparison).",
        "",
        "| what | C++ | Python | overhead |",
        "|---|---|---|---|",
        f"| `Predictor.predict(x)`, 3-joint rbfs model, {args.n} centres | {cxx * us:.2f} us | {py * us:.2f} us "
        f"| {(py - cxx) * us:.2f} us |",
        f"| `Predictor.predict(x, tau)` (into `tau`) | {cxx * us:.2f} us | {py_out * us:.2f} us | {(py_out - cxx) * us:.2f} us |",
        f"| `Predictor.predict(x)`, 50 centres | {s_cxx * us:.2f} us | {s_py * us:.2f} us | {(s_py - s_cxx) * us:.2f} us |",
        f"| `Predictor.predict(x, tau)`, 50 centres | {s_cxx * us:.2f} us | {s_py_out * us:.2f} us "
        f"| {(s_py_out - s_cxx) * us:.2f} us |",
        f"| `Model.predict(X)`, {args.batch} rows | {b_cxx * 1e3:.2f} ms | {b_py * 1e3:.2f} ms "
        f"| {100 * (b_py / b_cxx - 1):+.1f} % |",
        f"| `KernelRidge.predict(X)` (with scikit-learn's input checks), {args.batch} rows | {b_cxx * 1e3:.2f} ms "
        f"| {b_est * 1e3:.2f} ms | {100 * (b_est / b_cxx - 1):+.1f} % |",
        "",
        f"| n = {args.n}, 9 inputs, 3 outputs, rbf, fixed sigma and lambda | dynkern | scikit-learn | ratio |",
        "|---|---|---|---|",
        f"| fit | {fit['dynkern']:.3f} s | {fit['scikit-learn']:.3f} s | {fit['scikit-learn'] / fit['dynkern']:.2f}x |",
        f"| predict {args.batch} rows | {predict['dynkern']:.3f} s | {predict['scikit-learn']:.3f} s "
        f"| {predict['scikit-learn'] / predict['dynkern']:.2f}x |",
        "",
        f"Largest prediction difference between the two, relative to the largest prediction: {gap:.1e}.",
        "",
        "| diabetes (scikit-learn), 442 x 10, one target, rbf | dynkern | scikit-learn | ratio |",
        "|---|---|---|---|",
        f"| fit + predict, fixed sigma = 0.05 and lambda = 0.01 | {general['fit dynkern'] * 1e3:.1f} ms "
        f"| {general['fit scikit-learn'] * 1e3:.1f} ms | {general['fit scikit-learn'] / general['fit dynkern']:.2f}x |",
        f"| 3-fold search, 4 sigma x 4 lambda, refit (`cv=3` / `GridSearchCV`) | {general['cv dynkern'] * 1e3:.1f} ms "
        f"| {general['cv scikit-learn'] * 1e3:.1f} ms | {general['cv scikit-learn'] / general['cv dynkern']:.2f}x |",
        "",
        f"Largest prediction difference of the fixed fits, relative to the largest prediction: {general_gap:.1e}; "
        f"GridSearchCV on dynkern's folds (`PredefinedSplit`); {choices}.",
    ]
    return "\n".join(lines)


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--n", type=int, default=5000, help="training samples (default 5000)")
    parser.add_argument("--batch", type=int, default=10000, help="rows of the batch predictions (default 10^4)")
    parser.add_argument("--calls", type=int, default=2000, help="one-sample calls per run (default 2000)")
    parser.add_argument("--repeats", type=int, default=15, help="runs of the overhead measurements (default 15)")
    parser.add_argument("--sk-repeats", type=int, default=3, help="runs of the comparison (default 3)")
    parser.add_argument("--update", metavar="DOC", help="replace the benchmark block of this Markdown file")
    args = parser.parse_args()
    table = run(args)
    print(table)
    if args.update:
        with open(args.update, encoding="utf-8") as f:
            text = f.read()
        head, rest = text.split(BEGIN, 1)
        _, tail = rest.split(END, 1)
        with open(args.update, "w", encoding="utf-8") as f:
            f.write(f"{head}{BEGIN}\n{table}\n{END}{tail}")


if __name__ == "__main__":
    main()
