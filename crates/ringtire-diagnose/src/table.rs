//! Measured data: the modal-table exchange format of ARCHITECTURE.md
//! (`pressure_Pa,speed_mps,n,family,direction,freq_Hz,damping_ratio`), read and written by the
//! core's `ringtire::modal_table`, and optional FRFs.

use serde::{Deserialize, Serialize};

use ringtire::modal_table::{Direction, Family, ModalRow as CoreRow, ModalTable, TableFile};

use crate::error::DiagnoseError;

/// One measured (or predicted) mode. Units: Pa, m/s, Hz; damping ratio dimensionless.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct ModalRow {
    pub pressure_pa: f64,
    pub speed_mps: f64,
    /// Circumferential order.
    pub n: usize,
    /// 1 in phase, 2 anti-phase, 0 other (wheel, cavity).
    pub family: u8,
    /// 0 standing, +1 forward, −1 backward.
    pub direction: i8,
    pub freq_hz: f64,
    /// Modal damping ratio; NaN when not identified.
    pub damping_ratio: f64,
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
/// split doublet. The diagnosis matches it to a mode of each candidate model that no labelled
/// row claims (see `fitting`). Units as [`ModalRow`].
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct UnassignedRow {
    pub pressure_pa: f64,
    pub speed_mps: f64,
    /// Circumferential order, if known.
    pub n: Option<usize>,
    /// 1 in phase, 2 anti-phase, 0 other (wheel, cavity), if known.
    pub family: Option<u8>,
    /// 0 standing, +1 forward, −1 backward.
    pub direction: i8,
    pub freq_hz: f64,
    /// Modal damping ratio; NaN when not identified.
    pub damping_ratio: f64,
}

/// Highest circumferential order the diagnosis evaluates: a measured `n` above it is refused
/// (the model assembles every harmonic up to the highest measured one). Tyre modal tests resolve
/// n ≲ 12; 64 matches the `harmonics` limit of the parameter TOML.
pub const MAX_HARMONIC: usize = 64;
// The validation message spells the limit out.
const _: () = assert!(MAX_HARMONIC == 64);

/// What the diagnosis consumes: a modal table (from a test or from the identification module's
/// LSCE of an FRF set) and, optionally, the FRFs it came from.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Measured {
    /// Labelled modes (n and family given).
    pub rows: Vec<ModalRow>,
    pub frfs: Vec<Frf>,
    /// Modes with an empty `n` or `family`, in file order.
    #[serde(default)]
    pub unassigned: Vec<UnassignedRow>,
    /// Relative 1-σ frequency uncertainty of each row of `rows` (same order), e.g. the
    /// identification's pole uncertainty; empty when not known, NaN for a row without one.
    #[serde(default)]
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
    /// identification module's output format). `file` is used in error messages only. Rows
    /// with an empty `n` or `family` go to [`Measured::unassigned`].
    pub fn from_csv_str(text: &str, file: &str) -> Result<Self, DiagnoseError> {
        let t = TableFile::from_csv_str(text, file).map_err(|e| table_error(e, file))?;
        Self::from_rows_at(&t.table, file, &t.lines)
    }

    /// Converts a core modal table (unknown damping ↦ NaN); rows with an empty `n` or `family`
    /// become [`UnassignedRow`]s. `file` and `text` locate a row whose `n` exceeds
    /// [`MAX_HARMONIC`] in the error message (pass "" when there is no text).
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
        let mut out = Self::default();
        for (k, r) in table.rows.iter().enumerate() {
            if let Some(n) = r.n
                && n as usize > MAX_HARMONIC
            {
                return Err(DiagnoseError::Parse {
                    file: file.into(),
                    line: data_lines.get(k).copied().unwrap_or(0),
                    reason: format!(
                        "row {k}: n = {n} exceeds the highest harmonic the model evaluates ({MAX_HARMONIC})"
                    ),
                });
            }
            let damping_ratio = r.damping_ratio.unwrap_or(f64::NAN);
            match (r.n, r.family) {
                (Some(n), Some(family)) => out.rows.push(ModalRow {
                    pressure_pa: r.pressure_pa,
                    speed_mps: r.speed_mps,
                    n: n as usize,
                    family: family.code(),
                    direction: r.direction.code(),
                    freq_hz: r.freq_hz,
                    damping_ratio,
                }),
                (n, family) => out.unassigned.push(UnassignedRow {
                    pressure_pa: r.pressure_pa,
                    speed_mps: r.speed_mps,
                    n: n.map(|n| n as usize),
                    family: family.map(Family::code),
                    direction: r.direction.code(),
                    freq_hz: r.freq_hz,
                    damping_ratio,
                }),
            }
        }
        Ok(out)
    }

    /// The rows as a core modal table (NaN damping ↦ unknown): labelled rows, then the
    /// unassigned ones with their empty fields.
    pub fn to_table(&self) -> ModalTable {
        let damp = |z: f64| z.is_finite().then_some(z);
        let mut rows: Vec<CoreRow> = self
            .rows
            .iter()
            .map(|r| CoreRow {
                pressure_pa: r.pressure_pa,
                speed_mps: r.speed_mps,
                n: Some(r.n as u32),
                family: Family::from_code(r.family),
                direction: Direction::from_sign(r.direction),
                freq_hz: r.freq_hz,
                damping_ratio: damp(r.damping_ratio),
            })
            .collect();
        rows.extend(self.unassigned.iter().map(|r| CoreRow {
            pressure_pa: r.pressure_pa,
            speed_mps: r.speed_mps,
            n: r.n.map(|n| n as u32),
            family: r.family.and_then(Family::from_code),
            direction: Direction::from_sign(r.direction),
            freq_hz: r.freq_hz,
            damping_ratio: damp(r.damping_ratio),
        }));
        ModalTable { rows }
    }

    /// Writes the exchange CSV (the core's writer: shortest round-trip numbers).
    pub fn to_csv_string(&self) -> String {
        self.to_table().to_csv_string()
    }

    /// Checks every row (finite, positive frequency and pressure; damping NaN or in [0, 1);
    /// n ≤ [`MAX_HARMONIC`]; family 0, 1 or 2). Row indices count the labelled rows first, then
    /// the unassigned ones (the order of [`Measured::to_table`]).
    pub fn validate(&self) -> Result<(), DiagnoseError> {
        let all = self
            .rows
            .iter()
            .map(|r| {
                (
                    r.pressure_pa,
                    r.speed_mps,
                    Some(r.n),
                    Some(r.family),
                    r.freq_hz,
                    r.damping_ratio,
                )
            })
            .chain(self.unassigned.iter().map(|r| {
                (
                    r.pressure_pa,
                    r.speed_mps,
                    r.n,
                    r.family,
                    r.freq_hz,
                    r.damping_ratio,
                )
            }));
        for (i, (pressure_pa, speed_mps, n, family, freq_hz, damping_ratio)) in all.enumerate() {
            let r = ModalRow {
                pressure_pa,
                speed_mps,
                n: n.unwrap_or(0),
                family: family.unwrap_or(0),
                direction: 0,
                freq_hz,
                damping_ratio,
            };
            let bad = |field, value, reason| {
                Err(DiagnoseError::BadValue {
                    row: i,
                    field,
                    value,
                    reason,
                })
            };
            if r.n > MAX_HARMONIC {
                return bad(
                    "n",
                    r.n as f64,
                    "exceeds the highest harmonic the model evaluates (64)",
                );
            }
            if r.family > 2 {
                return bad("family", r.family as f64, "must be 0, 1 or 2");
            }
            if !r.freq_hz.is_finite() || r.freq_hz <= 0.0 {
                return bad("freq_Hz", r.freq_hz, "must be finite and > 0");
            }
            if !r.pressure_pa.is_finite() || r.pressure_pa <= 0.0 {
                return bad(
                    "pressure_Pa",
                    r.pressure_pa,
                    "must be finite and > 0 (Pa, gauge)",
                );
            }
            if !r.speed_mps.is_finite() || r.speed_mps < 0.0 {
                return bad("speed_mps", r.speed_mps, "must be finite and >= 0");
            }
            if !(r.damping_ratio.is_nan() || (0.0..1.0).contains(&r.damping_ratio)) {
                return bad(
                    "damping_ratio",
                    r.damping_ratio,
                    "must be in [0, 1) or empty",
                );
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
