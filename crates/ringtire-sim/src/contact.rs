//! Planar road contact: distributed radial tread springs/dampers under the belt, a brush tread
//! whose shear deflection carries the longitudinal force up to Coulomb friction, and the road
//! itself (flat with height and slope, or a height-vs-distance profile such as a cleat).
//!
//! # Model
//! The belt is sampled at `points` fixed-frame stations φ_j spread uniformly over
//! `[−π/2 − α_w, −π/2 + α_w]` (`window_half_angle_rad` = α_w). At each station:
//! - radial belt displacement `u_r(φ_j) = Σ_n ur_c,n cos nφ_j + ur_s,n sin nφ_j` (all harmonics,
//!   precomputed trig tables), its fixed-frame rate u̇_r, and u_t, u̇_t, ∂u_t/∂φ;
//! - the tread penetration along the radial line through φ_j, for a road at height h below the
//!   nominal wheel centre position `z = −R + h`:
//!   `δ_j = (R + u_r) + (R − h_j)/sin φ_j` (sin φ_j < 0; at the bottom δ = u_r + h);
//! - normal pressure per unit belt length `p_j = max(0, k_t δ_j + c_t δ̇_j)` if δ_j > 0, else 0
//!   (`tread_stiffness_n_per_m2` k_t, `tread_damping_ns_per_m2` c_t). Unilateral: p ≥ 0 always,
//!   so the road never pulls (no tension), the patch length follows from the deformation, and a
//!   road that falls away unloads the tyre completely. p acts on the belt along −e_r.
//! - the slip velocity of the belt material against the road
//!   `v_slip = v_frame − sinφ (Ω(R + u_r) + u̇_t + Ω ∂u_t/∂φ) + cosφ u̇_r`
//!   (material derivative; Ω the model spin, v_frame the forward speed of the fixed frame);
//! - the tread shear force per unit length along the road (X), `f_j = c_px e_j` with the tread
//!   deflection e_j that the elements passing the station have accumulated, `De/Dt = −v_slip`,
//!   limited to `|f_j| ≤ μ p_j` (stick and slide, no regularisation): the brush model of
//!   [`crate::tread`], whose deflection is part of the engine state.
//!
//! Station loads are projected on every harmonic with trapezoid weights R·Δφ (virtual work):
//! `Q_ur,c,n = Σ_j w_j q_r,j cos nφ_j` etc., with `q_r = −p + f cosφ`, `q_t = −f sinφ` (the shear
//! force on the belt lengths of [`crate::tread::effective_lengths`] at the patch ends).
//!
//! Road height at a station: `road_height_m + tan(road_slope_rad)·x_j + profile(X_j)` where
//! `x_j = R cos φ_j` is forward of the wheel centre and `X_j = s + x_j` with the travelled
//! distance `s = ∫ v dt`. A profile is averaged over each station's cell (length R·Δφ, exact
//! integral of the piecewise-linear profile) so that a cleat shorter than the station spacing
//! still enters smoothly instead of jumping from station to station.
//!
//! The contact is a nonlinear feedback evaluated at the start of every internal sub-step and
//! held constant over it (explicit, zero-order hold) on top of the exact linear step; see the
//! step rule in [`crate::slave`].

use crate::error::SimError;
use std::path::Path;

/// Contact parameters (see the module docs for the model).
#[derive(Clone, Debug, PartialEq)]
pub struct ContactParams {
    /// Switch the road contact on or off.
    pub enabled: bool,
    /// Radial tread stiffness per unit belt length k_t (N/m²).
    pub tread_stiffness_n_per_m2: f64,
    /// Radial tread damping per unit belt length c_t (N·s/m²).
    pub tread_damping_ns_per_m2: f64,
    /// Friction coefficient μ (-): the tread shear force per unit length is limited to μp.
    pub friction_mu: f64,
    /// Not used by the contact law (the brush tread's friction limit needs no regularisation,
    /// [`crate::tread`]); accepted (> 0) so that existing configurations stay valid (m/s).
    pub slip_regularisation_mps: f64,
    /// Longitudinal tread shear stiffness per unit contact area k_px (N/m³), the brush model's
    /// bristle stiffness; per unit belt length c_px = k_px·b (b the belt width), which gives
    /// the slip stiffness C_Fκ = 2·c_px·a² for a patch of half-length a.
    pub tread_shear_stiffness_n_per_m3: f64,
    /// Number of stations over the contact window (≥ 3).
    pub points: usize,
    /// Half-angle α_w of the station window around φ = −π/2 (rad).
    pub window_half_angle_rad: f64,
}

impl Default for ContactParams {
    /// k_t = 2e7 N/m² (a truck-tyre tread of ~20 mm on a 0.35 m wide belt), c_t = 1e4 N·s/m² (≈ 6 % of critical for the wheel-hop on the tread),
    /// μ = 0.9, v_reg = 0.05 m/s (unused), 64 stations over ±0.5 rad (≈ 10 mm spacing at R = 0.65 m).
    /// k_px = 4.5e7 N/m³: the shear modulus of tread rubber (G ≈ 0.9 MPa) over an effective depth
    /// of ≈ 20 mm (tread and undertread; k_px = G/t, the brush model's bristle stiffness), which on the GL073A belt
    /// (b = 0.35 m) at 0.8 MPa and a 20 mm deflection (F_z ≈ 27 kN) gives a slip stiffness
    /// C_Fκ ≈ 15·F_z (2 k_px b a² less the carcass' compliance in series), in the 10-20·F_z range
    /// measured on heavy-truck tyres.
    fn default() -> Self {
        Self {
            enabled: true,
            tread_stiffness_n_per_m2: 2.0e7,
            tread_damping_ns_per_m2: 1.0e4,
            friction_mu: 0.9,
            slip_regularisation_mps: 0.05,
            tread_shear_stiffness_n_per_m3: 4.5e7,
            points: 64,
            window_half_angle_rad: 0.5,
        }
    }
}

impl ContactParams {
    /// Check the values; the error names the field.
    pub fn validate(&self) -> Result<(), SimError> {
        let chk = |field: &'static str, v: f64, ok: bool| {
            if v.is_finite() && ok {
                Ok(())
            } else {
                Err(SimError::Config {
                    field,
                    value: v.to_string(),
                })
            }
        };
        chk(
            "contact.tread_stiffness_n_per_m2",
            self.tread_stiffness_n_per_m2,
            self.tread_stiffness_n_per_m2 >= 0.0,
        )?;
        chk(
            "contact.tread_damping_ns_per_m2",
            self.tread_damping_ns_per_m2,
            self.tread_damping_ns_per_m2 >= 0.0,
        )?;
        chk(
            "contact.friction_mu",
            self.friction_mu,
            self.friction_mu >= 0.0,
        )?;
        chk(
            "contact.tread_shear_stiffness_n_per_m3",
            self.tread_shear_stiffness_n_per_m3,
            self.tread_shear_stiffness_n_per_m3 > 0.0,
        )?;
        chk(
            "contact.slip_regularisation_mps",
            self.slip_regularisation_mps,
            self.slip_regularisation_mps > 0.0,
        )?;
        chk(
            "contact.window_half_angle_rad",
            self.window_half_angle_rad,
            self.window_half_angle_rad > 0.0 && self.window_half_angle_rad < 1.5,
        )?;
        if self.points < 3 || self.points > 4096 {
            return Err(SimError::Config {
                field: "contact.points",
                value: self.points.to_string(),
            });
        }
        Ok(())
    }
}

/// The trimmed fields of one CSV line, by the `csv` crate (quotes, spaces around fields).
fn csv_fields(line: &str) -> Result<Vec<String>, csv::Error> {
    let mut reader = csv::ReaderBuilder::new()
        .has_headers(false)
        .trim(csv::Trim::All)
        .from_reader(line.as_bytes());
    let mut rec = csv::StringRecord::new();
    reader.read_record(&mut rec)?;
    Ok(rec.iter().map(str::to_string).collect())
}

/// Road height vs travelled distance, linear between the samples, constant beyond the ends.
#[derive(Clone, Debug, PartialEq)]
pub struct RoadProfile {
    /// Distances (m), strictly increasing.
    pub distance_m: Vec<f64>,
    /// Heights (m), positive up.
    pub height_m: Vec<f64>,
    /// Cumulative integral ∫ h dx at each sample (m²), for cell averages.
    cum: Vec<f64>,
}

impl RoadProfile {
    /// Build from samples; checks length, finiteness and strictly increasing distance.
    pub fn new(distance_m: Vec<f64>, height_m: Vec<f64>) -> Result<Self, SimError> {
        if distance_m.len() != height_m.len() || distance_m.len() < 2 {
            return Err(SimError::Road {
                line: 0,
                message: "need at least two (distance, height) samples".into(),
            });
        }
        for i in 0..distance_m.len() {
            if !distance_m[i].is_finite() || !height_m[i].is_finite() {
                return Err(SimError::Road {
                    line: i + 2,
                    message: "non-finite value".into(),
                });
            }
            if i > 0 && distance_m[i] <= distance_m[i - 1] {
                return Err(SimError::Road {
                    line: i + 2,
                    message: "distance_m must increase strictly".into(),
                });
            }
        }
        let mut cum = vec![0.0; distance_m.len()];
        for i in 1..distance_m.len() {
            cum[i] = cum[i - 1]
                + 0.5 * (height_m[i] + height_m[i - 1]) * (distance_m[i] - distance_m[i - 1]);
        }
        Ok(Self {
            distance_m,
            height_m,
            cum,
        })
    }

    /// Parse CSV text with header `distance_m,height_m`; `#` lines and blank lines are skipped.
    /// Any CSV line is accepted (quoted fields, CRLF, a byte-order mark, spaces around fields);
    /// a record spans one line. Errors name the line number.
    pub fn from_csv_str(text: &str) -> Result<Self, SimError> {
        let mut d = Vec::new();
        let mut h = Vec::new();
        let mut header = false;
        let text = text.strip_prefix('\u{feff}').unwrap_or(text);
        for (i, raw) in text.lines().enumerate() {
            let line = raw.trim();
            if line.is_empty() || line.starts_with('#') {
                continue;
            }
            let err = |message: String| SimError::Road {
                line: i + 1,
                message,
            };
            let cols = csv_fields(line).map_err(|e| err(format!("not CSV: {e}")))?;
            if !header {
                if cols != ["distance_m", "height_m"] {
                    return Err(err(format!(
                        "expected header `distance_m,height_m`, found `{line}`"
                    )));
                }
                header = true;
                continue;
            }
            let [a, b] = cols.as_slice() else {
                return Err(err("expected two columns".into()));
            };
            let pa = a
                .parse::<f64>()
                .map_err(|e| err(format!("distance_m `{a}`: {e}")))?;
            let pb = b
                .parse::<f64>()
                .map_err(|e| err(format!("height_m `{b}`: {e}")))?;
            if !pa.is_finite() || !pb.is_finite() {
                return Err(err("non-finite value".into()));
            }
            if d.last().is_some_and(|&last| pa <= last) {
                return Err(err("distance_m must increase strictly".into()));
            }
            d.push(pa);
            h.push(pb);
        }
        if !header {
            return Err(SimError::Road {
                line: 1,
                message: "missing header `distance_m,height_m`".into(),
            });
        }
        Self::new(d, h)
    }

    /// Read a CSV profile file.
    pub fn from_csv_file(path: &Path) -> Result<Self, SimError> {
        let text = std::fs::read_to_string(path).map_err(|e| SimError::Io {
            path: path.display().to_string(),
            message: e.to_string(),
        })?;
        Self::from_csv_str(&text).map_err(|e| match e {
            SimError::Road { line, message } => SimError::Road {
                line,
                message: format!("{}: {message}", path.display()),
            },
            other => other,
        })
    }

    /// A rectangular cleat of `height` × `length` whose leading edge is at `start` (m), with
    /// 1 mm ramps (so the profile is a valid piecewise-linear function).
    pub fn cleat(start: f64, length: f64, height: f64) -> Result<Self, SimError> {
        let r = 1e-3f64.min(0.25 * length);
        Self::new(
            vec![
                start - 1.0,
                start,
                start + r,
                start + length - r,
                start + length,
                start + length + 1.0,
            ],
            vec![0.0, 0.0, height, height, 0.0, 0.0],
        )
    }

    /// Index i with d[i] ≤ x < d[i+1] (clamped).
    #[inline]
    fn seg(&self, x: f64) -> usize {
        let d = &self.distance_m;
        match d.binary_search_by(|v| v.partial_cmp(&x).unwrap_or(std::cmp::Ordering::Less)) {
            Ok(i) => i.min(d.len() - 2),
            Err(i) => i.saturating_sub(1).min(d.len() - 2),
        }
    }

    /// As [`Self::seg`], searching linearly from the cursor `hint` (updated): O(1) for the
    /// nearly sorted queries of the station loop. Same index as the binary search: the largest
    /// i ≤ len − 2 with d[i] ≤ x (0 if none).
    #[inline]
    fn seg_from(&self, x: f64, hint: &mut usize) -> usize {
        let d = &self.distance_m;
        let last = d.len() - 2;
        let mut i = (*hint).min(last);
        while i < last && d[i + 1] <= x {
            i += 1;
        }
        while i > 0 && d[i] > x {
            i -= 1;
        }
        *hint = i;
        i
    }

    /// Height at distance x (m), linear interpolation, end values held.
    pub fn height(&self, x: f64) -> f64 {
        let mut hint = self.seg(x);
        self.height_from(x, &mut hint)
    }

    #[inline]
    fn height_from(&self, x: f64, hint: &mut usize) -> f64 {
        let d = &self.distance_m;
        let h = &self.height_m;
        if x <= d[0] {
            return h[0];
        }
        if x >= d[d.len() - 1] {
            return h[h.len() - 1];
        }
        let i = self.seg_from(x, hint);
        let t = (x - d[i]) / (d[i + 1] - d[i]);
        h[i] + t * (h[i + 1] - h[i])
    }

    /// ∫_{d0}^{x} h dx (m²), with the end values held outside the samples.
    #[inline]
    fn integral_from(&self, x: f64, hint: &mut usize) -> f64 {
        let d = &self.distance_m;
        let h = &self.height_m;
        let n = d.len();
        if x <= d[0] {
            return (x - d[0]) * h[0];
        }
        if x >= d[n - 1] {
            return self.cum[n - 1] + (x - d[n - 1]) * h[n - 1];
        }
        let i = self.seg_from(x, hint);
        let hx = self.height_from(x, hint);
        self.cum[i] + 0.5 * (h[i] + hx) * (x - d[i])
    }

    /// Mean height over [x − w/2, x + w/2] (m) and its derivative d/dx (-).
    #[inline]
    pub fn cell_mean(&self, x: f64, w: f64) -> (f64, f64) {
        let mut hint = self.seg(x - 0.5 * w.max(0.0));
        self.cell_mean_from(x, w, &mut hint)
    }

    /// [`Self::cell_mean`] with a segment cursor `hint` carried between calls (any start value
    /// gives the same result; queries in increasing x make each lookup O(1)).
    #[inline]
    pub fn cell_mean_from(&self, x: f64, w: f64, hint: &mut usize) -> (f64, f64) {
        if w <= 0.0 {
            return (self.height_from(x, hint), 0.0);
        }
        let a = x - 0.5 * w;
        let b = x + 0.5 * w;
        let ia = self.integral_from(a, hint);
        let ha = self.height_from(a, hint);
        let ib = self.integral_from(b, hint);
        let hb = self.height_from(b, hint);
        ((ib - ia) / w, (hb - ha) / w)
    }
}

/// The road under the tyre.
#[derive(Clone, Debug, PartialEq)]
pub enum Road {
    /// Flat road; height and slope come from the inputs `road_height_m`, `road_slope_rad`.
    Flat,
    /// Height-vs-distance profile added to the flat-road inputs.
    Profile(RoadProfile),
}

/// The belt and the road at one contact station φ_j (fixed frame, SI).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StationState {
    /// Belt radial displacement u_r (m), outward +.
    pub belt_ur_m: f64,
    /// Its fixed-frame rate u̇_r (m/s).
    pub belt_vr_mps: f64,
    /// Tangential material rate of the belt w = u̇_t + Ω ∂u_t/∂φ (m/s).
    pub belt_w_mps: f64,
    /// Road gap of the undeformed belt along the radial line, R + (R − h_j)/sin φ_j (m): the
    /// penetration is δ = u_r + gap.
    pub road_gap_m: f64,
    /// Road slope h'(X_j) under the station (-).
    pub road_slope: f64,
    /// sin φ_j and cos φ_j of the station angle (sin φ_j < 0 in the contact window).
    pub sin_phi: f64,
    pub cos_phi: f64,
}

/// The tyre's motion that every station shares.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StationMotion {
    /// Belt radius R (m).
    pub belt_radius_m: f64,
    /// Model spin Ω (rad/s), counter-clockwise + (forward rolling is Ω < 0).
    pub spin_radps: f64,
    /// Forward speed of the fixed frame over the road (m/s).
    pub frame_speed_mps: f64,
}

/// What the tread does at one station, per unit belt length.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StationLoad {
    /// Penetration δ (m); > 0 in contact.
    pub penetration_m: f64,
    /// Normal pressure p ≥ 0 (N/m).
    pub pressure_n_per_m: f64,
    /// Normal load on the belt along e_r, −p (N/m); the tread shear force f adds f cos φ along
    /// e_r and −f sin φ along e_θ ([`crate::tread`]).
    pub radial_n_per_m: f64,
    /// Slip velocity of the belt material against the road v_slip (m/s), which drives the tread
    /// shear deflection.
    pub slip_mps: f64,
    /// Tread spring energy ½ k_t δ⁺² (J/m).
    pub energy_j_per_m: f64,
}

/// The contact law at one station (module docs, "Model"): penetration δ = u_r + gap, its rate
/// δ̇ = u̇_r − ḣ/sin φ with the road's rise under the station ḣ = h'·v; unilateral pressure
/// p = max(0, k_t δ + c_t δ̇) where δ > 0, else 0; the normal load −p on the belt; the slip
/// velocity of the belt against the road v_slip = v − sin φ (Ω(R + u_r) + w) + cos φ u̇_r, which
/// the tread law ([`crate::tread::station_tread`], a state of the patch) turns into the shear
/// force.
///
/// This is the law; the engine's contact pass evaluates the same operations lane-wise
/// (tested equal station by station).
pub fn station_load(c: &ContactParams, m: &StationMotion, s: &StationState) -> StationLoad {
    let penetration = s.belt_ur_m + s.road_gap_m;
    let road_rise_rate = s.road_slope * m.frame_speed_mps;
    let penetration_rate = s.belt_vr_mps - road_rise_rate / s.sin_phi;
    let pressure = if penetration > 0.0 {
        (c.tread_stiffness_n_per_m2 * penetration + c.tread_damping_ns_per_m2 * penetration_rate)
            .max(0.0)
    } else {
        0.0
    };
    let slip = m.frame_speed_mps
        - s.sin_phi * (m.spin_radps * (m.belt_radius_m + s.belt_ur_m) + s.belt_w_mps)
        + s.cos_phi * s.belt_vr_mps;
    let compressed = penetration.max(0.0);
    StationLoad {
        penetration_m: penetration,
        pressure_n_per_m: pressure,
        radial_n_per_m: -pressure,
        slip_mps: slip,
        energy_j_per_m: 0.5 * c.tread_stiffness_n_per_m2 * compressed * compressed,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn csv_parse_and_errors_name_line() {
        let p = RoadProfile::from_csv_str("# cleat\ndistance_m,height_m\n0,0\n1,0.01\n").unwrap();
        assert!((p.height(0.5) - 0.005).abs() < 1e-15);
        let e = RoadProfile::from_csv_str("distance_m,height_m\n0,0\n1,x\n").unwrap_err();
        assert!(e.to_string().contains("line 3"), "{e}");
        let e = RoadProfile::from_csv_str("distance_m,height_m\n0,0\n0,1\n").unwrap_err();
        assert!(e.to_string().contains("line 3"), "{e}");
        assert!(RoadProfile::from_csv_str("a,b\n0,0\n").is_err());
    }

    /// What CSV allows parses to the same profile as the plain file; line numbers still count
    /// comment and blank lines.
    #[test]
    fn csv_dialects_parse_alike() {
        let plain = RoadProfile::from_csv_str("distance_m,height_m\n0,0\n1,0.01\n").unwrap();
        let dressed = "\u{feff}# cleat\r\n\r\n distance_m ,\"height_m\"\r\n0, 0\r\n\"1\",0.01\r\n";
        assert_eq!(RoadProfile::from_csv_str(dressed).unwrap(), plain);
        let e = RoadProfile::from_csv_str("# c\r\n\r\ndistance_m,height_m\r\n0,0\r\n1,x\r\n")
            .unwrap_err();
        assert!(
            e.to_string().contains("line 5") && e.to_string().contains("height_m"),
            "{e}"
        );
    }

    #[test]
    fn cursor_lookup_equals_binary_search() {
        let p = RoadProfile::cleat(0.3, 0.02, 0.01).unwrap();
        let mut hint = 0;
        // sweep forward and back, through the samples and past both ends
        let xs: Vec<f64> = (0..4000)
            .map(|i| -1.0 + i as f64 * 7.3e-4)
            .chain((0..4000).map(|i| 2.0 - i as f64 * 9.1e-4))
            .chain(p.distance_m.clone())
            .collect();
        for &x in &xs {
            let mut h = hint;
            assert_eq!(p.seg_from(x, &mut h), p.seg(x), "x = {x}");
            let a = p.cell_mean_from(x, 0.01, &mut hint);
            let mut fresh = 0;
            let b = p.cell_mean_from(x, 0.01, &mut fresh);
            assert_eq!(a, b, "x = {x}");
            assert_eq!(a, p.cell_mean(x, 0.01));
        }
    }

    #[test]
    fn cell_mean_integrates_cleat_area() {
        // A cell covering the whole cleat sees its area / width: 10 mm × (20 mm − 1 mm ramps).
        let p = RoadProfile::cleat(0.0, 0.02, 0.01).unwrap();
        let (m, _) = p.cell_mean(0.01, 0.1);
        assert!((m - 0.01 * 0.019 / 0.1).abs() < 1e-15, "{m}");
        let (m, _) = p.cell_mean(0.01, 1e-4);
        assert!((m - 0.01).abs() < 1e-12);
    }
}
