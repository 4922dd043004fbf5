//! Runs of a plan by index (`imitate sweep run S/ --index I --chunk C`), each written whole to
//! `S/runs/<id>/run.json`, and the plan's status: which runs are done, failed or missing.

use super::plan::{Plan, PlannedRun};
use super::{RunRecord, run_seed};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// How a run ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum RunStatus {
    /// It completed (whatever its checks said).
    Done,
    /// It stopped with an error.
    Failed,
}

/// `S/runs/<id>/run.json`: one run's outcome.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunFile {
    /// The run's index in the plan.
    pub index: usize,
    /// Its id.
    pub id: String,
    /// How it ended.
    pub status: RunStatus,
    /// The error that stopped it.
    pub error: Option<String>,
    /// What it produced (when done).
    pub record: Option<RunRecord>,
    /// Wall time (s).
    pub seconds: f64,
}

/// The runs `[index * chunk, (index + 1) * chunk)` of a plan (the last chunk may be short).
pub fn chunk_range(
    plan: &Plan,
    index: usize,
    chunk: usize,
) -> Result<std::ops::Range<usize>, String> {
    let n = plan.runs.len();
    let tasks = n.div_ceil(chunk);
    if index >= tasks {
        return Err(format!(
            "--index {index} is beyond the plan: {n} runs in chunks of {chunk} are indices 0..={}",
            tasks.saturating_sub(1)
        ));
    }
    Ok(index * chunk..((index + 1) * chunk).min(n))
}

/// A run's result file, if it has one.
pub fn read_run(plan: &Plan, run: &PlannedRun) -> Option<RunFile> {
    let text = std::fs::read_to_string(plan.run_dir(&run.id).join("run.json")).ok()?;
    serde_json::from_str::<RunFile>(&text)
        .ok()
        .filter(|f| f.id == run.id)
}

/// Runs one planned run and writes its folder whole (temporary sibling, renamed).
pub fn execute_run(plan: &Plan, run: &PlannedRun) -> std::io::Result<RunFile> {
    let t0 = std::time::Instant::now();
    let row = run_seed(&run.runnable(), run.seed, run.cells);
    let (status, error, record) = match row.outcome {
        Ok(r) => (RunStatus::Done, None, Some(r)),
        Err(e) => (RunStatus::Failed, Some(e), None),
    };
    let file = RunFile {
        index: run.index,
        id: run.id.clone(),
        status,
        error,
        record,
        seconds: t0.elapsed().as_secs_f64(),
    };
    let json = serde_json::to_string_pretty(&file).expect("a run file serialises") + "\n";
    crate::atomic::write_dir(&plan.run_dir(&run.id), |tmp: &Path| {
        std::fs::write(tmp.join("run.json"), &json)
    })?;
    Ok(file)
}

/// What one `sweep run` did.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct ChunkOutcome {
    /// Runs already done, skipped.
    pub skipped: Vec<usize>,
    /// Runs that completed now.
    pub done: Vec<usize>,
    /// Runs that failed now, with their errors.
    pub failed: Vec<(usize, String)>,
}

/// Runs the plan's runs in `range` that are not done yet, in parallel; a failing run does not
/// stop the others. `on_done` is called as each finishes.
pub fn run_range(
    plan: &Plan,
    range: std::ops::Range<usize>,
    on_done: &(dyn Fn(&RunFile) + Sync),
) -> Result<ChunkOutcome, std::io::Error> {
    let mut out = ChunkOutcome::default();
    let todo: Vec<&PlannedRun> = plan.runs[range]
        .iter()
        .filter(|r| match read_run(plan, r) {
            Some(f) if f.status == RunStatus::Done => {
                out.skipped.push(r.index);
                false
            }
            _ => true,
        })
        .collect();
    let results: Vec<std::io::Result<RunFile>> = todo
        .par_iter()
        .map(|r| {
            let f = execute_run(plan, r)?;
            on_done(&f);
            Ok(f)
        })
        .collect();
    for f in results {
        let f = f?;
        match f.status {
            RunStatus::Done => out.done.push(f.index),
            RunStatus::Failed => out.failed.push((f.index, f.error.unwrap_or_default())),
        }
    }
    Ok(out)
}

/// Where every run of a plan stands.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct Status {
    /// Indices of completed runs.
    pub done: Vec<usize>,
    /// Indices of failed runs, with their errors.
    pub failed: Vec<(usize, String)>,
    /// Indices of runs with no result yet.
    pub missing: Vec<usize>,
}

/// Reads every run's result file.
pub fn status(plan: &Plan) -> Status {
    let mut s = Status::default();
    for r in &plan.runs {
        match read_run(plan, r) {
            Some(f) if f.status == RunStatus::Done => s.done.push(r.index),
            Some(f) => s.failed.push((r.index, f.error.unwrap_or_default())),
            None => s.missing.push(r.index),
        }
    }
    s
}

/// Indices as a Slurm array spec: ascending, consecutive runs joined (`3,17,40-42`).
pub fn array_spec(indices: &[usize]) -> String {
    let mut sorted = indices.to_vec();
    sorted.sort_unstable();
    sorted.dedup();
    let mut parts = Vec::new();
    let mut i = 0;
    while i < sorted.len() {
        let start = sorted[i];
        let mut end = start;
        while i + 1 < sorted.len() && sorted[i + 1] == end + 1 {
            i += 1;
            end = sorted[i];
        }
        parts.push(if end > start {
            format!("{start}-{end}")
        } else {
            start.to_string()
        });
        i += 1;
    }
    parts.join(",")
}

/// The array tasks (chunks of `chunk` runs) that hold `runs`.
pub fn tasks_of(runs: &[usize], chunk: usize) -> Vec<usize> {
    let mut t: Vec<usize> = runs.iter().map(|r| r / chunk).collect();
    t.sort_unstable();
    t.dedup();
    t
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn array_specs_join_consecutive_indices() {
        assert_eq!(array_spec(&[3, 17, 40, 41, 42]), "3,17,40-42");
        assert_eq!(array_spec(&[5, 4, 4, 0]), "0,4-5");
        assert_eq!(array_spec(&[]), "");
        assert_eq!(tasks_of(&[0, 1, 5, 9, 10], 5), vec![0, 1, 2]);
    }
}
