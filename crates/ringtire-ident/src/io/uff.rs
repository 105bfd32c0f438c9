//! Universal File Format dataset 58 (function at nodal DOF), ASCII and binary (58b), as
//! written by pyuff and test systems; nodes from datasets 15 and 2411 (FORMATS.md).
//!
//! Conventions: UFF direction ±1 = radial (outward), ±2 = tangential (+φ), in a per-node
//! cylindrical displacement system; a negative direction flips the sign of the FRF. A node's
//! ring and angle come from the sidecar `[nodes.<number>]`, else from dataset 15/2411
//! coordinates in the tire plane X-Z (φ = atan2(z, x), ring = belt when the radius is within
//! 5 % of the largest node radius, else sidewall). Quantity from the ordinate specific data
//! type (8 displacement → receptance, 11 velocity → mobility, 12 acceleration → accelerance),
//! else the sidecar `quantity`. Pressure and speed from `pressure_Pa=…` and `speed_mps=…`
//! tokens on the ID lines, else the sidecar.

use super::csv::{check_axis, num};
use super::sidecar::{Sidecar, line_of, parse_ring};
use crate::error::ReadError;
use crate::frf::{ChannelMeta, Direction, FrfSet, Point, Quantity, Ring};
use num_complex::Complex64;
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::Path;

/// Node label → (x, y, z) from datasets 15/2411.
pub type NodeMap = BTreeMap<i64, [f64; 3]>;

/// One dataset-58 record as read (before the node mapping).
#[derive(Debug, Clone, PartialEq)]
pub struct Uff58 {
    pub id: [String; 5],
    pub func_type: i64,
    pub rsp_node: i64,
    pub rsp_dir: i64,
    pub ref_node: i64,
    pub ref_dir: i64,
    /// Record 6 load case identification number.
    pub load_case: i64,
    pub ord_data_type: i64,
    pub ordinate_spec_data_type: i64,
    pub x: Vec<f64>,
    pub data: Vec<Complex64>,
    /// 1-based line of the record's header.
    pub line: usize,
}

struct Cursor<'a> {
    b: &'a [u8],
    pos: usize,
    line: usize,
}

impl<'a> Cursor<'a> {
    fn next_line(&mut self) -> Option<String> {
        if self.pos >= self.b.len() {
            return None;
        }
        let start = self.pos;
        while self.pos < self.b.len() && self.b[self.pos] != b'\n' {
            self.pos += 1;
        }
        let end = self.pos;
        if self.pos < self.b.len() {
            self.pos += 1;
        }
        self.line += 1;
        let s = String::from_utf8_lossy(&self.b[start..end]);
        Some(s.trim_end_matches('\r').to_string())
    }
}

fn field(line: &str, start: usize, width: usize) -> &str {
    let n = line.len();
    let a = start.min(n);
    let b = (start + width).min(n);
    line.get(a..b).unwrap_or("")
}

fn int(file: &str, ln: usize, name: &str, s: &str) -> Result<i64, ReadError> {
    let t = s.trim();
    if t.is_empty() {
        return Ok(0);
    }
    t.parse::<i64>()
        .map_err(|_| ReadError::parse(file, ln, name, format!("`{t}` is not an integer")))
}

/// The next line of dataset `ds`, None at its closing `-1`; an error if the file ends first.
fn dataset_line(c: &mut Cursor, file: &str, ds: i64) -> Result<Option<String>, ReadError> {
    let Some(a) = c.next_line() else {
        return Err(ReadError::parse(
            file,
            c.line,
            "dataset",
            format!("dataset {ds} not closed by -1"),
        ));
    };
    Ok((a.trim() != "-1").then_some(a))
}

/// One node of dataset 15 (label and x, y, z on the line `a`) or 2411 (label on `a`, the
/// coordinates, possibly in Fortran `D` exponents, on the next line).
fn read_node(c: &mut Cursor, file: &str, ds: i64, a: &str) -> Result<(i64, [f64; 3]), ReadError> {
    let al = c.line;
    let label = int(file, al, "node label", field(a, 0, 10))?;
    if ds == 15 {
        let xs = a.get(40..).unwrap_or("");
        let v: Vec<&str> = xs.split_whitespace().collect();
        if v.len() < 3 {
            return Err(ReadError::parse(
                file,
                al,
                "node coordinates",
                "need x, y, z",
            ));
        }
        return Ok((
            label,
            [
                num(file, al, "x", v[0])?,
                num(file, al, "y", v[1])?,
                num(file, al, "z", v[2])?,
            ],
        ));
    }
    let Some(b) = c.next_line() else {
        return Err(ReadError::parse(
            file,
            c.line,
            "node coordinates",
            "missing record 2",
        ));
    };
    let bl = c.line;
    let v: Vec<String> = b
        .split_whitespace()
        .map(|s| s.replace(['D', 'd'], "e"))
        .collect();
    if v.len() < 3 {
        return Err(ReadError::parse(
            file,
            bl,
            "node coordinates",
            "need x, y, z",
        ));
    }
    Ok((
        label,
        [
            num(file, bl, "x", &v[0])?,
            num(file, bl, "y", &v[1])?,
            num(file, bl, "z", &v[2])?,
        ],
    ))
}

/// Parses all datasets 58 and the node coordinates of datasets 15/2411.
pub fn parse_uff_records(bytes: &[u8], file: &str) -> Result<(Vec<Uff58>, NodeMap), ReadError> {
    let mut c = Cursor {
        b: bytes,
        pos: 0,
        line: 0,
    };
    let mut recs = Vec::new();
    let mut nodes = BTreeMap::new();
    while let Some(l) = c.next_line() {
        if l.trim().is_empty() {
            continue;
        }
        if l.trim() != "-1" {
            return Err(ReadError::parse(
                file,
                c.line,
                "delimiter",
                format!(
                    "expected `    -1`, found `{}`",
                    l.chars().take(40).collect::<String>()
                ),
            ));
        }
        // Some writers (pyuff) emit an empty `-1`/`-1` pair: skip repeated delimiters.
        let mut h = String::from("    -1");
        while h.trim() == "-1" {
            h = c.next_line().ok_or_else(|| {
                ReadError::parse(file, c.line, "dataset", "file ends after a delimiter")
            })?;
        }
        let hl = c.line;
        let num_s = field(&h, 0, 6).trim();
        let binary = h
            .as_bytes()
            .get(6)
            .is_some_and(|b| b.eq_ignore_ascii_case(&b'b'));
        let ds = int(file, hl, "dataset number", num_s)?;
        match ds {
            58 => recs.push(read58(&mut c, file, hl, &h, binary)?),
            15 | 2411 => {
                while let Some(a) = dataset_line(&mut c, file, ds)? {
                    let (label, coords) = read_node(&mut c, file, ds, &a)?;
                    nodes.insert(label, coords);
                }
            }
            // Unknown dataset: skip to its closing delimiter.
            _ => while dataset_line(&mut c, file, ds)?.is_some() {},
        }
    }
    Ok((recs, nodes))
}

fn read58(
    c: &mut Cursor,
    file: &str,
    hl: usize,
    h: &str,
    binary: bool,
) -> Result<Uff58, ReadError> {
    let little_endian = if binary {
        Some(binary_byte_order(file, hl, h)?)
    } else {
        None
    };
    let lines = header_records(c, file)?;
    let hd = Header58::parse(file, hl, &lines)?;
    let complex = hd.ord == 5 || hd.ord == 6;
    let per = (if complex { 2 } else { 1 }) + usize::from(hd.even == 0);
    let nvals = hd.npts as usize * per;
    let values: Vec<f64> = match little_endian {
        Some(little) => read_binary_values(c, file, hl, &hd, nvals, little)?,
        None => read_ascii_values(c, file, &hd, nvals)?,
    };
    if values.len() < nvals {
        return Err(ReadError::parse(
            file,
            hl + 7,
            "num_pts",
            format!(
                "{} points declared, {} values found",
                hd.npts,
                values.len() / per
            ),
        ));
    }
    let (mut x, mut data) = (
        Vec::with_capacity(hd.npts as usize),
        Vec::with_capacity(hd.npts as usize),
    );
    for k in 0..hd.npts as usize {
        let s = &values[k * per..(k + 1) * per];
        let (xv, rest) = if hd.even == 1 {
            (hd.xmin + k as f64 * hd.dx, s)
        } else {
            (s[0], &s[1..])
        };
        x.push(xv);
        data.push(if complex {
            Complex64::new(rest[0], rest[1])
        } else {
            Complex64::new(rest[0], 0.0)
        });
    }
    Ok(Uff58 {
        id: hd.id,
        func_type: hd.func_type,
        rsp_node: hd.rsp_node,
        rsp_dir: hd.rsp_dir,
        ref_node: hd.ref_node,
        ref_dir: hd.ref_dir,
        load_case: hd.load_case,
        ord_data_type: hd.ord,
        ordinate_spec_data_type: hd.ord_spec,
        x,
        data,
        line: hl,
    })
}

/// Byte order of a binary (58b) dataset from its header line `h` (true: little-endian);
/// `n_bytes` is checked but advisory (see [`read_binary_values`]).
fn binary_byte_order(file: &str, hl: usize, h: &str) -> Result<bool, ReadError> {
    let bo = int(file, hl, "byte_ordering", field(h, 7, 6))?;
    let nb = int(file, hl, "n_bytes", field(h, 31, 12))?;
    if nb < 0 {
        return Err(ReadError::parse(
            file,
            hl,
            "n_bytes",
            format!("{nb} is negative"),
        ));
    }
    Ok(bo != 2)
}

/// The 11 header records of a dataset 58.
fn header_records(c: &mut Cursor, file: &str) -> Result<Vec<String>, ReadError> {
    let mut lines = Vec::with_capacity(11);
    for _ in 0..11 {
        lines.push(c.next_line().ok_or_else(|| {
            ReadError::parse(
                file,
                c.line,
                "header",
                "dataset 58 header shorter than 11 records",
            )
        })?);
    }
    Ok(lines)
}

/// The fields of a dataset-58 header (records 1..11) that the reader uses.
struct Header58 {
    id: [String; 5],
    func_type: i64,
    load_case: i64,
    rsp_node: i64,
    rsp_dir: i64,
    ref_node: i64,
    ref_dir: i64,
    /// Ordinate data type: 2/4 real single/double, 5/6 complex single/double.
    ord: i64,
    npts: i64,
    /// Abscissa spacing: 1 even (from `xmin`, `dx`), 0 uneven (abscissa with each value).
    even: i64,
    xmin: f64,
    dx: f64,
    ord_spec: i64,
}

impl Header58 {
    /// Parses and checks the header records; `hl` is the 1-based line of the dataset number.
    fn parse(file: &str, hl: usize, lines: &[String]) -> Result<Self, ReadError> {
        let ln = |k: usize| hl + 1 + k;
        let id: [String; 5] = std::array::from_fn(|i| lines[i].trim().to_string());
        let r6 = &lines[5];
        let func_type = int(file, ln(5), "func_type", field(r6, 0, 5))?;
        let load_case = int(file, ln(5), "load_case", field(r6, 20, 10))?;
        let rsp_node = int(file, ln(5), "rsp_node", field(r6, 41, 10))?;
        let rsp_dir = int(file, ln(5), "rsp_dir", field(r6, 51, 4))?;
        let ref_node = int(file, ln(5), "ref_node", field(r6, 66, 10))?;
        let ref_dir = int(file, ln(5), "ref_dir", field(r6, 76, 4))?;
        let r7 = &lines[6];
        let ord = int(file, ln(6), "ord_data_type", field(r7, 0, 10))?;
        let npts = int(file, ln(6), "num_pts", field(r7, 10, 10))?;
        let even = int(file, ln(6), "abscissa_spacing", field(r7, 20, 10))?;
        let xmin = num(file, ln(6), "abscissa_min", field(r7, 30, 13))?;
        let dx = num(file, ln(6), "abscissa_inc", field(r7, 43, 13))?;
        if ![2, 4, 5, 6].contains(&ord) {
            return Err(ReadError::parse(
                file,
                ln(6),
                "ord_data_type",
                format!("{ord} is not 2, 4, 5 or 6"),
            ));
        }
        if !(0..=10_000_000).contains(&npts) {
            return Err(ReadError::parse(
                file,
                ln(6),
                "num_pts",
                format!("{npts} out of range"),
            ));
        }
        if even != 0 && even != 1 {
            return Err(ReadError::parse(
                file,
                ln(6),
                "abscissa_spacing",
                format!("{even} is not 0 or 1"),
            ));
        }
        let ord_spec = int(
            file,
            ln(8),
            "ordinate_spec_data_type",
            field(&lines[8], 0, 10),
        )?;
        Ok(Header58 {
            id,
            func_type,
            load_case,
            rsp_node,
            rsp_dir,
            ref_node,
            ref_dir,
            ord,
            npts,
            even,
            xmin,
            dx,
            ord_spec,
        })
    }
}

/// The `nvals` values of a binary (58b) data block and its closing delimiter.
fn read_binary_values(
    c: &mut Cursor,
    file: &str,
    hl: usize,
    hd: &Header58,
    nvals: usize,
    little: bool,
) -> Result<Vec<f64>, ReadError> {
    let w = if hd.ord == 2 || hd.ord == 5 { 4 } else { 8 };
    let need = nvals * w;
    // n_bytes is advisory: pyuff writes num_pts·8 even for complex doubles (16 bytes per
    // point), so the block length is taken from num_pts and the data type.
    let nb = need;
    if c.pos + nb > c.b.len() {
        return Err(ReadError::parse(
            file,
            hl + 12, // the line after the 11 header records
            "data",
            format!(
                "binary block of {nb} bytes, need {need} for {} points (file has {} left)",
                hd.npts,
                c.b.len() - c.pos
            ),
        ));
    }
    let raw = &c.b[c.pos..c.pos + need];
    c.pos += nb;
    let v = raw
        .chunks_exact(w)
        .map(|ch| {
            if w == 4 {
                let a: [u8; 4] = ch.try_into().unwrap_or([0; 4]);
                (if little {
                    f32::from_le_bytes(a)
                } else {
                    f32::from_be_bytes(a)
                }) as f64
            } else {
                let a: [u8; 8] = ch.try_into().unwrap_or([0; 8]);
                if little {
                    f64::from_le_bytes(a)
                } else {
                    f64::from_be_bytes(a)
                }
            }
        })
        .collect();
    // Binary data is followed by the closing delimiter (possibly after a newline).
    let Some(mut tail) = c.next_line() else {
        return Err(ReadError::parse(
            file,
            c.line,
            "delimiter",
            "binary dataset 58 not closed by -1",
        ));
    };
    if tail.trim().is_empty() {
        tail = c.next_line().unwrap_or_default();
    }
    if tail.trim() != "-1" {
        return Err(ReadError::parse(
            file,
            c.line,
            "delimiter",
            "binary dataset 58 not closed by -1",
        ));
    }
    Ok(v)
}

/// The values of an ASCII data block up to its closing delimiter, in the fixed-width fields
/// of the ordinate type (Fortran `D` exponents accepted).
fn read_ascii_values(
    c: &mut Cursor,
    file: &str,
    hd: &Header58,
    nvals: usize,
) -> Result<Vec<f64>, ReadError> {
    let widths: &[usize] = match (hd.ord, hd.even) {
        (2 | 5, _) => &[13; 6],
        (4 | 6, 1) => &[20; 4],
        (4, _) => &[13, 20, 13, 20],
        _ => &[13, 20, 20],
    };
    let mut v = Vec::with_capacity(nvals);
    loop {
        let Some(l) = c.next_line() else {
            return Err(ReadError::parse(
                file,
                c.line,
                "delimiter",
                "dataset 58 not closed by -1",
            ));
        };
        if l.trim() == "-1" {
            break;
        }
        let dl = c.line;
        let mut at = 0;
        for w in widths {
            let s = field(&l, at, *w);
            at += w;
            if s.trim().is_empty() {
                continue;
            }
            v.push(num(file, dl, "data", &s.replace(['D', 'd'], "e"))?);
        }
    }
    Ok(v)
}

/// Tokens `key=value` of the ID lines (separated by blanks, commas, semicolons or tabs).
fn id_tokens(id: &[String; 5]) -> impl Iterator<Item = (&str, &str)> {
    id.iter()
        .flat_map(|l| l.split([' ', ',', ';', '\t']))
        .filter_map(|t| t.split_once('='))
}

/// Splits `0.8MPa` into (0.8, "mpa").
fn number_unit(v: &str) -> Option<(f64, String)> {
    let v = v.trim();
    let cut = v
        .char_indices()
        .find(|(_, c)| !(c.is_ascii_digit() || matches!(c, '.' | '-' | '+' | 'e' | 'E')))
        .map_or(v.len(), |(i, _)| i);
    // `1e5Pa` splits at `P`; `5e` alone is not a number.
    let (num, unit) = v.split_at(cut);
    num.parse::<f64>()
        .ok()
        .map(|x| (x, unit.trim().to_ascii_lowercase()))
}

/// Pressure (Pa) and speed (m/s) tokens of the ID lines, each with the token's text:
/// `pressure_Pa=…`, `speed_mps=…`, `speed_kmh=…`, or `p=` / `pressure=` with a unit `Pa`,
/// `kPa`, `MPa`, `bar` (a bare number of at least 1000 is Pa) and `v=` / `speed=` with `m/s`,
/// `mps`, `km/h`, `kmh` (a bare number is m/s).
fn id_operating_point(
    id: &[String; 5],
    file: &str,
    line: usize,
) -> Result<(Option<f64>, Option<f64>), ReadError> {
    let (mut p, mut v) = (None, None);
    for (k, val) in id_tokens(id) {
        let key = k.to_ascii_lowercase();
        let bad = |what: &str| ReadError::parse(file, line, k, format!("`{k}={val}`: {what}"));
        match key.as_str() {
            "pressure_pa" | "p" | "pressure" => {
                let (x, unit) = number_unit(val).ok_or_else(|| bad("not a number"))?;
                let unit = if key == "pressure_pa" && unit.is_empty() {
                    "pa".to_string()
                } else {
                    unit
                };
                let pa = match unit.as_str() {
                    "pa" => x,
                    "kpa" => x * 1e3,
                    "mpa" => x * 1e6,
                    "bar" => x * 1e5,
                    "" if x >= 1e3 => x,
                    "" => return Err(bad("no unit (Pa, kPa, MPa, bar)")),
                    u => return Err(bad(&format!("unknown pressure unit `{u}`"))),
                };
                p = Some(pa);
            }
            "speed_mps" | "speed_kmh" | "v" | "speed" => {
                let (x, unit) = number_unit(val).ok_or_else(|| bad("not a number"))?;
                let unit = match (key.as_str(), unit.as_str()) {
                    ("speed_kmh", "") => "km/h".to_string(),
                    (_, u) => u.to_string(),
                };
                let mps = match unit.as_str() {
                    "" | "m/s" | "mps" => x,
                    "km/h" | "kmh" | "kph" => x / 3.6,
                    u => return Err(bad(&format!("unknown speed unit `{u}`"))),
                };
                v = Some(mps);
            }
            _ => {}
        }
    }
    Ok((p, v))
}

/// What a UFF direction code measures.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Axis {
    Radial,
    Tangential,
    /// Global X and Z: the tire plane.
    X,
    Z,
    /// Out of the tire plane, or declared `ignore`: not used by the planar model.
    Skip,
}

/// The direction-code convention of a file (see [`Sidecar::uff_directions`]).
fn direction_axis(
    code: i64,
    cartesian: bool,
    sc: Option<&Sidecar>,
    file: &str,
    line: usize,
    field: &str,
) -> Result<(Axis, f64), ReadError> {
    let sign = if code < 0 { -1.0 } else { 1.0 };
    if let Some(m) = sc.and_then(|s| s.uff_direction_codes.get(&code.abs().to_string())) {
        let axis = match m.trim().to_ascii_lowercase().as_str() {
            "radial" => Axis::Radial,
            "tangential" => Axis::Tangential,
            "x" => Axis::X,
            "z" => Axis::Z,
            "y" | "ignore" => Axis::Skip,
            other => {
                return Err(ReadError::parse(
                    file,
                    line,
                    field,
                    format!(
                        "sidecar uff_direction_codes.{}: `{other}` is not radial|tangential|x|y|z|ignore",
                        code.abs()
                    ),
                ));
            }
        };
        return Ok((axis, sign));
    }
    let axis = match (cartesian, code.abs()) {
        (false, 1) => Axis::Radial,
        (false, 2) => Axis::Tangential,
        (true, 1) => Axis::X,
        (true, 2) => Axis::Skip,
        (true, 3) => Axis::Z,
        // Rotations (4-6) carry no planar translation.
        (true, 4..=6) => Axis::Skip,
        _ => {
            return Err(ReadError::parse(
                file,
                line,
                field,
                format!(
                    "direction {code} is not ±1 (radial) or ±2 (tangential) of the cylindrical convention; give `uff_directions = \"cartesian\"` or `[uff_direction_codes]` in the sidecar"
                ),
            ));
        }
    };
    Ok((axis, sign))
}

/// Ring and angle (degrees) of a node: sidecar `[nodes.N]`, else its dataset 15/2411
/// coordinates in the tire plane X-Z.
fn node_geometry(
    node: i64,
    nodes: &NodeMap,
    sc: Option<&Sidecar>,
    file: &str,
    line: usize,
    field: &str,
) -> Result<(Ring, f64), ReadError> {
    if let Some(ns) = sc.and_then(|s| s.nodes.get(&node.to_string())) {
        let ring = parse_ring(&ns.ring).ok_or_else(|| {
            ReadError::parse(
                file,
                line,
                field,
                format!("sidecar node {node}: unknown ring `{}`", ns.ring),
            )
        })?;
        return Ok((ring, ns.angle_deg));
    }
    if let Some(xyz) = nodes.get(&node) {
        let rmax = nodes.values().map(|p| p[0].hypot(p[2])).fold(0.0, f64::max);
        let r = xyz[0].hypot(xyz[2]);
        let ring = if r >= 0.95 * rmax {
            Ring::Belt
        } else {
            Ring::Sidewall
        };
        return Ok((ring, xyz[2].atan2(xyz[0]).to_degrees()));
    }
    Err(ReadError::parse(
        file,
        line,
        field,
        format!(
            "node {node} has no angle: give [nodes.{node}] in the sidecar or a dataset 15/2411"
        ),
    ))
}

/// A global direction counts as radial or tangential at angle φ when its other component is
/// below this (0.06°): a sensor along X at φ = 0 is radial.
const ALIGNED: f64 = 1e-3;

/// (radial, tangential) components of the unit vector along `axis` at angle φ (degrees):
/// e_r = (cos φ, sin φ), e_θ = (−sin φ, cos φ) in (X, Z).
fn cyl_components(axis: Axis, angle_deg: f64) -> (f64, f64) {
    let (sn, cs) = angle_deg.to_radians().sin_cos();
    match axis {
        Axis::X => (cs, -sn),
        Axis::Z => (sn, cs),
        Axis::Radial => (1.0, 0.0),
        Axis::Tangential => (0.0, 1.0),
        Axis::Skip => (0.0, 0.0),
    }
}

/// Parses a UFF file's bytes into an FRF set (all datasets 58 on one frequency axis).
pub fn parse_uff(bytes: &[u8], file: &str, sc: Option<&Sidecar>) -> Result<FrfSet, ReadError> {
    parse_uff_with_notes(bytes, file, sc).map(|(s, _)| s)
}

/// One dataset 58 after decoding, before the Cartesian components are combined.
struct Decoded {
    line: usize,
    rsp_node: i64,
    rsp_ring: Ring,
    rsp_angle: f64,
    rsp_axis: Axis,
    ref_point: Point,
    /// (node, direction code) of the reference.
    ref_key: (i64, i64),
    rsp_dir: i64,
    quantity: Quantity,
    pressure_pa: f64,
    speed_mps: f64,
    data: Vec<Complex64>,
}

impl Decoded {
    /// Channel name: response node, `dir` tag, reference node and direction code.
    fn channel_name(&self, dir: &str) -> String {
        format!(
            "n{}{dir}_n{}d{}",
            self.rsp_node, self.ref_key.0, self.ref_key.1
        )
    }

    /// Channel description with the response along `direction` at this dataset's node.
    fn channel(&self, direction: Direction, name: String) -> ChannelMeta {
        ChannelMeta {
            name,
            response: Point {
                ring: self.rsp_ring,
                direction,
                angle_deg: self.rsp_angle,
            },
            reference: self.ref_point,
            quantity: self.quantity,
            pressure_pa: self.pressure_pa,
            speed_mps: self.speed_mps,
        }
    }
}

/// [`parse_uff`], plus notes on what was not used (datasets out of the tire plane).
///
/// Operating point per dataset: ID-line tokens (`id_operating_point`), else the sidecar
/// `[load_cases.<record 6 load case>]`, else the sidecar defaults; several load cases without
/// a per-case operating point are an error (they would be merged silently). Directions: see
/// [`Sidecar::uff_directions`]; global X/Z responses at a node are resolved into radial and
/// tangential with the node angle (u_r = cos φ u_x + sin φ u_z, u_θ = −sin φ u_x + cos φ u_z),
/// which needs both X and Z unless the one given is aligned with e_r or e_θ; a global
/// reference must be aligned.
pub fn parse_uff_with_notes(
    bytes: &[u8],
    file: &str,
    sc: Option<&Sidecar>,
) -> Result<(FrfSet, Vec<String>), ReadError> {
    let (recs, nodes) = parse_uff_records(bytes, file)?;
    if recs.is_empty() {
        return Err(ReadError::parse(
            file,
            0,
            "dataset 58",
            "no dataset 58 in the file",
        ));
    }
    let cartesian = cartesian_directions(&recs, file, sc)?;
    let load_cases: std::collections::BTreeSet<i64> = recs.iter().map(|r| r.load_case).collect();
    let mut notes = Vec::new();
    let freq = recs[0].x.clone();
    let mut prev = Vec::new();
    for f in &freq {
        check_axis(file, recs[0].line + 6, "abscissa", *f, &prev)?;
        prev.push(*f);
    }
    let ctx = DecodeContext {
        file,
        sc,
        nodes: &nodes,
        cartesian,
        load_cases: load_cases.len(),
        freq: &freq,
    };
    let mut dec: Vec<Decoded> = Vec::new();
    let mut skipped = 0usize;
    for r in &recs {
        match decode_record(r, &ctx)? {
            Some(d) => dec.push(d),
            None => skipped += 1,
        }
    }
    if skipped > 0 {
        notes.push(format!(
            "{file}: {skipped} dataset(s) 58 out of the tire plane (global Y, rotations, or mapped to `ignore`) not used"
        ));
    }
    let (channels, data) = cylindrical_channels(&dec, freq.len(), file)?;
    if channels.is_empty() {
        return Err(ReadError::parse(
            file,
            0,
            "dataset 58",
            "no dataset 58 in the tire plane",
        ));
    }
    Ok((
        FrfSet {
            freq_hz: freq,
            channels,
            data,
        },
        notes,
    ))
}

/// Whether the direction codes are global Cartesian: the sidecar's `uff_directions`, else
/// true when any dataset uses direction ±3 (global Z).
fn cartesian_directions(
    recs: &[Uff58],
    file: &str,
    sc: Option<&Sidecar>,
) -> Result<bool, ReadError> {
    Ok(match sc.and_then(|s| s.uff_directions.as_deref()) {
        Some(m) => match m.trim().to_ascii_lowercase().as_str() {
            "cartesian" | "global" => true,
            "cylindrical" => false,
            other => {
                let f = sc.map_or(file.to_string(), |s| s.file.clone());
                let line = sc.map_or(0, |s| line_of(&s.text, "uff_directions"));
                return Err(ReadError::parse(
                    &f,
                    line,
                    "uff_directions",
                    format!("`{other}` is not cylindrical|cartesian"),
                ));
            }
        },
        None => recs
            .iter()
            .any(|r| r.rsp_dir.abs() == 3 || r.ref_dir.abs() == 3),
    })
}

/// What decoding a dataset 58 needs from the file as a whole.
struct DecodeContext<'a> {
    file: &'a str,
    sc: Option<&'a Sidecar>,
    nodes: &'a NodeMap,
    cartesian: bool,
    /// Number of distinct record-6 load cases in the file.
    load_cases: usize,
    /// The frequency axis of the first dataset 58 (Hz).
    freq: &'a [f64],
}

/// Decodes one dataset 58: nodes, directions and sign, quantity and operating point;
/// `None` when it is out of the tire plane.
fn decode_record(r: &Uff58, ctx: &DecodeContext) -> Result<Option<Decoded>, ReadError> {
    let (file, sc, freq) = (ctx.file, ctx.sc, ctx.freq);
    let l6 = r.line + 6;
    if r.x.len() != freq.len()
        || r.x
            .iter()
            .zip(freq)
            .any(|(a, b)| (a - b).abs() > 1e-9 * b.abs().max(1.0))
    {
        return Err(ReadError::parse(
            file,
            r.line + 7,
            "abscissa",
            "frequency axis differs from the first dataset 58",
        ));
    }
    let (rsp_axis, s1) = direction_axis(r.rsp_dir, ctx.cartesian, sc, file, l6, "rsp_dir")?;
    let (ref_axis, s2) = direction_axis(r.ref_dir, ctx.cartesian, sc, file, l6, "ref_dir")?;
    if rsp_axis == Axis::Skip || ref_axis == Axis::Skip {
        return Ok(None);
    }
    let (rsp_ring, rsp_angle) = node_geometry(r.rsp_node, ctx.nodes, sc, file, l6, "rsp_node")?;
    let (ref_ring, ref_angle) = node_geometry(r.ref_node, ctx.nodes, sc, file, l6, "ref_node")?;
    // The reference must be along e_r or e_θ at its node.
    let (cr, ct) = cyl_components(ref_axis, ref_angle);
    let (ref_dir, s3) = if ct.abs() < ALIGNED {
        (Direction::Radial, cr.signum())
    } else if cr.abs() < ALIGNED {
        (Direction::Tangential, ct.signum())
    } else {
        return Err(ReadError::parse(
            file,
            l6,
            "ref_dir",
            format!(
                "reference node {} at {ref_angle:.3}° along a global axis that is neither radial nor tangential there",
                r.ref_node
            ),
        ));
    };
    let ref_point = Point {
        ring: ref_ring,
        direction: ref_dir,
        angle_deg: ref_angle,
    };
    let quantity = record_quantity(r, file, sc)?;
    let (pressure_pa, speed_mps) = record_operating_point(r, ctx)?;
    if let Some(k) = r
        .data
        .iter()
        .position(|v| !v.re.is_finite() || !v.im.is_finite())
    {
        return Err(ReadError::parse(
            file,
            r.line + 12,
            "data",
            format!("value {k} is not finite"),
        ));
    }
    let sign = s1 * s2 * s3;
    Ok(Some(Decoded {
        line: l6,
        rsp_node: r.rsp_node,
        rsp_ring,
        rsp_angle,
        rsp_axis,
        ref_point,
        ref_key: (r.ref_node, r.ref_dir),
        rsp_dir: r.rsp_dir,
        quantity,
        pressure_pa,
        speed_mps,
        data: r.data.iter().map(|v| v * sign).collect(),
    }))
}

/// The FRF quantity from the ordinate specific data type, else the sidecar `quantity`.
fn record_quantity(r: &Uff58, file: &str, sc: Option<&Sidecar>) -> Result<Quantity, ReadError> {
    Ok(match r.ordinate_spec_data_type {
        8 => Quantity::Receptance,
        11 => Quantity::Mobility,
        12 => Quantity::Accelerance,
        other => match sc.and_then(|s| s.quantity.as_deref()) {
            Some(q) => Quantity::parse(q).ok_or_else(|| {
                ReadError::parse(
                    file,
                    r.line + 9,
                    "quantity",
                    format!("unknown unit `{q}` in the sidecar"),
                )
            })?,
            None => {
                return Err(ReadError::parse(
                    file,
                    r.line + 9,
                    "ordinate_spec_data_type",
                    format!("unknown unit: {other} (need 8, 11, 12 or a sidecar quantity)"),
                ));
            }
        },
    })
}

/// (pressure in Pa, speed in m/s) of a dataset: ID-line tokens, else the sidecar's
/// `[load_cases.<load case>]`, else the sidecar defaults (speed 0 when none).
fn record_operating_point(r: &Uff58, ctx: &DecodeContext) -> Result<(f64, f64), ReadError> {
    let (file, sc) = (ctx.file, ctx.sc);
    let l6 = r.line + 6;
    let (tok_p, tok_v) = id_operating_point(&r.id, file, r.line + 1)?;
    let lc = sc.and_then(|s| s.load_cases.get(&r.load_case.to_string()));
    let pressure_pa = match tok_p.or(lc.map(|l| l.pressure_pa)) {
        Some(p) => p,
        None if ctx.load_cases > 1 => {
            return Err(ReadError::parse(
                file,
                l6,
                "load_case",
                format!(
                    "{} load cases in the file but no pressure for load case {}: give p=… on the ID lines or [load_cases.{}] in the sidecar",
                    ctx.load_cases, r.load_case, r.load_case
                ),
            ));
        }
        None => sc.and_then(|s| s.pressure_pa).ok_or_else(|| {
            ReadError::parse(
                file,
                r.line + 1,
                "pressure_Pa",
                "no pressure (pressure_Pa=… or p=…MPa) on the ID lines, nor in the sidecar",
            )
        })?,
    };
    if !(pressure_pa >= 0.0) || !pressure_pa.is_finite() {
        return Err(ReadError::parse(
            file,
            r.line + 1,
            "pressure_Pa",
            format!("{pressure_pa} is not a non-negative number"),
        ));
    }
    let speed_mps = tok_v
        .or(lc.map(|l| l.speed_mps))
        .or(sc.and_then(|s| s.speed_mps))
        .unwrap_or(0.0);
    if !speed_mps.is_finite() {
        return Err(ReadError::parse(
            file,
            r.line + 1,
            "speed_mps",
            "not finite",
        ));
    }
    Ok((pressure_pa, speed_mps))
}

/// Channels in the order of the datasets: radial/tangential responses as they are, global
/// X/Z responses combined per node, reference and operating point ([`resolve_global`]).
fn cylindrical_channels(
    dec: &[Decoded],
    n_freq: usize,
    file: &str,
) -> Result<(Vec<ChannelMeta>, Vec<Vec<Complex64>>), ReadError> {
    let mut channels = Vec::new();
    let mut data = Vec::new();
    let mut done = vec![false; dec.len()];
    for i in 0..dec.len() {
        if done[i] {
            continue;
        }
        let d = &dec[i];
        match d.rsp_axis {
            Axis::Radial | Axis::Tangential => {
                done[i] = true;
                let dir = if d.rsp_axis == Axis::Radial {
                    Direction::Radial
                } else {
                    Direction::Tangential
                };
                channels.push(d.channel(dir, d.channel_name(&format!("d{}", d.rsp_dir))));
                data.push(d.data.clone());
            }
            Axis::X | Axis::Z => {
                for (meta, v) in resolve_global(dec, i, &mut done, n_freq, file)? {
                    channels.push(meta);
                    data.push(v);
                }
            }
            Axis::Skip => unreachable!("skipped above"),
        }
    }
    Ok((channels, data))
}

/// The radial and tangential channels of the global X/Z response `dec[i]` and its partner
/// component (same response node, reference, quantity and operating point), both marked
/// `done`: H_dir = c_x H_x + c_z H_z with the node angle; a component whose weight is below
/// [`ALIGNED`] is not needed. An error when neither direction can be formed.
fn resolve_global(
    dec: &[Decoded],
    i: usize,
    done: &mut [bool],
    n_freq: usize,
    file: &str,
) -> Result<Vec<(ChannelMeta, Vec<Complex64>)>, ReadError> {
    let d = &dec[i];
    let group: Vec<usize> = (i..dec.len())
        .filter(|&j| {
            let e = &dec[j];
            !done[j]
                && matches!(e.rsp_axis, Axis::X | Axis::Z)
                && e.rsp_node == d.rsp_node
                && e.ref_key == d.ref_key
                && e.quantity == d.quantity
                && e.pressure_pa == d.pressure_pa
                && e.speed_mps == d.speed_mps
        })
        .collect();
    let x = group.iter().copied().find(|&j| dec[j].rsp_axis == Axis::X);
    let z = group.iter().copied().find(|&j| dec[j].rsp_axis == Axis::Z);
    for j in [x, z].into_iter().flatten() {
        done[j] = true;
    }
    let (sn, cs) = d.rsp_angle.to_radians().sin_cos();
    let mut made = Vec::new();
    for (dir, cx, cz, tag) in [
        (Direction::Radial, cs, sn, "r"),
        (Direction::Tangential, -sn, cs, "t"),
    ] {
        let hx = if cx.abs() < ALIGNED {
            Some(None)
        } else {
            x.map(Some)
        };
        let hz = if cz.abs() < ALIGNED {
            Some(None)
        } else {
            z.map(Some)
        };
        let (Some(hx), Some(hz)) = (hx, hz) else {
            continue;
        };
        let v: Vec<Complex64> = (0..n_freq)
            .map(|k| {
                hx.map_or(Complex64::default(), |j| dec[j].data[k] * cx)
                    + hz.map_or(Complex64::default(), |j| dec[j].data[k] * cz)
            })
            .collect();
        made.push((d.channel(dir, d.channel_name(tag)), v));
    }
    if made.is_empty() {
        return Err(ReadError::parse(
            file,
            d.line,
            "rsp_dir",
            format!(
                "node {} at {:.3}° measured along global {} only: radial and tangential need both X and Z there",
                d.rsp_node,
                d.rsp_angle,
                if x.is_some() { "X" } else { "Z" }
            ),
        ));
    }
    Ok(made)
}

/// Reads a UFF file, with its sidecar if one exists ([`Sidecar::locate`]).
pub fn read_uff(path: &Path) -> Result<FrfSet, ReadError> {
    read_uff_with_notes(path).map(|(s, _)| s)
}

/// [`read_uff`] with the notes of [`parse_uff_with_notes`].
pub fn read_uff_with_notes(path: &Path) -> Result<(FrfSet, Vec<String>), ReadError> {
    let file = path.display().to_string();
    let bytes = std::fs::read(path).map_err(|e| ReadError::Io {
        file: file.clone(),
        source: e,
    })?;
    let sc = match Sidecar::locate(path) {
        Some(p) => Some(Sidecar::from_file(&p)?),
        None => None,
    };
    parse_uff_with_notes(&bytes, &file, sc.as_ref())
}

/// Writes an ASCII UFF file: dataset 2411 nodes (belt at radius 1, sidewall at 0.8, tire plane
/// X-Z) and one dataset 58 per channel (complex double, even abscissa; pyuff's layout), with
/// `pressure_Pa=… speed_mps=…` on ID line 4.
pub fn write_uff_ascii(set: &FrfSet) -> String {
    let mut pts: Vec<Point> = Vec::new();
    let idx = |pts: &mut Vec<Point>, p: &Point| -> i64 {
        let key = Point {
            direction: Direction::Radial,
            ..*p
        };
        if let Some(i) = pts
            .iter()
            .position(|q| q.ring == key.ring && (q.angle_deg - key.angle_deg).abs() < 1e-12)
        {
            return i as i64 + 1;
        }
        pts.push(key);
        pts.len() as i64
    };
    let mut ids = Vec::new();
    for c in &set.channels {
        ids.push((idx(&mut pts, &c.response), idx(&mut pts, &c.reference)));
    }
    let mut s = String::new();
    s.push_str("    -1\n  2411\n");
    for (i, p) in pts.iter().enumerate() {
        let r = if p.ring == Ring::Belt { 1.0 } else { 0.8 };
        let a = p.angle_deg.to_radians();
        let _ = writeln!(s, "{:10}{:10}{:10}{:10}", i + 1, 0, 0, 0);
        let _ = writeln!(
            s,
            "{:25.16E}{:25.16E}{:25.16E}",
            r * a.cos(),
            0.0,
            r * a.sin()
        );
    }
    s.push_str("    -1\n");
    let dir = |d: Direction| if d == Direction::Radial { 1 } else { 2 };
    for (c, ((rn, fnode), row)) in set.channels.iter().zip(ids.iter().zip(&set.data)) {
        let spec = match c.quantity {
            Quantity::Receptance => 8,
            Quantity::Mobility => 11,
            Quantity::Accelerance => 12,
        };
        s.push_str("    -1\n    58\n");
        let _ = writeln!(s, "{:<80}", c.name);
        let _ = writeln!(s, "{:<80}", "ringtire-ident");
        let _ = writeln!(s, "{:<80}", "NONE");
        let _ = writeln!(
            s,
            "{:<80}",
            format!(
                "pressure_Pa={:?} speed_mps={:?}",
                c.pressure_pa, c.speed_mps
            )
        );
        let _ = writeln!(s, "{:<80}", "NONE");
        let _ = writeln!(
            s,
            "{:5}{:10}{:5}{:10} {:>10}{:10}{:4} {:>10}{:10}{:4}",
            4,
            1,
            1,
            0,
            "NONE",
            rn,
            dir(c.response.direction),
            "NONE",
            fnode,
            dir(c.reference.direction)
        );
        let f0 = set.freq_hz[0];
        let df = set.df();
        let _ = writeln!(
            s,
            "{:10}{:10}{:10}{}{}{}",
            6,
            set.freq_hz.len(),
            1,
            e13(f0),
            e13(df),
            e13(0.0)
        );
        let _ = writeln!(
            s,
            "{:10}{:5}{:5}{:5} {:<20} {:<20}",
            18, 0, 0, 0, "Frequency", "Hz"
        );
        let _ = writeln!(
            s,
            "{:10}{:5}{:5}{:5} {:<20} {:<20}",
            spec, 1, 0, 0, "Response", "SI"
        );
        let _ = writeln!(
            s,
            "{:10}{:5}{:5}{:5} {:<20} {:<20}",
            13, 0, 1, 0, "Force", "N"
        );
        let _ = writeln!(
            s,
            "{:10}{:5}{:5}{:5} {:<20} {:<20}",
            0, 0, 0, 0, "NONE", "NONE"
        );
        let vals: Vec<f64> = row.iter().flat_map(|v| [v.re, v.im]).collect();
        for chunk in vals.chunks(4) {
            for v in chunk {
                let _ = write!(s, "{:>20}", format!("{v:.11E}").replace('E', "e"));
            }
            s.push('\n');
        }
        s.push_str("    -1\n");
    }
    s
}

/// %13.5e-like field with full precision would overflow 13 columns, so the abscissa uses
/// 13 characters `d.ddddde±XX` exactly as pyuff writes it.
fn e13(v: f64) -> String {
    let t = format!("{v:.5e}");
    // Rust writes 1.95312e-1; UFF wants 1.95312e-01.
    let (m, e) = t.split_once('e').unwrap_or((&t, "0"));
    let ev: i32 = e.parse().unwrap_or(0);
    format!(
        "{:>13}",
        format!("{m}e{}{:02}", if ev < 0 { '-' } else { '+' }, ev.abs())
    )
}
