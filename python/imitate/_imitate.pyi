"""Type stubs of the extension module (python/src/lib.rs); the public API is imitate's."""

from os import PathLike
from pathlib import Path
from typing import Dict, List, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

__version__: str

_Path = Union[str, PathLike]

class Model:
    @staticmethod
    def from_json(text: str) -> "Model": ...
    def to_json(self) -> str: ...
    def save(self, path: _Path) -> None: ...
    @property
    def states(self) -> int: ...
    @property
    def columns(self) -> List[str]: ...
    @property
    def encoding(self) -> str: ...
    @property
    def time_range(self) -> Tuple[float, float]: ...
    @property
    def bic(self) -> Dict[str, np.ndarray]: ...
    @property
    def fit_seconds(self) -> Optional[float]: ...
    @property
    def skipped(self) -> List[int]: ...
    @property
    def bic_at_sweep_edge(self) -> bool: ...
    @property
    def gmm(self) -> Dict[str, np.ndarray]: ...
    @property
    def hmm(self) -> Dict[str, np.ndarray]: ...
    @property
    def gmr(self) -> Dict[str, np.ndarray]: ...
    @property
    def threshold(self) -> float: ...
    @property
    def thresholds_by_third(self) -> Optional[Tuple[float, float, float]]: ...
    @property
    def calibration(self) -> npt.NDArray[np.float64]: ...
    @property
    def recognition_rule(self) -> str: ...
    def recognize(
        self,
        demo: npt.NDArray[np.float64],
        time: Optional[npt.NDArray[np.float64]] = None,
        normalize_time: bool = False,
    ) -> Tuple[float, float, Tuple[float, float, float], bool]: ...
    def regress(
        self,
        times: Optional[npt.NDArray[np.float64]] = None,
        steps: Optional[int] = None,
    ) -> Tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]: ...

def learn(
    demos: Sequence[npt.NDArray[np.float64]],
    time: Optional[Sequence[npt.NDArray[np.float64]]] = None,
    columns: Optional[Sequence[str]] = None,
    states: Optional[int] = None,
    max_states: int = 15,
    restarts: int = 5,
    kmeans_restarts: int = 3,
    seed: int = 0,
    encoding: str = "hmm",
    covariance: str = "linear",
    normalize_time: bool = False,
    min_std: Optional[Sequence[float]] = None,
    tol: Optional[float] = None,
    recognition: str = "fitted",
    quiet: bool = False,
) -> Model: ...
def learn_defaults() -> Dict[str, Union[int, float]]: ...
def read_demonstrations(
    paths: Sequence[_Path], normalize_time: bool = False
) -> Tuple[List[npt.NDArray[np.float64]], List[str]]: ...
def load_model(path: _Path) -> Model: ...
def run(
    path: _Path,
    seed: Optional[int] = None,
    out: Optional[_Path] = None,
    cells: Optional[int] = None,
    quiet: bool = False,
) -> Tuple[Path, bool]: ...
def sweep(
    path: _Path,
    seeds: str,
    cells: Optional[int] = None,
    out: Optional[_Path] = None,
    quiet: bool = False,
) -> Tuple[Path, bool]: ...
