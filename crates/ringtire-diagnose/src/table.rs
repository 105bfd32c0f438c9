//! Measured data: the modal-table exchange format of ARCHITECTURE.md
//! (`pressure_Pa,speed_mps,n,family,direction,freq_Hz,damping_ratio`), read and written by the
//! core's `ringtire::modal_table`, and optional FRFs.

use std::fmt;
use std::sync::Arc;

use serde::{Deserialize, Serialize};

pub use ringtire::modal_table::{Direction, Family, ModalRow as CoreRow};
use ringtire::modal_table::{ModalTable, TableFile};

use crate::error::DiagnoseError;

/// Where a row was read: the file (as named in messages) and its 1-based line.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct RowSource {
    pub file: Arc<str>,
    pub line: usize,
}

/// Writes `file:line`, as the core's plausibility messages do.
impl fmt::Display for RowSource {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}:{}", self.file, self.line)
    }
}

/// How a message names a row: `file:line` where the row was read from text, otherwise `what k`
/// (e.g. `measured row 3`, the index in its list).
pub fn row_name(source: Option<&RowSource>, what: &str, index: usize) -> String {
    match source {
        Some(s) => s.to_string(),
        None => format!("{what} {index}"),
    }
}

/// One measured (or predicted) mode whose harmonic number and family are known: the checked
/// view of a core [`CoreRow`] the diagnosis fits ([`ModalRow::from_core`]). Units: Pa, m/s,
/// Hz; damping ratio dimensionless. Serialised with the table's codes (family 0/1/2,
/// direction −1/0/+1); `source` is not serialised.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ModalRow {
    pub pressure_pa: f64,
    pub speed_mps: f64,
    /// Circumferential order.
    pub n: usize,
    pub family: Family,
    /// Travelling direction in the fixed frame.
    pub direction: Direction,
    pub freq_hz: f64,
    /// Modal damping ratio; NaN when not identified.
    pub damping_ratio: f64,
    /// Where the row was read (None: made in code, e.g. a prediction or a synthetic case).
    #[serde(skip)]
    pub source: Option<RowSource>,
}

impl ModalRow {
    /// The labelled view of a core row: `None` when its `n` or `family` is not assigned
    /// (unknown damping ↦ NaN).
    pub fn from_core(r: &CoreRow, source: Option<RowSource>) -> Option<Self> {
        Some(Self {
            pressure_pa: r.pressure_pa,
            speed_mps: r.speed_mps,
            n: r.n? as usize,
            family: r.family?,
            direction: r.direction,
            freq_hz: r.freq_hz,
            damping_ratio: r.damping_ratio.unwrap_or(f64::NAN),
            source,
        })
    }

    /// The core row (NaN damping ↦ unknown).
    pub fn to_core(&self) -> CoreRow {
        CoreRow {
            pressure_pa: self.pressure_pa,
            speed_mps: self.speed_mps,
            n: Some(self.n as u32),
            family: Some(self.family),
            direction: self.direction,
            freq_hz: self.freq_hz,
            damping_ratio: self.damping_ratio.is_finite().then_some(self.damping_ratio),
        }
    }
}

/// A measured point FRF (radial drive and response at the same belt point), for overlays.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Frf {
    pub pressure_pa: f64,
    /// Frequency axis, Hz.
    pub freq_hz: Vec<f64>,
    /// |H| receptance magnitude, m/N.
    pub magnitude: Vec<f64>,
}

/// A measured mode whose harmonic number or family the table leaves empty ("not assigned" in
/// the modal-table format): typically a cavity or wheel/hub peak, or the second member of a
/// split doublet; also a labelled family-0 row when the diagnosis treats it as an extra. The
/// core row itself (units as [`ModalRow`]) and where it was read. The diagnosis matches it to
/// a mode of each candidate model that no labelled row claims (see `fitting`).
#[derive(Clone, Debug, PartialEq)]
pub struct UnassignedRow {
    pub row: CoreRow,
    /// Where the row was read (None: made in code).
    pub source: Option<RowSource>,
}

impl UnassignedRow {
    /// Circumferential order, if known.
    pub fn n(&self) -> Option<usize> {
        self.row.n.map(|n| n as usize)
    }

    /// Modal damping ratio; NaN when not identified.
    pub fn damping_ratio(&self) -> f64 {
        self.row.damping_ratio.unwrap_or(f64::NAN)
    }
}

impl std::ops::Deref for UnassignedRow {
    type Target = CoreRow;
    fn deref(&self) -> &CoreRow {
        &self.row
    }
}

impl std::ops::DerefMut for UnassignedRow {
    fn deref_mut(&mut self) -> &mut CoreRow {
        &mut self.row
    }
}

impl From<&ModalRow> for UnassignedRow {
    fn from(r: &ModalRow) -> Self {
        Self {
            row: r.to_core(),
            source: r.source.clone(),
        }
    }
}

/// Highest circumferential order the diagnosis evaluates: a measured `n` above it is refused
/// (the model assembles every harmonic up to the highest measured one). Tyre modal tests resolve
/// n ≲ 12; 64 matches the `harmonics` limit of the parameter TOML.
pub const MAX_HARMONIC: usize = 64;
// The validation message spells the limit out.
const _: () = assert!(MAX_HARMONIC == 64);

/// What the diagnosis consumes: a modal table (from a test or from the identification module's
/// LSCE of an FRF set) and, optionally, the FRFs it came from.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Measured {
    /// Labelled modes (n and family given).
    pub rows: Vec<ModalRow>,
    pub frfs: Vec<Frf>,
    /// Modes with an empty `n` or `family`, in file order.
    pub unassigned: Vec<UnassignedRow>,
    /// Relative 1-σ frequency uncertainty of each row of `rows` (same order), e.g. the
    /// identification's pole uncertainty; empty when not known, NaN for a row without one.
    pub freq_rel_sigma: Vec<f64>,
}

impl Measured {
    pub fn from_rows(rows: Vec<ModalRow>) -> Self {
        Self {
            rows,
            ..Default::default()
        }
    }

    /// Parses the exchange CSV with the core's reader (`ringtire::modal_table`, the
    /// identification module's output format). `file` is used in error messages and in each
    /// row's [`RowSource`]. Rows with an empty `n` or `family` go to [`Measured::unassigned`].
    pub fn from_csv_str(text: &str, file: &str) -> Result<Self, DiagnoseError> {
        let t = TableFile::from_csv_str(text, file).map_err(|e| table_error(e, file))?;
        Self::from_table_file(&t)
    }

    /// A table read by the core (its rows, file name and row lines), e.g. after converting its
    /// frequencies to another frame: every row keeps its `file:line`.
    pub fn from_table_file(t: &TableFile) -> Result<Self, DiagnoseError> {
        Self::from_rows_at(&t.table, &t.file, &t.lines)
    }

    /// Converts a core modal table (unknown damping ↦ NaN); rows with an empty `n` or `family`
    /// become [`UnassignedRow`]s. `file` and `text` locate the rows (their [`RowSource`]) and
    /// a row whose `n` exceeds [`MAX_HARMONIC`] in the error message (pass "" when there is no
    /// text: the rows then have no source).
    pub fn from_table(table: &ModalTable, file: &str, text: &str) -> Result<Self, DiagnoseError> {
        let lines = if text.is_empty() {
            Vec::new()
        } else {
            TableFile::from_csv_str(text, file)
                .map(|t| t.lines)
                .unwrap_or_default()
        };
        Self::from_rows_at(table, file, &lines)
    }

    /// [`Measured::from_table`] with the 1-based file line of each row (empty: not known).
    fn from_rows_at(
        table: &ModalTable,
        file: &str,
        data_lines: &[usize],
    ) -> Result<Self, DiagnoseError> {
        let file: Arc<str> = Arc::from(file);
        let mut out = Self::default();
        for (k, r) in table.rows.iter().enumerate() {
            let line = data_lines.get(k).copied();
            if let Some(n) = r.n
                && n as usize > MAX_HARMONIC
            {
                return Err(DiagnoseError::Parse {
                    file: file.to_string(),
                    line: line.unwrap_or(0),
                    reason: format!(
                        "n = {n} exceeds the highest harmonic the model evaluates ({MAX_HARMONIC})"
                    ),
                });
            }
            let source = line.map(|line| RowSource {
                file: file.clone(),
                line,
            });
            match ModalRow::from_core(r, source.clone()) {
                Some(row) => out.rows.push(row),
                None => out.unassigned.push(UnassignedRow {
                    row: r.clone(),
                    source,
                }),
            }
        }
        Ok(out)
    }

    /// The rows as a core modal table (NaN damping ↦ unknown): labelled rows, then the
    /// unassigned ones with their empty fields.
    pub fn to_table(&self) -> ModalTable {
        let rows = self
            .rows
            .iter()
            .map(ModalRow::to_core)
            .chain(self.unassigned.iter().map(|x| CoreRow {
                damping_ratio: x.damping_ratio.filter(|z| z.is_finite()),
                ..x.row.clone()
            }))
            .collect();
        ModalTable { rows }
    }

    /// Writes the exchange CSV (the core's writer: shortest round-trip numbers).
    pub fn to_csv_string(&self) -> String {
        self.to_table().to_csv_string()
    }

    /// Checks every row (finite, positive frequency and pressure; damping NaN or in [0, 1);
    /// n ≤ [`MAX_HARMONIC`]). Row indices count the labelled rows first, then the unassigned
    /// ones (the order of [`Measured::to_table`]); a row read from text is named `file:line`.
    pub fn validate(&self) -> Result<(), DiagnoseError> {
        let all = self
            .rows
            .iter()
            .map(|r| {
                (
                    r.pressure_pa,
                    r.speed_mps,
                    Some(r.n),
                    r.freq_hz,
                    r.damping_ratio,
                    r.source.as_ref(),
                )
            })
            .chain(self.unassigned.iter().map(|x| {
                (
                    x.pressure_pa,
                    x.speed_mps,
                    x.n(),
                    x.freq_hz,
                    x.damping_ratio(),
                    x.source.as_ref(),
                )
            }));
        for (i, (pressure_pa, speed_mps, n, freq_hz, damping_ratio, source)) in all.enumerate() {
            let bad = |field, value, reason| {
                Err(DiagnoseError::BadValue {
                    row: i,
                    at: row_name(source, "measured row", i),
                    field,
                    value,
                    reason,
                })
            };
            let n = n.unwrap_or(0);
            if n > MAX_HARMONIC {
                return bad(
                    "n",
                    n as f64,
                    "exceeds the highest harmonic the model evaluates (64)",
                );
            }
            if !freq_hz.is_finite() || freq_hz <= 0.0 {
                return bad("freq_Hz", freq_hz, "must be finite and > 0");
            }
            if !pressure_pa.is_finite() || pressure_pa <= 0.0 {
                return bad(
                    "pressure_Pa",
                    pressure_pa,
                    "must be finite and > 0 (Pa, gauge)",
                );
            }
            if !speed_mps.is_finite() || speed_mps < 0.0 {
                return bad("speed_mps", speed_mps, "must be finite and >= 0");
            }
            if !(damping_ratio.is_nan() || (0.0..1.0).contains(&damping_ratio)) {
                return bad("damping_ratio", damping_ratio, "must be in [0, 1) or empty");
            }
        }
        if !self.freq_rel_sigma.is_empty() {
            if self.freq_rel_sigma.len() != self.rows.len() {
                return Err(DiagnoseError::TooLittleData(format!(
                    "{} frequency uncertainties for {} labelled rows",
                    self.freq_rel_sigma.len(),
                    self.rows.len()
                )));
            }
            if let Some(i) = self
                .freq_rel_sigma
                .iter()
                .position(|s| !(s.is_nan() || (s.is_finite() && *s >= 0.0)))
            {
                return Err(DiagnoseError::BadValue {
                    row: i,
                    at: row_name(self.rows[i].source.as_ref(), "measured row", i),
                    field: "freq_rel_sigma",
                    value: self.freq_rel_sigma[i],
                    reason: "must be >= 0 and finite, or NaN (unknown)",
                });
            }
        }
        for (k, f) in self.frfs.iter().enumerate() {
            if f.freq_hz.len() != f.magnitude.len() || f.freq_hz.is_empty() {
                return Err(DiagnoseError::TooLittleData(format!(
                    "FRF {k}: frequency axis ({}) and magnitude ({}) differ in length or are empty",
                    f.freq_hz.len(),
                    f.magnitude.len()
                )));
            }
            if let Some(j) = f
                .freq_hz
                .iter()
                .chain(&f.magnitude)
                .position(|v| !v.is_finite())
            {
                return Err(DiagnoseError::TooLittleData(format!(
                    "FRF {k}: value {j} is not finite"
                )));
            }
        }
        Ok(())
    }

    /// Distinct operating points (pressure, speed), sorted.
    pub fn operating_points(&self) -> Vec<(f64, f64)> {
        let mut v: Vec<(f64, f64)> = Vec::new();
        let ops = self
            .rows
            .iter()
            .map(|r| (r.pressure_pa, r.speed_mps))
            .chain(self.unassigned.iter().map(|r| (r.pressure_pa, r.speed_mps)));
        for (pr, sp) in ops {
            if !v.iter().any(|&(p, s)| same(p, pr) && same(s, sp)) {
                v.push((pr, sp));
            }
        }
        v.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.total_cmp(&b.1)));
        v
    }
}

/// Two pressures/speeds are the same operating point within 1e-9 relative (CSV round-off).
pub(crate) fn same(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-9 * a.abs().max(b.abs()).max(1.0)
}

/// A core table error as this crate's error, keeping file and line.
fn table_error(e: ringtire::TableError, file: &str) -> DiagnoseError {
    use ringtire::TableError as T;
    let text = e.to_string();
    match e {
        T::Header { line, .. } | T::Columns { line, .. } | T::Field { line, .. } => {
            // The core's message starts with "file:line: "; keep the rest.
            let prefix = format!("{file}:{line}: ");
            DiagnoseError::Parse {
                file: file.into(),
                line,
                reason: text.strip_prefix(&prefix).unwrap_or(&text).to_string(),
            }
        }
        T::Empty { .. } => DiagnoseError::Parse {
            file: file.into(),
            line: 0,
            reason: "empty file (no header)".into(),
        },
        _ => DiagnoseError::Parse {
            file: file.into(),
            line: 0,
            reason: text,
        },
    }
}
