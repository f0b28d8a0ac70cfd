# Type stubs of the package dynkern (the compiled core has no annotations of its own).
from typing import Any, Callable, Dict, List, NamedTuple, Optional, Sequence, Tuple, Union

import os

import numpy as np
import numpy.typing as npt
from sklearn.base import BaseEstimator, RegressorMixin

__version__: str

ArrayLike = npt.ArrayLike
_Path = Union[str, "os.PathLike[str]"]

class NumericalError(RuntimeError):
    """A numerical failure (not positive definite, not converging, non-finite values)."""

class Model:
    """A fitted model (.dkm files of the CLI); immutable; pickles through its file bytes."""
    @property
    def dof(self) -> int: ...
    @property
    def inputs(self) -> int: ...
    @property
    def n_features_in(self) -> int: ...
    @property
    def solver(self) -> str: ...
    @property
    def info_json(self) -> str: ...
    @property
    def joints(self) -> List[Dict[str, Any]]: ...
    @property
    def centre_count(self) -> int: ...
    @property
    def feature_count(self) -> int: ...
    @property
    def input_divisor(self) -> Optional[np.ndarray]: ...
    @property
    def target_offset(self) -> Optional[np.ndarray]: ...
    @property
    def target_scale(self) -> Optional[np.ndarray]: ...
    def predict(self, X: ArrayLike, tile_size: int = 128) -> np.ndarray: ...
    def save(self, path: _Path) -> None: ...
    def to_bytes(self) -> bytes: ...
    @staticmethod
    def from_bytes(data: bytes, source: str = "bytes") -> "Model": ...

def load_model(path: _Path) -> Model: ...

class Predictor:
    """One-sample, allocation-free prediction (C++ dynkern::Predictor)."""
    def __init__(self, model: Model) -> None: ...
    @property
    def dof(self) -> int: ...
    @property
    def input_size(self) -> int: ...
    @property
    def centre_count(self) -> int: ...
    @property
    def feature_count(self) -> int: ...
    @property
    def memory_bytes(self) -> int: ...
    def predict(self, x: ArrayLike, out: Optional[np.ndarray] = None) -> np.ndarray: ...

class Robot:
    """A serial revolute robot (DH parameters, rigid bodies, friction, gravity)."""
    @staticmethod
    def random(dof: int, seed: int) -> "Robot": ...
    @staticmethod
    def from_json(path: _Path) -> "Robot": ...
    @staticmethod
    def from_json_text(text: str, source: str = "robot json") -> "Robot": ...
    @staticmethod
    def from_urdf(path: _Path, base_link: Optional[str] = None, tip_link: Optional[str] = None) -> "Robot": ...
    @staticmethod
    def from_file(path: _Path, base_link: Optional[str] = None, tip_link: Optional[str] = None) -> "Robot": ...
    def to_json(self) -> str: ...
    def save_json(self, path: _Path) -> None: ...
    @property
    def dof(self) -> int: ...
    @property
    def gravity(self) -> np.ndarray: ...
    @property
    def torque_scale(self) -> Optional[np.ndarray]: ...
    @property
    def links(self) -> List[Dict[str, Any]]: ...
    def rnea(self, q: ArrayLike, qd: ArrayLike, qdd: ArrayLike) -> np.ndarray: ...
    def mass_matrix(self, q: ArrayLike) -> np.ndarray: ...
    def gravity_torques(self, q: ArrayLike) -> np.ndarray: ...
    def friction_torques(self, qd: ArrayLike) -> np.ndarray: ...

class Simulation(NamedTuple):
    X: np.ndarray
    tau: np.ndarray
    clean_tau: np.ndarray
    torque_scale: Optional[np.ndarray]
    robot: Robot

def simulate(
    robot: Robot,
    n: int,
    seed: int,
    *,
    friction: bool = ...,
    normalize: bool = ...,
    noise: float = ...,
    q_range: Tuple[float, float] = ...,
    qd_range: Tuple[float, float] = ...,
    qdd_range: Tuple[float, float] = ...,
    trajectory: bool = ...,
    harmonics: int = ...,
    band: Tuple[float, float] = ...,
    rate: float = ...,
    count: int = ...,
) -> Simulation: ...

def gram(
    kernel: str,
    X: ArrayLike,
    Y: Optional[ArrayLike] = None,
    *,
    sigma: float = 1.0,
    sigma_rbfs: float = 1.0,
    delta: float = 0.5,
    ignore_q: Sequence[int] = (),
    trace_scale: Optional[float] = None,
    tile_size: int = 128,
) -> np.ndarray: ...

def set_num_threads(threads: int) -> None: ...
def num_threads() -> int: ...
def wait_policy() -> Tuple[str, str]: ...

_Numbers = Union[float, Sequence[float]]

class KernelRidge(RegressorMixin, BaseEstimator):
    model_: Model
    n_features_in_: int
    n_outputs_: int
    sigma_: np.ndarray
    sigma_rbfs_: np.ndarray
    delta_: np.ndarray
    lambda_: np.ndarray
    taper_radius_: np.ndarray
    ignore_q_: List[Tuple[int, ...]]
    cv_results_: Optional[Dict[str, Any]]
    best_index_: Optional[np.ndarray]
    fit_info_: Dict[str, Any]
    mean_parameters_: np.ndarray
    mean_summary_: str
    def __init__(
        self,
        kernel: str = "rbf",
        *,
        solver: str = "exact",
        sigma: Optional[float] = None,
        sigma_rbfs: Optional[float] = None,
        delta: Optional[float] = None,
        lam: Optional[_Numbers] = None,
        ignore_q: Union[None, str, int, Sequence[int]] = None,
        cv: int = 3,
        cv_split: str = "auto",
        sigma_grid: Optional[Sequence[float]] = None,
        sigma_rbfs_grid: Optional[Sequence[float]] = None,
        delta_grid: Optional[Sequence[float]] = None,
        lambda_grid: Optional[Sequence[float]] = None,
        sigma_grid_median: Optional[Sequence[float]] = None,
        scale_inputs: Optional[bool] = None,
        standardize_targets: bool = False,
        rank: Optional[int] = None,
        centres: str = "uniform",
        pivot_pool: int = 20000,
        nystrom_formulation: str = "auto",
        pol_features: str = "auto",
        taper_radius: Optional[float] = None,
        taper_radius_grid: Optional[Sequence[float]] = None,
        taper_smoothness: int = 1,
        sparse_factorization: str = "auto",
        max_factor_mib: float = 8192.0,
        tile_size: int = 128,
        cholesky: str = "tiled",
        lambda_path: str = "pcg",
        seed: int = 0,
        n_threads: Optional[int] = None,
        robot: Union[None, Robot, _Path] = None,
        mean: Optional[str] = None,
        mean_terms: Optional[str] = None,
        mean_consistency: Optional[str] = None,
        mean_prior: Optional[str] = None,
        mean_fit: Optional[str] = None,
    ) -> None: ...
    def fit(self, X: ArrayLike, Y: ArrayLike, progress: Optional[Callable[[int, int], object]] = None) -> "KernelRidge": ...
    def predict(self, X: ArrayLike) -> np.ndarray: ...
    def score(self, X: ArrayLike, y: ArrayLike, sample_weight: Optional[ArrayLike] = None) -> float: ...
    def save(self, path: _Path) -> None: ...
