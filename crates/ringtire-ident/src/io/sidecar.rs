//! The sidecar TOML that gives FRF and time-series channels their meaning (FORMATS.md).

use crate::error::ReadError;
use crate::frf::{Direction, Point, Quantity, Ring};
use serde::Deserialize;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// A point as written in the sidecar.
#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct PointSpec {
    pub ring: String,
    pub direction: String,
    pub angle_deg: f64,
}

/// (quantity, pressure_Pa, speed_mps, excitation) of a channel, each if given.
pub(crate) type ChannelCommon = (Option<Quantity>, Option<f64>, Option<f64>, Option<Point>);

/// Per-channel entry `[channels.<name>]`.
#[derive(Debug, Clone, Deserialize, PartialEq, Default)]
#[serde(deny_unknown_fields)]
pub struct ChannelSpec {
    pub ring: Option<String>,
    pub direction: Option<String>,
    pub angle_deg: Option<f64>,
    pub excitation: Option<PointSpec>,
    pub quantity: Option<String>,
    #[serde(rename = "pressure_Pa")]
    pub pressure_pa: Option<f64>,
    pub speed_mps: Option<f64>,
}

/// UFF node entry `[nodes.<number>]`.
#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct NodeSpec {
    pub ring: String,
    pub angle_deg: f64,
}

/// UFF load case entry `[load_cases.<id>]`: the operating point of every dataset 58 whose
/// record 6 load case is `<id>`.
#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct LoadCaseSpec {
    #[serde(rename = "pressure_Pa")]
    pub pressure_pa: f64,
    #[serde(default)]
    pub speed_mps: f64,
}

/// The sidecar file. Top-level keys are defaults for every channel.
#[derive(Debug, Clone, Deserialize, PartialEq, Default)]
#[serde(deny_unknown_fields)]
pub struct Sidecar {
    #[serde(rename = "pressure_Pa")]
    pub pressure_pa: Option<f64>,
    pub speed_mps: Option<f64>,
    pub quantity: Option<String>,
    pub excitation: Option<PointSpec>,
    #[serde(default)]
    pub channels: BTreeMap<String, ChannelSpec>,
    #[serde(default)]
    pub nodes: BTreeMap<String, NodeSpec>,
    /// UFF only: operating point per load case.
    #[serde(default)]
    pub load_cases: BTreeMap<String, LoadCaseSpec>,
    /// UFF only: `cylindrical` (code 1 radial, 2 tangential per node) or `cartesian` (1 X,
    /// 2 Y, 3 Z of the global frame, tire plane X-Z); default: cartesian when a code ±3
    /// occurs, else cylindrical.
    pub uff_directions: Option<String>,
    /// UFF only: meaning of each direction code, overriding `uff_directions`:
    /// `"<code>" = "radial" | "tangential" | "x" | "y" | "z" | "ignore"` (a negative code
    /// flips the sign of the mapped direction).
    #[serde(default)]
    pub uff_direction_codes: BTreeMap<String, String>,
    /// Source text and file name, for error lines.
    #[serde(skip)]
    pub(crate) text: String,
    #[serde(skip)]
    pub(crate) file: String,
}

/// 1-based line of the first occurrence of `needle` (0 if absent).
pub(crate) fn line_of(text: &str, needle: &str) -> usize {
    text.lines()
        .position(|l| l.contains(needle))
        .map(|i| i + 1)
        .unwrap_or(0)
}

impl Sidecar {
    /// Parses sidecar text; `file` names it in errors.
    pub fn from_str(text: &str, file: &str) -> Result<Self, ReadError> {
        let mut s: Sidecar = toml::from_str(text).map_err(|e| {
            let line = e
                .span()
                .map(|sp| text[..sp.start.min(text.len())].matches('\n').count() + 1)
                .unwrap_or(0);
            ReadError::parse(file, line, "toml", e.message().to_string())
        })?;
        s.text = text.to_string();
        s.file = file.to_string();
        for (key, v) in [("pressure_Pa", s.pressure_pa), ("speed_mps", s.speed_mps)] {
            if let Some(v) = v {
                check_value(&s, key, key, v, key == "pressure_Pa")?;
            }
        }
        for (id, lc) in &s.load_cases {
            for (key, v) in [("pressure_Pa", lc.pressure_pa), ("speed_mps", lc.speed_mps)] {
                check_value(
                    &s,
                    &format!("[load_cases.{id}]"),
                    &format!("load_cases.{id}.{key}"),
                    v,
                    key == "pressure_Pa",
                )?;
            }
        }
        for (name, c) in &s.channels {
            for (key, v) in [("pressure_Pa", c.pressure_pa), ("speed_mps", c.speed_mps)] {
                if let Some(v) = v {
                    check_value(
                        &s,
                        &format!("[channels.{name}]"),
                        &format!("channels.{name}.{key}"),
                        v,
                        key == "pressure_Pa",
                    )?;
                }
            }
        }
        Ok(s)
    }

    /// Reads `path`.
    pub fn from_file(path: &Path) -> Result<Self, ReadError> {
        let file = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|e| ReadError::Io {
            file: file.clone(),
            source: e,
        })?;
        Self::from_str(&text, &file)
    }

    /// The sidecar of a data file: `<file>.toml` (e.g. `frf.csv.toml`), else the file name with
    /// its extension replaced (`frf.toml`). None if neither exists.
    pub fn locate(data_file: &Path) -> Option<PathBuf> {
        let mut a = data_file.as_os_str().to_owned();
        a.push(".toml");
        let a = PathBuf::from(a);
        if a.exists() {
            return Some(a);
        }
        let b = data_file.with_extension("toml");
        (b.exists() && b != data_file).then_some(b)
    }

    pub(crate) fn err(&self, needle: &str, field: &str, reason: impl Into<String>) -> ReadError {
        ReadError::parse(&self.file, line_of(&self.text, needle), field, reason)
    }

    /// Parses a point spec.
    pub(crate) fn point(
        &self,
        p: &PointSpec,
        needle: &str,
        field: &str,
    ) -> Result<Point, ReadError> {
        let ring = parse_ring(&p.ring).ok_or_else(|| {
            self.err(
                needle,
                &format!("{field}.ring"),
                format!("unknown ring `{}` (belt|sidewall)", p.ring),
            )
        })?;
        let direction = parse_direction(&p.direction).ok_or_else(|| {
            self.err(
                needle,
                &format!("{field}.direction"),
                format!("unknown direction `{}` (radial|tangential)", p.direction),
            )
        })?;
        if !p.angle_deg.is_finite() {
            return Err(self.err(needle, &format!("{field}.angle_deg"), "not finite"));
        }
        Ok(Point {
            ring,
            direction,
            angle_deg: p.angle_deg,
        })
    }

    /// Quantity, pressure, speed and excitation of a channel (channel entry, then defaults).
    pub(crate) fn channel_common(&self, name: &str) -> Result<ChannelCommon, ReadError> {
        let c = self.channels.get(name).cloned().unwrap_or_default();
        let needle = format!("[channels.{name}]");
        let q = match c.quantity.as_ref().or(self.quantity.as_ref()) {
            Some(s) => Some(Quantity::parse(s).ok_or_else(|| {
                self.err(
                    &needle,
                    "quantity",
                    format!("unknown unit/quantity `{s}` (accelerance|mobility|receptance)"),
                )
            })?),
            None => None,
        };
        let exc = match c.excitation.as_ref() {
            Some(p) => Some(self.point(p, &needle, &format!("channels.{name}.excitation"))?),
            None => match self.excitation.as_ref() {
                Some(p) => Some(self.point(p, "excitation", "excitation")?),
                None => None,
            },
        };
        Ok((
            q,
            c.pressure_pa.or(self.pressure_pa),
            c.speed_mps.or(self.speed_mps),
            exc,
        ))
    }

    /// Full response point of a channel from `[channels.<name>]`.
    pub(crate) fn channel_point(&self, name: &str) -> Result<Option<Point>, ReadError> {
        let Some(c) = self.channels.get(name) else {
            return Ok(None);
        };
        let needle = format!("[channels.{name}]");
        match (&c.ring, &c.direction, c.angle_deg) {
            (Some(r), Some(d), Some(a)) => Ok(Some(self.point(
                &PointSpec {
                    ring: r.clone(),
                    direction: d.clone(),
                    angle_deg: a,
                },
                &needle,
                &format!("channels.{name}"),
            )?)),
            (None, None, None) => Ok(None),
            _ => Err(self.err(
                &needle,
                &format!("channels.{name}"),
                "give all of ring, direction and angle_deg",
            )),
        }
    }
}

fn check_value(
    s: &Sidecar,
    needle: &str,
    field: &str,
    v: f64,
    pressure: bool,
) -> Result<(), ReadError> {
    if !v.is_finite() || (pressure && v < 0.0) {
        return Err(s.err(
            needle,
            field,
            format!(
                "{v} is not a finite{} number",
                if pressure { " non-negative" } else { "" }
            ),
        ));
    }
    Ok(())
}

pub(crate) fn parse_ring(s: &str) -> Option<Ring> {
    match s.trim().to_ascii_lowercase().as_str() {
        "belt" => Some(Ring::Belt),
        "sidewall" => Some(Ring::Sidewall),
        _ => None,
    }
}

pub(crate) fn parse_direction(s: &str) -> Option<Direction> {
    match s.trim().to_ascii_lowercase().as_str() {
        "radial" => Some(Direction::Radial),
        "tangential" => Some(Direction::Tangential),
        _ => None,
    }
}
