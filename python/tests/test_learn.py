"""The learning core from Python against the CLI on the same files and options: the same model
JSON, byte for byte; recognition and GMR equal to what `imitate recognize` and `imitate
regress` print; models read across; bad input as ValueError; the GIL released while fitting."""

import csv
import threading
import time

import numpy as np
import pytest

import imitate
from conftest import curves, run_cli, write_csvs

COLUMNS = ["x1", "x2", "x3"]


@pytest.fixture(scope="module")
def demos(tmp_path_factory):
    folder = tmp_path_factory.mktemp("demos")
    data = curves(5, 60, 3, seed=7)
    # Unequal lengths and times not on [0, 1], as recorded demonstrations have.
    data[1] = data[1][:-9]
    data[2][:, 0] = data[2][:, 0] * 1.3 + 0.2
    paths = write_csvs(folder, data, COLUMNS)
    held = write_csvs(folder, curves(1, 55, 3, seed=99), COLUMNS, prefix="held")
    return folder, paths, held


OPTIONS = [
    ({}, []),
    ({"max_states": 6, "restarts": 2, "seed": 3, "covariance": "total",
      "min_std": [0.01, 0.02, 0.01], "recognition": "predictive", "normalize_time": True},
     ["--max-states", "6", "--restarts", "2", "--seed", "3", "--covariance", "total",
      "--min-std", "0.01,0.02,0.01", "--recognition", "predictive", "--normalize-time"]),
    ({"states": 4, "encoding": "joint", "tol": 1e-5, "kmeans_restarts": 1},
     ["--states", "4", "--encoding", "joint", "--tol", "1e-5", "--kmeans-restarts", "1"]),
]


@pytest.mark.parametrize("kwargs,flags", OPTIONS)
def test_the_model_json_is_the_clis_byte_for_byte(cli, demos, tmp_path, kwargs, flags):
    _, paths, _ = demos
    out = tmp_path / "cli.json"
    p = run_cli(cli, "learn", *paths, "--out", out, *flags)
    assert p.returncode == 0, p.stderr
    arrays, columns = imitate.read_demonstrations(paths)
    assert columns == COLUMNS
    model = imitate.learn(arrays, columns=columns, **kwargs)
    assert model.to_json().encode() == out.read_bytes()
    saved = tmp_path / "py.json"
    model.save(saved)
    assert saved.read_bytes() == out.read_bytes()


def test_arrays_read_in_python_equal_the_csv_values(demos):
    _, paths, _ = demos
    arrays, _ = imitate.read_demonstrations(paths)
    for a, p in zip(arrays, paths):
        np.testing.assert_array_equal(a, np.loadtxt(p, delimiter=",", skiprows=1))


def test_time_given_apart_learns_the_same_model(demos):
    _, paths, _ = demos
    arrays, columns = imitate.read_demonstrations(paths)
    first = imitate.learn(arrays, columns=columns, max_states=5)
    apart = imitate.learn([a[:, 1:] for a in arrays], time=[a[:, 0] for a in arrays],
                          columns=columns, max_states=5)
    assert first.to_json() == apart.to_json()


def test_recognition_and_regression_equal_the_clis(cli, demos, tmp_path):
    _, paths, held = demos
    out = tmp_path / "m.json"
    assert run_cli(cli, "learn", *paths, "--out", out).returncode == 0
    model = imitate.load_model(out)
    p = run_cli(cli, "recognize", "--model", out, *held, *paths[:2])
    assert p.returncode == 0, p.stderr
    rows = list(csv.DictReader(p.stdout.splitlines()))
    for row, path in zip(rows, [*held, *paths[:2]]):
        a, _ = imitate.read_demonstrations([path])
        r = imitate.recognize(model, a[0])
        assert r.log_likelihood == float(row["log_likelihood"])
        assert r.per_sample == float(row["per_sample"])
        assert r.thirds == tuple(float(row[f"third_{j}"]) for j in (1, 2, 3))
        assert r.accepted == (row["accepted"] == "true")
        assert r.accepted == (
            r.per_sample >= model.threshold
            and all(v >= t for v, t in zip(r.thirds, model.thresholds_by_third))
        )
    p = run_cli(cli, "regress", "--model", out, "--steps", "25")
    assert p.returncode == 0, p.stderr
    table = np.loadtxt(p.stdout.splitlines(), delimiter=",", skiprows=1)
    mean, cov = model.regress(table[:, 0])
    by_steps = model.regress(steps=25)
    np.testing.assert_array_equal(by_steps[0], mean)
    np.testing.assert_array_equal(by_steps[1], cov)
    assert mean.shape == (25, 3) and cov.shape == (25, 3, 3)
    np.testing.assert_array_equal(mean, table[:, 1:4])
    upper = [cov[:, a, b] for a in range(3) for b in range(a, 3)]
    np.testing.assert_array_equal(np.column_stack(upper), table[:, 4:])
    np.testing.assert_array_equal(cov, np.transpose(cov, (0, 2, 1)))


def test_a_model_saved_in_python_is_read_by_the_cli(cli, demos, tmp_path):
    _, paths, held = demos
    arrays, columns = imitate.read_demonstrations(paths)
    model = imitate.learn(arrays, columns=columns, max_states=5)
    saved = tmp_path / "py.json"
    model.save(saved)
    p = run_cli(cli, "recognize", "--model", saved, *held)
    assert p.returncode == 0, p.stderr
    row = next(csv.DictReader(p.stdout.splitlines()))
    a, _ = imitate.read_demonstrations(held)
    assert float(row["per_sample"]) == imitate.recognize(model, a[0]).per_sample
    assert imitate.Model.from_json(saved.read_text()).to_json() == model.to_json()


def test_the_model_shows_its_parts(demos):
    _, paths, _ = demos
    arrays, columns = imitate.read_demonstrations(paths)
    m = imitate.learn(arrays, columns=columns, max_states=6)
    k = m.states
    assert m.columns == COLUMNS and 1 <= k <= 6
    assert list(m.bic["states"]) == list(range(1, 7))
    assert np.argmin(m.bic["bic"]) == k - 1
    assert m.gmm["means"].shape == (k, 3) and m.gmm["covariances"].shape == (k, 3, 3)
    assert m.gmr["means"].shape == (k, 4)
    np.testing.assert_allclose(m.hmm["transition"].sum(axis=1), 1.0, atol=1e-9)
    np.testing.assert_allclose(m.hmm["initial"].sum(), 1.0, atol=1e-9)
    assert len(m.calibration) == 5 and m.threshold <= m.calibration.min()


BAD = [
    (lambda: [np.zeros(10)], "demonstration 0: expected a (samples x columns) array, got shape (10,)"),
    (lambda: [np.zeros((3, 4, 2))], "got shape (3, 4, 2)"),
    (lambda: [np.array([[0.0, 1.0]])], "demonstration 0: 1 sample(s); a demonstration needs at least 2"),
    (lambda: [np.array([[0.0, 1.0], [1.0, np.nan]])], "demonstration 0: row 1, column 1: NaN is not a finite number"),
    (lambda: [np.array([[0.0, 1.0], [0.0, 2.0]])], "row 1: t = 0 does not come after the previous t = 0"),
    (lambda: [np.zeros((5, 1))], "demonstration 0: 1 column(s); expected t in the first column"),
    (lambda: [c for c in curves(2, 20, 2)] + curves(1, 20, 3), "demonstration 2: 3 signal(s), demonstration 0 has 2"),
    (lambda: [], "no demonstrations given"),
    (lambda: [[["a", "b"], ["c", "d"]]], "demonstration 0: not an array of numbers"),
]


@pytest.mark.parametrize("make,message", BAD)
def test_bad_demonstrations_raise_value_error(make, message):
    with pytest.raises(ValueError) as e:
        imitate.learn(make())
    assert message in str(e.value)


def test_bad_options_name_the_keyword():
    data = curves(3, 30, 2)
    for kwargs, message in [
        ({"max_states": 0}, "max_states = 0: expected"),
        ({"restarts": 0}, "restarts = 0: expected"),
        ({"tol": -1.0}, "tol = -1: expected"),
        ({"encoding": "both"}, 'encoding: "both": expected hmm or joint'),
        ({"covariance": "x"}, "covariance:"),
        ({"recognition": "x"}, "recognition:"),
        ({"min_std": [0.1, 0.1, 0.1]}, "min_std"),
        ({"columns": ["a"]}, "columns: 1 name(s) for 2 signal(s)"),
        ({"columns": ["t", "b"]}, "columns: `t` is the time column's name"),
    ]:
        with pytest.raises(ValueError) as e:
            imitate.learn(data, **kwargs)
        assert message in str(e.value), (kwargs, str(e.value))


def test_a_constant_signal_gets_the_clis_message(cli, tmp_path):
    data = curves(3, 30, 2)
    for d in data:
        d[:, 2] = 0.5
    paths = write_csvs(tmp_path, data, ["a", "b"])
    p = run_cli(cli, "learn", *paths, "--out", tmp_path / "m.json")
    assert p.returncode == 2
    with pytest.raises(ValueError) as e:
        imitate.learn(data, columns=["a", "b"])
    assert str(e.value) in p.stderr


def test_files_that_are_missing_or_bad_raise_value_error(tmp_path):
    with pytest.raises(ValueError, match="nope.csv: cannot read the file"):
        imitate.read_demonstrations([tmp_path / "nope.csv"])
    with pytest.raises(ValueError, match="nope.json: cannot read the model"):
        imitate.load_model(tmp_path / "nope.json")
    bad = tmp_path / "bad.csv"
    bad.write_text("t,a\n0,1\n1,x\n")
    with pytest.raises(ValueError, match="line 3, column `a`: `x` is not a finite number"):
        imitate.read_demonstrations([bad])
    broken = tmp_path / "m.json"
    broken.write_text("{}")
    with pytest.raises(ValueError, match="m.json"):
        imitate.load_model(broken)


def test_recognize_checks_the_signal_count(demos):
    _, paths, _ = demos
    arrays, columns = imitate.read_demonstrations(paths)
    m = imitate.learn(arrays, columns=columns, max_states=4)
    with pytest.raises(ValueError, match="demonstration: 2 signal"):
        imitate.recognize(m, arrays[0][:, :3])
    with pytest.raises(ValueError, match="times: NaN is not a finite number"):
        m.regress(np.array([0.0, np.nan]))
    with pytest.raises(ValueError, match="steps = 0: expected at least 1"):
        m.regress(steps=0)
    with pytest.raises(ValueError, match="regress needs times or steps"):
        m.regress()


def test_the_gil_is_released_while_fitting():
    data = curves(7, 1000, 2)
    done = threading.Event()
    out = {}

    def fit():
        t0 = time.perf_counter()
        out["model"] = imitate.learn(data, restarts=1)
        out["seconds"] = time.perf_counter() - t0
        done.set()

    worker = threading.Thread(target=fit)
    ticks = 0
    worker.start()
    while not done.is_set():
        ticks += 1
        time.sleep(0.001)
    worker.join()
    # The fit takes most of a second; with the GIL held this thread would not run at all until
    # it returned (one tick), released it ticks every millisecond or so.
    assert out["seconds"] > 0.1
    assert ticks > 0.25 * out["seconds"] / 0.001, (ticks, out["seconds"])


def test_the_python_call_costs_under_5_percent_over_the_rust_fit():
    # The LASA-sized set (7 x 1000 x 2), 1 restart: imitate.learn's wall time against the time
    # the library's fit_task took inside it (measured in Rust, in the same call, so the VM's
    # noise is in both). What is left is the call's own cost: the arrays checked and copied, the
    # GIL released and taken back, the Model made. python/benches/overhead.py compares with the
    # CLI's `imitate learn` as a separate process (BENCHES.md, "From Python").
    data = curves(7, 1000, 2)
    overheads = []
    for _ in range(3):
        t0 = time.perf_counter()
        model = imitate.learn(data, restarts=1, quiet=True)
        wall = time.perf_counter() - t0
        assert 0 < model.fit_seconds <= wall
        overheads.append((wall - model.fit_seconds) / model.fit_seconds)
    assert min(overheads) < 0.05, overheads
    assert imitate.Model.from_json(model.to_json()).fit_seconds is None
