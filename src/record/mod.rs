//! Results on disk: demonstration folders, results CSV and JSON files, Rerun recordings and PNG
//! figures. Everything is written to a temporary path and renamed.

mod demos;
#[cfg(feature = "rerun")]
mod recording;
mod results;

pub use demos::{write_demos, write_demos_into};
pub use results::{costmap_csv, desired_csv, reproductions_csv};
#[cfg(feature = "rerun")]
pub use recording::{RecordingError, cost_color, write_recording};
