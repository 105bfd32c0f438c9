//! FRF CSV: `freq_Hz` then per channel `<name>_re,<name>_im` or `<name>_mag,<name>_phase_deg`,
//! `#` comment lines, plus the sidecar TOML (FORMATS.md). Any CSV: quoted fields, CRLF, a
//! byte-order mark, spaces around fields.

use super::records::{Record, records};
use super::sidecar::Sidecar;
use crate::error::ReadError;
use crate::frf::{ChannelMeta, FrfSet};
use num_complex::Complex64;
use std::fmt::Write as _;
use std::path::Path;

#[derive(Clone, Copy, PartialEq)]
enum Form {
    ReIm,
    MagPhase,
}

/// Parses a finite number in `field`.
pub(crate) fn num(file: &str, line: usize, field: &str, s: &str) -> Result<f64, ReadError> {
    let t = s.trim();
    let v: f64 = t.parse().map_err(|_| {
        ReadError::parse(
            file,
            line,
            field,
            format!(
                "`{}` is not a number",
                t.chars().take(40).collect::<String>()
            ),
        )
    })?;
    if !v.is_finite() {
        return Err(ReadError::parse(
            file,
            line,
            field,
            format!("{t} is not finite"),
        ));
    }
    Ok(v)
}

/// Checks a frequency column value against the uniform step.
pub(crate) fn check_axis(
    file: &str,
    line: usize,
    field: &str,
    f: f64,
    prev: &[f64],
) -> Result<(), ReadError> {
    if f < 0.0 {
        return Err(ReadError::parse(
            file,
            line,
            field,
            format!("negative frequency {f}"),
        ));
    }
    check_uniform_step(file, line, field, f, prev, "Hz", 1e-9 * f.abs())
}

/// Checks that `v` continues the increasing uniform step of `prev` (unit `unit`) to 1e-6 of
/// the step plus `slack`: the readers' shared test of an abscissa (frequency, time).
pub(crate) fn check_uniform_step(
    file: &str,
    line: usize,
    field: &str,
    v: f64,
    prev: &[f64],
    unit: &str,
    slack: f64,
) -> Result<(), ReadError> {
    if let [.., a, b] = prev {
        let step = b - a;
        if ((v - b) - step).abs() > 1e-6 * step.abs() + slack {
            return Err(ReadError::parse(
                file,
                line,
                field,
                format!("{v} breaks the uniform step {step} {unit}"),
            ));
        }
    } else if let [b] = prev
        && v <= *b
    {
        return Err(ReadError::parse(
            file,
            line,
            field,
            format!("{v} does not increase"),
        ));
    }
    Ok(())
}

/// Parses FRF CSV text with its sidecar. Every channel needs a response point
/// (`[channels.<name>]` ring, direction, angle_deg), an excitation, a quantity and a pressure
/// (speed defaults to 0).
pub fn parse_frf_csv(text: &str, file: &str, sidecar: &Sidecar) -> Result<FrfSet, ReadError> {
    let recs = records(text, file)?;
    let Some((head, rows)) = recs.split_first() else {
        return Err(ReadError::parse(file, 0, "header", "no header line"));
    };
    let chans = frf_header(head, file)?;
    let mut freq = Vec::with_capacity(rows.len());
    let mut data: Vec<Vec<Complex64>> = vec![Vec::with_capacity(rows.len()); chans.len()];
    for row in rows {
        let ln = row.line;
        check_width(row, file, 1 + 2 * chans.len())?;
        let f = num(file, ln, "freq_Hz", row.get(0))?;
        check_axis(file, ln, "freq_Hz", f, &freq)?;
        freq.push(f);
        for (c, (name, form)) in chans.iter().enumerate() {
            let (fa, fb) = match form {
                Form::ReIm => (format!("{name}_re"), format!("{name}_im")),
                Form::MagPhase => (format!("{name}_mag"), format!("{name}_phase_deg")),
            };
            let a = num(file, ln, &fa, row.get(1 + 2 * c))?;
            let b = num(file, ln, &fb, row.get(2 + 2 * c))?;
            data[c].push(match form {
                Form::ReIm => Complex64::new(a, b),
                Form::MagPhase => {
                    if a < 0.0 {
                        return Err(ReadError::parse(
                            file,
                            ln,
                            &fa,
                            format!("negative magnitude {a}"),
                        ));
                    }
                    Complex64::from_polar(a, b.to_radians())
                }
            });
        }
    }
    let hl = head.line;
    if freq.len() < 4 {
        return Err(ReadError::parse(
            file,
            hl,
            "rows",
            format!("{} data rows, need at least 4", freq.len()),
        ));
    }
    let mut channels = Vec::new();
    for (name, _) in &chans {
        channels.push(channel_meta(sidecar, name, file, hl)?);
    }
    Ok(FrfSet {
        freq_hz: freq,
        channels,
        data,
    })
}

/// A data row has as many fields as the header.
pub(crate) fn check_width(row: &Record, file: &str, header_width: usize) -> Result<(), ReadError> {
    if row.len() != header_width {
        return Err(ReadError::parse(
            file,
            row.line,
            "row",
            format!("{} fields, the header has {header_width}", row.len()),
        ));
    }
    Ok(())
}

/// The channels of the header `freq_Hz,<name>_re,<name>_im,...` (or `_mag,_phase_deg` pairs).
fn frf_header(head: &Record, file: &str) -> Result<Vec<(String, Form)>, ReadError> {
    let ln = head.line;
    let cols: Vec<&str> = head.fields.iter().collect();
    if cols[0] != "freq_Hz" {
        return Err(ReadError::parse(
            file,
            ln,
            "header",
            format!("first column must be `freq_Hz`, found `{}`", cols[0]),
        ));
    }
    if cols.len() < 3 || !(cols.len() - 1).is_multiple_of(2) {
        return Err(ReadError::parse(
            file,
            ln,
            "header",
            "channel columns must come in pairs",
        ));
    }
    let mut ch: Vec<(String, Form)> = Vec::new();
    for pair in cols[1..].chunks(2) {
        let (a, b) = (pair[0], pair[1]);
        let (name, form) = if let (Some(n1), Some(n2)) = (a.strip_suffix("_re"), b.strip_suffix("_im")) {
            (n1, n2, Form::ReIm)
        } else if let (Some(n1), Some(n2)) = (a.strip_suffix("_mag"), b.strip_suffix("_phase_deg")) {
            (n1, n2, Form::MagPhase)
        } else {
            return Err(ReadError::parse(
                file,
                ln,
                a,
                format!("columns `{a},{b}`: expected `<name>_re,<name>_im` or `<name>_mag,<name>_phase_deg`"),
            ));
        }
        .then_check(file, ln)?;
        if ch.iter().any(|(n, _)| n == name) {
            return Err(ReadError::parse(file, ln, name, "duplicate channel name"));
        }
        ch.push((name.to_string(), form));
    }
    Ok(ch)
}

trait ThenCheck<'a> {
    fn then_check(self, file: &str, ln: usize) -> Result<(&'a str, Form), ReadError>;
}
impl<'a> ThenCheck<'a> for (&'a str, &'a str, Form) {
    fn then_check(self, file: &str, ln: usize) -> Result<(&'a str, Form), ReadError> {
        if self.0 != self.1 || self.0.is_empty() {
            return Err(ReadError::parse(
                file,
                ln,
                self.0,
                format!(
                    "column pair names differ or are empty: `{}` vs `{}`",
                    self.0, self.1
                ),
            ));
        }
        Ok((self.0, self.2))
    }
}

/// Channel metadata from the sidecar; errors name the data file's header line when the
/// channel is missing from the sidecar.
pub(crate) fn channel_meta(
    sc: &Sidecar,
    name: &str,
    file: &str,
    header_line: usize,
) -> Result<ChannelMeta, ReadError> {
    let response = sc
        .channel_point(name)?
        .ok_or_else(|| ReadError::parse(file, header_line, name, format!("channel `{name}` has no [channels.{name}] ring/direction/angle_deg in the sidecar {}", sc.file)))?;
    let (q, p, v, exc) = sc.channel_common(name)?;
    let quantity = q.ok_or_else(|| {
        ReadError::parse(
            &sc.file,
            0,
            "quantity",
            format!("channel `{name}`: no quantity (accelerance|mobility|receptance)"),
        )
    })?;
    let reference = exc.ok_or_else(|| {
        ReadError::parse(
            &sc.file,
            0,
            "excitation",
            format!("channel `{name}`: no excitation point"),
        )
    })?;
    let pressure_pa = p.ok_or_else(|| {
        ReadError::parse(
            &sc.file,
            0,
            "pressure_Pa",
            format!("channel `{name}`: no pressure_Pa"),
        )
    })?;
    Ok(ChannelMeta {
        name: name.to_string(),
        response,
        reference,
        quantity,
        pressure_pa,
        speed_mps: v.unwrap_or(0.0),
    })
}

/// Reads an FRF CSV and its sidecar (located with [`Sidecar::locate`]).
pub fn read_frf_csv(path: &Path) -> Result<FrfSet, ReadError> {
    let (file, text, sc) = read_with_sidecar(path)?;
    parse_frf_csv(&text, &file, &sc)
}

/// The display name and text of the CSV file `path` and its sidecar ([`Sidecar::locate`]).
pub(crate) fn read_with_sidecar(path: &Path) -> Result<(String, String, Sidecar), ReadError> {
    let file = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|e| ReadError::Io {
        file: file.clone(),
        source: e,
    })?;
    let sc_path = Sidecar::locate(path)
        .ok_or_else(|| ReadError::parse(&file, 0, "sidecar", format!("no sidecar {file}.toml")))?;
    let sc = Sidecar::from_file(&sc_path)?;
    Ok((file, text, sc))
}

/// Writes CSV text (re/im columns, shortest round-trip number format) and the sidecar text.
pub fn write_frf_csv(set: &FrfSet) -> (String, String) {
    let mut csv = String::from("# ringtire-ident FRF CSV (FORMATS.md)\nfreq_Hz");
    for c in &set.channels {
        let _ = write!(csv, ",{0}_re,{0}_im", c.name);
    }
    csv.push('\n');
    for (k, f) in set.freq_hz.iter().enumerate() {
        let _ = write!(csv, "{f:?}");
        for row in &set.data {
            let _ = write!(csv, ",{:?},{:?}", row[k].re, row[k].im);
        }
        csv.push('\n');
    }
    let mut sc = String::new();
    for c in &set.channels {
        let _ = writeln!(sc, "[channels.{}]", c.name);
        let _ = writeln!(sc, "ring = \"{}\"", ring_str(c.response.ring));
        let _ = writeln!(sc, "direction = \"{}\"", dir_str(c.response.direction));
        let _ = writeln!(sc, "angle_deg = {:?}", c.response.angle_deg);
        let _ = writeln!(sc, "quantity = \"{}\"", qty_str(c.quantity));
        let _ = writeln!(sc, "pressure_Pa = {:?}", c.pressure_pa);
        let _ = writeln!(sc, "speed_mps = {:?}", c.speed_mps);
        let _ = writeln!(
            sc,
            "excitation = {{ ring = \"{}\", direction = \"{}\", angle_deg = {:?} }}\n",
            ring_str(c.reference.ring),
            dir_str(c.reference.direction),
            c.reference.angle_deg
        );
    }
    (csv, sc)
}

pub(crate) fn ring_str(r: crate::frf::Ring) -> &'static str {
    match r {
        crate::frf::Ring::Belt => "belt",
        crate::frf::Ring::Sidewall => "sidewall",
    }
}
pub(crate) fn dir_str(d: crate::frf::Direction) -> &'static str {
    match d {
        crate::frf::Direction::Radial => "radial",
        crate::frf::Direction::Tangential => "tangential",
    }
}
pub(crate) fn qty_str(q: crate::frf::Quantity) -> &'static str {
    match q {
        crate::frf::Quantity::Receptance => "receptance",
        crate::frf::Quantity::Mobility => "mobility",
        crate::frf::Quantity::Accelerance => "accelerance",
    }
}
