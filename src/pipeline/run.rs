use super::stages::{self, Bench};
use super::summary::{Summary, summarize};
use crate::data::Modality;
use crate::learn::LearnError;
use crate::progress::Progress;
use crate::record::{Artifacts, RecordError, write_artifacts};
use crate::reproduce::ReproduceError;
use crate::scenario::Scenario;
use crate::sim::SimError;
use crate::teach::{TeachError, Teacher};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::time::Instant;
use thiserror::Error;

/// Why a run could not complete.
#[derive(Debug, Error)]
pub enum PipelineError {
    /// Demonstrations failed.
    #[error(transparent)]
    Teach(#[from] TeachError),
    /// Learning failed.
    #[error("learning the {modality} model: {source}")]
    Learn {
        /// The model's modality.
        modality: Modality,
        /// The cause.
        source: LearnError,
    },
    /// Recognition failed.
    #[error("recognising with the {modality} model: {source}")]
    Recognize {
        /// The model's modality.
        modality: Modality,
        /// The cause.
        source: LearnError,
    },
    /// Reproduction could not be set up.
    #[error(transparent)]
    Reproduce(#[from] ReproduceError),
    /// The physics replay failed.
    #[error(transparent)]
    Sim(#[from] SimError),
    /// Writing results failed.
    #[error("{}: cannot write results: {source}", path.display())]
    Write {
        /// The results folder.
        path: PathBuf,
        /// What went wrong.
        source: RecordError,
    },
}

/// Options of [`run`] beyond the scenario.
#[derive(Debug, Clone)]
pub struct RunOptions {
    /// Results folder (default `results/<name>`); replaced whole at the end.
    pub out: PathBuf,
    /// Cost map cells per axis, overriding the scenario's (e.g. a reduced grid in CI).
    pub costmap_cells: Option<usize>,
}

/// Everything a run produced, in memory.
#[derive(Debug, Clone)]
pub struct Report {
    /// The figures and the checks.
    pub summary: Summary,
    /// What the results files, the figures and the recording are drawn from.
    pub artifacts: Artifacts,
}

impl Report {
    /// True when every check passed.
    pub fn passed(&self) -> bool {
        self.summary.checks.iter().all(|c| c.passed)
    }
}

/// Seconds per stage, by name.
#[derive(Default)]
struct Timings(BTreeMap<String, f64>);

impl Timings {
    /// Runs `stage`, keeping its wall time under `name`.
    fn time<T>(&mut self, name: &str, stage: impl FnOnce() -> T) -> T {
        let t = Instant::now();
        let out = stage();
        self.0.insert(name.into(), t.elapsed().as_secs_f64());
        out
    }
}

/// Runs the whole pipeline for `scenario` and writes `opts.out` (ARCHITECTURE.md outputs).
pub fn run(
    scenario: &Scenario,
    opts: &RunOptions,
    progress: &dyn Progress,
) -> Result<Report, PipelineError> {
    let report = execute(scenario, opts.costmap_cells, progress)?;
    write_results(&report, &opts.out, progress)?;
    Ok(report)
}

/// Every stage of the pipeline for `scenario` in memory, the checks included; nothing is
/// written. `costmap_cells` overrides the scenario's grid.
pub fn execute(
    scenario: &Scenario,
    costmap_cells: Option<usize>,
    progress: &dyn Progress,
) -> Result<Report, PipelineError> {
    let mut timings = Timings::default();
    let teacher = Teacher::new(scenario)?;
    // A layout `imitate check` refuses is refused here too, before anything runs.
    crate::teach::check_layouts(&teacher, scenario).map_err(TeachError::from)?;
    let demos = timings.time("demos", || stages::teach(&teacher, progress))?;
    let models = timings.time("learn", || stages::learn(scenario, &demos, progress))?;
    let recognition = stages::recognize(&models, &demos, scenario.demonstrations.samples)?;
    let (bench, reproductions) = timings.time("reproduce", || {
        let bench = Bench::new(scenario, &teacher, &models, &demos)?;
        let reproduced = stages::reproduce_contexts(scenario, &bench, progress)?;
        Ok::<_, PipelineError>((bench, reproduced))
    })?;
    let cells = costmap_cells.unwrap_or(scenario.costmap.cells);
    let costmap = timings.time("costmap", || stages::map_costs(&bench, cells, progress));
    let costmap_physics = timings.time("costmap_physics", || {
        stages::replay_map(scenario, &bench, &costmap, progress)
    })?;
    let Bench { desired, grasp, .. } = bench;
    let artifacts = Artifacts {
        demos,
        samples: scenario.demonstrations.samples,
        models,
        desired,
        reproductions,
        judged_method: scenario.reproduction.method,
        costmap,
        costmap_physics,
        grasp,
        arm: teacher.arm().clone(),
        layout: teacher.layout().clone(),
    };
    let summary = summarize(scenario, &artifacts, recognition, timings.0);
    Ok(Report { summary, artifacts })
}

/// Writes `report` as the results folder `out` (ARCHITECTURE.md outputs), whole through a
/// temporary sibling and renamed, so a failure leaves the previous results as they were.
pub fn write_results(
    report: &Report,
    out: &Path,
    progress: &dyn Progress,
) -> Result<(), PipelineError> {
    let t = Instant::now();
    progress.begin("write", None);
    let write = |dir: &Path| -> Result<(), RecordError> {
        let recording_s = write_artifacts(dir, &report.artifacts)?;
        let mut s = report.summary.clone();
        s.timings.insert("write".into(), t.elapsed().as_secs_f64());
        s.timings.insert("recording".into(), recording_s);
        let text = serde_json::to_string_pretty(&s)? + "\n";
        crate::record::write_file(&dir.join("summary.json"), text)
    };
    crate::atomic::write_dir(out, |dir| write(dir).map_err(FolderError::Record)).map_err(|e| {
        PipelineError::Write {
            path: out.to_path_buf(),
            source: match e {
                FolderError::Record(e) => e,
                FolderError::Io(source) => RecordError::Io {
                    path: out.to_path_buf(),
                    source,
                },
            },
        }
    })?;
    progress.end(&format!("{}", out.display()));
    Ok(())
}

/// An error of the results folder: of a file in it, or of the folder itself (creating,
/// replacing, renaming).
enum FolderError {
    Record(RecordError),
    Io(std::io::Error),
}

impl From<std::io::Error> for FolderError {
    fn from(e: std::io::Error) -> Self {
        FolderError::Io(e)
    }
}
