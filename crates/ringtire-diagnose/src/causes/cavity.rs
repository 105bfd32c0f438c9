//! `cavity`: the air cavity's acoustic modes (one per n ≥ 1 near n·c/(2πR_cav)) couple to the
//! belt's radial motion and repel the structural modes of the same n. The paper sees
//! structure-cavity peaks at 120 and 240 Hz (n = 1, 2) that its model lacks (docs/MODEL.md §9
//! item 9). Two forms of the core's `extensions::Cavity` (MODEL.md §11):
//! * default, the fixed resonator (`cav_gas` = 0): nearly pressure independent;
//! * with `RINGTIRE_DIAGNOSE_CAVITY_GAS` = 1, the air of the torus as an adiabatic gas duct (`cav_gas` = 1):
//!   the mode at n·c/(2πR_cav) whatever the pressure (an ideal gas's speed of sound does not
//!   depend on it), air mass and coupling both ∝ p + p_atm, so the repulsion grows with the
//!   inflation pressure.

use super::{Cause, DataSummary};
use crate::fitting::FreeParam;
use crate::model::TireModel;
use ringtire::extensions::ATMOSPHERIC_PRESSURE_PA;

pub struct CavityCause;

/// Cavity ring radius as a fraction of R (GL073A: 0.7·0.65 m gives c/(2πR_cav) = 120 Hz at c = 343 m/s).
/// Only c/R_cav is identifiable from frequencies, so the ratio only fixes the scale of `cav_c`.
pub const CAVITY_RADIUS_RATIO: f64 = 0.7;
/// Modal mass of the acoustic coordinate, kg/m. In the gas duct it only normalises that
/// coordinate: no frequency depends on it.
pub const CAVITY_MASS: f64 = 0.5;
/// Ratio of specific heats of air (the adiabatic bulk modulus is γ·p_abs).
pub const AIR_GAMMA: f64 = 1.4;
/// Thinnest cavity section the coupling bound allows, as a fraction of R (a low-profile tyre).
pub const MIN_SECTION_HEIGHT_RATIO: f64 = 0.3;

/// The environment variable that switches the cause to the gas duct (value `1`). Off by default:
/// the gas form raises the independent generator's cavity hits but the first generator's
/// two-cause search does not yet find a strongly coupled gas cavity next to a hub compliance.
pub const GAS_FORM_ENV: &str = "RINGTIRE_DIAGNOSE_CAVITY_GAS";

/// Largest coupling of the fixed resonator for which the n = 1 stiffness stays positive definite
/// with margin.
fn k_max_resonator(base: &TireModel) -> f64 {
    let w = 343.0 / (CAVITY_RADIUS_RATIO * base.r);
    0.8 * ((base.k_sr1 + base.k_st1) * CAVITY_MASS * w * w).sqrt()
}

impl CavityCause {
    /// Whether the cause uses the gas duct (`cav_gas` = 1) rather than the fixed resonator:
    /// the environment variable `RINGTIRE_DIAGNOSE_CAVITY_GAS` = `1`.
    pub fn gas_form() -> bool {
        std::env::var(GAS_FORM_ENV).is_ok_and(|v| v == "1")
    }

    /// Largest coupling the cause fits and the synthetic cases draw, N/m²: the gas duct's
    /// physical bound [`CavityCause::k_max_gas`], or for the fixed resonator the largest coupling
    /// for which the n = 1 stiffness stays positive definite with margin.
    pub fn k_max(base: &TireModel) -> f64 {
        if Self::gas_form() {
            Self::k_max_gas(base)
        } else {
            k_max_resonator(base)
        }
    }

    /// Largest physical coupling at p0, N/m². The duct of section A = b_c·h at mean radius R_c,
    /// bounded by a belt width b_c ≤ b, has k = γ·(p0 + p_atm)·b_c²·R/(A·R_c) (the bulk modulus
    /// times the belt's volume change per unit u_r, per unit cavity volume); it is largest for
    /// the whole belt width and the thinnest section h = 0.3·R (R_c = R − h/2).
    pub fn k_max_gas(base: &TireModel) -> f64 {
        let h = MIN_SECTION_HEIGHT_RATIO * base.r;
        let r_c = base.r - 0.5 * h;
        AIR_GAMMA * (base.p0 + ATMOSPHERIC_PRESSURE_PA) * base.b * base.r / (h * r_c)
    }
}

impl Cause for CavityCause {
    fn name(&self) -> &'static str {
        "cavity"
    }
    fn description(&self) -> &'static str {
        if Self::gas_form() {
            "air-cavity acoustic modes coupled to the belt: an extra mode at n·c/(2πR_cav) per harmonic, independent of pressure, that repels the structural modes of the same n more strongly the higher the pressure (air mass and coupling ∝ absolute pressure)"
        } else {
            "air-cavity acoustic modes coupled to the belt: an extra mode near n·c/(2πR_cav) per harmonic that repels structural modes of the same n, nearly independent of pressure"
        }
    }
    fn parameters(&self, base: &TireModel, _d: &DataSummary) -> Vec<FreeParam> {
        // R_cav and the coordinate's mass are fixed: in the gas duct the frequencies depend only on
        // c/R_cav and the coupling k at p0 (its pressure scaling is the gas law's, not free).
        // The resonator: only c/R_cav and k²/m are identifiable, up to the positive-definiteness
        // limit itself (k_max without its 0.8 margin): the measured tyre's springs may be
        // stiffer than the base values, which allows more. The gas duct: its physical bound
        // with the same margin, so a coupling at the bound (where the synthetic cases can draw
        // it) stays inside the box when the jointly fitted baseline trades against it.
        let k_top = if Self::gas_form() {
            Self::k_max_gas(base) / 0.8
        } else {
            k_max_resonator(base) / 0.8
        };
        vec![
            FreeParam::linear("cav_c", 200.0, 520.0),
            FreeParam::linear("cav_k", 0.0, k_top),
        ]
    }
    fn profile(&self) -> Option<(usize, Vec<f64>)> {
        // c/R_cav sweeps the cavity mode across the structural ones: a fine grid (~25 m/s).
        Some((0, (0..=12).map(|i| i as f64 / 12.0).collect()))
    }
    fn applies(&self, _base: &TireModel, d: &DataSummary) -> bool {
        d.max_n >= 1
    }
    fn enable(&self, model: &mut TireModel) {
        let r = CAVITY_RADIUS_RATIO * model.r;
        for (s, v) in [
            ("cav_c", 343.0),
            ("cav_R", r),
            ("cav_m", CAVITY_MASS),
            ("cav_k", 0.0),
            ("cav_gas", if Self::gas_form() { 1.0 } else { 0.0 }),
        ] {
            let _ = model.set_symbol(s, v);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    /// The cause's model with the gas form (what [`GAS_FORM_ENV`] = 1 selects).
    fn enabled(base: &TireModel) -> TireModel {
        let mut m = base.clone();
        CavityCause.enable(&mut m);
        m.set_symbol("cav_gas", 1.0).unwrap();
        m.set_symbol("cav_m", CAVITY_MASS).unwrap();
        m
    }

    /// Uncoupled, the cause's cavity mode is the duct's n-th acoustic mode n·c/(2πR_cav) at every
    /// pressure (an ideal gas's c = √(γ·R_air·T) does not depend on it).
    #[test]
    fn uncoupled_cavity_mode_is_n_c_over_2pi_r_at_every_pressure() {
        let base = TireModel::gl073a();
        let mut m = enabled(&base);
        let c = (AIR_GAMMA * 287.05 * 300.0f64).sqrt();
        m.set_symbol("cav_c", c).unwrap();
        let r_cav = m.get_symbol("cav_R").unwrap();
        for p in [0.3e6, 0.8e6, 1.2e6] {
            let ms = m.modes(p, 0.0);
            for n in 1..=4 {
                let f = n as f64 * c / (2.0 * PI * r_cav);
                // k = 0: only the eigensolver's rounding separates them
                assert!(
                    ms.iter().any(|x| x.n == n
                        && x.family == ringtire::Family::Other
                        && (x.freq_hz / f - 1.0).abs() < 1e-9),
                    "p={p} n={n}: no mode at {f} Hz"
                );
            }
        }
    }

    /// The gas law's p_abs scaling of the structure-cavity split. At coincidence and weak
    /// coupling the two modes of harmonic n are λ0 ± |H| (λ = ω²) with H the coupling in
    /// mass-normalised coordinates: gas duct |H|² = Ω²·φ²·πR·k·s, s = (p + p_atm)/(p0 + p_atm);
    /// fixed resonator |H|² = φ²·πR·k_r²/m_r (φ the structural mode's belt-radial amplitude).
    /// Their ratio Ω²·k·s·m_r/k_r² cancels the structure's shape, which changes with pressure,
    /// and must follow s from 0.3 to 1.2 MPa.
    #[test]
    fn split_squared_scales_with_absolute_pressure() {
        let base = TireModel::gl073a();
        let n = 2;
        let (k_gas, k_res, m_res) = (1.0e3, 1.0e3, CAVITY_MASS);
        let gap2 = |m: &TireModel, p: f64, f0: f64| -> f64 {
            let mut near: Vec<f64> = m
                .modes(p, 0.0)
                .iter()
                .filter(|x| x.n == n && (x.freq_hz / f0 - 1.0).abs() < 0.1)
                .map(|x| x.freq_hz)
                .collect();
            near.sort_by(f64::total_cmp);
            assert_eq!(near.len(), 2, "p={p}: {near:?}");
            let w = |f: f64| (2.0 * PI * f).powi(2);
            (w(near[1]) - w(near[0])).powi(2)
        };
        for p in [0.3e6, 0.8e6, 1.2e6] {
            let f0 = base
                .modes(p, 0.0)
                .iter()
                .find(|x| x.n == n && x.family == ringtire::Family::InPhase)
                .unwrap()
                .freq_hz;
            let omega = 2.0 * PI * f0;
            let mut gas = enabled(&base);
            let r_cav = gas.get_symbol("cav_R").unwrap();
            gas.set_symbol("cav_k", k_gas).unwrap();
            gas.set_symbol("cav_c", omega * r_cav / n as f64).unwrap();
            let mut res = enabled(&base);
            res.set_symbol("cav_gas", 0.0).unwrap();
            res.set_symbol("cav_m", m_res).unwrap();
            res.set_symbol("cav_k", k_res).unwrap();
            // the resonator's own ω² is (nc/R_cav)² + k/m: put that on the structural mode
            let c_res = (omega * omega - k_res / m_res).sqrt() * r_cav / n as f64;
            res.set_symbol("cav_c", c_res).unwrap();
            let s = (p + ATMOSPHERIC_PRESSURE_PA) / (base.p0 + ATMOSPHERIC_PRESSURE_PA);
            let ratio = gap2(&gas, p, f0) / gap2(&res, p, f0);
            let expected = omega * omega * k_gas * s * m_res / (k_res * k_res);
            // detuning by the diagonal shifts (πR·k·φ² on the structure) is ≤ 6 % of the gap
            // here and enters the gap² at second order (0.4 % measured); without the gas law the
            // ratio would be off by 1/s, −31 % to +125 %: 2 % separates the two
            assert!(
                (ratio / expected - 1.0).abs() < 0.02,
                "p={p}: ratio {ratio}, gas law {expected}"
            );
        }
    }

    /// The coupling bound covers a real heavy tyre's duct: the whole belt width over a section
    /// of height R − r_rim (GL073A on a 20" rim, r_rim = 0.254 m).
    #[test]
    fn coupling_bound_covers_a_full_width_cavity() {
        let base = TireModel::gl073a();
        let h = base.r - 0.254;
        let r_c = base.r - 0.5 * h;
        let k = AIR_GAMMA * (base.p0 + ATMOSPHERIC_PRESSURE_PA) * base.b * base.r / (h * r_c);
        assert!(CavityCause::k_max_gas(&base) > k);
        assert!(
            CavityCause::k_max(&base) < 3.0 * k,
            "a physical bound, not an open range"
        );
    }
}
