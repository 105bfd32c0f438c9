//! The modal-table exchange format (CSV).
//!
//! Header exactly `pressure_Pa,speed_mps,n,family,direction,freq_Hz,damping_ratio`; blank lines
//! are ignored; `n`, `family` and `damping_ratio` may be empty (unknown, not assigned).
//! `direction` is 0 (standing), 1 (forward, travelling with +θ) or −1 (backward).
//!
//! Lines starting with `#` are comments, except two markers that say what the data are:
//! `# tire: FILE` (the tire's parameter TOML, a path relative to the table's folder) and
//! `# frame: fixed` or `# frame: rotating` (the frame of the frequencies: a sensor on the ground
//! sees fixed-frame frequencies). [`TableFile`] reads them, [`ModalTable::to_csv_string_with`]
//! writes them; every other `#` line stays a comment.
//!
//! [`ModalTable::check_plausible`] / [`TableFile::check_plausible`] refuse rows that cannot be a
//! tire measurement (units, ranges, swapped family labels) before anything is fitted to them.

use crate::error::TableError;
use crate::harmonic::Frame;
use crate::modal::Mode;
pub use crate::mode_class::{Direction, Family};
use crate::params::OperatingPoint;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// The exact header line.
pub const HEADER: &str = "pressure_Pa,speed_mps,n,family,direction,freq_Hz,damping_ratio";

/// One identified or predicted mode.
#[derive(Debug, Clone, PartialEq)]
pub struct ModalRow {
    /// Inflation pressure [Pa].
    pub pressure_pa: f64,
    /// Rolling speed [m/s].
    pub speed_mps: f64,
    /// Harmonic number, if known.
    pub n: Option<u32>,
    /// Family, if known (empty field: not assigned).
    pub family: Option<Family>,
    /// Travelling direction in the table's frame.
    pub direction: Direction,
    /// Frequency [Hz], finite and ≥ 0.
    pub freq_hz: f64,
    /// Damping ratio [-], if known.
    pub damping_ratio: Option<f64>,
}

/// A modal table.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ModalTable {
    /// Rows in file order.
    pub rows: Vec<ModalRow>,
}

impl ModalTable {
    /// Parse CSV text; `file` is used in error messages. The `# tire:` / `# frame:` markers are
    /// checked but dropped (use [`TableFile::from_csv_str`] to keep them).
    pub fn from_csv_str(text: &str, file: &str) -> Result<Self, TableError> {
        TableFile::from_csv_str(text, file).map(|t| t.table)
    }

    /// Read a CSV file (markers dropped, as [`ModalTable::from_csv_str`]).
    pub fn from_csv_file(path: &Path) -> Result<Self, TableError> {
        TableFile::from_csv_file(path).map(|t| t.table)
    }

    /// CSV text with header (numbers in shortest round-trip form).
    pub fn to_csv_string(&self) -> String {
        let mut s = String::with_capacity(64 * (self.rows.len() + 1));
        s.push_str(HEADER);
        s.push('\n');
        for r in &self.rows {
            let n = r.n.map(|v| v.to_string()).unwrap_or_default();
            let f = r.family.map(|v| v.to_string()).unwrap_or_default();
            let z = r.damping_ratio.map(|v| v.to_string()).unwrap_or_default();
            let _ = writeln!(
                s,
                "{},{},{},{},{},{},{}",
                r.pressure_pa, r.speed_mps, n, f, r.direction, r.freq_hz, z
            );
        }
        s
    }

    /// Write a CSV file.
    pub fn write_csv_file(&self, path: &Path) -> Result<(), TableError> {
        std::fs::write(path, self.to_csv_string()).map_err(|e| TableError::Io {
            path: path.display().to_string(),
            message: e.to_string(),
        })
    }

    /// CSV text with the `# tire:` / `# frame:` markers of `meta` (those that are set) before the
    /// header, then the rows as [`ModalTable::to_csv_string`].
    pub fn to_csv_string_with(&self, meta: &TableMeta) -> String {
        let mut s = String::new();
        if let Some(t) = &meta.tire {
            let _ = writeln!(s, "# tire: {t}");
        }
        if let Some(f) = meta.frame {
            let _ = writeln!(s, "# frame: {}", frame_name(f));
        }
        s.push_str(&self.to_csv_string());
        s
    }

    /// Write a CSV file with the markers of `meta`.
    pub fn write_csv_file_with(&self, path: &Path, meta: &TableMeta) -> Result<(), TableError> {
        std::fs::write(path, self.to_csv_string_with(meta)).map_err(|e| TableError::Io {
            path: path.display().to_string(),
            message: e.to_string(),
        })
    }

    /// Refuses rows that cannot be a tire measurement (see [`Limits`]); the error names the row
    /// as `row k` (1-based, file order). Returns the warnings about rows that are possible but
    /// unusual. A table read from a file is better checked with [`TableFile::check_plausible`],
    /// which names `file:line`.
    pub fn check_plausible(&self, limits: &Limits) -> Result<Vec<Warning>, TableError> {
        check_rows(&self.rows, limits, &|i| format!("row {}", i + 1))
    }

    /// Rows from computed modes at one operating point.
    pub fn from_modes(op: &OperatingPoint, modes: &[Mode]) -> Self {
        Self {
            rows: modes
                .iter()
                .map(|m| ModalRow {
                    pressure_pa: op.pressure_pa,
                    speed_mps: op.speed_mps,
                    n: Some(m.n as u32),
                    family: Some(m.family),
                    direction: m.direction,
                    freq_hz: m.freq_hz,
                    damping_ratio: Some(m.damping_ratio),
                })
                .collect(),
        }
    }
}

/// Name of a frame as written in the `# frame:` marker.
pub fn frame_name(f: Frame) -> &'static str {
    match f {
        Frame::Fixed => "fixed",
        Frame::Rotating => "rotating",
    }
}

/// What a table says about itself: the `# tire: FILE` and `# frame: fixed|rotating` markers.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct TableMeta {
    /// The tire's parameter file as written (relative paths are relative to the table's folder).
    pub tire: Option<String>,
    /// Frame of the frequencies.
    pub frame: Option<Frame>,
    /// 1-based lines of the `# tire:` and `# frame:` markers (0 = none or not read from text).
    pub tire_line: usize,
    /// See `tire_line`.
    pub frame_line: usize,
}

impl TableMeta {
    /// Reads one comment (the text after `#`, trimmed) as a marker; other comments are ignored.
    fn read_marker(&mut self, comment: &str, file: &str, line: usize) -> Result<(), TableError> {
        let bad = |field: &'static str, text: &str, reason: &'static str| TableError::Field {
            file: file.to_string(),
            line,
            field,
            text: text.chars().take(100).collect(),
            reason,
        };
        if let Some(v) = comment.strip_prefix("tire:") {
            let v = v.trim();
            if v.is_empty() {
                return Err(bad("# tire", v, "empty: expected `# tire: FILE`"));
            }
            if self.tire.as_deref().is_some_and(|t| t != v) {
                return Err(bad("# tire", v, "a second, different `# tire:` line"));
            }
            self.tire = Some(v.to_string());
            self.tire_line = line;
        } else if let Some(v) = comment.strip_prefix("frame:") {
            let v = v.trim();
            let f = match v {
                "fixed" => Frame::Fixed,
                "rotating" => Frame::Rotating,
                _ => return Err(bad("# frame", v, "expected `fixed` or `rotating`")),
            };
            if self.frame.is_some_and(|g| g != f) {
                return Err(bad("# frame", v, "a second, different `# frame:` line"));
            }
            self.frame = Some(f);
            self.frame_line = line;
        }
        Ok(())
    }
}

/// A modal table as read from a file: the rows, the markers, and the line of every row.
#[derive(Debug, Clone, PartialEq)]
pub struct TableFile {
    /// File name used in messages.
    pub file: String,
    /// The rows.
    pub table: ModalTable,
    /// `# tire:` / `# frame:` markers.
    pub meta: TableMeta,
    /// 1-based line of each row (same order as `table.rows`).
    pub lines: Vec<usize>,
}

impl TableFile {
    /// Parse CSV text; `file` is used in error messages and to resolve a relative `# tire:`.
    ///
    /// Accepts what the format allows: a UTF-8 byte-order mark, CRLF or LF line ends, spaces
    /// around fields, quoted fields, blank lines and `#` comment lines anywhere.
    pub fn from_csv_str(text: &str, file: &str) -> Result<Self, TableError> {
        let text = text.strip_prefix('\u{feff}').unwrap_or(text);
        let (data, meta) = split_comments(text, file)?;
        let mut reader = csv::ReaderBuilder::new()
            .has_headers(false)
            .flexible(true)
            .trim(csv::Trim::All)
            .from_reader(data.text.as_bytes());
        let mut rows = Vec::new();
        let mut lines = Vec::new();
        let mut header_seen = false;
        let mut record = csv::StringRecord::new();
        loop {
            match reader.read_record(&mut record) {
                Ok(true) => {}
                Ok(false) => break,
                Err(e) => {
                    return Err(TableError::Syntax {
                        file: file.to_string(),
                        line: e.position().map_or(0, |p| data.line_at(p.byte())),
                        message: e.to_string(),
                    });
                }
            }
            let line_no = record.position().map_or(0, |p| data.line_at(p.byte()));
            if !header_seen {
                check_header(&record, text, file, line_no)?;
                header_seen = true;
                continue;
            }
            rows.push(parse_row(&record, file, line_no)?);
            lines.push(line_no);
        }
        if !header_seen {
            return Err(TableError::Empty {
                file: file.to_string(),
            });
        }
        Ok(Self {
            file: file.to_string(),
            table: ModalTable { rows },
            meta,
            lines,
        })
    }

    /// Read a CSV file.
    pub fn from_csv_file(path: &Path) -> Result<Self, TableError> {
        let text = std::fs::read_to_string(path).map_err(|e| TableError::Io {
            path: path.display().to_string(),
            message: e.to_string(),
        })?;
        Self::from_csv_str(&text, &path.display().to_string())
    }

    /// [`ModalTable::check_plausible`], errors and warnings naming `file:line`.
    pub fn check_plausible(&self, limits: &Limits) -> Result<Vec<Warning>, TableError> {
        check_rows(&self.table.rows, limits, &|i| {
            format!("{}:{}", self.file, self.lines.get(i).copied().unwrap_or(0))
        })
    }

    /// The `# tire:` file, relative to the folder of the table (absolute paths as they are).
    pub fn tire_path(&self) -> Option<PathBuf> {
        let t = Path::new(self.meta.tire.as_deref()?);
        if t.is_absolute() {
            return Some(t.to_path_buf());
        }
        let dir = Path::new(&self.file)
            .parent()
            .filter(|d| !d.as_os_str().is_empty())
            .unwrap_or(Path::new("."));
        Some(dir.join(t))
    }

    /// The frame of the frequencies: `requested` (e.g. a `--frame` option, named by `option` in
    /// messages) or the `# frame:` marker. At zero speed both frames coincide and the fixed frame
    /// is returned; a table with a moving row and neither is refused, as is a request that
    /// contradicts the marker.
    pub fn resolve_frame(
        &self,
        requested: Option<Frame>,
        option: &str,
    ) -> Result<Frame, TableError> {
        if let (Some(r), Some(t)) = (requested, self.meta.frame)
            && r != t
        {
            return Err(TableError::FrameConflict {
                file: self.file.clone(),
                line: self.meta.frame_line,
                table: frame_name(t),
                given: format!("{option} {}", frame_name(r)),
            });
        }
        if let Some(f) = requested.or(self.meta.frame) {
            return Ok(f);
        }
        match self.table.rows.iter().position(|r| r.speed_mps != 0.0) {
            Some(i) => Err(TableError::FrameUnknown {
                file: self.file.clone(),
                line: self.lines.get(i).copied().unwrap_or(0),
                speed_mps: self.table.rows[i].speed_mps,
            }),
            None => Ok(Frame::Fixed),
        }
    }
}

/// The CSV lines of a table (blank and `#` comment lines taken out), where each starts in the
/// file, and the markers the comments hold.
struct DataLines {
    /// The data lines, trimmed, each ended by `\n`.
    text: String,
    /// (byte offset in `text`, 1-based line in the file) of each data line, ascending.
    starts: Vec<(usize, usize)>,
}

impl DataLines {
    /// The file line of the data line holding byte `offset` of `text`.
    fn line_at(&self, offset: u64) -> usize {
        let k = self.starts.partition_point(|&(b, _)| b as u64 <= offset);
        k.checked_sub(1).map_or(0, |k| self.starts[k].1)
    }
}

fn split_comments(text: &str, file: &str) -> Result<(DataLines, TableMeta), TableError> {
    let mut meta = TableMeta::default();
    let mut data = DataLines {
        text: String::with_capacity(text.len()),
        starts: Vec::new(),
    };
    for (idx, raw) in text.lines().enumerate() {
        let line = raw.trim();
        if let Some(comment) = line.strip_prefix('#') {
            meta.read_marker(comment.trim(), file, idx + 1)?;
        } else if !line.is_empty() {
            data.starts.push((data.text.len(), idx + 1));
            data.text.push_str(line);
            data.text.push('\n');
        }
    }
    Ok((data, meta))
}

/// The first record must be [`HEADER`]'s seven names (spaces around them allowed).
fn check_header(
    record: &csv::StringRecord,
    text: &str,
    file: &str,
    line_no: usize,
) -> Result<(), TableError> {
    if record.iter().eq(HEADER.split(',')) {
        return Ok(());
    }
    let found = text
        .lines()
        .nth(line_no.saturating_sub(1))
        .unwrap_or_default()
        .trim();
    Err(TableError::Header {
        file: file.to_string(),
        line: line_no,
        found: found.chars().take(200).collect(),
        expected: HEADER,
    })
}

/// An empty field is an unknown value.
fn optional(t: &str) -> Option<&str> {
    (!t.is_empty()).then_some(t)
}

/// One data record as a row; errors name `file:line` and the column.
fn parse_row(
    record: &csv::StringRecord,
    file: &str,
    line_no: usize,
) -> Result<ModalRow, TableError> {
    if record.len() != 7 {
        return Err(TableError::Columns {
            file: file.to_string(),
            line: line_no,
            expected: 7,
            found: record.len(),
        });
    }
    let cols: [&str; 7] = std::array::from_fn(|i| &record[i]);
    let err = |field: &'static str, text: &str, reason: &'static str| TableError::Field {
        file: file.to_string(),
        line: line_no,
        field,
        text: text.chars().take(100).collect(),
        reason,
    };
    let num = |field: &'static str, t: &str| -> Result<f64, TableError> {
        let v: f64 = t.parse().map_err(|_| err(field, t, "not a number"))?;
        if !v.is_finite() {
            return Err(err(field, t, "must be finite"));
        }
        Ok(v)
    };
    let non_negative = |field: &'static str, t: &str| -> Result<f64, TableError> {
        let v = num(field, t)?;
        if v < 0.0 {
            return Err(err(field, t, "must be >= 0"));
        }
        Ok(v)
    };
    // Columns in file order, so the first bad field is the one named.
    let pressure_pa = non_negative("pressure_Pa", cols[0])?;
    let speed_mps = num("speed_mps", cols[1])?;
    let n = optional(cols[2])
        .map(|t| {
            t.parse::<u32>()
                .map_err(|_| err("n", t, "not a non-negative integer"))
        })
        .transpose()?;
    let family = optional(cols[3])
        .map(|t| {
            t.parse::<u8>()
                .ok()
                .and_then(Family::from_code)
                .ok_or_else(|| err("family", t, "not 0, 1 or 2"))
        })
        .transpose()?;
    let direction = Direction::from_table_text(cols[4])
        .ok_or_else(|| err("direction", cols[4], "not -1, 0 or 1"))?;
    let freq_hz = non_negative("freq_Hz", cols[5])?;
    let damping_ratio = optional(cols[6])
        .map(|t| non_negative("damping_ratio", t))
        .transpose()?;
    Ok(ModalRow {
        pressure_pa,
        speed_mps,
        n,
        family,
        direction,
        freq_hz,
        damping_ratio,
    })
}

/// Highest circumferential harmonic the tools accept (`--harmonics`, `n` in a table), the cap
/// `modes` and `simulate` use too. A tire's structural modes below the 10 kHz of
/// [`Limits::freq_hz`] have n of a few tens (the ring's frequencies grow like n²); the cap keeps
/// every per-harmonic loop bounded.
pub const MAX_HARMONICS: usize = 64;

/// Default speed rating: 300 km/h (speed symbol Y), above the rating of any road tire's use.
pub const DEFAULT_MAX_SPEED_MPS: f64 = 300.0 / 3.6;

/// Ranges outside which a row cannot be a tire measurement.
#[derive(Debug, Clone, PartialEq)]
pub struct Limits {
    /// Admissible gauge inflation pressure [Pa], inclusive (default 1e4..2e6).
    pub pressure_pa: (f64, f64),
    /// Admissible frequency [Hz], inclusive (default 1..1e4).
    pub freq_hz: (f64, f64),
    /// Largest |speed| [m/s] (default [`DEFAULT_MAX_SPEED_MPS`]).
    pub max_speed_mps: f64,
    /// Largest harmonic number n (default [`MAX_HARMONICS`]; a fit uses its model's N).
    pub max_n: u32,
}

impl Default for Limits {
    fn default() -> Self {
        Self {
            pressure_pa: (1e4, 2e6),
            freq_hz: (1.0, 1e4),
            max_speed_mps: DEFAULT_MAX_SPEED_MPS,
            max_n: MAX_HARMONICS as u32,
        }
    }
}

/// A row that is possible but unusual; `at` as in [`TableError::Implausible`].
#[derive(Debug, Clone, PartialEq)]
pub struct Warning {
    /// `file:line` or `row k`.
    pub at: String,
    /// What is unusual.
    pub message: String,
}

impl std::fmt::Display for Warning {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}: {}", self.at, self.message)
    }
}

/// Damping ratio above which a tire mode is unusual (tires: a few per cent).
const HIGH_DAMPING_RATIO: f64 = 0.3;

/// Why a pressure outside the admissible range is not a gauge pressure in Pa.
fn pressure_reason(p: f64, (lo, hi): (f64, f64)) -> String {
    if p > hi {
        format!("above {hi} Pa: not a tire's gauge inflation pressure")
    } else if p <= 0.0 {
        format!("a tire measurement needs an inflation pressure of {lo}..{hi} Pa (gauge)")
    } else if p <= 2.5 {
        format!(
            "looks like MPa ({p} MPa = {} Pa): the column is in Pa, {lo}..{hi}",
            p * 1e6
        )
    } else if p < 100.0 {
        format!(
            "looks like bar ({p} bar = {} Pa): the column is in Pa, {lo}..{hi}",
            p * 1e5
        )
    } else {
        format!(
            "looks like kPa ({p} kPa = {} Pa): the column is in Pa, {lo}..{hi}",
            p * 1e3
        )
    }
}

/// A number as a person reads it: plain in 1e-4..1e7, else with an exponent.
fn short_number(v: f64) -> String {
    if v != 0.0 && v.is_finite() && !(1e-4..1e7).contains(&v.abs()) {
        format!("{v:e}")
    } else {
        v.to_string()
    }
}

/// A refused value: the column, the value as text, and why.
type Refusal = (&'static str, String, String);

/// Every check of [`ModalTable::check_plausible`], row by row in file order, then across rows.
fn check_rows(
    rows: &[ModalRow],
    lim: &Limits,
    at: &dyn Fn(usize) -> String,
) -> Result<Vec<Warning>, TableError> {
    let refuse = |i: usize, (field, value, reason): Refusal| TableError::Implausible {
        at: at(i),
        field,
        value,
        reason,
    };
    let mut warnings = Vec::new();
    for (i, r) in rows.iter().enumerate() {
        check_finite(r)
            .and_then(|()| check_pressure(r, lim))
            .and_then(|()| check_speed(r, lim))
            .and_then(|()| check_freq(r, lim))
            .and_then(|()| check_harmonic(r, lim))
            .map_err(|e| refuse(i, e))?;
        if let Some(message) = damping_warning(r) {
            warnings.push(Warning { at: at(i), message });
        }
    }
    if let Some((i2, i1)) = first_swapped_family(rows) {
        // One row of the crossing out of line with its own family (a typing or unit error of
        // that row) is named itself; both out of line, or neither (a whole table labelled the
        // other way round), is a swap of the labels.
        let lone = match (out_of_line(rows, i2), out_of_line(rows, i1)) {
            (Some(own), None) => Some((i2, i1, own)),
            (None, Some(own)) => Some((i1, i2, own)),
            _ => None,
        };
        if let Some((bad, other, (lo, hi))) = lone {
            let r = &rows[bad];
            let code = |i: usize| rows[i].family.map_or(0, Family::code);
            let near = [lo, hi]
                .into_iter()
                .flatten()
                .map(|j| format!("{} Hz at n = {}", rows[j].freq_hz, rows[j].n.unwrap_or(0)))
                .collect::<Vec<_>>()
                .join(", ");
            return Err(refuse(
                bad,
                (
                    "freq_Hz",
                    short_number(r.freq_hz),
                    format!(
                        "out of line with the other family-{} modes at this operating point ({near}) and on the wrong side of family {} at {} Hz ({}) for n = {}: a typing or unit error in this row?",
                        code(bad),
                        code(other),
                        rows[other].freq_hz,
                        at(other),
                        r.n.unwrap_or(0)
                    ),
                ),
            ));
        }
        return Err(refuse(
            i2,
            (
                "freq_Hz",
                short_number(rows[i2].freq_hz),
                format!(
                    "family 2 (anti-phase) below family 1 at {} Hz ({}) for n = {}: family labels 1 and 2 swapped?",
                    rows[i1].freq_hz,
                    at(i1),
                    rows[i2].n.unwrap_or(0)
                ),
            ),
        ));
    }
    Ok(warnings)
}

/// Every number of the row is finite.
fn check_finite(r: &ModalRow) -> Result<(), Refusal> {
    for (field, v) in [
        ("pressure_Pa", r.pressure_pa),
        ("speed_mps", r.speed_mps),
        ("freq_Hz", r.freq_hz),
        ("damping_ratio", r.damping_ratio.unwrap_or(0.0)),
    ] {
        if !v.is_finite() {
            return Err((field, short_number(v), "must be finite".into()));
        }
    }
    Ok(())
}

/// `value` of column `field` lies in `lo..=hi`; otherwise refused for `reason`.
fn check_in(
    field: &'static str,
    value: f64,
    (lo, hi): (f64, f64),
    reason: impl FnOnce() -> String,
) -> Result<(), Refusal> {
    if value >= lo && value <= hi {
        return Ok(());
    }
    Err((field, short_number(value), reason()))
}

/// The pressure is a tire's gauge inflation pressure in Pa.
fn check_pressure(r: &ModalRow, lim: &Limits) -> Result<(), Refusal> {
    check_in("pressure_Pa", r.pressure_pa, lim.pressure_pa, || {
        pressure_reason(r.pressure_pa, lim.pressure_pa)
    })
}

/// The speed is within the tire's speed rating.
fn check_speed(r: &ModalRow, lim: &Limits) -> Result<(), Refusal> {
    if r.speed_mps.abs() <= lim.max_speed_mps {
        return Ok(());
    }
    Err((
        "speed_mps",
        short_number(r.speed_mps),
        format!(
            "beyond the tire's speed rating {:.1} m/s ({:.0} km/h); km/h instead of m/s? \
(the rating is an option, e.g. --max-speed-mps)",
            lim.max_speed_mps,
            lim.max_speed_mps * 3.6
        ),
    ))
}

/// The frequency lies in the band of a tire's structural modes.
fn check_freq(r: &ModalRow, lim: &Limits) -> Result<(), Refusal> {
    let (flo, fhi) = lim.freq_hz;
    check_in("freq_Hz", r.freq_hz, lim.freq_hz, || {
        format!("outside {flo}..{fhi} Hz, the band of a tire's structural modes")
    })
}

/// The harmonic number, if given, is one the model evaluates.
fn check_harmonic(r: &ModalRow, lim: &Limits) -> Result<(), Refusal> {
    let Some(n) = r.n.filter(|&n| n > lim.max_n) else {
        return Ok(());
    };
    let reason = if (lim.max_n as usize) < MAX_HARMONICS {
        format!(
            "above the model's highest harmonic {} (raise --harmonics, at most {MAX_HARMONICS})",
            lim.max_n
        )
    } else {
        format!("above {}, the highest harmonic ringtire handles", lim.max_n)
    };
    Err(("n", n.to_string(), reason))
}

/// A damping ratio above [`HIGH_DAMPING_RATIO`] is possible but unusual.
fn damping_warning(r: &ModalRow) -> Option<String> {
    let z = r.damping_ratio.filter(|&z| z > HIGH_DAMPING_RATIO)?;
    Some(format!(
        "damping_ratio = {z} is unusually high for a tire mode (> {HIGH_DAMPING_RATIO})"
    ))
}

/// Nearest rows below and above `n` (by n) of `family` at the operating point and direction of
/// `r`, other than `r`'s own n.
fn family_neighbours(
    rows: &[ModalRow],
    r: &ModalRow,
    family: Family,
) -> (Option<usize>, Option<usize>) {
    let Some(n) = r.n else {
        return (None, None);
    };
    let (mut lo, mut hi): (Option<usize>, Option<usize>) = (None, None);
    for (j, q) in rows.iter().enumerate() {
        let (Some(m), Some(f)) = (q.n, q.family) else {
            continue;
        };
        if f != family
            || q.direction != r.direction
            || q.pressure_pa != r.pressure_pa
            || q.speed_mps != r.speed_mps
        {
            continue;
        }
        if m < n && lo.is_none_or(|k| rows[k].n < Some(m)) {
            lo = Some(j);
        }
        if m > n && hi.is_none_or(|k| rows[k].n > Some(m)) {
            hi = Some(j);
        }
    }
    (lo, hi)
}

/// The frequency of `family` at `r`'s n from its neighbours in n: linear between the nearest
/// below and above, or the nearest one.
fn family_curve(
    rows: &[ModalRow],
    (lo, hi): (Option<usize>, Option<usize>),
    n: f64,
) -> Option<f64> {
    let at = |j: usize| (rows[j].n.unwrap_or(0) as f64, rows[j].freq_hz);
    match (lo.map(at), hi.map(at)) {
        (Some((n0, f0)), Some((n1, f1))) => Some(f0 + (f1 - f0) * (n - n0) / (n1 - n0)),
        (Some((_, f)), None) | (None, Some((_, f))) => Some(f),
        (None, None) => None,
    }
}

/// Row `i` (family 1 or 2) lies closer (in log frequency) to the other family's modes at its n
/// (interpolated from the neighbouring orders at its operating point) than to its own family's:
/// Some(its own family's neighbours below and above) then.
fn out_of_line(rows: &[ModalRow], i: usize) -> Option<(Option<usize>, Option<usize>)> {
    let r = &rows[i];
    let own = r.family?;
    let other = match own {
        Family::InPhase => Family::AntiPhase,
        Family::AntiPhase => Family::InPhase,
        Family::Other => return None,
    };
    let n = r.n? as f64;
    let own_nb = family_neighbours(rows, r, own);
    let c_own = family_curve(rows, own_nb, n)?;
    let c_other = family_curve(rows, family_neighbours(rows, r, other), n)?;
    let d = |c: f64| (r.freq_hz / c).ln().abs();
    (c_own > 0.0 && c_other > 0.0 && d(c_other) < d(c_own)).then_some(own_nb)
}

/// The first (in file order) family-2 row below the highest family-1 row of its key, with that
/// family-1 row: `(family-2 row, family-1 row)`.
///
/// Family 2 (anti-phase) lies above family 1 (in phase) at the same n, operating point and
/// direction (Eq. 39: the anti-phase branch adds the belt-sidewall springs). One pass keeps,
/// per key, the highest family-1 and the lowest family-2 row.
fn first_swapped_family(rows: &[ModalRow]) -> Option<(usize, usize)> {
    type Key = (u64, u64, u32, Direction);
    let mut extremes: std::collections::HashMap<Key, (Option<usize>, Option<usize>)> =
        std::collections::HashMap::new();
    for (i, r) in rows.iter().enumerate() {
        let (Some(n), Some(fam)) = (r.n, r.family) else {
            continue;
        };
        let key = (
            r.pressure_pa.to_bits(),
            r.speed_mps.to_bits(),
            n,
            r.direction,
        );
        match fam {
            Family::InPhase => {
                let e = extremes.entry(key).or_default();
                if e.0.is_none_or(|j| rows[j].freq_hz < r.freq_hz) {
                    e.0 = Some(i);
                }
            }
            Family::AntiPhase => {
                let e = extremes.entry(key).or_default();
                if e.1.is_none_or(|j| rows[j].freq_hz > r.freq_hz) {
                    e.1 = Some(i);
                }
            }
            Family::Other => {}
        }
    }
    extremes
        .values()
        .filter_map(|e| match *e {
            (Some(i1), Some(i2)) if rows[i2].freq_hz < rows[i1].freq_hz => Some((i2, i1)),
            _ => None,
        })
        .min()
}
