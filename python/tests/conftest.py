"""Shared fixtures of the Python tests (run by ctest as python.pytest, PYTHONPATH=build/python)."""

import os
import subprocess

import numpy as np
import pytest

import dynkern


@pytest.fixture(scope="session")
def robot3():
    return dynkern.Robot.random(3, seed=7)


@pytest.fixture(scope="session")
def data3(robot3):
    """A small noisy 3-joint training set and a test set normalised like it."""
    train = dynkern.simulate(robot3, 240, seed=1, friction=True, normalize=True, noise=0.02)
    test = dynkern.simulate(train.robot, 60, seed=2, friction=True, normalize=True)
    return train, test


@pytest.fixture(scope="session")
def cli():
    """The dynkern command-line tool of this build (ctest passes DYNKERN_CLI)."""
    path = os.environ.get("DYNKERN_CLI", "")
    if not path or not os.path.exists(path):
        pytest.skip("the dynkern CLI is not built (DYNKERN_CLI unset)")

    def run(*args):
        done = subprocess.run([path, *map(str, args)], capture_output=True, text=True)
        if done.returncode != 0:
            raise AssertionError(f"dynkern {' '.join(map(str, args))} failed:\n{done.stderr}")
        return done.stdout

    return run


def write_dataset(path, X, tau):
    """A data-set CSV in the canonical column order, 17 significant digits (reads back bit for bit)."""
    n_joints = X.shape[1] // 3
    header = [f"{p}{i}" for p in ("q", "qd", "qdd") for i in range(1, n_joints + 1)]
    header += [f"tau{i}" for i in range(1, tau.shape[1] + 1)]
    np.savetxt(path, np.hstack([X, tau]), delimiter=",", header=",".join(header), comments="", fmt="%.17g")


def read_csv(path):
    """A CSV with a header row as (names, n x columns array)."""
    with open(path, encoding="utf-8") as f:
        names = f.readline().strip().split(",")
    return names, np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
