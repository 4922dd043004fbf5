//! `imitate._imitate`: the Rust library behind the Python package `imitate` (python/imitate).
//!
//! Nothing is computed here that the library does not compute for the CLI: demonstrations
//! arrive as NumPy arrays, are checked as `imitate learn` checks its CSV files, and go to the
//! same `fit_task`, `TaskModel::recognize`, `TaskModel::regress`, `pipeline::run` and sweep
//! functions. The GIL is released while they work. Every error is a Python exception carrying
//! the message the CLI prints (`ValueError` for bad input, `RuntimeError` when a run fails).

use imitate::data::{self, Dataset, Sequence};
use imitate::learn::{CovarianceRule, Emissions, Encoding, LearnParams, TaskModel, fit_task};
use imitate::pipeline::{RunOptions, run as run_pipeline};
use imitate::progress::{Bars, Progress};
use imitate::scenario::Scenario;
use imitate::sweep::{SeedRange, run_seeds, summarise, write_sweep};
use numpy::ndarray::{Array1, Array2, Array3, ArrayView1, ArrayView2};
use numpy::{IntoPyArray, PyArray1, PyArray2, PyArray3, PyReadonlyArray1, PyReadonlyArray2};
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::path::{Path, PathBuf};

/// What `Model.recognize` returns: (log-likelihood, per sample, its thirds, accepted).
type Scored = (f64, f64, (f64, f64, f64), bool);

/// GMR's mean (T x D) and covariance (T x D x D) arrays.
type MeanAndCovariance<'py> = (Bound<'py, PyArray2<f64>>, Bound<'py, PyArray3<f64>>);

/// Demonstration arrays and their signal names.
type ArraysAndNames<'py> = (Vec<Bound<'py, PyArray2<f64>>>, Vec<String>);

/// An error and its causes on one line, as the CLI prints them.
fn one_line(e: &(dyn std::error::Error + 'static)) -> String {
    imitate::scenario::one_line(&imitate::report::error_line(e))
}

fn value_error(e: &(dyn std::error::Error + 'static)) -> PyErr {
    PyValueError::new_err(one_line(e))
}

/// The demonstration `index` as a sequence: time from `time` or the first column, the rest
/// signals. Checked as a CSV file is ([`data::read_sequence`]): at least 2 samples, every value
/// finite, time strictly increasing.
fn sequence(
    index: usize,
    values: ArrayView2<f64>,
    time: Option<ArrayView1<f64>>,
) -> PyResult<Sequence> {
    let name = format!("demonstration {index}");
    let (rows, cols) = values.dim();
    let first_signal = usize::from(time.is_none());
    if cols <= first_signal {
        return Err(PyValueError::new_err(match time {
            None => format!(
                "{name}: {cols} column(s); expected t in the first column, then at least one signal (or give time=)"
            ),
            Some(_) => format!("{name}: no signal columns"),
        }));
    }
    if let Some(t) = &time
        && t.len() != rows
    {
        return Err(PyValueError::new_err(format!(
            "{name}: {} time(s) for {rows} sample(s)",
            t.len()
        )));
    }
    if rows < 2 {
        return Err(PyValueError::new_err(format!(
            "{name}: {rows} sample(s); a demonstration needs at least 2"
        )));
    }
    let t_at = |r: usize| match &time {
        Some(t) => t[r],
        None => values[(r, 0)],
    };
    let mut times = Vec::with_capacity(rows);
    let mut signals = Vec::with_capacity(rows * (cols - first_signal));
    for r in 0..rows {
        let t = t_at(r);
        if !t.is_finite() {
            return Err(PyValueError::new_err(format!(
                "{name}: row {r}: t = {t} is not a finite number"
            )));
        }
        if let Some(&previous) = times.last()
            && t <= previous
        {
            return Err(PyValueError::new_err(format!(
                "{name}: row {r}: t = {t} does not come after the previous t = {previous}; time must be strictly increasing"
            )));
        }
        times.push(t);
        for c in first_signal..cols {
            let v = values[(r, c)];
            if !v.is_finite() {
                return Err(PyValueError::new_err(format!(
                    "{name}: row {r}, column {c}: {v} is not a finite number"
                )));
            }
            signals.push(v);
        }
    }
    Ok(Sequence::new(name, times, signals, cols - first_signal))
}

/// The signal names: `columns` as given (checked) or `s1`..`sD`.
fn signal_names(columns: Option<Vec<String>>, dim: usize) -> PyResult<Vec<String>> {
    let Some(columns) = columns else {
        return Ok((1..=dim).map(|i| format!("s{i}")).collect());
    };
    if columns.len() != dim {
        return Err(PyValueError::new_err(format!(
            "columns: {} name(s) for {dim} signal(s) (time is not named: it is `t`)",
            columns.len()
        )));
    }
    for (i, c) in columns.iter().enumerate() {
        if c == "t" || c.is_empty() || columns[..i].contains(c) {
            return Err(PyValueError::new_err(format!(
                "columns: `{c}` {}",
                if c == "t" {
                    "is the time column's name"
                } else if c.is_empty() {
                    "is empty"
                } else {
                    "appears twice"
                }
            )));
        }
    }
    Ok(columns)
}

/// The demonstrations as a dataset: every one with the same signal count.
fn dataset(
    demos: Vec<PyReadonlyArray2<f64>>,
    times: Option<Vec<PyReadonlyArray1<f64>>>,
    columns: Option<Vec<String>>,
    normalize_time: bool,
) -> PyResult<Dataset> {
    if demos.is_empty() {
        return Err(PyValueError::new_err("no demonstrations given"));
    }
    if let Some(t) = &times
        && t.len() != demos.len()
    {
        return Err(PyValueError::new_err(format!(
            "time: {} array(s) for {} demonstration(s)",
            t.len(),
            demos.len()
        )));
    }
    let mut sequences: Vec<Sequence> = Vec::with_capacity(demos.len());
    for (i, d) in demos.iter().enumerate() {
        let t = times.as_ref().map(|t| t[i].as_array());
        let s = sequence(i, d.as_array(), t)?;
        if let Some(first) = sequences.first()
            && first.dim != s.dim
        {
            return Err(PyValueError::new_err(format!(
                "demonstration {i}: {} signal(s), demonstration 0 has {}: all demonstrations must have the same columns",
                s.dim, first.dim
            )));
        }
        sequences.push(if normalize_time {
            s.normalized_time()
        } else {
            s
        });
    }
    let columns = signal_names(columns, sequences[0].dim)?;
    Ok(Dataset { columns, sequences })
}

/// A learnt task model: GMM, HMM, GMR and the recognition threshold of one modality, as
/// `imitate learn` writes it.
#[pyclass(module = "imitate._imitate", frozen)]
struct Model {
    model: TaskModel,
    skipped: Vec<usize>,
    /// How long the library's fit took (s), for a model learnt in this process.
    fit_seconds: Option<f64>,
}

fn vec2(rows: &[Vec<f64>]) -> Array2<f64> {
    let cols = rows.first().map_or(0, Vec::len);
    Array2::from_shape_fn((rows.len(), cols), |(r, c)| rows[r][c])
}

fn vec3(mats: &[Vec<Vec<f64>>]) -> Array3<f64> {
    let n = mats.first().map_or(0, Vec::len);
    Array3::from_shape_fn((mats.len(), n, n), |(k, r, c)| mats[k][r][c])
}

/// A Gaussian mixture as a dict of arrays: `priors` (K), `means` (K x D), `covariances`.
fn mixture<'py>(
    py: Python<'py>,
    priors: &[f64],
    means: &[Vec<f64>],
    covariances: &[Vec<Vec<f64>>],
) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("priors", Array1::from(priors.to_vec()).into_pyarray(py))?;
    d.set_item("means", vec2(means).into_pyarray(py))?;
    d.set_item("covariances", vec3(covariances).into_pyarray(py))?;
    Ok(d)
}

#[pymethods]
impl Model {
    /// Reads a model from the JSON `imitate learn` writes.
    #[staticmethod]
    fn from_json(text: &str) -> PyResult<Self> {
        let model = TaskModel::from_json(text).map_err(|e| value_error(&e))?;
        Ok(Self {
            model,
            skipped: Vec::new(),
            fit_seconds: None,
        })
    }

    /// The model as `imitate learn` writes it (the same bytes for the same data and options).
    fn to_json(&self) -> String {
        self.model.to_json()
    }

    /// Writes the model JSON to `path` (to a temporary file, then renamed).
    fn save(&self, path: PathBuf) -> PyResult<()> {
        imitate::atomic::write_atomic(&path, self.model.to_json().as_bytes()).map_err(|e| {
            PyValueError::new_err(format!("{}: cannot write the model: {e}", path.display()))
        })
    }

    /// The number of states K.
    #[getter]
    fn states(&self) -> usize {
        self.model.states
    }

    /// The signal names (the columns after `t`).
    #[getter]
    fn columns(&self) -> Vec<String> {
        self.model.signals().to_vec()
    }

    /// `hmm` or `joint`.
    #[getter]
    fn encoding(&self) -> String {
        match self.model.encoding {
            Encoding::Hmm => "hmm",
            Encoding::Joint => "joint",
        }
        .to_string()
    }

    /// The demonstrations' time range [t0, t1].
    #[getter]
    fn time_range(&self) -> (f64, f64) {
        (self.model.time_range[0], self.model.time_range[1])
    }

    /// The BIC sweep: K, log-likelihood, free parameters and BIC of every K tried.
    #[getter]
    fn bic<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let s = &self.model.selection;
        let d = PyDict::new(py);
        let col = |f: fn(&imitate::learn::Candidate) -> f64| -> Bound<'py, PyArray1<f64>> {
            s.iter().map(f).collect::<Array1<f64>>().into_pyarray(py)
        };
        let count = |f: fn(&imitate::learn::Candidate) -> usize| -> Bound<'py, PyArray1<i64>> {
            s.iter()
                .map(|c| f(c) as i64)
                .collect::<Array1<i64>>()
                .into_pyarray(py)
        };
        d.set_item("states", count(|c| c.states))?;
        d.set_item("log_likelihood", col(|c| c.log_likelihood))?;
        d.set_item("parameters", count(|c| c.parameters))?;
        d.set_item("bic", col(|c| c.bic))?;
        Ok(d)
    }

    /// How long `fit_task` took (s, measured in Rust around the library's call), or None for a
    /// model read from JSON: `learn`'s wall time minus this is the Python call's overhead.
    #[getter]
    fn fit_seconds(&self) -> Option<f64> {
        self.fit_seconds
    }

    /// K values the sweep skipped: their parameter count reaches the sample count.
    #[getter]
    fn skipped(&self) -> Vec<usize> {
        self.skipped.clone()
    }

    /// Whether BIC is lowest at the largest K tried (a larger max_states may score better).
    #[getter]
    fn bic_at_sweep_edge(&self) -> bool {
        self.model.bic_at_sweep_edge()
    }

    /// The GMM over the signals: priors (K), means (K x D), covariances (K x D x D).
    #[getter]
    fn gmm<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let g = &self.model.gmm;
        mixture(py, &g.priors, &g.means, &g.covariances)
    }

    /// The HMM over the states: initial (K) and transition (K x K) probabilities.
    #[getter]
    fn hmm<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let h = &self.model.hmm;
        let d = PyDict::new(py);
        d.set_item("initial", Array1::from(h.initial.clone()).into_pyarray(py))?;
        d.set_item("transition", vec2(&h.transition).into_pyarray(py))?;
        Ok(d)
    }

    /// GMR's mixture on [t, signals]: priors (K), means (K x (1+D)), covariances.
    #[getter]
    fn gmr<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let g = &self.model.gmr;
        mixture(py, &g.priors, &g.means, &g.covariances)
    }

    /// Recognition's threshold (nats per sample) and the calibration scores it came from.
    #[getter]
    fn threshold(&self) -> f64 {
        self.model.recognition.threshold_per_sample
    }

    /// The threshold of each third of a score (absent for a model without them).
    #[getter]
    fn thresholds_by_third(&self) -> Option<(f64, f64, f64)> {
        self.model
            .recognition
            .thresholds_by_third
            .map(|[a, b, c]| (a, b, c))
    }

    /// The calibration scores (nats per sample) behind the threshold.
    #[getter]
    fn calibration<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        Array1::from(self.model.recognition.calibration.clone()).into_pyarray(py)
    }

    /// How the threshold was set.
    #[getter]
    fn recognition_rule(&self) -> String {
        self.model.recognition.rule.clone()
    }

    /// Scores one demonstration by the forward algorithm: (log-likelihood, per sample, its
    /// three thirds, accepted). `demo` as in `learn`: time in its first column unless `time` is given.
    #[pyo3(signature = (demo, time=None, normalize_time=false))]
    fn recognize(
        &self,
        py: Python<'_>,
        demo: PyReadonlyArray2<f64>,
        time: Option<PyReadonlyArray1<f64>>,
        normalize_time: bool,
    ) -> PyResult<Scored> {
        let seq = sequence(0, demo.as_array(), time.as_ref().map(|t| t.as_array()))
            .map_err(|e| rename(py, e, "demonstration 0", "demonstration"))?;
        let d = self.model.signals().len();
        if seq.dim != d {
            return Err(PyValueError::new_err(format!(
                "demonstration: {} signal(s), the model has {d} ({})",
                seq.dim,
                self.model.signals().join(", ")
            )));
        }
        let seq = if normalize_time {
            seq.normalized_time()
        } else {
            seq
        };
        let columns = self.model.columns.clone();
        let r = py
            .detach(|| self.model.recognize("demonstration", &columns, &seq))
            .map_err(|e| value_error(&e))?;
        let [a, b, c] = r.thirds;
        Ok((r.log_likelihood, r.per_sample, (a, b, c), r.accepted))
    }

    /// GMR at `times`, or at `steps` times evenly spaced over the model's time range (both
    /// ends included; `imitate regress --steps`): the mean (T x D) and Sigma(t) (T x D x D).
    #[pyo3(signature = (times=None, steps=None))]
    fn regress<'py>(
        &self,
        py: Python<'py>,
        times: Option<PyReadonlyArray1<f64>>,
        steps: Option<usize>,
    ) -> PyResult<MeanAndCovariance<'py>> {
        let times: Vec<f64> = match (times, steps) {
            (Some(t), None) => t.as_array().to_vec(),
            (None, Some(n)) if n >= 1 => self.model.even_times(n),
            (None, Some(n)) => {
                return Err(PyValueError::new_err(format!(
                    "steps = {n}: expected at least 1"
                )));
            }
            _ => {
                return Err(PyValueError::new_err(
                    "regress needs times or steps (one of them)",
                ));
            }
        };
        if let Some(t) = times.iter().find(|t| !t.is_finite()) {
            return Err(PyValueError::new_err(format!(
                "times: {t} is not a finite number"
            )));
        }
        let d = self.model.signals().len();
        let rs = py.detach(|| self.model.regress(&times));
        let mean = Array2::from_shape_fn((rs.len(), d), |(i, a)| rs[i].mean[a]);
        let cov = Array3::from_shape_fn((rs.len(), d, d), |(i, a, b)| rs[i].covariance[(a, b)]);
        Ok((mean.into_pyarray(py), cov.into_pyarray(py)))
    }

    fn __repr__(&self) -> String {
        let columns: Vec<String> = self
            .model
            .signals()
            .iter()
            .map(|c| format!("'{c}'"))
            .collect();
        format!(
            "Model(states={}, columns=[{}], encoding='{}')",
            self.model.states,
            columns.join(", "),
            self.encoding()
        )
    }
}

/// The message of `e` with `from` replaced by `to` (one demonstration needs no number).
fn rename(py: Python<'_>, e: PyErr, from: &str, to: &str) -> PyErr {
    let text = e.value(py).to_string().replace(from, to);
    PyValueError::new_err(text)
}

/// `imitate learn` on arrays (python/imitate/__init__.py documents the arguments).
#[pyfunction]
#[pyo3(signature = (demos, time=None, columns=None, states=None, max_states=15, restarts=5,
    kmeans_restarts=3, seed=0, encoding="hmm", covariance="linear", normalize_time=false,
    min_std=None, tol=None, recognition="fitted", quiet=false))]
#[allow(clippy::too_many_arguments)]
fn learn(
    py: Python<'_>,
    demos: Vec<PyReadonlyArray2<f64>>,
    time: Option<Vec<PyReadonlyArray1<f64>>>,
    columns: Option<Vec<String>>,
    states: Option<usize>,
    max_states: usize,
    restarts: usize,
    kmeans_restarts: usize,
    seed: u64,
    encoding: &str,
    covariance: &str,
    normalize_time: bool,
    min_std: Option<Vec<f64>>,
    tol: Option<f64>,
    recognition: &str,
    quiet: bool,
) -> PyResult<Model> {
    // An error names the keyword.
    let parse_err = |name: &str, e: String| PyValueError::new_err(format!("{name}: {e}"));
    let params = LearnParams {
        max_states,
        states,
        restarts,
        kmeans_restarts,
        seed,
        encoding: encoding
            .parse::<Encoding>()
            .map_err(|e| parse_err("encoding", e.to_string()))?,
        covariance: covariance
            .parse::<CovarianceRule>()
            .map_err(|e| parse_err("covariance", e.to_string()))?,
        min_std: min_std.unwrap_or_default(),
        tolerance: tol.unwrap_or(LearnParams::default().tolerance),
        recognition: recognition
            .parse::<Emissions>()
            .map_err(|e| parse_err("recognition", e.to_string()))?,
        ..LearnParams::default()
    };
    let params = params.check().map_err(|e| {
        let name = if e.name == "tolerance" { "tol" } else { e.name };
        PyValueError::new_err(format!("{name} = {}: expected {}", e.value, e.expected))
    })?;
    let data = dataset(demos, time, columns, normalize_time)?;
    let (learned, seconds) = py.detach(|| {
        let bar = Bars::begun(
            "learn",
            Some(params.work_units(data.sequences.len())),
            quiet,
        );
        let t0 = std::time::Instant::now();
        let learned = fit_task(&data, &params, &bar);
        let seconds = t0.elapsed().as_secs_f64();
        if let Ok(l) = &learned {
            bar.end(&format!("{} states", l.model.states));
        }
        (learned, seconds)
    });
    let learned = learned.map_err(|e| value_error(&e))?;
    Ok(Model {
        model: learned.model,
        skipped: learned.skipped,
        fit_seconds: Some(seconds),
    })
}

/// The defaults of `learn`'s keyword arguments, from the library (`imitate learn`'s).
#[pyfunction]
fn learn_defaults<'py>(py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
    let p = LearnParams::default();
    let d = PyDict::new(py);
    d.set_item("max_states", p.max_states)?;
    d.set_item("restarts", p.restarts)?;
    d.set_item("kmeans_restarts", p.kmeans_restarts)?;
    d.set_item("tol", p.tolerance)?;
    Ok(d)
}

/// Reads demonstration CSV files as `imitate learn` does: (arrays with t first, signal names).
#[pyfunction]
#[pyo3(signature = (paths, normalize_time=false))]
fn read_demonstrations<'py>(
    py: Python<'py>,
    paths: Vec<PathBuf>,
    normalize_time: bool,
) -> PyResult<ArraysAndNames<'py>> {
    let data = data::read_dataset(&paths, normalize_time).map_err(|e| value_error(&e))?;
    let arrays = data
        .sequences
        .iter()
        .map(|s| {
            Array2::from_shape_fn((s.len(), s.dim + 1), |(r, c)| {
                if c == 0 { s.times[r] } else { s.row(r)[c - 1] }
            })
            .into_pyarray(py)
        })
        .collect();
    Ok((arrays, data.columns))
}

/// Reads a model JSON file.
#[pyfunction]
fn load_model(path: PathBuf) -> PyResult<Model> {
    let text = std::fs::read_to_string(&path).map_err(|e| {
        PyValueError::new_err(format!("{}: cannot read the model: {e}", path.display()))
    })?;
    let model = TaskModel::from_json(&text)
        .map_err(|e| PyValueError::new_err(format!("{}: {}", path.display(), one_line(&e))))?;
    Ok(Model {
        model,
        skipped: Vec::new(),
        fit_seconds: None,
    })
}

/// A scenario read and given its seed, as `imitate run` and `imitate sweep` read it.
fn scenario(path: &Path, cells: Option<usize>) -> PyResult<Scenario> {
    let s = Scenario::from_file(path).map_err(|e| value_error(&e))?;
    if let Some(n) = cells
        && !(2..=201).contains(&n)
    {
        return Err(PyValueError::new_err(format!(
            "cells must be between 2 and 201, got {n}"
        )));
    }
    Ok(s)
}

/// `imitate run`: every stage of a scenario, its results folder written; (folder, passed).
#[pyfunction]
#[pyo3(signature = (path, seed=None, out=None, cells=None, quiet=false))]
fn run(
    py: Python<'_>,
    path: PathBuf,
    seed: Option<u64>,
    out: Option<PathBuf>,
    cells: Option<usize>,
    quiet: bool,
) -> PyResult<(PathBuf, bool)> {
    let mut scenario = scenario(&path, cells)?;
    if let Some(seed) = seed {
        scenario.seed = seed;
    }
    let out = out.unwrap_or_else(|| PathBuf::from("results").join(&scenario.name));
    let options = RunOptions {
        out: out.clone(),
        costmap_cells: cells,
    };
    let report = py
        .detach(|| run_pipeline(&scenario, &options, &Bars::new(quiet)))
        .map_err(|e| PyRuntimeError::new_err(one_line(&e)))?;
    Ok((out, report.passed()))
}

/// `imitate sweep`: the scenario once per seed `first..=last`, its sweep folder written;
/// (folder, every required rate met).
#[pyfunction]
#[pyo3(signature = (path, seeds, cells=None, out=None, quiet=false))]
fn sweep(
    py: Python<'_>,
    path: PathBuf,
    seeds: &str,
    cells: Option<usize>,
    out: Option<PathBuf>,
    quiet: bool,
) -> PyResult<(PathBuf, bool)> {
    let scenario = scenario(&path, cells)?;
    let seeds: SeedRange = seeds.parse().map_err(|e: imitate::sweep::SeedRangeError| {
        PyValueError::new_err(format!("seeds: {e}"))
    })?;
    let out =
        out.unwrap_or_else(|| PathBuf::from("results").join(format!("{}-sweep", scenario.name)));
    let all_cells = cells.unwrap_or(scenario.costmap.cells);
    let report = py.detach(|| {
        let bar = Bars::begun("sweep", Some(seeds.len() as u64), quiet);
        let rows = run_seeds(&scenario, seeds, cells, &|_| bar.advance());
        bar.end(&format!("{} runs", rows.len()));
        summarise(&scenario, seeds, all_cells, rows)
    });
    write_sweep(&out, &report).map_err(|e| {
        PyRuntimeError::new_err(format!(
            "{}: cannot write the sweep folder: {e}",
            out.display()
        ))
    })?;
    Ok((out, report.passed()))
}

/// The extension module.
#[pymodule]
fn _imitate(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<Model>()?;
    m.add_function(wrap_pyfunction!(learn, m)?)?;
    m.add_function(wrap_pyfunction!(learn_defaults, m)?)?;
    m.add_function(wrap_pyfunction!(read_demonstrations, m)?)?;
    m.add_function(wrap_pyfunction!(load_model, m)?)?;
    m.add_function(wrap_pyfunction!(run, m)?)?;
    m.add_function(wrap_pyfunction!(sweep, m)?)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
