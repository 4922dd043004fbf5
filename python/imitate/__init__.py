"""imitate from Python: robot programming by demonstration with NumPy arrays.

The learning core (GMM by EM with BIC, the HMM, recognition by the forward algorithm, GMR on
time), whole scenario runs and seed sweeps, all computed by the Rust library the ``imitate``
command line uses: a model learnt here is the same JSON, byte for byte, as ``imitate learn``
writes for the same data and options, and either reads the other's.

    import imitate
    demos, columns = imitate.read_demonstrations(["x_1.csv", "x_2.csv", "x_3.csv"])
    model = imitate.learn(demos, columns=columns, max_states=10, seed=0)
    mean, cov = model.regress(np.linspace(0, 1, 100))
    results = imitate.run("scenarios/chess.toml", seed=3, cells=5)

docs/python.md lists the whole API.
"""

from __future__ import annotations

from typing import Iterable, NamedTuple, Optional, Sequence, Tuple, Union
import os

import numpy as np

from . import _imitate
from ._results import Results, SweepResults, Table, load_results, load_sweep

__all__ = [
    "Model",
    "Recognition",
    "Results",
    "SweepResults",
    "Table",
    "learn",
    "load_model",
    "load_results",
    "load_sweep",
    "read_demonstrations",
    "recognize",
    "run",
    "sweep",
]

__version__ = _imitate.__version__

Model = _imitate.Model
"""A learnt task model (GMM, HMM, GMR and recognition threshold of one set of signals)."""

_DEFAULTS = _imitate.learn_defaults()

PathLike = Union[str, "os.PathLike[str]"]


class Recognition(NamedTuple):
    """A demonstration scored by a model's HMM (the forward algorithm)."""

    log_likelihood: float
    """log p(signals | HMM), nats."""
    per_sample: float
    """The log-likelihood divided by the number of samples, what the threshold judges."""
    thirds: Tuple[float, float, float]
    """``per_sample`` split by the thirds of the demonstration's time span (they add up to it),
    what the model's ``thresholds_by_third`` judge."""
    accepted: bool
    """Whether ``per_sample`` reaches the model's threshold and each third its own: the
    demonstration is of the task."""


def _array(a, what: str, ndim: int) -> np.ndarray:
    """``a`` as a contiguous float64 array of ``ndim`` dimensions, or a ValueError naming it."""
    try:
        arr = np.ascontiguousarray(a, dtype=np.float64)
    except (TypeError, ValueError) as e:
        raise ValueError(f"{what}: not an array of numbers ({e})") from None
    if arr.ndim != ndim:
        shape = "a (samples x columns) array" if ndim == 2 else "a 1-D array"
        raise ValueError(f"{what}: expected {shape}, got shape {arr.shape}")
    return arr


def _array2(a, what: str) -> np.ndarray:
    return _array(a, what, 2)


def _array1(a, what: str) -> np.ndarray:
    return _array(a, what, 1)


def learn(
    demos: Sequence[np.ndarray],
    *,
    time: Optional[Sequence[np.ndarray]] = None,
    columns: Optional[Sequence[str]] = None,
    states: Optional[int] = None,
    max_states: int = _DEFAULTS["max_states"],
    restarts: int = _DEFAULTS["restarts"],
    kmeans_restarts: int = _DEFAULTS["kmeans_restarts"],
    seed: int = 0,
    encoding: str = "hmm",
    covariance: str = "linear",
    normalize_time: bool = False,
    min_std: Union[None, float, Sequence[float]] = None,
    tol: float = _DEFAULTS["tol"],
    recognition: str = "fitted",
    quiet: bool = False,
) -> Model:
    """Learns a task model from demonstrations, as ``imitate learn`` does.

    demos: one (samples x D+1) float64 array per demonstration, time in the first column; or
        (samples x D) arrays of signals alone with their times in ``time``.
    time: one 1-D array of times per demonstration (strictly increasing), or None.
    columns: the D signal names (``s1``..``sD`` if None); the model's CSV columns.
    states: fit exactly K states instead of a BIC sweep over 1..max_states.
    max_states: largest K of the BIC sweep (at most 15, the paper's range).
    restarts: EM restarts per K; kmeans_restarts: k-means++ seedings behind each.
    seed: the seed of every random choice.
    encoding: "hmm" (GMM over the signals, time moments from the HMM, the paper's) or "joint"
        (GMM on [t, signals]).
    covariance: GMR's Sigma(t) rule: "linear" (the paper's), "squared" or "total".
    normalize_time: map each demonstration's time linearly onto [0, 1] first.
    min_std: the smallest standard deviation of each signal in every state (one value, or one
        per signal), e.g. the sensors' accuracy; None for no floor.
    tol: EM and Baum-Welch stop when the mean log-likelihood gain per sample falls below it.
    recognition: what recognition scores with: "fitted" or "predictive" (Student-t).
    quiet: no progress bar on stderr (shown only when stderr is a terminal).

    The GIL is released while fitting. Bad input raises ValueError with the CLI's message.
    """
    if isinstance(demos, np.ndarray) and demos.ndim == 2:
        raise ValueError("demos: expected a list of arrays, one per demonstration")
    arrays = [_array2(d, f"demonstration {i}") for i, d in enumerate(demos)]
    times = None
    if time is not None:
        times = [_array1(t, f"time {i}") for i, t in enumerate(time)]
    floor = None
    if min_std is not None:
        floor = [float(v) for v in np.atleast_1d(np.asarray(min_std, dtype=np.float64))]
    return _imitate.learn(
        arrays,
        time=times,
        columns=None if columns is None else [str(c) for c in columns],
        states=states,
        max_states=max_states,
        restarts=restarts,
        kmeans_restarts=kmeans_restarts,
        seed=seed,
        encoding=encoding,
        covariance=covariance,
        normalize_time=normalize_time,
        min_std=floor,
        tol=tol,
        recognition=recognition,
        quiet=quiet,
    )


def recognize(
    model: Model,
    demo: np.ndarray,
    *,
    time: Optional[np.ndarray] = None,
    normalize_time: bool = False,
) -> Recognition:
    """Scores one demonstration against ``model`` (``imitate recognize``): its log-likelihood,
    the score per sample, and whether it is accepted as a demonstration of the task."""
    arr = _array2(demo, "demonstration")
    t = None if time is None else _array1(time, "time")
    return Recognition(*model.recognize(arr, time=t, normalize_time=normalize_time))


def read_demonstrations(
    paths: Iterable[PathLike], *, normalize_time: bool = False
) -> tuple[list[np.ndarray], list[str]]:
    """Reads demonstration CSV files (header ``t,<signals...>``) as ``imitate learn`` reads
    them, with the same checks: a list of (samples x D+1) arrays, time first, and the D signal
    names."""
    return _imitate.read_demonstrations([os.fspath(p) for p in paths], normalize_time)


def load_model(path: PathLike) -> Model:
    """Reads a model JSON file written by ``imitate learn`` or ``Model.save``."""
    return _imitate.load_model(os.fspath(path))


def run(
    path: PathLike,
    seed: Optional[int] = None,
    out: Optional[PathLike] = None,
    cells: Optional[int] = None,
    quiet: bool = False,
) -> Results:
    """Runs a scenario as ``imitate run`` does (its results folder written: ``out``, default
    results/<name>) and returns the results read back (:func:`load_results`), with
    ``passed`` telling whether every check held. The GIL is released while it runs; each
    stage's progress bar goes to stderr unless ``quiet``."""
    folder, passed = _imitate.run(
        os.fspath(path),
        seed=seed,
        out=None if out is None else os.fspath(out),
        cells=cells,
        quiet=quiet,
    )
    results = load_results(folder)
    results.passed = passed
    return results


def _seed_text(seeds) -> str:
    if isinstance(seeds, str):
        return seeds
    if isinstance(seeds, int):
        return str(seeds)
    if isinstance(seeds, range):
        if seeds.step != 1 or len(seeds) == 0:
            raise ValueError(f"seeds: {seeds!r}: expected consecutive seeds (step 1)")
        return f"{seeds.start}..{seeds.stop - 1}"
    raise ValueError(f"seeds: {seeds!r}: expected 'A..B', a range or a seed")


def sweep(
    path: PathLike,
    seeds: Union[str, range, int],
    cells: Optional[int] = None,
    out: Optional[PathLike] = None,
    quiet: bool = False,
) -> SweepResults:
    """Runs a scenario once per seed, as ``imitate sweep`` does (``seeds``: "A..B" with both
    ends included, a range, or one seed), writes its sweep folder (``out``, default
    results/<name>-sweep) and returns its tables read back (:func:`load_sweep`), with
    ``passed`` telling whether every check met its required rate."""
    folder, passed = _imitate.sweep(
        os.fspath(path),
        _seed_text(seeds),
        cells=cells,
        out=None if out is None else os.fspath(out),
        quiet=quiet,
    )
    results = load_sweep(folder)
    results.passed = passed
    return results
