//! Errors of the diagnosis. Every variant names the offending row, field or file.

use std::path::PathBuf;

/// Why a diagnosis could not be made. No variant is a guess: the caller gets the reason.
#[derive(Debug, thiserror::Error)]
pub enum DiagnoseError {
    /// A measured row holds a non-finite or non-physical value. `row` is its index (labelled
    /// rows, then unassigned ones); `at` names it in the message: `file:line` where it was read
    /// from text, `measured row k` otherwise.
    #[error("{at}: field '{field}' = {value} is invalid: {reason}")]
    BadValue {
        row: usize,
        at: String,
        field: &'static str,
        value: f64,
        reason: &'static str,
    },
    /// Text input (modal-table CSV) could not be parsed.
    #[error("{file}, line {line}: {reason}")]
    Parse {
        file: String,
        line: usize,
        reason: String,
    },
    /// Not enough data to fit the baseline and still judge a cause on held-out data.
    #[error("too little data: {0}")]
    TooLittleData(String),
    /// A parameter symbol that the model does not know, or a value out of its domain.
    #[error("parameter '{symbol}': {reason}")]
    Param { symbol: String, reason: String },
    /// The options are inconsistent (e.g. noise <= 0).
    #[error("option '{option}': {reason}")]
    Option {
        option: &'static str,
        reason: String,
    },
    /// Writing the report failed.
    #[error("cannot write '{path}': {reason}")]
    Io { path: PathBuf, reason: String },
}
