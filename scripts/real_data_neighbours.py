#!/usr/bin/python3
"""How far a data set's test rows are from its training rows, against how far
consecutive training rows are from each other (docs/real-data.md, "Folds on
time series"): a test set as close to the training rows as consecutive rows
are measures interpolation within the logged motion, not new motion.

    real_data_neighbours.py DATA_DIR [data set ...]

Inputs (q, qd, qdd) scaled by the training rows' standard deviation; medians
of Euclidean distances. numpy + scipy.
"""
import sys

import numpy as np
from scipy.spatial import cKDTree


def inputs(path):
    a = np.loadtxt(path, delimiter=",", skiprows=1)
    return a[:, : 3 * (a.shape[1] // 4)]


def main(argv):
    if len(argv) < 2:
        sys.stderr.write(__doc__)
        return 2
    sets = argv[2:] or ["sarcos-ias-real", "barrett-wam-ias-real"]
    print("| data set | consecutive training rows | test row to nearest training row | random pairs of training rows |")
    print("|---|---|---|---|")
    for ds in sets:
        train = inputs(f"{argv[1]}/{ds}/train.csv")
        test = inputs(f"{argv[1]}/{ds}/test.csv")
        scale = train.std(axis=0)
        scale[scale == 0] = 1
        train, test = train / scale, test / scale
        consecutive = np.median(np.linalg.norm(np.diff(train, axis=0), axis=1))
        nearest = np.median(cKDTree(train).query(test)[0])
        pairs = np.median(np.linalg.norm(train[np.random.default_rng(0).permutation(len(train))] - train, axis=1))
        print(f"| {ds} | {consecutive:.3g} | {nearest:.3g} | {pairs:.3g} |")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
