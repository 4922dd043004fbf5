//! `imitate run`: every stage in order for one scenario (`stages`), with progress, the summary
//! and the checks against the scenario's thresholds (pure functions of the stages' values), and
//! the results folder.

mod checks;
mod run;
pub mod stages;
mod summary;

pub use checks::{Check, evaluate};
pub use run::{PipelineError, Report, RunOptions, execute, run, write_results};
pub use summary::{
    ContextEntry, CostMapSummary, MAP_PHYSICS_DEFAULT_M, MapPhysics, RecognitionEntry, States,
    Summary, context_entry, costmap_summary, map_physics, summarize,
};
