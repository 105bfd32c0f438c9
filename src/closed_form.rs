//! Closed forms: Eq. 37-40 (in-extensible, Ω = 0, wheel fixed) with the corrected Eq. 42/43
//! signs (E16), and the rotating in-extensible closed form of MODEL.md §4.
//!
//! Eq. 37 (per unit belt length, u_θ = V cos nθ sin ωt):
//! K11 = EI/R⁴(n⁶−2n⁴+n²) + (pb/R)(n⁴−n²) + k_sr1n² + k_sθ1, K12 = −(k_sr1n² + k_sθ1),
//! K22 = E_sI_s/R_s⁴(n⁶−2n⁴+n²) + (k_sr1+k_sr2)n² + k_sθ1 + k_sθ2, masses ρA(1+n²), m_s(1+n²).
//! Eq. 39: ω² = [(ρAK22 + m_sK11) ∓ S] / (2ρAm_s(1+n²)), S = √((ρAK22 − m_sK11)² + 4ρAm_sK12²);
//! − gives f_n1 (in phase), + gives f_n2. Eq. 40/42 corrected (E16):
//! V/V_s = 2m_sK12/([ρAK22 − m_sK11] − S) for f_n1 (> 0), … + S for f_n2 (< 0).
//! The sidewall stiffnesses come from the pressure law at `pressure_pa` (Eq. 47).

use crate::params::TireParams;
use std::f64::consts::PI;

/// Eq. 39 result for one harmonic.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Eq39 {
    /// Harmonic number.
    pub n: usize,
    /// In-phase family frequency f_n1 [Hz].
    pub f1_hz: f64,
    /// Anti-phase family frequency f_n2 [Hz].
    pub f2_hz: f64,
    /// V_θ/V_sθ for f_n1 (> 0).
    pub ratio1: f64,
    /// V_θ/V_sθ for f_n2 (< 0).
    pub ratio2: f64,
}

/// Eq. 37 stiffness coefficients (K11, K12, K22) [N/m²] at pressure `pressure_pa`.
pub fn eq37(params: &TireParams, pressure_pa: f64, n: usize) -> (f64, f64, f64) {
    let nf = n as f64;
    let n2 = nf * nf;
    let r = params.geometry.belt_radius_m;
    let rs = params.geometry.sidewall_radius_m;
    let b = params.geometry.belt_width_m;
    let k = params.sidewall_stiffness(pressure_pa);
    let poly = n2 * n2 * n2 - 2.0 * n2 * n2 + n2;
    let k11 = params.belt.bending_stiffness_n_m2 / r.powi(4) * poly
        + pressure_pa * b / r * (n2 * n2 - n2)
        + k.k_sr1 * n2
        + k.k_st1;
    let k12 = -(k.k_sr1 * n2 + k.k_st1);
    let k22 = params.sidewall.bending_stiffness_n_m2 / rs.powi(4) * poly
        + (k.k_sr1 + k.k_sr2) * n2
        + k.k_st1
        + k.k_st2;
    (k11, k12, k22)
}

/// Eq. 39 frequencies and Eq. 40 amplitude ratios (signs corrected, E16).
pub fn eq39(params: &TireParams, pressure_pa: f64, n: usize) -> Eq39 {
    let (k11, k12, k22) = eq37(params, pressure_pa, n);
    let ra = params.belt.mass_per_length_kg_per_m;
    let ms = params.sidewall.mass_per_length_kg_per_m;
    let n2 = (n * n) as f64;
    let d = ra * k22 - ms * k11;
    let s = (d * d + 4.0 * ra * ms * k12 * k12).sqrt();
    let den = 2.0 * ra * ms * (1.0 + n2);
    let w1 = ((ra * k22 + ms * k11 - s) / den).max(0.0).sqrt();
    let w2 = ((ra * k22 + ms * k11 + s) / den).sqrt();
    Eq39 {
        n,
        f1_hz: w1 / (2.0 * PI),
        f2_hz: w2 / (2.0 * PI),
        ratio1: 2.0 * ms * k12 / (d - s),
        ratio2: 2.0 * ms * k12 / (d + s),
    }
}

/// Rotating-frame and fixed-frame frequencies of one in-extensible family (MODEL.md §4).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RotatingPair {
    /// Rotating frame, backward wave (∝ e^{i(ωt+nθ)}) [Hz].
    pub rot_backward_hz: f64,
    /// Rotating frame, forward wave (∝ e^{i(ωt−nθ)}) [Hz].
    pub rot_forward_hz: f64,
    /// Fixed frame backward = rot_backward − nΩ/2π [Hz] (may be negative: then it travels forward in space).
    pub fixed_backward_hz: f64,
    /// Fixed frame forward = rot_forward + nΩ/2π [Hz].
    pub fixed_forward_hz: f64,
}

/// MODEL.md §4: ω_b,f = [±2nΩ + √((1+n²)²ω0² + n²(n²−1)²Ω²)]/(1+n²) from the Ω = 0 frequency `f0_hz`
/// of the in-extensible model and spin `omega` [rad/s].
pub fn rotating(f0_hz: f64, n: usize, omega: f64) -> RotatingPair {
    let nf = n as f64;
    let n2 = nf * nf;
    let w0 = 2.0 * PI * f0_hz;
    let root = ((1.0 + n2).powi(2) * w0 * w0 + n2 * (n2 - 1.0).powi(2) * omega * omega).sqrt();
    let wb = (2.0 * nf * omega + root) / (1.0 + n2);
    let wf = (-2.0 * nf * omega + root) / (1.0 + n2);
    let h = 1.0 / (2.0 * PI);
    RotatingPair {
        rot_backward_hz: wb * h,
        rot_forward_hz: wf * h,
        fixed_backward_hz: (wb - nf * omega) * h,
        fixed_forward_hz: (wf + nf * omega) * h,
    }
}
