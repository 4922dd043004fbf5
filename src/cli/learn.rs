use anyhow::Context;
use clap::Args;
use imitate::data::{self, read_dataset};
use imitate::learn::{CovarianceRule, Emissions, Encoding, LearnParams, TaskModel, fit_task};
use imitate::progress::Progress;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// `imitate learn`.
#[derive(Debug, Args)]
pub struct LearnArgs {
    /// Demonstration CSV files (header `t,<signals...>`), one sequence each.
    #[arg(required = true, value_name = "DEMO.csv")]
    demos: Vec<PathBuf>,
    /// Where to write the model JSON (written to a temporary file, then renamed).
    #[arg(long, value_name = "MODEL.json")]
    out: PathBuf,
    /// Fit exactly K states instead of a BIC sweep.
    #[arg(long, value_name = "K", conflicts_with = "max_states")]
    states: Option<usize>,
    /// Largest K of the BIC sweep over 1..=K (at most 15, the paper's range).
    #[arg(long, value_name = "K", default_value_t = LearnParams::default().max_states)]
    max_states: usize,
    /// EM restarts per K (from different k-means++ seedings).
    #[arg(long, default_value_t = LearnParams::default().restarts)]
    restarts: usize,
    /// k-means++ seedings behind each EM restart's initialisation; the lowest inertia is kept
    /// (scikit-learn's GaussianMixture uses 1).
    #[arg(long, value_name = "N", default_value_t = LearnParams::default().kmeans_restarts)]
    kmeans_restarts: usize,
    /// Seed of every random choice.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// `hmm`: GMM over the signals, time moments from HMM posteriors (the paper's); `joint`: GMM on [t, signals].
    #[arg(long, value_name = "hmm|joint", default_value = "hmm")]
    encoding: Encoding,
    /// How GMR combines component covariances into Sigma(t): linear (the paper's), squared or total.
    #[arg(long, value_name = "linear|squared|total", default_value = "linear")]
    covariance: CovarianceRule,
    /// Map each file's t linearly onto [0, 1] before learning.
    #[arg(long)]
    normalize_time: bool,
    /// Covariance floor: the smallest standard deviation of each signal in every state, in the
    /// signals' units (e.g. your sensors' accuracy); one value for every signal or one per
    /// signal, comma-separated. Default: none.
    #[arg(long, value_name = "SD[,SD...]", value_delimiter = ',')]
    min_std: Vec<f64>,
    /// EM and Baum-Welch stop when the mean log-likelihood gain per sample falls below this
    /// (scikit-learn's `tol` is the same quantity; its default is 1e-3).
    #[arg(long, value_name = "GAIN", default_value_t = LearnParams::default().tolerance)]
    tol: f64,
    /// What recognition scores with: `fitted` (the states as EM fitted them) or `predictive`
    /// (each state's posterior predictive, a Student-t, given the number of demonstrations:
    /// heavier tails for the few demonstrations a task is taught with; docs/findings.md, "Recognition").
    #[arg(long, value_name = "fitted|predictive", default_value = "fitted")]
    recognition: Emissions,
}

/// The flag of a [`LearnParams`] field.
fn flag(field: &str) -> String {
    match field {
        "tolerance" => "tol".into(),
        f => f.replace('_', "-"),
    }
}

pub fn learn(a: LearnArgs, quiet: bool) -> anyhow::Result<ExitCode> {
    let params = LearnParams {
        max_states: a.max_states,
        states: a.states,
        restarts: a.restarts,
        kmeans_restarts: a.kmeans_restarts,
        seed: a.seed,
        encoding: a.encoding,
        covariance: a.covariance,
        min_std: a.min_std,
        tolerance: a.tol,
        recognition: a.recognition,
        ..LearnParams::default()
    }
    .check()
    .map_err(|e| anyhow::anyhow!("--{} {}: expected {}", flag(e.name), e.value, e.expected))?;
    let data = read_dataset(&a.demos, a.normalize_time)?;
    let bar = super::Bars::begun(
        "learn",
        Some(params.work_units(data.sequences.len())),
        quiet,
    );
    let learned = fit_task(&data, &params, &bar)?;
    bar.end(&format!("{} states", learned.model.states));
    if !learned.skipped.is_empty() && !quiet {
        eprintln!(
            "imitate: skipped K = {:?}: their parameter count reaches the {} samples",
            learned.skipped,
            data.samples()
        );
    }
    if learned.model.bic_at_sweep_edge() && !quiet {
        eprintln!(
            "imitate: note: BIC is lowest at the largest K tried ({}); a larger --max-states may score better",
            learned.model.states
        );
    }
    imitate::atomic::write_atomic(&a.out, learned.model.to_json().as_bytes())
        .with_context(|| format!("{}: cannot write the model", a.out.display()))?;
    Ok(ExitCode::SUCCESS)
}

/// `imitate recognize`.
#[derive(Debug, Args)]
pub struct RecognizeArgs {
    /// The model JSON written by `imitate learn`.
    #[arg(long, value_name = "MODEL.json")]
    model: PathBuf,
    /// Demonstration CSV files to score; their columns must be the model's.
    #[arg(required = true, value_name = "DEMO.csv")]
    demos: Vec<PathBuf>,
    /// Map each file's t linearly onto [0, 1] first (time is not an HMM input, so this only
    /// matters for files whose t is checked).
    #[arg(long)]
    normalize_time: bool,
}

/// Reads and validates a model file.
pub fn load_model(path: &Path) -> anyhow::Result<TaskModel> {
    let text = std::fs::read_to_string(path)
        .with_context(|| format!("{}: cannot read the model", path.display()))?;
    TaskModel::from_json(&text).with_context(|| format!("{}", path.display()))
}

pub fn recognize(a: RecognizeArgs) -> anyhow::Result<ExitCode> {
    let model = load_model(&a.model)?;
    let mut out = String::from("file,log_likelihood,per_sample,third_1,third_2,third_3,accepted\n");
    for path in &a.demos {
        let (header, seq) = data::read_sequence(path)?;
        let seq = if a.normalize_time {
            seq.normalized_time()
        } else {
            seq
        };
        let file = path.display().to_string();
        let r = model.recognize(&file, &header, &seq)?;
        writeln!(
            out,
            "{},{},{},{},{},{},{}",
            csv_field(&file),
            r.log_likelihood,
            r.per_sample,
            r.thirds[0],
            r.thirds[1],
            r.thirds[2],
            r.accepted
        )
        .expect("string write");
    }
    super::emit(&out)?;
    Ok(ExitCode::SUCCESS)
}

/// A CSV field, quoted when it holds a comma, quote or newline.
fn csv_field(s: &str) -> String {
    if s.contains([',', '"', '\n']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

/// `imitate regress`.
#[derive(Debug, Args)]
pub struct RegressArgs {
    /// The model JSON written by `imitate learn`.
    #[arg(long, value_name = "MODEL.json")]
    model: PathBuf,
    /// N times evenly spaced over the model's time_range (both ends included).
    #[arg(
        long,
        value_name = "N",
        conflicts_with = "times",
        required_unless_present = "times"
    )]
    steps: Option<usize>,
    /// A CSV file with a `t` column giving the times.
    #[arg(long, value_name = "FILE.csv")]
    times: Option<PathBuf>,
}

pub fn regress(a: RegressArgs) -> anyhow::Result<ExitCode> {
    let model = load_model(&a.model)?;
    let times = match (a.steps, &a.times) {
        (Some(n), _) => {
            anyhow::ensure!(n >= 1, "--steps must be at least 1");
            model.even_times(n)
        }
        (None, Some(path)) => data::read_times(path)?,
        (None, None) => unreachable!("clap requires --steps or --times"),
    };
    super::emit(&regression_csv(&model, &times))?;
    Ok(ExitCode::SUCCESS)
}

/// The `regress` CSV: `t`, the conditional means, then the upper triangle of Sigma(t).
pub fn regression_csv(model: &TaskModel, times: &[f64]) -> String {
    let names = model.signals();
    let d = names.len();
    let mut out = String::from("t");
    for n in names {
        write!(out, ",{n}").expect("string write");
    }
    for a in 0..d {
        for b in a..d {
            write!(out, ",cov_{}_{}", names[a], names[b]).expect("string write");
        }
    }
    out.push('\n');
    for (t, r) in times.iter().zip(model.regress(times)) {
        write!(out, "{t}").expect("string write");
        for v in r.mean.iter() {
            write!(out, ",{v}").expect("string write");
        }
        for a in 0..d {
            for b in a..d {
                write!(out, ",{}", r.covariance[(a, b)]).expect("string write");
            }
        }
        out.push('\n');
    }
    out
}
