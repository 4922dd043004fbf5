use std::path::PathBuf;
use thiserror::Error;

/// What can be wrong with a demonstration file or a set of them.
#[derive(Debug, Error)]
pub enum DataError {
    /// The file could not be opened or read.
    #[error("{}: cannot read the file: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The underlying error.
        source: std::io::Error,
    },
    /// The CSV layer failed (unterminated quote, invalid UTF-8, ...).
    #[error("{}: line {line}: malformed CSV: {message}", path.display())]
    Csv {
        /// The file.
        path: PathBuf,
        /// 1-based line number.
        line: u64,
        /// What the CSV reader said.
        message: String,
    },
    /// The file is empty or has a header only.
    #[error("{}: {rows} data row(s); a demonstration needs at least 2", path.display())]
    TooFewRows {
        /// The file.
        path: PathBuf,
        /// Rows found.
        rows: usize,
    },
    /// The first column is not `t`.
    #[error("{}: the first column must be `t` (time in seconds), found `{found}`", path.display())]
    NoTimeColumn {
        /// The file.
        path: PathBuf,
        /// The first header field.
        found: String,
    },
    /// A header with `t` only.
    #[error("{}: no signal columns after `t`", path.display())]
    NoSignals {
        /// The file.
        path: PathBuf,
    },
    /// Two header fields share a name.
    #[error("{}: column `{column}` appears twice in the header", path.display())]
    DuplicateColumn {
        /// The file.
        path: PathBuf,
        /// The repeated name.
        column: String,
    },
    /// The header differs from the first file's.
    #[error(
        "{}: header [{}] differs from [{}] in {}: all demonstrations must have the same columns",
        path.display(), found.join(","), expected.join(","), first.display()
    )]
    HeaderMismatch {
        /// The file.
        path: PathBuf,
        /// Its header.
        found: Vec<String>,
        /// The first file's header.
        expected: Vec<String>,
        /// The first file.
        first: PathBuf,
    },
    /// A row with the wrong number of fields.
    #[error("{}: line {line}: {found} field(s), the header has {expected}", path.display())]
    RowLength {
        /// The file.
        path: PathBuf,
        /// 1-based line number.
        line: u64,
        /// Fields in the row.
        found: usize,
        /// Fields in the header.
        expected: usize,
    },
    /// A value that is not a finite number (text, NaN, inf).
    #[error("{}: line {line}, column `{column}`: `{value}` is not a finite number", path.display())]
    BadValue {
        /// The file.
        path: PathBuf,
        /// 1-based line number.
        line: u64,
        /// The column name.
        column: String,
        /// The text found.
        value: String,
    },
    /// Time does not increase.
    #[error(
        "{}: line {line}: t = {t} does not come after the previous t = {previous}; time must be strictly increasing",
        path.display()
    )]
    TimeNotIncreasing {
        /// The file.
        path: PathBuf,
        /// 1-based line number.
        line: u64,
        /// The time on that line.
        t: f64,
        /// The time on the line before.
        previous: f64,
    },
    /// No files were given.
    #[error("no demonstration files given")]
    Empty,
    /// Writing a file failed.
    #[error("{}: cannot write the file: {source}", path.display())]
    Write {
        /// The file.
        path: PathBuf,
        /// The underlying error.
        source: std::io::Error,
    },
}
