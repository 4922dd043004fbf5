//! Demonstrations as data: the CSV format of ARCHITECTURE.md, validation, time normalisation
//! and resampling.
//!
//! A demonstration file has a header whose first column is `t` (seconds) and whose other columns
//! are signals; each file is one sequence. [`read_dataset`] reads several files that must share
//! one header, [`write_sequence`] writes one back with full round-trip precision.

mod csv_io;
mod dataset;
mod error;
mod modality;

pub use csv_io::{read_dataset, read_sequence, read_times, sequence_to_csv, write_sequence};
pub use dataset::{Dataset, Sequence};
pub use error::DataError;
pub use modality::{HAND_COLUMNS, Modality, PerModality};
