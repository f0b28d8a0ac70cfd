#!/usr/bin/env python3
"""scikit-learn references for the exact solver (docs/performance.md, "Exact KRR and cross-validation").

    sklearn_exact.py fit TRAIN.csv KERNEL SIGMA LAMBDA      KernelRidge.fit, whole process from the CSV
    sklearn_exact.py cv  TRAIN.csv SIGMAS LAMBDAS FOLDS     GridSearchCV(KernelRidge(kernel='rbf'))

Kernels as in SPEC 2: rbf on the raw (q, qd, qdd); rbfs on (cos q, sin q, qd, qdd), both
exp(-||.||^2 / (2 sigma)) = scikit-learn's rbf with gamma = 1 / (2 sigma); lambda is
KernelRidge's alpha. Prints the seconds of the timed part (reading included for fit).
"""
import sys
import time

import numpy as np
from sklearn.kernel_ridge import KernelRidge
from sklearn.model_selection import GridSearchCV, KFold


def load(path):
    with open(path) as f:
        header = f.readline().strip().split(",")
    data = np.loadtxt(path, delimiter=",", skiprows=1)
    n = sum(1 for h in header if h.startswith("tau"))
    col = {h: i for i, h in enumerate(header)}
    q = data[:, [col[f"q{i}"] for i in range(1, n + 1)]]
    qd = data[:, [col[f"qd{i}"] for i in range(1, n + 1)]]
    qdd = data[:, [col[f"qdd{i}"] for i in range(1, n + 1)]]
    tau = data[:, [col[f"tau{i}"] for i in range(1, n + 1)]]
    return q, qd, qdd, tau


def features(kernel, q, qd, qdd):
    if kernel == "rbf":
        return np.hstack([q, qd, qdd])
    return np.hstack([np.cos(q), np.sin(q), qd, qdd])


def main():
    mode = sys.argv[1]
    if mode == "fit":
        path, kernel, sigma, lam = sys.argv[2], sys.argv[3], float(sys.argv[4]), float(sys.argv[5])
        t0 = time.perf_counter()
        q, qd, qdd, tau = load(path)
        KernelRidge(kernel="rbf", gamma=1.0 / (2 * sigma), alpha=lam).fit(features(kernel, q, qd, qdd), tau)
        print(f"{time.perf_counter() - t0:.3f}")
    elif mode == "cv":
        path = sys.argv[2]
        sigmas = [float(s) for s in sys.argv[3].split(",")]
        lambdas = [float(s) for s in sys.argv[4].split(",")]
        folds = int(sys.argv[5])
        q, qd, qdd, tau = load(path)
        x = features("rbfs", q, qd, qdd)
        grid = {"gamma": [1.0 / (2 * s) for s in sigmas], "alpha": lambdas}
        search = GridSearchCV(KernelRidge(kernel="rbf"), grid, cv=KFold(folds, shuffle=True, random_state=0),
                              scoring="neg_mean_squared_error", n_jobs=1)
        t0 = time.perf_counter()
        search.fit(x, tau)
        print(f"{time.perf_counter() - t0:.3f}")
    else:
        sys.exit("usage: see the docstring")


if __name__ == "__main__":
    main()
