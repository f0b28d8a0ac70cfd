"""dynkern.KernelRidge: a scikit-learn regressor over dynkern's C++ core."""

import numbers
import os

import numpy as np
import scipy.sparse
from sklearn.base import BaseEstimator, RegressorMixin
from sklearn.utils.validation import check_array, check_is_fitted

from . import _dynkern
from ._threads import check_thread_count, thread_count

try:  # scikit-learn >= 1.6
    from sklearn.utils.validation import validate_data as _validate_data
except ImportError:  # Debian 12's 1.2

    def _validate_data(estimator, X, **kwargs):
        return estimator._validate_data(X, **kwargs)

_GRIDS = ("sigma_grid", "sigma_rbfs_grid", "delta_grid", "lambda_grid", "sigma_grid_median", "taper_radius_grid")
_STRINGS = ("kernel", "solver", "cv_split", "centres", "nystrom_formulation", "pol_features", "sparse_factorization",
            "cholesky", "lambda_path")
_INTS = ("pivot_pool", "taper_smoothness", "tile_size")
_OPTIONAL_NUMBERS = ("sigma", "sigma_rbfs", "delta", "taper_radius")


def _is_int(v):
    return isinstance(v, numbers.Integral) and not isinstance(v, bool)


def _number(name, v):
    if isinstance(v, bool) or not isinstance(v, numbers.Real):
        raise ValueError(f"{name}: expected a number, got {v!r}")
    return float(v)


def _numbers(name, v):
    """A number or a sequence of numbers as a list of floats."""
    if isinstance(v, numbers.Real) and not isinstance(v, bool):
        return [float(v)]
    if isinstance(v, (str, bytes)) or not hasattr(v, "__iter__"):
        raise ValueError(f"{name}: expected a number or a sequence of numbers, got {v!r}")
    return [_number(name, x) for x in v]


def _ignore_q(v):
    """(auto, joints) for ignore_q = None, 'auto', a 1-based joint or a sequence of them."""
    if v is None:
        return False, []
    if isinstance(v, str):
        if v != "auto":
            raise ValueError(f"ignore_q: expected None, 'auto', a 1-based joint or a sequence of them, got {v!r}")
        return True, []
    joints = [v] if _is_int(v) else list(v) if hasattr(v, "__iter__") else None
    if joints is None or not all(_is_int(j) for j in joints):
        raise ValueError(f"ignore_q: expected None, 'auto', a 1-based joint or a sequence of them, got {v!r}")
    return False, [int(j) for j in joints]


def _check_dense(a, name, dims):
    """One-line errors for what scikit-learn's validation would report at length."""
    if scipy.sparse.issparse(a):
        raise TypeError(f"{name}: expected a dense array, got a sparse matrix (dynkern takes no sparse input; "
                        f"use {name}.toarray())")
    # Sequences and array-likes without dtype and shape (some refuse numpy's array functions) are
    # looked at through np.asarray.
    arr = a if all(hasattr(a, k) for k in ("dtype", "ndim", "shape")) else np.asarray(a)
    if arr.dtype.kind == "c":
        raise ValueError(f"{name}: Complex data not supported (expected real numbers, got complex values)")
    if arr.ndim not in dims:
        expected = "a 2-D array (rows = samples)" if dims == (2,) else "a 1-D or 2-D array (rows = samples)"
        hint = "; Reshape your data: a single sample is X.reshape(1, -1)" if arr.ndim == 1 else ""
        raise ValueError(f"{name}: expected {expected}, got a {arr.ndim}-D array of shape {arr.shape}{hint}")


class KernelRidge(RegressorMixin, BaseEstimator):
    """Kernel ridge regression of robot inverse dynamics (q, qd, qdd -> tau) over dynkern's C++ core.

    The keywords are the flags of ``dynkern fit`` (docs/guide.md) under Python
    names; ``fit`` with the same settings computes the same model, bit for bit,
    as the command line on the same data. ``X`` holds n rows of 3N inputs
    (q1..qN in rad, qd1..qdN in rad/s, qdd1..qddN in rad/s^2, the column order
    of the CSV files); ``Y`` the n x N torques (1-D for N = 1).

    With ``kernel="rbf"``, X and Y may be any data (general data, SPEC 9):
    X n x d, Y n x k or a 1-D y, as scikit-learn's
    ``KernelRidge(kernel="rbf", gamma=1 / (2 * sigma), alpha=lam)``. X with a
    column count other than 3 x Y's is general data; pol, rbfs, mkl and
    ``ignore_q`` need the robot layout and raise ValueError on it.

    Parameters
    ----------
    kernel : {'rbf', 'rbfs', 'pol', 'mkl', 'none'}, default 'rbf'
        The kernel (SPEC section 2): rbf on the raw inputs, rbfs on
        (cos q, sin q, qd, qdd), pol the structured kernel, mkl = pol + rbfs;
        'none' (with mean='rbd'): the physics mean alone (``--kernel none``).
    solver : {'exact', 'nystrom', 'rff', 'sparse-lowrank'}, default 'exact'
    sigma, sigma_rbfs, delta : float, optional
        Kernel parameters (pol/rbf/rbfs sigma, mkl's pol sigma; mkl's rbfs
        sigma; mkl's weight in [0, 1]). Without cv the defaults are 1, 1, 0.5;
        under cv a given value fixes the parameter, else its grid is searched.
    lam : float or sequence of float, optional
        Ridge lambda added to the Gram diagonal (``--lambda``): one value or
        one per joint; required with cv=0; under cv, the lambda grid.
    ignore_q : None, 'auto', int or sequence of int
        1-based joints whose angle the kernel ignores; 'auto' (cv only) tries
        with and without joint 1's.
    cv : int, default 3
        Folds of cross-validation (0: none; each joint picks its own parameters).
    cv_split : {'auto', 'random', 'contiguous'}, default 'auto'
        How the rows are dealt into folds (``--cv-split``): contiguous blocks
        when consecutive rows look like a time series, random folds otherwise.
    sigma_grid, sigma_rbfs_grid, delta_grid, lambda_grid, sigma_grid_median : sequence of float, optional
        The CV grids (``--sigma-grid`` ...; ``sigma_grid_median``: the rbf/rbfs
        sigma grid as multiples of the median heuristic). None: the defaults.
    scale_inputs : bool, optional
        Divide qd, qdd (rbf: all) columns by their training std. None: on under
        cv, off otherwise (the CLI's default; False under cv is ``--raw``).
    standardize_targets : bool, default False
        Learn (tau - mean) / std per joint.
    rank : int, optional
        Centres m (Nystrom, sparse + low-rank) or features D (rff); None: 1000.
        Refused with the exact solver, as ``--rank`` is.
    centres, pivot_pool, nystrom_formulation, pol_features :
        Nystrom / random-feature / sparse + low-rank options (docs/solvers.md).
    taper_radius, taper_radius_grid, taper_smoothness, sparse_factorization, max_factor_mib :
        Sparse + low-rank options (docs/sparse-lowrank.md).
    tile_size, cholesky, lambda_path :
        Performance options (results do not depend on them beyond rounding).
    seed : int, default 0
        Seed of the CV folds, the Nystrom centres and the random features.
    n_threads : int, optional
        Threads for fit and predict (0: all cores; None: leave the setting).
    robot : None, dynkern.Robot or path
        The robot of the physics mean (``--robot``): a dynkern.Robot, or a
        robot file, dynkern JSON or URDF (read by ``Robot.from_file``). Its N
        must be Y's. Only with mean='rbd'.
    mean : None or 'rbd'
        ``--mean rbd``: tau = Y(q, qd, qdd) pi + kernel parts, pi (the robot's
        lumped parameters) identified first, the kernels fitted to the
        residual (docs/guide.md, "A physics mean").
    mean_terms, mean_consistency, mean_prior : str, optional
        ``--mean-terms`` (a subset of 'rigid,viscous,coulomb,offset', the
        default), ``--mean-consistency`` ('consistent', the default, or
        'none'), ``--mean-prior`` ('none', the default, or 'nominal': towards
        the robot's own parameters, the weight by contiguous CV over cv blocks,
        5 with cv=0). Only with mean='rbd'. None: the default.
    mean_fit : {None, 'joint', 'backfit'}
        ``--mean-fit``: pi and the kernel parts at the optimum of one objective
        ('joint', the default) or pi identified alone and the kernels fitted to
        its residual ('backfit'; docs/guide.md, "A physics mean"). Only with
        mean='rbd'.

    Attributes
    ----------
    model_ : dynkern.Model
        The fitted model (``model_.save(path)`` writes the CLI's file).
    n_features_in_ : int
        3N (general data: d).
    n_outputs_ : int
        N (general data: k).
    sigma_, sigma_rbfs_, delta_, lambda_, taper_radius_ : ndarray of shape (N,)
        The hyper-parameters each joint was fitted with (chosen by CV if cv > 0).
    ignore_q_ : list of tuple
        Per joint, the ignored joint angles.
    cv_results_ : dict or None
        The cross-validation search (None with cv=0): ``params`` (list of dicts),
        ``param_sigma``, ``param_sigma_rbfs``, ``param_delta``, ``param_lambda``,
        ``param_ignore_q``, ``param_taper_radius``, ``mean_test_mse`` and
        ``rank_test_mse`` (n_candidates x N: each joint chooses its own),
        ``best_index`` (per joint) and ``folds`` (fold of each sample).
    mean_parameters_ : ndarray of shape (13N,)
        With mean='rbd': the identified parameters pi in the 13N layout
        (docs/identification.md; 0 for unused columns).
    mean_summary_ : str
        With mean='rbd': the mean's one-line summary, as ``dynkern fit`` prints it.
    best_index_ : ndarray of shape (N,) or None
        Per joint, the chosen row of ``cv_results_``.
    fit_info_ : dict
        What the fit did: the scalings applied (``scale_inputs``,
        ``standardize_targets``), one dict per fitted part (``parts``: its
        1-based joints, kernel, rank, jitter and the solver's description, the
        lines ``dynkern fit`` prints) and, under cv, the split used and why
        (``cv_split``, ``cv_split_reason``).
    """

    def __init__(self, kernel="rbf", *, solver="exact", sigma=None, sigma_rbfs=None, delta=None, lam=None,
                 ignore_q=None, cv=3, cv_split="auto", sigma_grid=None, sigma_rbfs_grid=None, delta_grid=None,
                 lambda_grid=None, sigma_grid_median=None, scale_inputs=None, standardize_targets=False, rank=None,
                 centres="uniform", pivot_pool=20000, nystrom_formulation="auto", pol_features="auto",
                 taper_radius=None, taper_radius_grid=None, taper_smoothness=1, sparse_factorization="auto",
                 max_factor_mib=8192.0, tile_size=128, cholesky="tiled", lambda_path="pcg", seed=0, n_threads=None,
                 robot=None, mean=None, mean_terms=None, mean_consistency=None, mean_prior=None, mean_fit=None):
        self.kernel = kernel
        self.solver = solver
        self.sigma = sigma
        self.sigma_rbfs = sigma_rbfs
        self.delta = delta
        self.lam = lam
        self.ignore_q = ignore_q
        self.cv = cv
        self.cv_split = cv_split
        self.sigma_grid = sigma_grid
        self.sigma_rbfs_grid = sigma_rbfs_grid
        self.delta_grid = delta_grid
        self.lambda_grid = lambda_grid
        self.sigma_grid_median = sigma_grid_median
        self.scale_inputs = scale_inputs
        self.standardize_targets = standardize_targets
        self.rank = rank
        self.centres = centres
        self.pivot_pool = pivot_pool
        self.nystrom_formulation = nystrom_formulation
        self.pol_features = pol_features
        self.taper_radius = taper_radius
        self.taper_radius_grid = taper_radius_grid
        self.taper_smoothness = taper_smoothness
        self.sparse_factorization = sparse_factorization
        self.max_factor_mib = max_factor_mib
        self.tile_size = tile_size
        self.cholesky = cholesky
        self.lambda_path = lambda_path
        self.seed = seed
        self.n_threads = n_threads
        self.robot = robot
        self.mean = mean
        self.mean_terms = mean_terms
        self.mean_consistency = mean_consistency
        self.mean_prior = mean_prior
        self.mean_fit = mean_fit

    def _settings(self):
        """The keywords as the C++ adapter's FitSettings (types checked; values checked in C++)."""
        s = _dynkern.FitSettings()
        self._mean_settings(s)
        for name in _STRINGS:
            value = getattr(self, name)
            if not isinstance(value, str):
                raise ValueError(f"{name}: expected a string, got {value!r}")
            setattr(s, name, value)
        for name in _INTS + ("cv", "seed"):
            value = getattr(self, name)
            if not _is_int(value) or (name in ("cv", "seed") and value < 0):
                raise ValueError(f"{name}: expected an integer{' >= 0' if name in ('cv', 'seed') else ''}, got {value!r}")
            setattr(s, name, int(value))
        if self.rank is not None and not _is_int(self.rank):
            raise ValueError(f"rank: expected None or an integer, got {self.rank!r}")
        s.rank = None if self.rank is None else int(self.rank)
        for name in _OPTIONAL_NUMBERS:
            value = getattr(self, name)
            setattr(s, name, None if value is None else _number(name, value))
        for name in _GRIDS:
            value = getattr(self, name)
            setattr(s, name, [] if value is None else _numbers(name, value))
        s.lam = [] if self.lam is None else _numbers("lam", self.lam)
        s.ignore_q_auto, s.ignore_q = _ignore_q(self.ignore_q)
        for name in ("scale_inputs", "standardize_targets"):
            value = getattr(self, name)
            if not (isinstance(value, (bool, np.bool_)) or (value is None and name == "scale_inputs")):
                raise ValueError(f"{name}: expected True or False, got {value!r}")
        s.scale_inputs = None if self.scale_inputs is None else bool(self.scale_inputs)
        s.standardize_targets = bool(self.standardize_targets)
        s.max_factor_mib = _number("max_factor_mib", self.max_factor_mib)
        check_thread_count(self.n_threads)
        return s

    def _mean_settings(self, s):
        """robot, mean and mean_* into the FitSettings (combinations checked in C++, as the CLI's flags)."""
        robot = self.robot
        if isinstance(robot, (str, os.PathLike)):
            s.robot_source = os.fspath(robot)
            robot = _dynkern.Robot.from_file(robot)
        elif robot is not None and not isinstance(robot, _dynkern.Robot):
            raise ValueError(f"robot: expected None, a dynkern.Robot or a robot file (URDF or JSON), got {robot!r}")
        s.robot = robot
        for name in ("mean", "mean_terms", "mean_consistency", "mean_prior", "mean_fit"):
            value = getattr(self, name)
            if value is not None and not isinstance(value, str):
                raise ValueError(f"{name}: expected None or a string, got {value!r}")
        s.mean = "" if self.mean is None else self.mean
        s.mean_terms, s.mean_consistency, s.mean_prior = self.mean_terms, self.mean_consistency, self.mean_prior
        s.mean_fit = self.mean_fit

    def fit(self, X, Y, progress=None):
        """Fits the model to X (n x 3N) and Y (n x N, or n for N = 1), or rbf to general X (n x d), Y (n x k); returns self.

        The GIL is released during the fit. ``progress(done, total)`` is called
        after each kernel configuration of the cross-validation (done counts
        folds) and at the step boundaries of the fit itself (without CV, and
        the refit after it: done counts the steps of the stage running, e.g.
        the kernel matrix's panels, the Cholesky's, the parts). Ctrl-C
        (KeyboardInterrupt), or an exception raised by ``progress``, stops the
        fit at the next call, leaving the estimator as it was.
        float64 arrays are used as they are (copied once into the library's
        data set), float32 and integer arrays converted once. ValueError for
        invalid settings or data (shapes, NaN/Inf), dynkern.NumericalError when
        the solve fails numerically (the message says what to try).
        """
        settings = self._settings()
        before = dict(self.__dict__)
        try:
            self._fit(settings, X, Y, progress)
        except BaseException:  # KeyboardInterrupt too: the estimator stays as it was
            self.__dict__.clear()
            self.__dict__.update(before)
            raise
        return self

    def _fit(self, settings, X, Y, progress):
        _check_dense(X, "X", (2,))
        if Y is None:  # scikit-learn's wording
            raise ValueError("KernelRidge requires y to be passed, but the target y is None (Y: expected n x k targets)")
        _check_dense(Y, "Y", (1, 2))
        X = _validate_data(self, X, reset=True, dtype=None, force_all_finite=False)
        Y = check_array(Y, ensure_2d=False, dtype=None, force_all_finite=False, input_name="Y")
        with thread_count(self.n_threads):
            model, cv, info = _dynkern._fit(settings, X, Y[:, None] if Y.ndim == 1 else Y, progress)
        self._y_1d = Y.ndim == 1
        self.model_ = model
        self.n_outputs_ = model.dof
        if cv is not None:
            info["cv_split"], info["cv_split_reason"] = cv["split"], cv["split_reason"]
        if "mean_parameters" in info:
            self.mean_parameters_ = info.pop("mean_parameters")
            self.mean_summary_ = info.pop("mean_summary")
        else:
            for name in ("mean_parameters_", "mean_summary_"):
                self.__dict__.pop(name, None)
        self.fit_info_ = info
        joints = model.joints
        for key in ("sigma", "sigma_rbfs", "delta", "lambda", "taper_radius"):
            setattr(self, key + "_", np.array([j[key] for j in joints]))
        self.ignore_q_ = [tuple(j["ignore_q"]) for j in joints]
        self.cv_results_ = None if cv is None else _cv_results(cv)
        self.best_index_ = None if cv is None else self.cv_results_["best_index"]

    def predict(self, X):
        """Predicted torques for the rows of X (n x 3N): n x N, or n when fitted on 1-D Y.

        Parallel, without the GIL; a float64 Fortran-ordered X is read in place.
        ValueError for a wrong column count or NaN/Inf inputs (naming the row).
        """
        check_is_fitted(self)
        _check_dense(X, "X", (2,))
        X = _validate_data(self, X, reset=False, dtype=None, force_all_finite=False)
        with thread_count(self.n_threads):
            predicted = self.model_.predict(X, tile_size=self.tile_size)
        return predicted[:, 0] if self._y_1d else predicted

    def save(self, path):
        """Writes the fitted model file (the CLI's ``dynkern predict --model`` and C++'s ``load_model`` read it)."""
        check_is_fitted(self)
        self.model_.save(path)

    def _more_tags(self):
        return {"multioutput": True}


def _cv_results(cv):
    """The C++ CV record as a GridSearchCV-like dict of arrays (one column per joint where it differs)."""
    params = cv["params"]
    mse = cv["mse"]
    out = {"params": params}
    for key in ("sigma", "sigma_rbfs", "delta", "lambda", "taper_radius"):
        out["param_" + key] = np.array([p[key] for p in params])
    out["param_ignore_q"] = np.empty(len(params), dtype=object)
    out["param_ignore_q"][:] = [tuple(p["ignore_q"]) for p in params]
    out["mean_test_mse"] = mse
    # Rank 1 = lowest validation MSE; ties keep the candidate order, as the library's choice does.
    out["rank_test_mse"] = np.argsort(np.argsort(mse, axis=0, kind="stable"), axis=0, kind="stable") + 1
    out["best_index"] = np.array(cv["best"])
    out["folds"] = np.array(cv["folds"])
    return out
