"""Shared fixtures: the repository, the CLI binary the Python results are compared with, and
synthetic demonstrations written as CSV files the CLI reads."""

import os
import subprocess
from pathlib import Path

import numpy as np
import pytest

REPO = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="session")
def repo() -> Path:
    return REPO


@pytest.fixture(scope="session")
def cli() -> Path:
    """The `imitate` binary (IMITATE_BIN, or target/release/imitate as `cargo test --release`
    and `cargo build --release` leave it)."""
    path = Path(os.environ.get("IMITATE_BIN", REPO / "target" / "release" / "imitate"))
    if not path.is_file():
        pytest.fail(f"{path}: no imitate binary to compare with; run `cargo build --release` "
                    "or set IMITATE_BIN")
    return path


def run_cli(cli, *args, cwd=None) -> subprocess.CompletedProcess:
    return subprocess.run([str(cli), "--quiet", *map(str, args)], capture_output=True,
                          text=True, cwd=cwd)


def curves(demos: int, rows: int, dim: int, seed: int = 42) -> list:
    """`demos` demonstrations of `rows` samples of `dim` smooth signals with jitter and noise,
    time in [0, 1] first (the shape of benches/learn.rs's data)."""
    rng = np.random.default_rng(seed)
    t = np.linspace(0.0, 1.0, rows)
    out = []
    for _ in range(demos):
        amp = 1.0 + 0.1 * rng.random()
        cols = [amp * np.sin((j + 1) * np.pi * t + j) + 0.01 * rng.standard_normal(rows)
                for j in range(dim)]
        out.append(np.column_stack([t, *cols]))
    return out


def write_csvs(folder: Path, demos: list, columns: list, prefix: str = "demo") -> list:
    """Writes each demonstration as a CSV with header `t,<columns>` and Python's shortest
    round-trip repr of every value, which the CLI parses back to the same float."""
    paths = []
    for i, d in enumerate(demos, start=1):
        p = folder / f"{prefix}_{i}.csv"
        with open(p, "w") as f:
            f.write(",".join(["t", *columns]) + "\n")
            for row in d:
                f.write(",".join(repr(float(v)) for v in row) + "\n")
        paths.append(p)
    return paths
