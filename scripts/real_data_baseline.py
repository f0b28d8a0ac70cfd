#!/usr/bin/python3
"""Linear least-squares baseline for docs/real-data.md (tau ~ [1, q, qd, qdd] per joint).

    real_data_baseline.py TRAIN.csv TEST.csv OUT.metrics.csv [--exclude-rows-of TRAIN.csv]

Fits ordinary least squares with an intercept per joint on the training rows (numpy.linalg.lstsq)
and writes the test errors in the format of `dynkern predict --metrics-out`
(subset,joint,n,mse,nmse,rms,pe). With --exclude-rows-of it adds the subset of test rows that
do not occur verbatim in that file. Independent of dynkern (numpy only): a reference point that
the GPML book also quotes for SARCOS (linear regression, SMSE 0.075 on torque 1).
"""
import csv
import sys

import numpy as np


def load(path):
    with open(path, newline="") as f:
        r = csv.reader(f)
        header = next(r)
        data = np.array([[float(v) for v in row] for row in r])
    n_joints = sum(1 for h in header if h.startswith("tau"))
    x_cols = [i for i, h in enumerate(header) if not h.startswith("tau")]
    t_cols = [header.index(f"tau{j}") for j in range(1, n_joints + 1)]
    return data[:, x_cols], data[:, t_cols], data


def rows(subset, e, t):
    out = []
    mse = (e ** 2).mean(axis=0)
    var = t.var(axis=0)
    nmse = mse / var
    for j in range(t.shape[1]):
        out.append([subset, j + 1, len(t), mse[j], nmse[j], np.sqrt(mse[j]), np.abs(e[:, j]).max()])
    out.append([subset, "mean", len(t), mse.mean(), nmse.mean(), np.sqrt(mse.mean()), np.abs(e).max()])
    return out


def main(argv):
    if len(argv) not in (4, 6):
        sys.stderr.write(__doc__)
        return 2
    xtr, ttr, _ = load(argv[1])
    xte, tte, rte = load(argv[2])
    a = np.hstack([np.ones((len(xtr), 1)), xtr])
    w, *_ = np.linalg.lstsq(a, ttr, rcond=None)
    pred = np.hstack([np.ones((len(xte), 1)), xte]) @ w
    e = pred - tte
    table = rows("all", e, tte)
    if len(argv) == 6 and argv[4] == "--exclude-rows-of":
        _, _, rtr = load(argv[5])
        seen = {tuple(r) for r in rtr}
        keep = np.array([tuple(r) not in seen for r in rte])
        table += rows("not-in-reference", e[keep], tte[keep])
    with open(argv[3], "w", newline="") as f:
        wr = csv.writer(f, lineterminator="\n")
        wr.writerow(["subset", "joint", "n", "mse", "nmse", "rms", "pe"])
        for r in table:
            wr.writerow([r[0], r[1], r[2]] + [repr(float(v)) for v in r[3:]])
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
