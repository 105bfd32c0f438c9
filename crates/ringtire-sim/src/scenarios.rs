//! Ready-made runs of [`TireSlave`] used by the tests and the CLI. Each returns a
//! [`Table`]: column names and rows of numbers (SI), written as CSV by [`Table::to_csv`].
//!
//! Conventions (see [`crate::slave`]): motion-in coupling unless stated; free rolling uses
//! `wheel_omega = v/R` because the effective rolling radius of the (nearly) in-extensible belt is
//! its radius R: the slip speed contains Ω(R + u_r + ∂u_t/∂φ) = ΩR(1 + ε_θ).

use crate::contact::{Road, RoadProfile};
use crate::error::SimError;
use crate::slave::{HubCoupling, SlaveConfig, TireSlave};

/// A time-history table.
#[derive(Clone, Debug, PartialEq)]
pub struct Table {
    /// Column names (with units).
    pub columns: Vec<String>,
    /// Rows, each `columns.len()` long.
    pub rows: Vec<Vec<f64>>,
}

impl Table {
    fn new(cols: &[&str]) -> Self {
        Self {
            columns: cols.iter().map(|s| s.to_string()).collect(),
            rows: Vec::new(),
        }
    }
    /// Index of a column by name.
    pub fn col(&self, name: &str) -> Option<usize> {
        self.columns.iter().position(|c| c == name)
    }
    /// One column as a vector (empty if absent).
    pub fn column(&self, name: &str) -> Vec<f64> {
        match self.col(name) {
            Some(i) => self.rows.iter().map(|r| r[i]).collect(),
            None => Vec::new(),
        }
    }
    /// CSV text: header line then one line per row (`{:e}`-free plain decimal via `{}`).
    pub fn to_csv(&self) -> String {
        let mut s = self.columns.join(",");
        s.push('\n');
        for r in &self.rows {
            let line: Vec<String> = r.iter().map(|v| format!("{v}")).collect();
            s.push_str(&line.join(","));
            s.push('\n');
        }
        s
    }
}

const HUB_COLS: [&str; 8] = [
    "t_s",
    "fx_hub_n",
    "fz_hub_n",
    "my_hub_nm",
    "contact_length_m",
    "contact_center_m",
    "deflection_m",
    "energy_j",
];

fn hub_row(s: &mut TireSlave) -> Vec<f64> {
    let o = *s.outputs();
    vec![
        s.time(),
        o.fx_hub_n,
        o.fz_hub_n,
        o.my_hub_nm,
        o.contact_length_m,
        o.contact_center_m,
        o.deflection_m,
        o.total_energy_j,
    ]
}

/// Free hammer test, hub fixed, contact off: a radial force `impulse_ns / pulse_s` on the belt
/// at `belt_load_angle_rad` for `pulse_s`, then free for `duration_s`. Columns: time, belt ur,
/// vr, ar at the 16 sensors (`ur_0..ur_15` …) and the energy.
pub fn hammer(
    mut cfg: SlaveConfig,
    impulse_ns: f64,
    pulse_s: f64,
    duration_s: f64,
    dt_s: f64,
) -> Result<Table, SimError> {
    cfg.contact.enabled = false;
    cfg.coupling = HubCoupling::MotionIn;
    let mut cols: Vec<String> = vec!["t_s".into()];
    for k in ["ur", "vr", "ar"] {
        for i in 0..16 {
            cols.push(format!("{k}_{i}"));
        }
    }
    cols.push("energy_j".into());
    let mut tab = Table {
        columns: cols,
        rows: Vec::new(),
    };
    let mut s = TireSlave::new(cfg)?;
    let mut t: f64 = 0.0;
    s.inputs_mut().belt_load_radial_n = impulse_ns / pulse_s;
    s.do_step(t, pulse_s)?;
    t += pulse_s;
    s.inputs_mut().belt_load_radial_n = 0.0;
    let n = (duration_s / dt_s).round() as usize;
    for _ in 0..n {
        s.do_step(t, dt_s)?;
        t = s.time();
        let o = s.outputs();
        let mut row = vec![t];
        row.extend(o.sensors.iter().map(|x| x.belt_ur_m));
        row.extend(o.sensors.iter().map(|x| x.belt_vr_mps));
        row.extend(o.sensors.iter().map(|x| x.belt_ar_mps2));
        row.push(o.total_energy_j);
        tab.rows.push(row);
    }
    Ok(tab)
}

/// Static deflection: the hub is lowered linearly to each deflection of `deflections_m` in
/// `ramp_s`, held `hold_s`, and the settled values are recorded (one row per deflection:
/// deflection, Fz, contact length, energy). Standing tyre, flat road.
pub fn static_deflection(
    cfg: SlaveConfig,
    deflections_m: &[f64],
    ramp_s: f64,
    hold_s: f64,
) -> Result<Table, SimError> {
    let mut tab = Table::new(&[
        "deflection_m",
        "fz_hub_n",
        "fx_hub_n",
        "contact_length_m",
        "energy_j",
    ]);
    let dt = 1e-3;
    for &d in deflections_m {
        let mut s = TireSlave::new(cfg.clone())?;
        let nr = (ramp_s / dt).round().max(1.0) as usize;
        let nh = (hold_s / dt).round() as usize;
        let mut t: f64 = 0.0;
        for k in 0..nr + nh {
            let z = -d * ((k + 1) as f64 / nr as f64).min(1.0);
            s.inputs_mut().hub_z_m = z;
            s.do_step(t, dt)?;
            t = s.time();
        }
        let o = s.outputs();
        tab.rows.push(vec![
            o.deflection_m,
            o.fz_hub_n,
            o.fx_hub_n,
            o.contact_length_m,
            o.total_energy_j,
        ]);
    }
    Ok(tab)
}

/// Smooth lowering profile 0 → 1 over `ramp_s` (half cosine), so the ramp excites little ringing.
fn smooth(t: f64, ramp_s: f64) -> f64 {
    if t >= ramp_s {
        1.0
    } else {
        0.5 - 0.5 * (std::f64::consts::PI * t / ramp_s).cos()
    }
}

fn roll(s: &mut TireSlave, t: f64, v: f64, z: f64, r: f64) {
    let i = s.inputs_mut();
    i.hub_x_m = v * t;
    i.hub_vx_mps = v;
    i.hub_z_m = z;
    i.wheel_omega_radps = v / r;
}

/// Free rolling on a flat road at `speed_mps` with the hub at `-deflection_m`, spin from
/// [`free_rolling_omega`] (no drive torque): the hub is lowered in 0.1 s, then rolled for
/// `duration_s`. Columns: t_s, fx_hub_n, fz_hub_n, my_hub_nm, contact_length_m, contact_center_m, deflection_m, energy_j.
pub fn flat_rolling(
    cfg: SlaveConfig,
    speed_mps: f64,
    deflection_m: f64,
    duration_s: f64,
    dt_s: f64,
) -> Result<Table, SimError> {
    let r = cfg.params.geometry.belt_radius_m;
    let w_free = free_rolling_omega(&cfg, speed_mps, deflection_m)?;
    let mut s = TireSlave::new(cfg)?;
    let mut tab = Table::new(&HUB_COLS);
    let n = (duration_s / dt_s).round() as usize;
    let mut t: f64 = 0.0;
    for k in 0..n {
        let z = -deflection_m * (t / 0.1).min(1.0);
        roll(&mut s, t, speed_mps, z, r);
        s.inputs_mut().wheel_omega_radps = w_free;
        s.do_step(t, dt_s)?;
        t = s.time();
        let _ = k;
        tab.rows.push(hub_row(&mut s));
    }
    Ok(tab)
}

/// Rolling over a cleat (`height_m` × `length_m`, leading edge `lead_m` ahead of the wheel
/// centre at t = 0) at `speed_mps` with the hub fixed at `-deflection_m` (drum/cleat test rig:
/// the axle is held, Fx and Fz are measured). The hub is lowered smoothly during the first 0.2 s;
/// place the cleat ≥ 0.5 s of travel ahead so the ringing of the lowering has decayed.
#[allow(clippy::too_many_arguments)]
pub fn cleat(
    cfg: SlaveConfig,
    speed_mps: f64,
    deflection_m: f64,
    height_m: f64,
    length_m: f64,
    lead_m: f64,
    duration_s: f64,
    dt_s: f64,
) -> Result<Table, SimError> {
    let mut cfg = cfg;
    cfg.road = Road::Profile(RoadProfile::cleat(lead_m, length_m, height_m)?);
    cleat_with_road(cfg, speed_mps, deflection_m, duration_s, dt_s)
}

/// Free-rolling spin (rad/s) on a flat road at `speed_mps` and hub deflection `deflection_m`:
/// the spin at which the tyre exerts no moment on the hub (My = 0, no drive or brake torque),
/// found by a secant iteration on steady rolling runs from one settled state. Without a tread
/// shear layer the slip stiffness is high, so v/R is not accurate enough (0.2 % spin error gives
/// kN of Fx). The belt's tangential response relaxes with τ ≈ c_fric/k_torsion ≈ 0.1 s (the
/// regularised friction acts as a viscous slip element μp/v_reg), so each run lasts 0.6 s and My
/// is averaged over its last 0.1 s.
pub fn free_rolling_omega(
    cfg: &SlaveConfig,
    speed_mps: f64,
    deflection_m: f64,
) -> Result<f64, SimError> {
    let mut c = cfg.clone();
    c.road = Road::Flat;
    let r = c.params.geometry.belt_radius_m;
    let mut s = TireSlave::new(c)?;
    let dt = 1e-3;
    let mut t: f64 = 0.0;
    let w0 = speed_mps / r;
    for _ in 0..600 {
        roll(&mut s, t, speed_mps, -deflection_m * smooth(t, 0.2), r);
        s.inputs_mut().wheel_omega_radps = w0;
        s.do_step(t, dt)?;
        t = s.time();
    }
    let my_at = |w: f64| -> Result<f64, SimError> {
        let mut q = s.clone();
        let mut t = q.time();
        let mut acc = 0.0;
        for k in 0..600 {
            roll(&mut q, t, speed_mps, -deflection_m, r);
            q.inputs_mut().wheel_omega_radps = w;
            q.do_step(t, dt)?;
            t = q.time();
            if k >= 500 {
                acc += q.hub_outputs().my_hub_nm;
            }
        }
        Ok(acc / 100.0)
    };
    let (mut wa, mut wb) = (w0, w0 * 1.002);
    let (mut fa, mut fb) = (my_at(wa)?, my_at(wb)?);
    for _ in 0..6 {
        if (fb - fa).abs() < 1e-12 {
            break;
        }
        let wn = wb - fb * (wb - wa) / (fb - fa);
        wa = wb;
        fa = fb;
        wb = wn;
        fb = my_at(wb)?;
        if fb.abs() < 2.0 {
            break;
        }
    }
    Ok(wb)
}

/// As [`cleat`] with the road already in `cfg.road` (e.g. `data/cleat_10x20mm.csv`).
/// The spin is the free-rolling spin of [`free_rolling_omega`] (held constant: the wheel's spin
/// inertia is large against the cleat's short torque pulse).
pub fn cleat_with_road(
    cfg: SlaveConfig,
    speed_mps: f64,
    deflection_m: f64,
    duration_s: f64,
    dt_s: f64,
) -> Result<Table, SimError> {
    let r = cfg.params.geometry.belt_radius_m;
    let w_free = free_rolling_omega(&cfg, speed_mps, deflection_m)?;
    let mut s = TireSlave::new(cfg)?;
    let mut cols = HUB_COLS.to_vec();
    cols.push("travel_m");
    let mut tab = Table::new(&cols);
    let n = (duration_s / dt_s).round() as usize;
    let mut t: f64 = 0.0;
    for _ in 0..n {
        let z = -deflection_m * smooth(t, 0.2);
        roll(&mut s, t, speed_mps, z, r);
        s.inputs_mut().wheel_omega_radps = w_free;
        s.do_step(t, dt_s)?;
        t = s.time();
        let mut row = hub_row(&mut s);
        row.push(speed_mps * t);
        tab.rows.push(row);
    }
    Ok(tab)
}

/// Pressure step: standing tyre at `-deflection_m`, the inflation pressure jumps from p0 to
/// `p1_pa` at `t_step_s` (the Eq. 47 stiffnesses and the belt pre-tension change, the matrices
/// are rebuilt). Columns as [`flat_rolling`] plus the pressure.
pub fn pressure_step(
    cfg: SlaveConfig,
    deflection_m: f64,
    p1_pa: f64,
    t_step_s: f64,
    duration_s: f64,
    dt_s: f64,
) -> Result<Table, SimError> {
    let mut s = TireSlave::new(cfg)?;
    let p0 = s.inputs().inflation_pressure_pa;
    let mut cols = HUB_COLS.to_vec();
    cols.push("pressure_pa");
    let mut tab = Table::new(&cols);
    let n = (duration_s / dt_s).round() as usize;
    let mut t: f64 = 0.0;
    for _ in 0..n {
        let i = s.inputs_mut();
        i.hub_z_m = -deflection_m * (t / 0.1).min(1.0);
        i.inflation_pressure_pa = if t + 0.5 * dt_s >= t_step_s {
            p1_pa
        } else {
            p0
        };
        let p = i.inflation_pressure_pa;
        s.do_step(t, dt_s)?;
        t = s.time();
        let mut row = hub_row(&mut s);
        row.push(p);
        tab.rows.push(row);
    }
    Ok(tab)
}
