//! Hammer FRFs from the generator's modes: receptance at belt and sidewall radial sensors for a
//! radial hammer blow on the belt, as the modal sum
//! H_ij(ω) = Σ_r φ_ir φ_jr / (ω_r² − ω² + 2iζ_r ω_r ω) (φ mass-normalised, modal damping ζ_r of
//! [`crate::case::damping_ratio`]), written as Universal File Format dataset 58 (ASCII, complex
//! double, even abscissa) with the node geometry in dataset 15.
//!
//! UFF conventions used: direction 1 = radial (outward) in each node's cylindrical system;
//! nodes in the tyre plane X-Z at φ = station angle, belt nodes at radius R and sidewall nodes at
//! 0.8 R (a reader tells the rings apart by radius); the inflation pressure as
//! `pressure_Pa=<value> speed_mps=0` on ID line 4.

use num_complex::Complex64;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

use crate::case::{Case, damping_ratio};
use crate::ring::{FdMode, System, solve};

/// Ring of a sensor or of the drive point.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SensorRing {
    Belt,
    Sidewall,
}

/// A radial sensor (or drive point) at a station of the grid.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Sensor {
    pub ring: SensorRing,
    pub station: usize,
}

impl Sensor {
    fn dof(&self, sys: &System) -> usize {
        match self.ring {
            SensorRing::Belt => sys.belt_radial(self.station),
            SensorRing::Sidewall => sys.side_radial(self.station),
        }
    }
    /// UFF node label: belt stations 1.., sidewall stations 1001...
    pub fn node(&self) -> i64 {
        match self.ring {
            SensorRing::Belt => 1 + self.station as i64,
            SensorRing::Sidewall => 1001 + self.station as i64,
        }
    }
}

/// One FRF channel: response, reference (the hammer), pressure.
#[derive(Clone, Debug, PartialEq)]
pub struct Channel {
    pub response: Sensor,
    pub reference: Sensor,
    pub pressure_pa: f64,
    /// Receptance, m/N, at every line of [`FrfData::freq_hz`].
    pub data: Vec<Complex64>,
}

/// A set of FRFs on one frequency axis.
#[derive(Clone, Debug, PartialEq)]
pub struct FrfData {
    pub freq_hz: Vec<f64>,
    /// Number of grid stations (for the node angles).
    pub stations: usize,
    /// Belt radius, m (for the node coordinates).
    pub radius_m: f64,
    pub channels: Vec<Channel>,
}

/// Receptance between two DOFs from a set of modes of their system (mass-normalised shapes).
pub fn receptance(modes: &[FdMode], resp: usize, refr: usize, freq_hz: &[f64]) -> Vec<Complex64> {
    let two_pi = 2.0 * std::f64::consts::PI;
    freq_hz
        .iter()
        .map(|&f| {
            let w = two_pi * f;
            modes
                .iter()
                .filter(|m| m.freq_hz > 1e-3)
                .map(|m| {
                    let wr = two_pi * m.freq_hz;
                    let z = damping_ratio(m.freq_hz);
                    let num = m.shape[resp] * m.shape[refr];
                    Complex64::new(num, 0.0) / Complex64::new(wr * wr - w * w, 2.0 * z * wr * w)
                })
                .sum()
        })
        .collect()
}

/// The hammer test of a case: at every pressure, `sensors_per_ring` equally spaced radial
/// sensors on the belt and on the sidewall, the drive point at belt station 0, lines
/// 0..`f_max_hz` every `df_hz`; complex Gaussian noise of relative size `noise` × the channel's
/// rms (seeded by the case).
pub fn hammer_test(
    case: &Case,
    sensors_per_ring: usize,
    f_max_hz: f64,
    df_hz: f64,
    noise: f64,
) -> FrfData {
    let (sys0, _) = &case.modes[0];
    let m = sys0.stations;
    let lines = (f_max_hz / df_hz).round() as usize;
    let freq_hz: Vec<f64> = (0..=lines).map(|k| k as f64 * df_hz).collect();
    let drive = Sensor {
        ring: SensorRing::Belt,
        station: 0,
    };
    let mut rng = ChaCha8Rng::seed_from_u64(case.seed ^ 0xF4F);
    let mut channels = Vec::new();
    for (pi, (sys, _)) in case.modes.iter().enumerate() {
        // Modes up to 4× the band: the modal sum's truncation stays below the noise.
        let modes = solve(sys, 4.0 * f_max_hz);
        for ring in [SensorRing::Belt, SensorRing::Sidewall] {
            for s in 0..sensors_per_ring {
                let resp = Sensor {
                    ring,
                    station: s * m / sensors_per_ring,
                };
                let mut data = receptance(&modes, resp.dof(sys), drive.dof(sys), &freq_hz);
                let rms =
                    (data.iter().map(|h| h.norm_sqr()).sum::<f64>() / data.len() as f64).sqrt();
                for h in data.iter_mut() {
                    *h += Complex64::new(gauss(&mut rng), gauss(&mut rng))
                        * (noise * rms / 2f64.sqrt());
                }
                channels.push(Channel {
                    response: resp,
                    reference: drive,
                    pressure_pa: case.pressures_pa[pi],
                    data,
                });
            }
        }
    }
    FrfData {
        freq_hz,
        stations: m,
        radius_m: case.truth.radius_m,
        channels,
    }
}

fn gauss(rng: &mut ChaCha8Rng) -> f64 {
    use rand::Rng;
    let u1: f64 = rng.r#gen::<f64>().max(1e-300);
    let u2: f64 = rng.r#gen();
    (-2.0 * u1.ln()).sqrt() * (2.0 * std::f64::consts::PI * u2).cos()
}

/// Fortran `Ew.d` formatting (`-1.23450E+02`, right-aligned in `width`).
pub fn fortran_e(x: f64, width: usize, decimals: usize) -> String {
    let s = if x == 0.0 || !x.is_finite() {
        format!("{:.*}E+00", decimals, 0.0)
    } else {
        let e = x.abs().log10().floor() as i32;
        let mut mant = x / 10f64.powi(e);
        let mut e = e;
        // Rounding can carry the mantissa to 10.
        if format!("{:.*}", decimals, mant.abs()).starts_with("10") {
            mant /= 10.0;
            e += 1;
        }
        format!(
            "{:.*}E{}{:02}",
            decimals,
            mant,
            if e < 0 { '-' } else { '+' },
            e.abs()
        )
    };
    format!("{s:>width$}")
}

/// The FRF set as ASCII UFF: dataset 15 (nodes), then one dataset 58 per channel.
pub fn to_uff58(frf: &FrfData) -> String {
    let mut out = String::new();
    let h = 2.0 * std::f64::consts::PI / frf.stations as f64;
    let mut nodes: Vec<Sensor> = Vec::new();
    for c in &frf.channels {
        for s in [c.response, c.reference] {
            if !nodes.contains(&s) {
                nodes.push(s);
            }
        }
    }
    nodes.sort_by_key(|s| s.node());
    out.push_str("    -1\n    15\n");
    for s in &nodes {
        let r = match s.ring {
            SensorRing::Belt => frf.radius_m,
            SensorRing::Sidewall => 0.8 * frf.radius_m,
        };
        let phi = s.station as f64 * h;
        out.push_str(&format!(
            "{:10}{:10}{:10}{:10}{}{}{}\n",
            s.node(),
            0,
            0,
            11,
            fortran_e(r * phi.cos(), 13, 5),
            fortran_e(0.0, 13, 5),
            fortran_e(r * phi.sin(), 13, 5)
        ));
    }
    out.push_str("    -1\n");
    let n = frf.freq_hz.len();
    let df = if n > 1 {
        frf.freq_hz[1] - frf.freq_hz[0]
    } else {
        0.0
    };
    for c in &frf.channels {
        out.push_str("    -1\n    58\n");
        out.push_str(&format!(
            "H{}:+Z / {}:+Z receptance (ringtire-testgen)\n",
            c.response.node(),
            c.reference.node()
        ));
        out.push_str("NONE\nNONE\n");
        out.push_str(&format!("pressure_Pa={} speed_mps=0\n", c.pressure_pa));
        out.push_str("NONE\n");
        // Record 6: function type 4 (FRF), response / reference node and direction (1 radial).
        out.push_str(&format!(
            "{:5}{:10}{:5}{:10} {:<10}{:10}{:4} {:<10}{:10}{:4}\n",
            4,
            1,
            0,
            0,
            "NONE",
            c.response.node(),
            1,
            "NONE",
            c.reference.node(),
            1
        ));
        // Record 7: complex double (6), even spacing.
        out.push_str(&format!(
            "{:10}{:10}{:10}{}{}{}\n",
            6,
            n,
            1,
            fortran_e(frf.freq_hz[0], 13, 5),
            fortran_e(df, 13, 5),
            fortran_e(0.0, 13, 5)
        ));
        // Records 8-11: abscissa (18 frequency), ordinate (8 displacement), denominator
        // (13 excitation force), z axis.
        out.push_str(&format!(
            "{:10}{:5}{:5}{:5} {:<20} {:<20}\n",
            18, 0, 0, 0, "Frequency", "Hz"
        ));
        out.push_str(&format!(
            "{:10}{:5}{:5}{:5} {:<20} {:<20}\n",
            8, 1, 0, 0, "Receptance", "m/N"
        ));
        out.push_str(&format!(
            "{:10}{:5}{:5}{:5} {:<20} {:<20}\n",
            13, 0, 1, 0, "Force", "N"
        ));
        out.push_str(&format!(
            "{:10}{:5}{:5}{:5} {:<20} {:<20}\n",
            0, 0, 0, 0, "NONE", "NONE"
        ));
        // Record 12: re, im pairs, 4 values per line (E20.12).
        let mut vals = Vec::with_capacity(2 * n);
        for h in &c.data {
            vals.push(h.re);
            vals.push(h.im);
        }
        for chunk in vals.chunks(4) {
            for v in chunk {
                out.push_str(&fortran_e(*v, 20, 12));
            }
            out.push('\n');
        }
        out.push_str("    -1\n");
    }
    out
}
