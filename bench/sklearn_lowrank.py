#!/usr/bin/python3
"""scikit-learn's Nystroem + Ridge and RBFSampler + Ridge on a dynkern data set.

The same model as `dynkern fit --kernel rbfs --sigma S --lambda L --solver
nystrom|rff --rank M`: sklearn's rbf kernel exp(-gamma*||u - v||^2) with
gamma = 1/(2S) on phi(x) = (cos q, sin q, qd, qdd) is dynkern's rbfs (SPEC §2),
and Ridge(alpha=L, fit_intercept=False) on the features is KRR with the
approximate kernel and lambda added as is.

usage: sklearn_lowrank.py nystrom|rff TRAIN.csv TEST.csv SIGMA LAMBDA RANK
Prints one line: method, n, rank, read_s, fit_s, predict_us_per_sample, test_rms.
"""
import sys
import time

import numpy as np
from sklearn.kernel_approximation import Nystroem, RBFSampler
from sklearn.linear_model import Ridge
from sklearn.pipeline import make_pipeline


def load(path):
    with open(path) as f:
        names = f.readline().strip().split(",")
    data = np.loadtxt(path, delimiter=",", skiprows=1)
    dof = sum(1 for c in names if c.startswith("q") and c[1:].isdigit())
    col = lambda p: data[:, [names.index(f"{p}{i}") for i in range(1, dof + 1)]]
    q = col("q")
    phi = np.hstack([np.cos(q), np.sin(q), col("qd"), col("qdd")])
    return phi, col("tau")


def main():
    method, train, test, sigma, lam, rank = sys.argv[1], sys.argv[2], sys.argv[3], float(sys.argv[4]), float(
        sys.argv[5]), int(sys.argv[6])
    t0 = time.perf_counter()
    X, Y = load(train)
    Xt, Yt = load(test)
    read = time.perf_counter() - t0
    gamma = 1.0 / (2.0 * sigma)
    approx = Nystroem(gamma=gamma, n_components=rank, random_state=0) if method == "nystrom" else RBFSampler(
        gamma=gamma, n_components=rank, random_state=0)
    model = make_pipeline(approx, Ridge(alpha=lam, fit_intercept=False))
    t0 = time.perf_counter()
    model.fit(X, Y)
    fit = time.perf_counter() - t0
    t0 = time.perf_counter()
    P = model.predict(Xt)
    predict = time.perf_counter() - t0
    rms = float(np.sqrt(np.mean((P - Yt) ** 2)))
    print(f"sklearn-{method},{len(X)},{rank},{read:.3f},{fit:.3f},{1e6 * predict / len(Xt):.3f},{rms:.6f}")


if __name__ == "__main__":
    main()
