//! `imitate sweep`: the whole pipeline once per seed, and the checks as pass rates over the
//! seeds with the distributions of their values.
//!
//! A sweep has three steps, kept apart so that a cluster can run them on different machines:
//! the plan (the scenario and the seeds, [`SeedRange`]), the runs (one seed each, [`run_seed`],
//! independent of each other and of the thread count), and the merge of their rows into rates
//! and distributions ([`summarise`]), written by [`write_sweep`].
//!
//! Sweeps that outgrow one machine take the same steps apart: a sweep file of scenarios, seeds
//! and a grid of overrides is frozen into a plan ([`plan`]), its runs are run by index anywhere
//! (a Slurm job array, GNU parallel, a loop: [`batch`], [`slurm`]), and merged by grid values
//! ([`merge`]).

pub mod batch;
pub mod merge;
pub mod plan;
mod seeds;
pub mod slurm;
mod stats;
mod tables;

pub use seeds::{SeedRange, SeedRangeError};
pub use stats::{Spread, quantile, worst};
pub use tables::{checks_csv, runs_csv, summary_json, write_sweep};

use crate::pipeline::{Check, execute};
use crate::scenario::Scenario;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use serde_json::{Value, json};

/// The name of the pseudo-check that a run completed without an error.
pub const COMPLETED: &str = "run.completed";
/// The name of the sweep-level check on how many demonstrations the teacher redid.
pub const REDO_RATE: &str = "sweep.demos_not_redone";

/// The figures of one named context in one run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ContextErrors {
    /// Context name.
    pub name: String,
    /// |x'(T) - x_d(T)| of the metric reproduction (m).
    pub final_error_m: f64,
    /// The object's distance from its goal after the physics replay (m), if replayed.
    pub physics_error_m: Option<f64>,
}

/// What one completed run produced that a sweep keeps.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunRecord {
    /// States chosen by BIC: [theta, x].
    pub states: [usize; 2],
    /// Demonstrations taught (training, held out and the other task's).
    pub demonstrations: usize,
    /// Of those, how many the teacher had to redo (attempts beyond the first, summed).
    pub redone: usize,
    /// Every check of the run.
    pub checks: Vec<Check>,
    /// The named contexts' errors.
    pub contexts: Vec<ContextErrors>,
}

/// One seed's row: its record, or the error that stopped it.
#[derive(Debug, Clone, PartialEq)]
pub struct RunRow {
    /// The seed.
    pub seed: u64,
    /// The run's record, or its error message.
    pub outcome: Result<RunRecord, String>,
}

impl RunRow {
    /// True when the run completed and every check passed.
    pub fn passed(&self) -> bool {
        self.outcome
            .as_ref()
            .is_ok_and(|r| r.checks.iter().all(|c| c.passed))
    }
}

/// `scenario` with its seed replaced.
pub fn with_seed(scenario: &Scenario, seed: u64) -> Scenario {
    Scenario {
        seed,
        ..scenario.clone()
    }
}

/// Runs the whole pipeline in memory for `scenario` under `seed` (cost map of `cells` per axis,
/// if given); an error becomes the row's outcome.
pub fn run_seed(scenario: &Scenario, seed: u64, cells: Option<usize>) -> RunRow {
    let outcome = execute(&with_seed(scenario, seed), cells, &())
        .map(|report| {
            let s = &report.summary;
            let demos = &report.artifacts.demos;
            RunRecord {
                states: [s.states.theta, s.states.x],
                demonstrations: demos.all().count(),
                redone: demos.all().map(|d| d.summary.redone).sum(),
                checks: s.checks.clone(),
                contexts: s
                    .contexts
                    .iter()
                    .filter(|c| c.method == s.judged_method)
                    .map(|c| ContextErrors {
                        name: c.name.clone(),
                        final_error_m: c.final_error,
                        physics_error_m: c.physics.as_ref().map(|p| p.object_error_m),
                    })
                    .collect(),
            }
        })
        .map_err(|e| e.to_string());
    RunRow { seed, outcome }
}

/// Every seed of `seeds`, in parallel; the rows come back in seed order and each depends only
/// on its seed, never on the thread count. `on_done` is called as each run finishes.
pub fn run_seeds(
    scenario: &Scenario,
    seeds: SeedRange,
    cells: Option<usize>,
    on_done: &(dyn Fn(&RunRow) + Sync),
) -> Vec<RunRow> {
    let all: Vec<u64> = seeds.iter().collect();
    all.par_iter()
        .map(|&seed| {
            let row = run_seed(scenario, seed, cells);
            on_done(&row);
            row
        })
        .collect()
}

/// One check over a sweep.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CheckRate {
    /// The check's name (as in a run's summary.json).
    pub check: String,
    /// Runs it is counted over: every seed of the sweep (a run that stopped with an error fails
    /// every check); for [`REDO_RATE`], every demonstration taught.
    pub runs: usize,
    /// Runs in which it passed.
    pub passed: usize,
    /// `passed / runs`.
    pub pass_rate: f64,
    /// The rate the scenario requires (`[checks] min_pass_rate`, `min_pass_rates`).
    pub required_rate: f64,
    /// Median, 95th percentile and largest of its numeric values over the runs that measured
    /// it (booleans as 0 and 1); `None` when it has none.
    pub spread: Option<Spread>,
    /// Its value farthest on the failing side of the threshold.
    pub worst: Option<Value>,
    /// The threshold of a single run.
    pub threshold: Value,
    /// Seeds in which it failed (ascending).
    pub failed_seeds: Vec<u64>,
}

impl CheckRate {
    /// Whether the sweep meets the required rate for this check.
    pub fn met(&self) -> bool {
        self.pass_rate >= self.required_rate
    }
}

/// A named context's error distributions over the completed runs.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ContextSpread {
    /// Context name.
    pub name: String,
    /// |x'(T) - x_d(T)| (m).
    pub final_error_m: Option<Spread>,
    /// The physics replay's object error (m).
    pub physics_error_m: Option<Spread>,
    /// Every run's final error, seed order (for the figure).
    #[serde(skip)]
    pub final_values: Vec<f64>,
    /// Every run's physics error, seed order (for the figure).
    #[serde(skip)]
    pub physics_values: Vec<f64>,
}

/// A whole sweep: its rows, the checks as rates and the context distributions.
#[derive(Debug, Clone)]
pub struct SweepReport {
    /// Scenario name.
    pub scenario: String,
    /// The task's name.
    pub task: String,
    /// The seeds.
    pub seeds: SeedRange,
    /// Cost-map cells per axis of every run.
    pub cells: usize,
    /// One row per seed, seed order.
    pub rows: Vec<RunRow>,
    /// Every check as a rate, in the order the runs give them, [`COMPLETED`] first and
    /// [`REDO_RATE`] last when the scenario bounds it.
    pub checks: Vec<CheckRate>,
    /// The named contexts' distributions.
    pub contexts: Vec<ContextSpread>,
    /// The scenario's single-run thresholds of the final and physics errors (demonstrated,
    /// moved), for the figure.
    pub thresholds: ErrorThresholds,
}

/// The single-run thresholds the figure draws.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ErrorThresholds {
    /// `[checks] final_error_m`.
    pub final_error_m: Option<f64>,
    /// `[checks] physics_error_m` (the demonstrated context).
    pub physics_error_m: Option<f64>,
    /// `[checks] context_physics_error_m` (the moved contexts).
    pub context_physics_error_m: Option<f64>,
}

impl SweepReport {
    /// True when every check meets its required rate.
    pub fn passed(&self) -> bool {
        self.checks.iter().all(CheckRate::met)
    }

    /// Runs that completed.
    pub fn completed(&self) -> usize {
        self.rows.iter().filter(|r| r.outcome.is_ok()).count()
    }

    /// Runs in which every check passed.
    pub fn all_passed(&self) -> usize {
        self.rows.iter().filter(|r| r.passed()).count()
    }
}

fn numeric(v: &Value) -> Option<f64> {
    match v {
        Value::Bool(b) => Some(f64::from(u8::from(*b))),
        other => other.as_f64(),
    }
}

/// Merges the rows of a sweep of `scenario` into rates and distributions.
pub fn summarise(
    scenario: &Scenario,
    seeds: SeedRange,
    cells: usize,
    rows: Vec<RunRow>,
) -> SweepReport {
    let c = &scenario.checks;
    let completed: Vec<&RunRecord> = rows
        .iter()
        .filter_map(|r| r.outcome.as_ref().ok())
        .collect();
    // Check names in the order the runs give them.
    let names = first_appearances(completed.iter().flat_map(|r| &r.checks).map(|c| &c.name));
    let mut checks = Vec::with_capacity(names.len() + 2);
    checks.push(completion_rate(&rows, c));
    checks.extend(
        names
            .iter()
            .map(|name| check_rate(name, &rows, &completed, c)),
    );
    checks.extend(c.max_redo_rate.map(|max| redo_rate(max, &rows, &completed)));
    let contexts = context_spreads(&completed);
    SweepReport {
        scenario: scenario.name.clone(),
        task: scenario.task.def().name.clone(),
        seeds,
        cells,
        rows,
        checks,
        contexts,
        thresholds: ErrorThresholds {
            final_error_m: c.final_error_m,
            physics_error_m: c.physics_error_m,
            context_physics_error_m: c.context_physics_error_m,
        },
    }
}

/// The seeds of the rows `fails` picks.
fn failed_seeds(rows: &[RunRow], fails: impl Fn(&RunRow) -> bool) -> Vec<u64> {
    rows.iter().filter(|r| fails(r)).map(|r| r.seed).collect()
}

/// How many runs completed (no error).
fn completion_rate(rows: &[RunRow], c: &crate::scenario::Checks) -> CheckRate {
    let n = rows.len();
    let errored = failed_seeds(rows, |r| r.outcome.is_err());
    CheckRate {
        check: COMPLETED.into(),
        runs: n,
        passed: n - errored.len(),
        pass_rate: rate(n - errored.len(), n),
        required_rate: c.required_rate(COMPLETED),
        spread: None,
        worst: None,
        threshold: json!(true),
        failed_seeds: errored,
    }
}

/// Check `name` over every run: a run that errored, or lacks the check, fails it.
fn check_rate(
    name: &str,
    rows: &[RunRow],
    completed: &[&RunRecord],
    c: &crate::scenario::Checks,
) -> CheckRate {
    let found: Vec<&Check> = completed
        .iter()
        .filter_map(|r| r.checks.iter().find(|ch| ch.name == name))
        .collect();
    let values: Vec<Value> = found.iter().map(|ch| ch.value.clone()).collect();
    let threshold = found.first().map_or(Value::Null, |ch| ch.threshold.clone());
    let numbers: Vec<f64> = values.iter().filter_map(numeric).collect();
    let failed = failed_seeds(rows, |r| match &r.outcome {
        Ok(rec) => rec.checks.iter().any(|ch| ch.name == name && !ch.passed),
        Err(_) => true,
    });
    let passed = found.iter().filter(|ch| ch.passed).count();
    CheckRate {
        check: name.to_string(),
        runs: rows.len(),
        passed,
        pass_rate: rate(passed, rows.len()),
        required_rate: c.required_rate(name),
        spread: if threshold.is_boolean() {
            None
        } else {
            Spread::of(&numbers)
        },
        worst: worst(&values, &threshold),
        threshold,
        failed_seeds: failed,
    }
}

/// The share of demonstrations the teacher did not redo, against `1 - max` redone.
fn redo_rate(max: f64, rows: &[RunRow], completed: &[&RunRecord]) -> CheckRate {
    let taught: usize = completed.iter().map(|r| r.demonstrations).sum();
    let redone: usize = completed.iter().map(|r| r.redone).sum();
    let not_redone = taught.saturating_sub(redone);
    CheckRate {
        check: REDO_RATE.into(),
        runs: taught,
        passed: not_redone,
        pass_rate: rate(not_redone, taught),
        required_rate: 1.0 - max,
        spread: None,
        worst: Some(json!(redone)),
        threshold: json!(max),
        failed_seeds: failed_seeds(rows, |r| r.outcome.as_ref().is_ok_and(|rec| rec.redone > 0)),
    }
}

/// Each named context's final and physics errors over the completed runs.
fn context_spreads(completed: &[&RunRecord]) -> Vec<ContextSpread> {
    first_appearances(completed.iter().flat_map(|r| &r.contexts).map(|e| &e.name))
        .into_iter()
        .map(|name| {
            let found: Vec<&ContextErrors> = completed
                .iter()
                .filter_map(|r| r.contexts.iter().find(|e| e.name == name))
                .collect();
            let final_values: Vec<f64> = found.iter().map(|e| e.final_error_m).collect();
            let physics_values: Vec<f64> = found.iter().filter_map(|e| e.physics_error_m).collect();
            ContextSpread {
                final_error_m: Spread::of(&final_values),
                physics_error_m: Spread::of(&physics_values),
                name,
                final_values,
                physics_values,
            }
        })
        .collect()
}

/// The distinct names, in the order they first appear.
fn first_appearances<'a>(names: impl Iterator<Item = &'a String>) -> Vec<String> {
    let mut out: Vec<String> = Vec::new();
    for n in names {
        if !out.contains(n) {
            out.push(n.clone());
        }
    }
    out
}

fn rate(passed: usize, runs: usize) -> f64 {
    if runs == 0 {
        0.0
    } else {
        passed as f64 / runs as f64
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::Path;

    fn check(name: &str, value: Value, threshold: Value, passed: bool) -> Check {
        Check {
            name: name.into(),
            value,
            threshold,
            passed,
            detail: None,
        }
    }

    fn record(final_error: f64, collided: bool, redone: usize) -> RunRecord {
        RunRecord {
            states: [4, 3],
            demonstrations: 7,
            redone,
            checks: vec![
                check(
                    "left.final_error_m",
                    json!(final_error),
                    json!(0.02),
                    final_error <= 0.02,
                ),
                check(
                    "left.collisions",
                    json!(u8::from(collided)),
                    json!(0),
                    !collided,
                ),
                check(
                    "recognition.held_out_accepted",
                    json!(true),
                    json!(true),
                    true,
                ),
            ],
            contexts: vec![ContextErrors {
                name: "left".into(),
                final_error_m: final_error,
                physics_error_m: Some(final_error / 2.0),
            }],
        }
    }

    fn scenario(extra: &str) -> Scenario {
        Scenario::from_str_at(
            &format!(
                "name = \"s\"\ntask = \"tasks/chess.toml\"\nother_task = \"tasks/sugar.toml\"\n\
                 robot = \"../robots/hoap2_right_arm.toml\"\n[checks]\n{extra}"
            ),
            Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/scenarios/s.toml")),
        )
        .unwrap()
    }

    #[test]
    fn rates_count_every_seed_and_errors_fail_every_check() {
        let rows = vec![
            RunRow {
                seed: 1,
                outcome: Ok(record(0.010, false, 0)),
            },
            RunRow {
                seed: 2,
                outcome: Ok(record(0.030, false, 1)),
            },
            RunRow {
                seed: 3,
                outcome: Err("demonstration 2: boom".into()),
            },
            RunRow {
                seed: 4,
                outcome: Ok(record(0.005, true, 0)),
            },
        ];
        let s = scenario(
            "min_pass_rate = 0.7\nmax_redo_rate = 0.04\n[checks.min_pass_rates]\n\"recognition.*\" = 0.75\n",
        );
        let r = summarise(&s, "1..4".parse().unwrap(), 3, rows);
        let by = |name: &str| r.checks.iter().find(|c| c.check == name).unwrap();
        let done = by(COMPLETED);
        assert_eq!(
            (done.runs, done.passed, done.failed_seeds.clone()),
            (4, 3, vec![3])
        );
        assert!(done.met() && done.pass_rate == 0.75);
        let fe = by("left.final_error_m");
        assert_eq!((fe.passed, fe.failed_seeds.clone()), (2, vec![2, 3]));
        assert_eq!(fe.pass_rate, 0.5);
        assert!(!fe.met());
        let spread = fe.spread.unwrap();
        assert_eq!((spread.n, spread.median, spread.max), (3, 0.010, 0.030));
        assert_eq!(fe.worst, Some(json!(0.030)));
        let col = by("left.collisions");
        assert_eq!((col.passed, col.failed_seeds.clone()), (2, vec![3, 4]));
        let rec = by("recognition.held_out_accepted");
        assert_eq!(
            (rec.required_rate, rec.pass_rate, rec.spread),
            (0.75, 0.75, None)
        );
        assert!(rec.met());
        // 21 demonstrations taught by the completed runs, 1 redone: 20/21 < 1 - 0.04.
        let redo = by(REDO_RATE);
        assert_eq!(
            (redo.runs, redo.passed, redo.failed_seeds.clone()),
            (21, 20, vec![2])
        );
        assert!(!redo.met());
        assert!(!r.passed());
        assert_eq!((r.completed(), r.all_passed()), (3, 1));
        let left = &r.contexts[0];
        assert_eq!(left.final_values, [0.010, 0.030, 0.005]);
        assert_eq!(left.physics_error_m.unwrap().max, 0.015);
    }
}
