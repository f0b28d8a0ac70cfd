"""Simulated data sets: dynkern.simulate (SPEC section 4, docs/robot.md)."""

import math
import numbers
from typing import NamedTuple, Optional

import numpy as np

from . import _dynkern


class Simulation(NamedTuple):
    """A simulated data set (the arrays own their memory)."""

    X: np.ndarray
    """n x 3N states: columns q1..qN (rad), qd1..qdN (rad/s), qdd1..qddN (rad/s^2)."""
    tau: np.ndarray
    """n x N torques as in the data file: noisy when noise > 0, normalised when normalize."""
    clean_tau: np.ndarray
    """n x N noise-free torques of the same states, normalised like ``tau``."""
    torque_scale: Optional[np.ndarray]
    """Per-joint scale (N m) the torques were divided by; None when not normalising."""
    robot: "_dynkern.Robot"
    """The robot with the torque scale of these data (simulate a test set with it to normalise it the same way)."""


def _seed(name, value):
    if isinstance(value, bool) or not isinstance(value, numbers.Integral) or not 0 <= value < 2**64:
        raise ValueError(f"{name}: expected an integer in [0, 2^64), got {value!r}")
    return int(value)


def _pair(name, value):
    try:
        lo, hi = (float(v) for v in value)
    except (TypeError, ValueError):
        raise ValueError(f"{name}: expected a pair (lo, hi) of numbers, got {value!r}") from None
    return lo, hi


def simulate(robot, n, seed, *, friction=False, normalize=False, noise=0.0, q_range=(-math.pi, math.pi),
             qd_range=(-2.0, 2.0), qdd_range=(-4.0, 4.0), trajectory=False, harmonics=5, band=(0.1, 1.0),
             rate=100.0, count=1):
    """Simulates ``n`` samples of ``robot``: states and recursive Newton-Euler torques.

    The same computation as ``dynkern simulate`` (bitwise: the same seed gives
    the same arrays, at any thread count; sample s depends only on (seed, s)).

    robot: a :class:`dynkern.Robot` (``Robot.random(dof, seed)``, ``Robot.from_json(path)``).
    n: samples (>= 1). seed: seed of the states and the noise.
    friction: add viscous + Coulomb friction. normalize: divide each joint's
    torques by the robot's stored scale, else by the largest |tau| of these
    noise-free torques. noise: standard deviation of Gaussian noise added after
    normalising. q_range, qd_range, qdd_range: uniform state ranges (rad,
    rad/s, rad/s^2). trajectory: sample sums of sinusoids instead (harmonics,
    band (Hz), rate (samples/s), count trajectories).

    Returns a :class:`Simulation` (X, tau, clean_tau, torque_scale, robot).
    ValueError for invalid options.
    """
    if isinstance(n, bool) or not isinstance(n, numbers.Integral):
        raise ValueError(f"n: expected an integer >= 1, got {n!r}")
    d = _dynkern._simulate(robot, int(n), _seed("seed", seed), bool(friction), bool(normalize), float(noise),
                           _pair("q_range", q_range), _pair("qd_range", qd_range), _pair("qdd_range", qdd_range),
                           bool(trajectory), int(harmonics), _pair("band", band), float(rate), int(count))
    scale = None if d["torque_scale"] is None else np.array(d["torque_scale"])
    return Simulation(d["X"], d["tau"], d["clean_tau"], scale, d["robot"])
