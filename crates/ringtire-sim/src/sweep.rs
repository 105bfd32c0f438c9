//! Settled static load-deflection and the pressure sweep of vertical stiffness and hub resonance.
//!
//! * [`settled_static`]: the hub is lowered onto the flat road with a half-cosine ramp and held
//!   until Fz has settled by [`SettleCriterion`]; the value read is the mean of the last window.
//! * [`pressure_sweep`]: per inflation pressure (each inside the parameters' valid range, see
//!   `TireParams::valid_pressure_range`), the vertical stiffness from two settled static
//!   deflections, and the first hub resonance of the wheel-free tire (no road) two ways: the
//!   modal model's n = 1 mode with the largest wheel kinetic-energy share, and the peak of the
//!   simulated hub velocity after a force impulse on the wheel, vertical and longitudinal.
//!   At Ω = 0 the free tire is axisymmetric, so the vertical and longitudinal hub resonances are
//!   the same n = 1 (cos, sin) doublet: two impulses, one frequency, a check of the engine.

use crate::error::SimError;
use crate::slave::{HubCoupling, SlaveConfig, TireSlave};
use ringtire::harmonic::{DofKind, ModelOptions, WheelBc, assemble};
use ringtire::{OperatingPoint, TireParams};

/// When a held static run counts as settled.
///
/// Fz is averaged over consecutive windows of `window_s`; the run is settled when two
/// consecutive window means differ by less than `rel_tol`·|mean| and every sample of the last
/// window lies within 10·`rel_tol`·|mean| of its mean (the ringing has decayed, not only averaged
/// out). The default window of 0.05 s spans ≥ 2 periods of every structural mode of the tyres
/// shipped (lowest ≈ 35-40 Hz), so a ringing mode cannot pass as settled by aliasing with the
/// window; 1e-5 is far below the 0.5-1 % the un-settled reading was off and below the 1e-4 a
/// stiffness needs.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SettleCriterion {
    /// Averaging window \[s\].
    pub window_s: f64,
    /// Relative tolerance on the window means [-].
    pub rel_tol: f64,
    /// Give up (error) after this much hold time \[s\].
    pub max_hold_s: f64,
}

impl Default for SettleCriterion {
    fn default() -> Self {
        Self {
            window_s: 0.05,
            rel_tol: 1e-5,
            max_hold_s: 10.0,
        }
    }
}

/// One settled static point on the flat road.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StaticPoint {
    /// Hub deflection towards the road \[m\] (compression +).
    pub deflection_m: f64,
    /// Vertical force of the tyre on the hub \[N\] (> 0 under load): mean of the last window.
    pub fz_hub_n: f64,
    /// Longitudinal force \[N\] (≈ 0 on a standing tyre).
    pub fx_hub_n: f64,
    /// Contact patch length \[m\].
    pub contact_length_m: f64,
    /// Total energy \[J\].
    pub energy_j: f64,
    /// Hold time the criterion needed \[s\].
    pub hold_s: f64,
}

/// Static deflection `deflection_m` on the flat road (motion-in, standing tyre): half-cosine
/// lowering over `ramp_s` (no velocity jump at its end), then held at communication step `dt_s`
/// until `crit` is met. Error if it does not settle within `crit.max_hold_s`.
pub fn settled_static(
    cfg: &SlaveConfig,
    deflection_m: f64,
    ramp_s: f64,
    dt_s: f64,
    crit: &SettleCriterion,
) -> Result<StaticPoint, SimError> {
    let mut cfg = cfg.clone();
    cfg.coupling = HubCoupling::MotionIn;
    let mut s = TireSlave::new(cfg)?;
    let nr = (ramp_s / dt_s).round().max(1.0) as usize;
    let mut t = 0.0;
    for k in 0..nr {
        let x = (k + 1) as f64 / nr as f64;
        s.inputs_mut().hub_z_m = -deflection_m * (0.5 - 0.5 * (std::f64::consts::PI * x).cos());
        s.do_step(t, dt_s)?;
        t = s.time();
    }
    s.inputs_mut().hub_z_m = -deflection_m;
    let nw = (crit.window_s / dt_s).round().max(2.0) as usize;
    let mut prev: Option<f64> = None;
    let mut win = vec![0.0; nw];
    let mut held = 0.0;
    while held < crit.max_hold_s {
        for w in win.iter_mut() {
            s.do_step(t, dt_s)?;
            t = s.time();
            *w = s.hub_outputs().fz_hub_n;
        }
        held += nw as f64 * dt_s;
        let mean = win.iter().sum::<f64>() / nw as f64;
        let spread = win.iter().fold(0.0f64, |a, &f| a.max((f - mean).abs()));
        let scale = mean.abs().max(f64::MIN_POSITIVE);
        if let Some(p) = prev
            && (mean - p).abs() < crit.rel_tol * scale
            && spread < 10.0 * crit.rel_tol * scale
        {
            let o = *s.outputs();
            return Ok(StaticPoint {
                deflection_m: o.deflection_m,
                fz_hub_n: mean,
                fx_hub_n: o.fx_hub_n,
                contact_length_m: o.contact_length_m,
                energy_j: o.total_energy_j,
                hold_s: held,
            });
        }
        prev = Some(mean);
    }
    Err(SimError::Numerics {
        message: format!(
            "static deflection {deflection_m} m: Fz did not settle to {} within {} s of hold",
            crit.rel_tol, crit.max_hold_s
        ),
    })
}

/// The wheel-free tire's first hub resonance from the modal model \[Hz\]: the n = 1 mode (Ω = 0,
/// wheel free, no road, damping of `params`) with the largest share of its kinetic energy
/// (diagonal of M) in the wheel translation x*, y*. `None` if the block has no such mode.
pub fn modal_hub_frequency(params: &TireParams, pressure_pa: f64, harmonics: usize) -> Option<f64> {
    let opts = ModelOptions {
        harmonics: harmonics.max(1),
        wheel: WheelBc::Free,
        ..ModelOptions::default()
    };
    let op = OperatingPoint {
        pressure_pa,
        speed_mps: 0.0,
    };
    let block = assemble(params, &op, &opts, 1);
    let modes = ringtire::modal::block_modes(&block).ok()?;
    let share = |m: &ringtire::Mode| {
        let (mut w, mut tot) = (0.0, 0.0);
        for (i, d) in block.dofs.iter().enumerate() {
            let e = block.m[(i, i)] * m.shape[i].norm_sqr();
            tot += e;
            if matches!(d.kind, DofKind::WheelX | DofKind::WheelY) {
                w += e;
            }
        }
        if tot > 0.0 { w / tot } else { 0.0 }
    };
    modes
        .iter()
        .filter(|m| m.freq_hz > 0.0)
        .map(|m| (share(m), m.freq_hz))
        .max_by(|a, b| a.0.total_cmp(&b.0))
        .map(|(_, f)| f)
}

/// Which way the hub is struck in [`simulated_hub_frequency`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum HubDirection {
    /// Along Z (vertical).
    Vertical,
    /// Along X (longitudinal).
    Longitudinal,
}

/// The free tire's (no road, force-in) hub resonance from a simulation \[Hz\]: a 1 ms force pulse
/// on the wheel mass along `dir`, then `record_s` of the hub velocity sampled at `dt_s`; the
/// frequency of the largest peak of its Hann-windowed spectrum in (`fmin_hz`, `fmax_hz`), refined
/// by a parabola through the three lines around it (line spacing 0.05 Hz). The velocity is used
/// because the free tire also drifts as a rigid body after the blow (a constant velocity, which
/// the window confines to below 2/record_s).
pub fn simulated_hub_frequency(
    cfg: &SlaveConfig,
    dir: HubDirection,
    record_s: f64,
    dt_s: f64,
    fmin_hz: f64,
    fmax_hz: f64,
) -> Result<f64, SimError> {
    let mut cfg = cfg.clone();
    cfg.coupling = HubCoupling::ForceIn;
    cfg.contact.enabled = false;
    let mut s = TireSlave::new(cfg)?;
    let pulse_s = 1e-3;
    let f = 100.0; // N over 1 ms: 0.1 N·s, a linear response (no road, no contact nonlinearity)
    match dir {
        HubDirection::Vertical => s.inputs_mut().hub_fz_n = f,
        HubDirection::Longitudinal => s.inputs_mut().hub_fx_n = f,
    }
    s.do_step(0.0, pulse_s)?;
    s.inputs_mut().hub_fz_n = 0.0;
    s.inputs_mut().hub_fx_n = 0.0;
    let n = (record_s / dt_s).round() as usize;
    let mut v = Vec::with_capacity(n);
    let mut t = s.time();
    for _ in 0..n {
        s.do_step(t, dt_s)?;
        t = s.time();
        let h = s.hub_outputs();
        v.push(match dir {
            HubDirection::Vertical => h.hub_vz_mps,
            HubDirection::Longitudinal => h.hub_vx_mps,
        });
    }
    let mean = v.iter().sum::<f64>() / n.max(1) as f64;
    for x in v.iter_mut() {
        *x -= mean;
    }
    peak_frequency(&v, dt_s, fmin_hz, fmax_hz, 0.05).ok_or_else(|| SimError::Numerics {
        message: format!("no spectral peak of the hub response in ({fmin_hz}, {fmax_hz}) Hz"),
    })
}

/// Frequency \[Hz\] of the largest Hann-windowed DFT magnitude of `x` (sampled at `dt_s`) on the
/// lines fmin, fmin + df, …, fmax, refined by a parabola through the peak line and its
/// neighbours; `None` if the largest line is at an end of the band.
pub fn peak_frequency(x: &[f64], dt_s: f64, fmin_hz: f64, fmax_hz: f64, df_hz: f64) -> Option<f64> {
    let n = x.len();
    if n < 4 || fmax_hz.is_nan() || fmin_hz.is_nan() || fmax_hz <= fmin_hz {
        return None;
    }
    let w: Vec<f64> = (0..n)
        .map(|i| {
            x[i] * (0.5 - 0.5 * (2.0 * std::f64::consts::PI * i as f64 / (n - 1) as f64).cos())
        })
        .collect();
    let nf = ((fmax_hz - fmin_hz) / df_hz).floor() as usize + 1;
    let mag: Vec<f64> = (0..nf)
        .map(|k| {
            let f = fmin_hz + k as f64 * df_hz;
            let dphi = 2.0 * std::f64::consts::PI * f * dt_s;
            let (c, s) = (dphi.cos(), dphi.sin());
            let (mut cr, mut ci) = (1.0f64, 0.0f64);
            let (mut re, mut im) = (0.0, 0.0);
            for &wi in &w {
                re += wi * cr;
                im -= wi * ci;
                let t = cr * c - ci * s;
                ci = cr * s + ci * c;
                cr = t;
            }
            (re * re + im * im).sqrt()
        })
        .collect();
    let (k, _) = mag.iter().enumerate().max_by(|a, b| a.1.total_cmp(b.1))?;
    if k == 0 || k + 1 >= nf {
        return None;
    }
    let (a, b, c) = (mag[k - 1], mag[k], mag[k + 1]);
    let den = a - 2.0 * b + c;
    let delta = if den != 0.0 { 0.5 * (a - c) / den } else { 0.0 };
    Some(fmin_hz + (k as f64 + delta) * df_hz)
}

/// Settings of [`pressure_sweep`].
#[derive(Clone, Debug, PartialEq)]
pub struct SweepSettings {
    /// Inflation pressures \[Pa\]; each must lie in `TireParams::valid_pressure_range`.
    pub pressures_pa: Vec<f64>,
    /// The two static deflections \[m\] whose settled forces give the secant vertical stiffness.
    pub deflections_m: [f64; 2],
    /// Settling of the static runs.
    pub settle: SettleCriterion,
    /// Record length of the hub response \[s\].
    pub record_s: f64,
    /// Band searched for the hub resonance \[Hz\].
    pub band_hz: (f64, f64),
}

impl Default for SweepSettings {
    /// 0.2-1.4 MPa in 0.2 MPa steps (inside GL073A's valid range, 0-1.4365 MPa), stiffness
    /// between 10 and 20 mm of deflection, 2 s hub records, hub resonance searched in 5-300 Hz.
    fn default() -> Self {
        Self {
            pressures_pa: (1..=7).map(|k| 0.2e6 * k as f64).collect(),
            deflections_m: [0.01, 0.02],
            settle: SettleCriterion::default(),
            record_s: 2.0,
            band_hz: (5.0, 300.0),
        }
    }
}

/// One pressure of the sweep.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SweepPoint {
    /// Inflation pressure \[Pa\].
    pub pressure_pa: f64,
    /// Settled Fz at the two deflections \[N\].
    pub fz_hub_n: [f64; 2],
    /// Secant vertical stiffness (Fz2 − Fz1)/(d2 − d1) on the flat road [N/m].
    pub vertical_stiffness_n_per_m: f64,
    /// Hub resonance of the free tire from the simulated vertical blow \[Hz\].
    pub hub_vertical_hz: f64,
    /// Same from the longitudinal blow \[Hz\].
    pub hub_longitudinal_hz: f64,
    /// The modal model's hub mode (wheel free, n = 1) \[Hz\].
    pub hub_modal_hz: f64,
}

/// Error naming the pressure and the range when `pressure_pa` is outside the valid range of the
/// parameters' pressure law.
pub fn check_pressure(params: &TireParams, pressure_pa: f64) -> Result<(), SimError> {
    params
        .check_pressure(pressure_pa)
        .map_err(|e| SimError::Model {
            message: e.to_string(),
        })
}

/// The pressure sweep: for each pressure of `set`, the settled static stiffness on the flat
/// road and the free tire's hub resonance (simulated and modal). `cfg.params` is the tyre;
/// `cfg`'s other fields (harmonics, contact, damping) are used as given.
pub fn pressure_sweep(cfg: &SlaveConfig, set: &SweepSettings) -> Result<Vec<SweepPoint>, SimError> {
    let [d1, d2] = set.deflections_m;
    if d1.is_nan() || d2.is_nan() || d2 <= d1 || d1 < 0.0 {
        return Err(SimError::Config {
            field: "deflections_m",
            value: format!("{d1}, {d2} (need 0 <= d1 < d2)"),
        });
    }
    let mut out = Vec::with_capacity(set.pressures_pa.len());
    for &p in &set.pressures_pa {
        check_pressure(&cfg.params, p)?;
        let c = cfg;
        let f1 = settled_static_at(c, p, d1, &set.settle)?;
        let f2 = settled_static_at(c, p, d2, &set.settle)?;
        let hv = simulated_hub_frequency_at(c, p, HubDirection::Vertical, set)?;
        let hl = simulated_hub_frequency_at(c, p, HubDirection::Longitudinal, set)?;
        let hm = modal_hub_frequency(&c.params, p, c.harmonics).ok_or_else(|| SimError::Model {
            message: format!("no wheel mode at n = 1 at p = {p} Pa"),
        })?;
        out.push(SweepPoint {
            pressure_pa: p,
            fz_hub_n: [f1.fz_hub_n, f2.fz_hub_n],
            vertical_stiffness_n_per_m: (f2.fz_hub_n - f1.fz_hub_n)
                / (f2.deflection_m - f1.deflection_m),
            hub_vertical_hz: hv,
            hub_longitudinal_hz: hl,
            hub_modal_hz: hm,
        });
    }
    Ok(out)
}

/// [`settled_static`] with the inflation pressure input at `pressure_pa`.
pub fn settled_static_at(
    cfg: &SlaveConfig,
    pressure_pa: f64,
    deflection_m: f64,
    crit: &SettleCriterion,
) -> Result<StaticPoint, SimError> {
    settled_static(
        &with_pressure(cfg, pressure_pa),
        deflection_m,
        0.2,
        1e-3,
        crit,
    )
}

fn simulated_hub_frequency_at(
    cfg: &SlaveConfig,
    pressure_pa: f64,
    dir: HubDirection,
    set: &SweepSettings,
) -> Result<f64, SimError> {
    simulated_hub_frequency(
        &with_pressure(cfg, pressure_pa),
        dir,
        set.record_s,
        5e-4,
        set.band_hz.0,
        set.band_hz.1,
    )
}

/// The configuration whose engine starts at `pressure_pa`: the engine builds its matrices at
/// the parameters' p0 and keeps the pressure input at p0, so the law's reference point is kept
/// and the pressure is moved by re-expressing Eq. 47 about `pressure_pa` (springs at p, same
/// slopes and quadratic terms about the new reference): k(p') is unchanged for every p'.
fn with_pressure(cfg: &SlaveConfig, pressure_pa: f64) -> SlaveConfig {
    let mut c = cfg.clone();
    let p = &mut c.params;
    let k = p.sidewall_stiffness(pressure_pa);
    let dp = pressure_pa - p.pressure_law.reference_pressure_pa;
    if let Some(q) = p.extensions.pressure_nonlinearity.as_mut() {
        // k(p0 + dp + e) = K + c(dp + e) + c2(dp + e)² = k(p) + (c + 2c2·dp)e + c2e²
        p.pressure_law.aa += 2.0 * q.aa2 * dp;
        p.pressure_law.bb += 2.0 * q.bb2 * dp;
        p.pressure_law.cc += 2.0 * q.cc2 * dp;
        p.pressure_law.dd += 2.0 * q.dd2 * dp;
    }
    p.springs.k_sr1_n_per_m2 = k.k_sr1;
    p.springs.k_sr2_n_per_m2 = k.k_sr2;
    p.springs.k_st1_n_per_m2 = k.k_st1;
    p.springs.k_st2_n_per_m2 = k.k_st2;
    p.pressure_law.reference_pressure_pa = pressure_pa;
    c
}
