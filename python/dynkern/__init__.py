"""dynkern: robot inverse dynamics (q, qd, qdd -> tau) by kernel ridge regression, over the C++ library.

    import dynkern
    robot = dynkern.Robot.random(3, seed=7)
    train = dynkern.simulate(robot, 2000, seed=1, normalize=True)
    est = dynkern.KernelRidge(kernel="pol", cv=3).fit(train.X, train.tau)
    test = dynkern.simulate(train.robot, 500, seed=2, normalize=True)
    print(est.score(test.X, test.tau))

docs/python.md is the guide: the estimator's keywords (the flags of
``dynkern fit``), arrays and copies, threads and the GIL, errors.
"""

from . import _threads  # sets OMP_WAIT_POLICY before the core loads libgomp: keep it first

from ._dynkern import (  # noqa: E402
    Model,
    NumericalError,
    Predictor,
    Robot,
    __version__,
    gram,
    load_model,
    num_threads,
    set_num_threads,
)
from ._simulate import Simulation, simulate  # noqa: E402

wait_policy = _threads.wait_policy


def __getattr__(name):
    # KernelRidge imports scikit-learn (a second or more): only when it is used, so that programs that
    # only load models and predict start quickly.
    if name == "KernelRidge":
        from ._estimator import KernelRidge

        return KernelRidge
    raise AttributeError(f"module 'dynkern' has no attribute {name!r}")

__all__ = [
    "KernelRidge",
    "Model",
    "NumericalError",
    "Predictor",
    "Robot",
    "Simulation",
    "gram",
    "load_model",
    "num_threads",
    "set_num_threads",
    "simulate",
    "wait_policy",
    "__version__",
]
