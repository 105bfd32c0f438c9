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

/// Cavity model: per harmonic n ≥ 1 one acoustic (c, s) pair `a` with, per unit belt length,
/// kinetic energy ½·m·ȧ², potential ½·m·(n·c/R_cav)²·a² and coupling ½·k·(a − u_r)².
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
    /// `cav_k`: belt-cavity coupling stiffness per unit belt length [N/m²]. Default 2e4 (weak).
    pub coupling_n_per_m2: f64,
}

impl Default for Cavity {
    fn default() -> Self {
        Self {
            speed_of_sound_mps: 343.0,
            radius_m: 0.455,
            modal_mass_kg_per_m: 1.0,
            coupling_n_per_m2: 2.0e4,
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
