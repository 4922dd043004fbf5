//! Results on disk: demonstration folders, results CSV and JSON files, Rerun recordings and PNG
//! figures. Everything is written to a temporary path and renamed.

mod demos;

pub use demos::write_demos;
