//! Error types of the core crate. Every variant names the field, symbol, file or line involved.

use thiserror::Error;

/// A parameter set, a parameter file or a symbol override was rejected.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum ParamError {
    /// A value is out of its physical range (`field` is the TOML path, e.g. `belt.mass_per_length_kg_per_m`).
    #[error("invalid parameter `{field}` = {value}: {reason}")]
    Invalid {
        /// TOML path of the offending field (or the symbol, for `set_symbol`).
        field: String,
        /// The rejected value.
        value: f64,
        /// Why it was rejected (the admissible range).
        reason: &'static str,
    },
    /// The TOML text could not be parsed or does not match the schema (unknown key, wrong type).
    /// `message` is the `toml` crate's message, which carries the key name and the line/column.
    #[error("{file}: {message}")]
    Toml {
        /// File name (or `<string>`).
        file: String,
        /// Parser message including key and position.
        message: String,
    },
    /// `set_symbol` / `get_symbol` with a name that is not in [`crate::params::TireParams::SYMBOLS`].
    #[error("unknown parameter symbol `{0}` (see TireParams::SYMBOLS)")]
    UnknownSymbol(String),
    /// A parameter file could not be read.
    #[error("cannot read parameter file {path}: {message}")]
    Io {
        /// Path as given.
        path: String,
        /// OS error text.
        message: String,
    },
}

/// A modal table (CSV exchange format) could not be read.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum TableError {
    /// The header line is not exactly the expected one.
    #[error("{file}:{line}: bad header `{found}`, expected `{expected}`")]
    Header {
        /// File name.
        file: String,
        /// 1-based line number.
        line: usize,
        /// The header found.
        found: String,
        /// The required header.
        expected: &'static str,
    },
    /// A data line has the wrong number of columns.
    #[error("{file}:{line}: expected {expected} comma-separated columns, found {found}")]
    Columns {
        /// File name.
        file: String,
        /// 1-based line number.
        line: usize,
        /// Required column count.
        expected: usize,
        /// Columns found.
        found: usize,
    },
    /// A field could not be parsed or is out of range.
    #[error("{file}:{line}: field `{field}` = `{text}`: {reason}")]
    Field {
        /// File name.
        file: String,
        /// 1-based line number.
        line: usize,
        /// Column name.
        field: &'static str,
        /// The text found.
        text: String,
        /// What is wrong.
        reason: &'static str,
    },
    /// The CSV syntax is broken (e.g. a quoted field that never ends).
    #[error("{file}:{line}: {message}")]
    Syntax {
        /// File name.
        file: String,
        /// 1-based line number where the record starts.
        line: usize,
        /// What the CSV reader found.
        message: String,
    },
    /// The file has no header line.
    #[error("{file}: empty table (no header line)")]
    Empty {
        /// File name.
        file: String,
    },
    /// A row cannot be a tire measurement (see `ModalTable::check_plausible`). `at` is
    /// `file:line` for a table read from a file, `row k` otherwise.
    #[error("{at}: {field} = {value}: {reason}")]
    Implausible {
        /// `file:line` or `row k` (1-based).
        at: String,
        /// Column name.
        field: &'static str,
        /// The value found, as text.
        value: String,
        /// Why it cannot be a tire measurement, and the likely cause.
        reason: String,
    },
    /// The table has rows at non-zero speed but does not say in which frame its frequencies are.
    #[error(
        "{file}:{line}: speed_mps = {speed_mps} but the table has no `# frame: fixed` or `# frame: rotating` line: \
give --frame fixed|rotating or add the marker (fixed- and rotating-frame frequencies differ by n·Ω/2π)"
    )]
    FrameUnknown {
        /// File name.
        file: String,
        /// Line of the first row at non-zero speed.
        line: usize,
        /// Its speed [m/s].
        speed_mps: f64,
    },
    /// The frame given on the command line contradicts the table's `# frame:` line.
    #[error("{file}:{line}: the table says `# frame: {table}` but {given} was requested")]
    FrameConflict {
        /// File name.
        file: String,
        /// Line of the `# frame:` marker.
        line: usize,
        /// The table's frame (`fixed` / `rotating`).
        table: &'static str,
        /// What was requested (e.g. `--frame rotating`).
        given: String,
    },
    /// The file could not be read.
    #[error("cannot read modal table {path}: {message}")]
    Io {
        /// Path as given.
        path: String,
        /// OS error text.
        message: String,
    },
}

/// An analysis could not be carried out (bad operating point, eigen-solver failure).
#[derive(Debug, Clone, PartialEq, Error)]
pub enum ModelError {
    /// Invalid parameters.
    #[error(transparent)]
    Param(#[from] ParamError),
    /// The operating point is not admissible (`field` is `pressure_pa` or `speed_mps`).
    #[error("invalid operating point `{field}` = {value}: {reason}")]
    OperatingPoint {
        /// Field name.
        field: &'static str,
        /// Value given.
        value: f64,
        /// Why.
        reason: &'static str,
    },
    /// The pressure law gives a negative sidewall stiffness at this pressure.
    #[error(
        "pressure law gives negative sidewall stiffness {symbol} = {value} N/m² at p = {pressure_pa} Pa"
    )]
    NegativeStiffness {
        /// Symbol of the stiffness.
        symbol: &'static str,
        /// Its value.
        value: f64,
        /// Pressure.
        pressure_pa: f64,
    },
    /// The inflation pressure is outside the range in which the pressure law is usable
    /// (`TireParams::valid_pressure_range`).
    #[error("inflation pressure {pressure_pa} Pa is outside the valid range {range}")]
    PressureOutOfRange {
        /// Pressure given [Pa].
        pressure_pa: f64,
        /// The range, as text (bounds and the stiffnesses that set them).
        range: String,
    },
    /// The eigen-solver did not converge for harmonic `n` (non-finite or ill-conditioned matrices).
    #[error("eigen-analysis failed for harmonic n = {n}")]
    Eigen {
        /// Harmonic number.
        n: usize,
    },
}
