"""A finished run's or sweep's folder read into Python objects (ARCHITECTURE.md gives the
formats): the JSON summaries as dicts, every CSV as a :class:`Table` of NumPy columns."""

from __future__ import annotations

import csv
import json
import os
import re
from pathlib import Path
from typing import Dict, List, Optional

import numpy as np


class Table:
    """A CSV file's columns by name: float64 arrays, or arrays of str where a column holds
    text (a context's or method's name). ``to_frame()`` gives a pandas DataFrame."""

    def __init__(self, columns: List[str], data: Dict[str, np.ndarray], path: str = ""):
        self.columns = columns
        self.data = data
        self.path = path

    @classmethod
    def read(cls, path) -> "Table":
        path = os.fspath(path)
        with open(path, newline="") as f:
            rows = list(csv.reader(f))
        if not rows:
            raise ValueError(f"{path}: empty file, expected a CSV header")
        header, body = rows[0], rows[1:]
        for i, r in enumerate(body):
            if len(r) != len(header):
                raise ValueError(
                    f"{path}: line {i + 2}: {len(r)} field(s), the header has {len(header)}"
                )
        data = {}
        for j, name in enumerate(header):
            raw = [r[j] for r in body]
            try:
                data[name] = np.array([float(v) for v in raw], dtype=np.float64)
            except ValueError:
                data[name] = np.array(raw, dtype=str)
        return cls(header, data, path)

    def __getitem__(self, name: str) -> np.ndarray:
        try:
            return self.data[name]
        except KeyError:
            raise KeyError(f"{name!r}: no such column in {self.path or 'the table'} "
                           f"(columns: {', '.join(self.columns)})") from None

    def __len__(self) -> int:
        return len(self.data[self.columns[0]]) if self.columns else 0

    def __contains__(self, name: str) -> bool:
        return name in self.data

    def numeric(self) -> List[str]:
        """The names of the columns of numbers."""
        return [c for c in self.columns if self.data[c].dtype == np.float64]

    def array(self, columns: Optional[List[str]] = None) -> np.ndarray:
        """The (rows x columns) float64 array of ``columns`` (default: every numeric one)."""
        names = self.numeric() if columns is None else list(columns)
        if not names:
            return np.zeros((len(self), 0))
        return np.column_stack([self[c].astype(np.float64) for c in names])

    def where(self, **equal) -> "Table":
        """The rows whose columns equal the given values, e.g. ``where(context="left")``."""
        keep = np.ones(len(self), dtype=bool)
        for name, value in equal.items():
            keep &= self[name] == value
        return Table(self.columns, {c: v[keep] for c, v in self.data.items()}, self.path)

    def to_frame(self):
        """The table as a pandas DataFrame (pandas must be installed)."""
        try:
            import pandas as pd
        except ImportError:
            raise ImportError("Table.to_frame needs pandas: pip install pandas") from None
        return pd.DataFrame({c: self.data[c] for c in self.columns}, columns=self.columns)

    def __repr__(self) -> str:
        return f"Table({len(self)} rows; {', '.join(self.columns)})"


def _numbered(folder: Path, prefix: str) -> List[Path]:
    pattern = re.compile(rf"^{re.escape(prefix)}_(\d+)\.csv$")
    found = [(int(m.group(1)), p) for p in folder.iterdir() if (m := pattern.match(p.name))] \
        if folder.is_dir() else []
    return [p for _, p in sorted(found)]


def _summary(folder: Path, what: str) -> dict:
    """A finished folder's summary.json, or a ValueError saying the folder is not one."""
    path = folder / "summary.json"
    if not path.is_file():
        raise ValueError(f"{folder}: no summary.json: not a finished {what}'s folder")
    with open(path) as f:
        return json.load(f)


class Results:
    """A run's results folder (``imitate run``, :func:`imitate.run`).

    summary: summary.json as a dict (states, recognition, contexts, cost map, checks);
    demos: per modality ("theta", "x") the training demonstrations' tables, in order, and
    held_out / other: those of the held-out demonstration and the other task's;
    desired, reproductions, costmap, costmap_physics: the CSV tables (None where absent);
    models: per modality the learnt :class:`imitate.Model`;
    passed: whether every check held (from summary.json).
    """

    def __init__(self, folder):
        from . import load_model

        self.folder = Path(folder)
        self.summary = _summary(self.folder, "run")
        demos = self.folder / "demos"
        self.demos = {m: [Table.read(p) for p in _numbered(demos, m)] for m in ("theta", "x")}
        self.held_out = {m: [Table.read(p) for p in _numbered(demos / "heldout", m)]
                         for m in ("theta", "x")}
        self.other = {m: [Table.read(p) for p in _numbered(demos / "other", m)]
                      for m in ("theta", "x")}

        def table(name):
            p = self.folder / name
            return Table.read(p) if p.is_file() else None

        self.desired = table("desired.csv")
        self.reproductions = table("reproductions.csv")
        self.costmap = table("costmap.csv")
        self.costmap_physics = table("costmap_physics.csv")
        self.models = {}
        for m in ("theta", "x"):
            p = self.folder / f"model_{m}.json"
            if p.is_file():
                self.models[m] = load_model(p)
        self.passed = all(c.get("passed", False) for c in self.summary.get("checks", []))

    @property
    def checks(self) -> Dict[str, bool]:
        """Every check's name and whether it passed."""
        return {c["name"]: c["passed"] for c in self.summary.get("checks", [])}

    def __repr__(self) -> str:
        s = self.summary
        return (f"Results({str(self.folder)!r}: scenario {s.get('scenario')}, seed {s.get('seed')}, "
                f"{sum(self.checks.values())}/{len(self.checks)} checks passed)")


class SweepResults:
    """A sweep's folder (``imitate sweep``, :func:`imitate.sweep`): summary.json as a dict,
    runs.csv (one row per seed) and checks.csv (one row per check: pass rate, required rate,
    spread) as tables; passed: whether every check met its required rate."""

    def __init__(self, folder):
        self.folder = Path(folder)
        self.summary = _summary(self.folder, "sweep")
        self.runs = Table.read(self.folder / "runs.csv")
        self.checks = Table.read(self.folder / "checks.csv")
        self.passed = bool(self.summary.get("passed", False))

    def __repr__(self) -> str:
        return f"SweepResults({str(self.folder)!r}: {len(self.runs)} runs)"


def load_results(folder) -> Results:
    """Reads a finished run's folder (``imitate run``'s results/<name>)."""
    return Results(folder)


def load_sweep(folder) -> SweepResults:
    """Reads a finished sweep's folder (``imitate sweep``'s results/<name>-sweep)."""
    return SweepResults(folder)
