//! `imitate run`: every stage in order for one scenario, with progress, the results folder and
//! the checks against the scenario's thresholds.

mod checks;
mod run;

pub use checks::{Check, evaluate};
pub use run::{PipelineError, Report, RunOptions, Stages, Summary, execute, run, write_results};
