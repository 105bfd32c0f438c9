//! Error type of the simulation engine. Every variant names what was wrong.

use std::fmt;

/// Errors of [`crate::TireSlave`] and its configuration.
#[derive(Debug, Clone, PartialEq)]
pub enum SimError {
    /// A configuration field is out of range.
    Config {
        /// Field name (dotted path).
        field: &'static str,
        /// Offending value.
        value: String,
    },
    /// An input is not finite or out of range at `do_step`.
    Input {
        /// Input name.
        field: &'static str,
        /// Offending value.
        value: f64,
    },
    /// `do_step` called with a bad time or step size.
    Step {
        /// What was wrong.
        message: String,
    },
    /// A road profile could not be read (line 0 = whole file).
    Road {
        /// 1-based line number.
        line: usize,
        /// What was wrong.
        message: String,
    },
    /// File I/O.
    Io {
        /// File.
        path: String,
        /// OS message.
        message: String,
    },
    /// `deserialize_state` rejected a buffer.
    State {
        /// Why.
        message: String,
    },
    /// The tyre parameters or an operating point were rejected.
    Model {
        /// Message of the underlying error.
        message: String,
    },
    /// The matrix exponential failed (non-finite matrices).
    Numerics {
        /// Where.
        message: String,
    },
    /// A step ran away (non-finite or unphysical state); the slave is back at the state of the
    /// step's start.
    Diverged {
        /// What ran away, in which step, and the bound.
        message: String,
    },
}

impl fmt::Display for SimError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            SimError::Config { field, value } => {
                write!(f, "invalid configuration: {field} = {value}")
            }
            SimError::Input { field, value } => write!(f, "invalid input: {field} = {value}"),
            SimError::Step { message } => write!(f, "invalid step: {message}"),
            SimError::Road { line, message } => write!(f, "road profile, line {line}: {message}"),
            SimError::Io { path, message } => write!(f, "{path}: {message}"),
            SimError::State { message } => write!(f, "state buffer rejected: {message}"),
            SimError::Model { message } => write!(f, "tyre model: {message}"),
            SimError::Numerics { message } => write!(f, "numerics: {message}"),
            SimError::Diverged { message } => write!(f, "diverged: {message}"),
        }
    }
}

impl std::error::Error for SimError {}
