use std::path::PathBuf;
use thiserror::Error;

/// What is wrong with a scenario file.
#[derive(Debug, Error)]
pub enum ScenarioError {
    /// The file could not be read.
    #[error("{}: cannot read the scenario: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
    /// TOML syntax, an unknown key, or a value of the wrong type (toml's message has the line).
    #[error("{}: {message}", path.display())]
    Parse {
        /// The file.
        path: PathBuf,
        /// toml's message, flattened to one line.
        message: String,
    },
    /// The `[robot]` table does not describe an arm of its URDF, or the URDF cannot be used.
    #[error("{}: line {line}: `{field}`: {message}", path.display())]
    Robot {
        /// The scenario file.
        path: PathBuf,
        /// Line of the key (0 when not found).
        line: usize,
        /// Dotted field path, e.g. `robot.tip_link`.
        field: String,
        /// What is wrong.
        message: String,
    },
    /// A value outside its range.
    #[error("{}: line {line}: `{field}` = {value}: {expected}", path.display())]
    OutOfRange {
        /// The file.
        path: PathBuf,
        /// Line of the key (0 when the default was used).
        line: usize,
        /// Dotted field path, e.g. `demonstrations.count`.
        field: String,
        /// The value found.
        value: String,
        /// What is allowed.
        expected: String,
    },
}
