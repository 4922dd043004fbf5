use super::{
    FigureError, costmap_csv, costmap_physics_csv, desired_csv, reproductions_csv,
    write_demos_into, write_figures,
};
use crate::data::{DataError, PerModality};
use crate::learn::TaskModel;
use crate::reproduce::{CostMap, Desired, GraspPlan, Method, ReplayedCell, Reproduced};
use crate::robot::Arm;
use crate::scene::SceneLayout;
use crate::teach::DemoSet;
use std::path::{Path, PathBuf};
use std::time::Instant;
use thiserror::Error;

/// Every value a run's results files, figures and recording are drawn from (ARCHITECTURE.md,
/// outputs); the pipeline fills it, `record` writes it.
#[derive(Debug, Clone)]
pub struct Artifacts {
    /// The demonstrations.
    pub demos: DemoSet,
    /// `[demonstrations] samples`: how the learning input was resampled.
    pub samples: Option<usize>,
    /// The learned models.
    pub models: PerModality<TaskModel>,
    /// Desired trajectories.
    pub desired: Desired,
    /// Reproductions (every named context, every method).
    pub reproductions: Vec<Reproduced>,
    /// The method whose reproductions the checks judge (`[reproduction] method`).
    pub judged_method: Method,
    /// The cost map.
    pub costmap: CostMap,
    /// The cost map's subsample replayed in physics (cell order, then method).
    pub costmap_physics: Vec<ReplayedCell>,
    /// The replays' timing and grip, from the demonstrations.
    pub grasp: GraspPlan,
    /// The robot and its arm.
    pub arm: Arm,
    /// The demonstrated scene layout.
    pub layout: SceneLayout,
}

impl Artifacts {
    /// The reproductions of the judged method, in context order.
    pub fn judged(&self) -> impl Iterator<Item = &Reproduced> {
        self.reproductions
            .iter()
            .filter(|r| r.reproduction.method == self.judged_method)
    }
}

/// Why a results file could not be written.
#[derive(Debug, Error)]
pub enum RecordError {
    /// A file or folder could not be written.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
    /// A demonstration file.
    #[error(transparent)]
    Data(#[from] DataError),
    /// A JSON file.
    #[error("JSON: {0}")]
    Json(#[from] serde_json::Error),
    /// A figure.
    #[error(transparent)]
    Figure(#[from] FigureError),
    /// The recording.
    #[cfg(feature = "rerun")]
    #[error(transparent)]
    Recording(#[from] super::RecordingError),
}

/// Writes `bytes` as `path`, naming the file when it fails.
pub fn write_file(path: &Path, bytes: impl AsRef<[u8]>) -> Result<(), RecordError> {
    std::fs::write(path, bytes).map_err(|source| RecordError::Io {
        path: path.into(),
        source,
    })
}

/// Writes every file of `a` into the (temporary) results folder `dir`: the demonstrations,
/// the models, desired.csv, reproductions.csv, costmap.csv, costmap_physics.csv, the figures
/// and, with the `rerun` feature, recording.rrd. Returns the seconds the recording took (0
/// without it).
pub fn write_artifacts(dir: &Path, a: &Artifacts) -> Result<f64, RecordError> {
    let demos = &a.demos;
    write_demos_into(&dir.join("demos"), &demos.train, a.samples)?;
    write_demos_into(
        &dir.join("demos/heldout"),
        std::slice::from_ref(&demos.held_out),
        a.samples,
    )?;
    write_demos_into(
        &dir.join("demos/other"),
        std::slice::from_ref(&demos.other),
        a.samples,
    )?;
    for (m, model) in a.models.iter() {
        write_file(&dir.join(format!("model_{m}.json")), model.to_json())?;
    }
    write_file(
        &dir.join("desired.csv"),
        desired_csv(&a.desired, a.arm.joint_names()),
    )?;
    write_file(
        &dir.join("reproductions.csv"),
        reproductions_csv(&a.reproductions, a.arm.joint_names()),
    )?;
    write_file(&dir.join("costmap.csv"), costmap_csv(&a.costmap))?;
    write_file(
        &dir.join("costmap_physics.csv"),
        costmap_physics_csv(&a.costmap.task, &a.costmap_physics),
    )?;
    write_figures(dir, a)?;
    #[cfg(feature = "rerun")]
    {
        let t = Instant::now();
        super::write_recording(&dir.join("recording.rrd"), a)?;
        Ok(t.elapsed().as_secs_f64())
    }
    #[cfg(not(feature = "rerun"))]
    {
        let _ = Instant::now;
        Ok(0.0)
    }
}
