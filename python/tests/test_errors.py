"""Errors become Python exceptions with the library's one-line messages: invalid arguments and data ->
ValueError, files -> OSError, numerical failure -> dynkern.NumericalError (a RuntimeError)."""

import re

import numpy as np
import pytest
import scipy.sparse

import dynkern

KR = dynkern.KernelRidge


@pytest.fixture(scope="module")
def xy(data3):
    train, _ = data3
    return train.X[:60], train.tau[:60]


@pytest.fixture(scope="module")
def fitted(xy):
    return KR(cv=0, lam=1e-3, kernel="rbfs", sigma=4.0).fit(*xy)


def raises(kind, message):
    """pytest.raises for exactly `message` (one line, matched literally)."""
    assert "\n" not in message
    return pytest.raises(kind, match="^" + re.escape(message) + "$")


def with_value(a, index, value):
    a = a.copy()
    a[index] = value
    return a


@pytest.mark.parametrize("kwargs, message", [
    (dict(kernel="foo"), "kernel: expected one of pol, rbf, rbfs, mkl, got 'foo'"),
    (dict(solver="qr"), "solver: expected one of exact, nystrom, rff, sparse-lowrank, got 'qr'"),
    (dict(cv=0), "lam is required with cv=0 (or cross-validate with cv=K)"),
    (dict(cv=0, lam=-1), "lam: expected a finite value >= 0, got -1"),
    (dict(cv=0, lam=[1e-3, 1e-2]), "lam: expected 1 value or N = 3 values (one per joint), got 2 values"),
    (dict(cv=0, lam=1, sigma=-1), "sigma: expected a finite value > 0, got -1"),
    (dict(cv=0, lam=1, kernel="mkl", delta=2), "delta: expected a value in [0, 1], got 2"),
    (dict(cv=3, kernel="mkl", delta_grid=[0.5, 1.5]), "delta_grid: expected values >= 0 and <= 1, got 1.5"),
    (dict(cv=0, lam=1, delta=0.5), "delta and delta_grid need kernel='mkl'"),
    (dict(cv=0, lam=1, sigma_rbfs=2.0), "sigma_rbfs and sigma_rbfs_grid need kernel='mkl' (pol, rbf and rbfs take sigma)"),
    (dict(cv=0, lam=1, rank=100), "rank needs solver='nystrom', 'rff' or 'sparse-lowrank'"),
    (dict(cv=0, lam=1, solver="rff", rank=101), "rank: expected an even count >= 2 (cos/sin pairs), got 101"),
    (dict(cv=0, lam=1, taper_radius=1.0), "taper_radius and taper_radius_grid need solver='sparse-lowrank'"),
    (dict(cv=3, cv_split="blocks"), "cv split: expected one of auto, random, contiguous, got 'blocks'"),
    (dict(cv=1), "cv: expected a number of folds >= 2 (0 = no cross-validation), got 1"),
    (dict(cv=3, sigma=1.0, sigma_grid=[1, 2]), "sigma and sigma_grid both given: use one of them"),
    (dict(cv=0, lam=1, sigma_grid=[1, 2]), "the *_grid settings need cv=K"),
    (dict(cv=0, lam=1, ignore_q=4), "ignore_q: expected joint indices in [1, 3], got 4"),
    (dict(cv=0, lam=1, ignore_q="all"), "ignore_q: expected None, 'auto', a 1-based joint or a sequence of them, got 'all'"),
    (dict(cv=0, lam=1, ignore_q="auto"), "ignore_q='auto' needs cv=K (cross-validation decides it)"),
    (dict(cv=0, lam=1, solver="sparse-lowrank"),
     "taper_radius is required with solver='sparse-lowrank' (or cross-validate with cv=K)"),
    (dict(cv=0, lam=1, n_threads=-1), "n_threads: expected None or an integer >= 0 (0 = all cores), got -1"),
    (dict(cv=0, lam=1, mean="rigid-body"),
     "mean: expected None or 'rbd' (the rigid-body dynamics of robot), got 'rigid-body'"),
])
def test_invalid_settings(kwargs, message, xy):
    with raises(ValueError, message):
        KR(**kwargs).fit(*xy)


def test_invalid_data(xy):
    X, Y = xy
    est = KR(cv=0, lam=1e-3, kernel="rbfs")
    for kernel in ("pol", "rbfs", "mkl"):
        with raises(ValueError, f"kernel='{kernel}' needs the robot layout: X of 3N = 9 columns (q, qd, qdd of the "
                                "N = 3 joints of Y; got 8 columns, general data, which only kernel='rbf' fits)"):
            KR(cv=0, lam=1e-3, kernel=kernel).fit(X[:, :8], Y)
    with raises(ValueError, "ignore_q needs the robot layout: X of 3N = 9 columns (q, qd, qdd of the N = 3 joints "
                            "of Y; got 8 columns, general data, which only kernel='rbf' fits)"):
        KR(cv=0, lam=1e-3, ignore_q=1).fit(X[:, :8], Y)
    with raises(ValueError, "lam: expected 1 value or k = 3 values (one per output), got 2 values"):
        KR(cv=0, lam=[1e-3, 1e-2]).fit(X[:, :8], Y)
    with raises(ValueError, "Y: expected 60 rows (one per row of X), got 59"):
        est.fit(X, Y[:-1])
    with raises(ValueError, "X: expected a 2-D array (rows = samples), got a 1-D array of shape (9,); Reshape your data: a single "
                            "sample is X.reshape(1, -1)"):
        est.fit(X[0], Y)
    with raises(ValueError, "X: Complex data not supported (expected real numbers, got complex values)"):
        est.fit(X + 1j, Y)
    with pytest.raises(TypeError, match="sparse"):
        est.fit(scipy.sparse.csr_matrix(X), Y)
    with raises(ValueError, "cv: expected at most n_samples = 2 folds (at least one sample per fold), got 3"):
        KR(cv=3).fit(X[:2], Y[:2])


def test_nan_and_inf_in_training_data(xy):
    X, Y = xy
    with raises(ValueError, "training data: expected finite values, got NaN or Inf"):
        KR(cv=3).fit(with_value(X, (3, 2), np.nan), Y)
    with raises(ValueError, "targets: expected finite values, got NaN or Inf"):
        KR(cv=0, lam=1e-3).fit(X, with_value(Y, (3, 1), np.inf))
    with pytest.raises(ValueError, match="expected a finite value, got NaN"):
        KR(cv=0, lam=1e-3).fit(with_value(X, (3, 2), np.nan), Y)


def test_prediction_errors(fitted, xy):
    X, _ = xy
    with raises(ValueError, "input columns: expected 3N = 9 (the model's N = 3), got 6"):
        fitted.model_.predict(X[:, :6])  # N mismatch with a model
    with raises(ValueError, "X has 6 features, but KernelRidge is expecting 9 features as input."):
        fitted.predict(X[:, :6])  # the estimator says it the scikit-learn way
    with raises(ValueError, "input row 4: expected finite values, got NaN or Inf"):
        fitted.predict(with_value(X, (3, 5), np.nan))
    p = dynkern.Predictor(fitted.model_)
    with raises(ValueError, "x: expected a 1-D array of 9 values (q, qd, qdd), got shape (6,)"):
        p.predict(X[0, :6])
    with raises(ValueError, "x: expected 9 finite values, got NaN or Inf"):
        p.predict(with_value(X[0], 1, np.inf))
    with pytest.raises(ValueError, match="^out: expected a writable contiguous float64 array of 3 values"):
        p.predict(X[0], out=np.empty(3, dtype=np.float32))


def test_numerical_failure_is_a_numerical_error(xy):
    X, Y = xy
    twice = np.vstack([X, X]), np.vstack([Y, Y])  # every sample twice and lambda = 0: K + 0 I is singular
    with pytest.raises(dynkern.NumericalError, match=r"^K \+ lambda\*I is not numerically positive definite "
                                                     r"\(lambda = 0, .*\): increase lambda$") as info:
        KR(kernel="rbf", sigma=1.0, lam=0.0, cv=0).fit(*twice)
    assert isinstance(info.value, RuntimeError)
    with pytest.raises(dynkern.NumericalError, match="every candidate failed"):
        KR(kernel="rbf", cv=2, lambda_grid=[0.0], sigma_grid=[1.0]).fit(*twice)


def test_file_errors(tmp_path, fitted):
    with raises(OSError, f"cannot read '{tmp_path}/missing.dkm': No such file or directory"):
        dynkern.load_model(tmp_path / "missing.dkm")
    with raises(OSError, f"cannot write '{tmp_path}/no/such/dir/m.dkm': directory '{tmp_path}/no/such/dir' "
                         "does not exist"):
        fitted.save(tmp_path / "no" / "such" / "dir" / "m.dkm")
    (tmp_path / "junk.dkm").write_bytes(b"not a model")
    with raises(ValueError, f"{tmp_path}/junk.dkm: not a dynkern model file"):
        dynkern.load_model(str(tmp_path / "junk.dkm"))
    good = fitted.model_.to_bytes()
    with pytest.raises(ValueError, match="^truncated: "):
        dynkern.Model.from_bytes(good[: len(good) // 2], source="truncated")
    with raises(OSError, f"cannot read '{tmp_path}/robot.json': No such file or directory"):
        dynkern.Robot.from_json(tmp_path / "robot.json")
    with raises(ValueError, "robot json: link 1: missing field 'alpha'"):
        dynkern.Robot.from_json_text('{"links": [{"a": 1}]}')
    assert not list(tmp_path.glob("**/*.tmp.*"))  # nothing half-written


def test_other_entry_points(robot3, xy):
    X, _ = xy
    with raises(ValueError, "X: expected 3N columns (q, qd, qdd of N joints; kernel='rbf' takes any number), "
                            "got 4 columns"):
        dynkern.gram("pol", X[:, :4])
    with raises(ValueError, "sigma: expected a finite value > 0, got 0"):
        dynkern.gram("rbfs", X, sigma=0)
    with raises(ValueError, "kernel: expected one of pol, rbf, rbfs, mkl, got 'gauss'"):
        dynkern.gram("gauss", X)
    with raises(ValueError, "seed: expected an integer in [0, 2^64), got -1"):
        dynkern.simulate(robot3, 5, seed=-1)
    with raises(ValueError, "qd_range: expected lo < hi, got 2,1"):
        dynkern.simulate(robot3, 5, seed=1, qd_range=(2, 1))
    with raises(ValueError, "q: expected a 1-D array of 3 values, got an array of shape (2,)"):
        robot3.rnea(np.zeros(2), np.zeros(3), np.zeros(3))
