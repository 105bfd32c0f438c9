//! Optional physical effects beyond the paper's model (all `None` by default).
//!
//! Each is honoured by [`crate::harmonic::assemble`], so the FMU, the fitter and the diagnosis see the
//! same physics. `TireParams::set_symbol` on any symbol of an extension enables it, with the neutral
//! defaults below for its other fields.

use serde::{Deserialize, Serialize};

/// All optional extensions. `None` = effect absent (the paper's model).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Extensions {
    /// Acoustic cavity modes coupled to the belt radial motion.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub cavity: Option<Cavity>,
    /// Quadratic term of the sidewall pressure law (makes the law `PressureLaw::Quadratic`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub pressure_nonlinearity: Option<PressureNonlinearity>,
    /// Pressure pre-tension of the sidewall ring (relaxes assumption A5 of MODEL.md §4).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sidewall_pretension: Option<SidewallPretension>,
    /// A point mass and a local radial spring on the belt (splits cos/sin doublets).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub nonuniformity: Option<Nonuniformity>,
    /// Wheel free but tied to ground by isotropic hub springs.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub hub_compliance: Option<HubCompliance>,
}

/// Cavity model, per harmonic n ≥ 1 one acoustic (c, s) pair `a`, in one of two forms chosen by
/// `gas_law` (MODEL.md §11):
///
/// * `gas_law = 0`, fixed resonator: per unit belt length kinetic energy ½·m·ȧ², potential
///   ½·m·(n·c/R_cav)²·a² and coupling ½·k·(a − u_r)², none of them pressure dependent.
/// * `gas_law = 1`, the air of the torus as an adiabatic 1-D duct: density ρ ∝ p_abs and bulk
///   modulus γ·p_abs with p_abs = p + [`ATMOSPHERIC_PRESSURE_PA`], so the speed of sound c does not
///   depend on the pressure while the air mass and the coupling both scale with
///   s = (p + p_atm)/(p0 + p_atm), p0 the tyre's Eq. 47 reference pressure (the pressure at which
///   `cav_k` is quoted, as the sidewall springs are). In belt-radial units the duct is
///   ½·s·m_n·ȧ² + ½·s·k·(a − u_r)² with m_n = k·(R_cav/(n·c))²: no air spring of its own (a static
///   belt wave only moves the air around the ring) and the uncoupled cavity mode at n·c/R_cav.
///   Assembled in the coordinate b = a·√(m_n/m) whose modal mass is m, so k = 0 stays regular:
///   ½·s·m·ḃ² + ½·s·[m·ω_n²·b² − 2·ω_n·√(k·m)·b·u_r + k·u_r²], ω_n = n·c/R_cav; `cav_m` then only
///   scales the acoustic coordinate and no frequency depends on it.
///
/// The air is taken to co-rotate with the tyre (no Coriolis term on the air), so in the fixed
/// frame cavity waves split by ±nΩ like the structure.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Cavity {
    /// `cav_c`: speed of sound in the cavity [m/s]. Default 343 (air, 20 °C).
    pub speed_of_sound_mps: f64,
    /// `cav_R`: effective (mean) radius of the annular cavity [m]. Default 0.455, which puts the
    /// n = 1 cavity mode at 120 Hz and n = 2 at 240 Hz, the resonances the paper reports.
    pub radius_m: f64,
    /// `cav_m`: acoustic modal mass per unit belt length [kg/m]. Default 1.0.
    pub modal_mass_kg_per_m: f64,
    /// `cav_k`: belt-cavity coupling stiffness per unit belt length [N/m²] (gas law: at p0).
    /// Default 2e4 (weak).
    pub coupling_n_per_m2: f64,
    /// `cav_gas`: 0 the fixed resonator, 1 the adiabatic gas duct (see the type). Default 0.
    #[serde(default, skip_serializing_if = "is_zero")]
    pub gas_law: f64,
}

fn is_zero(v: &f64) -> bool {
    *v == 0.0
}

/// Atmospheric pressure that turns the gauge inflation pressure into the absolute pressure of
/// the cavity gas [Pa].
pub const ATMOSPHERIC_PRESSURE_PA: f64 = 101_325.0;

/// The cavity's terms of one harmonic block, already multiplied by the block's length factor:
/// M_aa on the acoustic pair, K_aa, K_au (acoustic × belt u_r, symmetric) and K_uu (added to u_r).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CavityTerms {
    /// Mass of each acoustic coordinate [kg].
    pub m_aa: f64,
    /// Stiffness of each acoustic coordinate [N/m].
    pub k_aa: f64,
    /// Stiffness between an acoustic coordinate and the belt u_r of the same trig [N/m].
    pub k_au: f64,
    /// Stiffness added to each belt u_r coordinate [N/m].
    pub k_uu: f64,
}

impl Cavity {
    /// Terms of harmonic `n` ≥ 1 at gauge pressure `pressure_pa` [Pa] for a tyre of Eq. 47
    /// reference pressure `reference_pressure_pa` [Pa]; `length` = f·R, the factor that turns
    /// per-unit-length energies into the block's (π·R for n ≥ 1, MODEL.md §5).
    pub fn terms(
        &self,
        n: usize,
        pressure_pa: f64,
        reference_pressure_pa: f64,
        length: f64,
    ) -> CavityTerms {
        let wc = n as f64 * self.speed_of_sound_mps / self.radius_m;
        if self.gas_law == 0.0 {
            let mc = length * self.modal_mass_kg_per_m;
            let kc = length * self.coupling_n_per_m2;
            return CavityTerms {
                m_aa: mc,
                k_aa: mc * wc * wc + kc,
                k_au: -kc,
                k_uu: kc,
            };
        }
        let s = (pressure_pa + ATMOSPHERIC_PRESSURE_PA)
            / (reference_pressure_pa + ATMOSPHERIC_PRESSURE_PA);
        let (m, k) = (self.modal_mass_kg_per_m, self.coupling_n_per_m2);
        let ls = length * s;
        CavityTerms {
            m_aa: ls * m,
            k_aa: ls * m * wc * wc,
            k_au: -ls * wc * (k * m).sqrt(),
            k_uu: ls * k,
        }
    }
}

impl Default for Cavity {
    fn default() -> Self {
        Self {
            speed_of_sound_mps: 343.0,
            radius_m: 0.455,
            modal_mass_kg_per_m: 1.0,
            coupling_n_per_m2: 2.0e4,
            gas_law: 0.0,
        }
    }
}

/// Quadratic pressure term: k = K + (p − p0)·coef + (p − p0)²·coef2 [coef2 in N/m² per Pa²].
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PressureNonlinearity {
    /// `AA2`, for k_sr1 [N/m²/Pa²].
    pub aa2: f64,
    /// `BB2`, for k_sr2 [N/m²/Pa²].
    pub bb2: f64,
    /// `CC2`, for k_sθ1 [N/m²/Pa²].
    pub cc2: f64,
    /// `DD2`, for k_sθ2 [N/m²/Pa²].
    pub dd2: f64,
}

/// Sidewall pre-tension T_s = η_s·p·b·R_s [N]. It enters U_s exactly as σ0A enters U_c
/// (R_s·T_s(½χe_s² + ½β_s²)), with no follower term: the load that equilibrates T_s is taken to do
/// no work in the perturbation. Per harmonic it adds (×π, or 2π at n = 0) T_s/R_s·[n² on u_sr,
/// 1 on u_sθ, n·J coupling] plus χ·T_s/R_s to the extensional term (see `harmonic`).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SidewallPretension {
    /// `eta_s`: dimensionless pre-tension factor. Default 0 (no effect).
    pub eta_s: f64,
}

/// A point mass Δm and a local radial spring at belt material angle θ0.
///
/// Per harmonic n it adds Δm·v vᵀ (v = [cos nθ0, sin nθ0], n = 0: v = [1]) to the u_r and u_θ mass
/// sub-blocks (with the matching Coriolis −2ΩΔm and centrifugal −Ω²Δm terms in the rotating
/// frame) and k·v vᵀ to the u_r stiffness sub-block. Coupling between different harmonics is
/// neglected: first-order degenerate perturbation theory, exact to O(Δm/ρ_b) for the doublet
/// split. The fixed-frame matrices use the mass frozen at t = 0 (exact only for Ω = 0).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Nonuniformity {
    /// `nu_m`: point mass [kg]. Default 0.
    pub mass_kg: f64,
    /// `nu_angle`: belt material angle of mass and spring [rad]. Default 0.
    pub angle_rad: f64,
    /// `nu_k`: local radial stiffness [N/m]. Default 0.
    pub radial_stiffness_n_per_m: f64,
}

/// Hub compliance: the wheel DOFs (x*, y* at n = 1, γ at n = 0) are present and tied to ground by
/// isotropic springs (isotropic ⇒ time-invariant in both frames). `WheelBc::Fixed` = infinite.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HubCompliance {
    /// `k_hub`: translational hub stiffness [N/m]. Default 1e12 (nearly rigid).
    pub translational_n_per_m: f64,
    /// `k_hub_rot`: rotational hub stiffness [N·m/rad]. Default 1e12 (nearly rigid).
    pub rotational_nm_per_rad: f64,
}

impl Default for HubCompliance {
    fn default() -> Self {
        Self {
            translational_n_per_m: 1.0e12,
            rotational_nm_per_rad: 1.0e12,
        }
    }
}
