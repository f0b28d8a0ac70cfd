#!/usr/bin/python3
"""Synthetic 7-DOF data sets for the low-rank benchmarks (timing only).

States are i.i.d. uniform as in SPEC §4 (q in [-pi, pi], qd in [-2, 2],
qdd in [-4, 4]); the torques are a smooth, robot-like function of them
(gravity-like sin/cos terms, inertia-like qdd couplings, Coriolis-like qd
products) plus N(0, 0.05^2) noise. Not a robot: for the study on a simulated
robot use `dynkern simulate` (docs/rank-study.md).

usage: make_lowrank_data.py OUT.csv N_SAMPLES [DOF] [SEED]
"""
import sys

import numpy as np


def main():
    out, n = sys.argv[1], int(sys.argv[2])
    dof = int(sys.argv[3]) if len(sys.argv) > 3 else 7
    seed = int(sys.argv[4]) if len(sys.argv) > 4 else 0
    rng = np.random.default_rng(seed)
    q = rng.uniform(-np.pi, np.pi, (n, dof))
    qd = rng.uniform(-2, 2, (n, dof))
    qdd = rng.uniform(-4, 4, (n, dof))
    cum = np.cumsum(q, axis=1)
    tau = np.empty((n, dof))
    for j in range(dof):
        g = np.sin(cum[:, j]) + 0.5 * np.cos(cum[:, min(j + 1, dof - 1)])
        m = (1.0 + 0.3 * np.cos(q[:, (j + 1) % dof])) * qdd[:, j] + 0.2 * qdd[:, (j + 2) % dof] * np.cos(q[:, j])
        c = 0.1 * qd[:, j] * qd[:, (j + 1) % dof] * np.sin(q[:, (j + 1) % dof])
        tau[:, j] = g + 0.2 * m + c
    tau /= np.abs(tau).max(axis=0)
    tau += rng.normal(0.0, 0.05, tau.shape)
    header = ",".join([f"q{i}" for i in range(1, dof + 1)] + [f"qd{i}" for i in range(1, dof + 1)] +
                      [f"qdd{i}" for i in range(1, dof + 1)] + [f"tau{i}" for i in range(1, dof + 1)])
    np.savetxt(out, np.hstack([q, qd, qdd, tau]), delimiter=",", header=header, comments="", fmt="%.9g")


if __name__ == "__main__":
    main()
