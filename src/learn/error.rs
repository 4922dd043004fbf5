use thiserror::Error;

/// Why learning or loading a model failed.
#[derive(Debug, Error)]
pub enum LearnError {
    /// A signal is constant over all data, so no covariance can be estimated for it.
    #[error(
        "signal `{column}` has zero variance across all demonstrations; remove the column or record it moving"
    )]
    ZeroVariance {
        /// The column.
        column: String,
    },
    /// `--states K` asks for more parameters than there are samples.
    #[error(
        "{states} states need {parameters} free parameters but the data has only {samples} samples; \
         use fewer states or more demonstrations"
    )]
    TooManyStates {
        /// Requested states.
        states: usize,
        /// Free parameters (K-1) + K(D + D(D+1)/2).
        parameters: usize,
        /// Samples N.
        samples: usize,
    },
    /// No candidate K is supported by the data.
    #[error(
        "no state count from 1 to {max_states} fits {samples} samples of {dim} signals; record more data"
    )]
    NoCandidate {
        /// Largest K tried.
        max_states: usize,
        /// Samples N.
        samples: usize,
        /// Signals D.
        dim: usize,
    },
    /// A setting out of its range.
    #[error("invalid parameter {0}")]
    Param(#[from] super::ParamError),
    /// A parameter does not fit the data.
    #[error("invalid parameter `{name}`: {message}")]
    BadParameter {
        /// The parameter.
        name: &'static str,
        /// What was expected.
        message: String,
    },
    /// A model file is not of this format or is inconsistent.
    #[error("invalid model: {field}: {message}")]
    BadModel {
        /// JSON path of the offending field.
        field: String,
        /// What is wrong.
        message: String,
    },
    /// Input columns differ from the model's.
    #[error("{file}: columns [{}] differ from the model's [{}]", found.join(","), expected.join(","))]
    ColumnMismatch {
        /// The file.
        file: String,
        /// Its columns.
        found: Vec<String>,
        /// The model's.
        expected: Vec<String>,
    },
}
