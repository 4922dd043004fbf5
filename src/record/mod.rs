//! Results on disk: demonstration folders, results CSV and JSON files, Rerun recordings and PNG
//! figures. Everything is written to a temporary path and renamed.

mod artifacts;
mod colors;
mod demos;
mod figures;
#[cfg(feature = "rerun")]
mod recording;
mod results;
mod sweep_figure;

pub use artifacts::{Artifacts, RecordError, write_artifacts, write_file};
pub use colors::{OUT_OF_REACH_VEIL, cost_color_plain};
pub use demos::{write_demos, write_demos_into};
pub use figures::{FIGURE_SIZE, FigureError, write_figures};
#[cfg(feature = "rerun")]
pub use recording::{RecordingError, write_recording};
pub use results::{costmap_csv, costmap_physics_csv, desired_csv, reproductions_csv};
pub use sweep_figure::sweep_figure;
