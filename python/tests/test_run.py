"""Runs and sweeps from Python against the CLI's on the same scenario and seed: the same
summary and the same values in every table; a finished folder read back; bad input as
ValueError."""

import json
import subprocess
import sys

import numpy as np
import pytest

import imitate
from conftest import run_cli


def without_timings(summary: dict) -> dict:
    """The summary without what a clock measured (`timings`, the cost map's `seconds`)."""
    out = {k: v for k, v in summary.items() if k != "timings"}
    out["costmap"] = {k: v for k, v in out["costmap"].items() if k != "seconds"}
    return out


@pytest.fixture(scope="module")
def chess(repo, cli, tmp_path_factory):
    """seed 3 of the chess scenario on a 3 x 3 map, from Python and from the CLI."""
    folder = tmp_path_factory.mktemp("run")
    scenario = repo / "scenarios" / "chess.toml"
    py = imitate.run(scenario, seed=3, out=folder / "py", cells=3)
    p = run_cli(cli, "run", scenario, "--seed", "3", "--cells", "3", "--out", folder / "cli")
    assert p.returncode in (0, 1), p.stderr
    return py, imitate.load_results(folder / "cli"), p.returncode


def test_a_run_from_python_equals_the_clis(chess):
    py, cli, code = chess
    assert without_timings(py.summary) == without_timings(cli.summary)
    assert py.passed == (code == 0) == cli.passed
    for name in ["desired", "reproductions", "costmap", "costmap_physics"]:
        a, b = getattr(py, name), getattr(cli, name)
        assert a.columns == b.columns, name
        for c in a.columns:
            np.testing.assert_array_equal(a[c], b[c], err_msg=f"{name}.{c}")
    for m in ["theta", "x"]:
        assert py.models[m].to_json() == cli.models[m].to_json()
        assert len(py.demos[m]) == 5 and len(py.held_out[m]) == 1 and len(py.other[m]) == 1


def test_tables_hold_the_files_values(chess, repo):
    py, _, _ = chess
    desired = py.folder / "desired.csv"
    header = desired.read_text().splitlines()[0].split(",")
    assert py.desired.columns == header
    np.testing.assert_array_equal(py.desired.array(), np.loadtxt(desired, delimiter=",", skiprows=1))
    r = py.reproductions
    assert set(r["context"]) >= {"demonstrated"} and r["context"].dtype.kind == "U"
    demonstrated = r.where(context="demonstrated", method="metric")
    assert len(demonstrated) == 100
    x = py.demos["x"][0]
    assert x.columns == ["t", "x1", "x2", "x3"]
    assert py.checks and all(isinstance(v, bool) for v in py.checks.values())
    json.dumps(py.summary)


def test_tables_become_data_frames(chess):
    pd = pytest.importorskip("pandas")
    py, _, _ = chess
    frame = py.reproductions.to_frame()
    assert isinstance(frame, pd.DataFrame)
    assert list(frame.columns) == py.reproductions.columns
    assert len(frame) == len(py.reproductions)


def test_a_sweep_from_python_equals_the_clis(repo, cli, tmp_path):
    scenario = repo / "scenarios" / "chess.toml"
    py = imitate.sweep(scenario, seeds=range(1, 3), cells=2, out=tmp_path / "py")
    p = run_cli(cli, "sweep", scenario, "--seeds", "1..2", "--cells", "2", "--out", tmp_path / "cli")
    assert p.returncode in (0, 1), p.stderr
    cli_sweep = imitate.load_sweep(tmp_path / "cli")
    assert list(py.runs["seed"]) == [1.0, 2.0]
    assert (tmp_path / "py" / "checks.csv").read_bytes() == (tmp_path / "cli" / "checks.csv").read_bytes()
    assert py.checks.columns == cli_sweep.checks.columns
    assert py.passed == (p.returncode == 0)


def test_bad_scenarios_raise_value_error(repo, tmp_path):
    with pytest.raises(ValueError, match="nope.toml"):
        imitate.run(tmp_path / "nope.toml")
    bad = tmp_path / "bad.toml"
    bad.write_text('name = "b"\ntask = "tasks/chess.toml"\nseed = "x"\n')
    with pytest.raises(ValueError, match="bad.toml"):
        imitate.run(bad)
    with pytest.raises(ValueError, match="cells must be between 2 and 201, got 1"):
        imitate.run(repo / "scenarios" / "chess.toml", cells=1)
    with pytest.raises(ValueError, match="seeds"):
        imitate.sweep(repo / "scenarios" / "chess.toml", seeds="3..1")
    with pytest.raises(ValueError, match="seeds"):
        imitate.sweep(repo / "scenarios" / "chess.toml", seeds=range(1, 9, 2))
    with pytest.raises(ValueError, match="not a finished run"):
        imitate.load_results(tmp_path)


def test_the_example_runs(repo, tmp_path):
    p = subprocess.run([sys.executable, str(repo / "examples" / "learn_and_plot.py"),
                        "--out", str(tmp_path), "--cells", "2"],
                       capture_output=True, text=True, cwd=repo)
    assert p.returncode == 0, p.stdout + p.stderr
    assert (tmp_path / "gmr_x.png").stat().st_size > 10_000
    assert "states" in p.stdout
