//! Tire parameters (SI units, names carry the unit), validation, TOML I/O, symbol access and the
//! sidewall pressure law (Eq. 47).
//!
//! Defaults ([`TireParams::gl073a`]) are the paper's Tables 1-3 with the unit reading of MODEL.md §1
//! (k's in N/m² per unit length, EI in N·m², m_s in kg/m, p in Pa, AA..DD dimensionless).

use crate::error::ParamError;
use crate::extensions::{
    Cavity, Extensions, HubCompliance, Nonuniformity, PressureNonlinearity, SidewallPretension,
};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// Ring geometry.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Geometry {
    /// `R`: belt ring radius [m]. Table 1: 0.65.
    pub belt_radius_m: f64,
    /// `R_s`: sidewall ring radius [m]. Not in the paper; default R_s = R (MODEL.md §8: Eq. 17 is
    /// self-consistent only then, and Eq. 39 sees R_s only through E_sI_s/R_s⁴).
    pub sidewall_radius_m: f64,
    /// `b`: belt width [m]. Table 1: 0.35.
    pub belt_width_m: f64,
}

/// Belt ring properties.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Belt {
    /// `rhoA`: belt mass per unit length [kg/m]. Table 1: 19.64.
    pub mass_per_length_kg_per_m: f64,
    /// `EI`: belt bending stiffness [N·m²] (Table 2 says N/m, E12). Table 2: 48.670.
    pub bending_stiffness_n_m2: f64,
    /// `EA`: belt extensional stiffness [N]. Not in the paper; default 1e10 keeps the full
    /// model within 1e-4 of Eq. 39 (MODEL.md §7.2, MODEL.md §9).
    pub extensional_stiffness_n: f64,
}

/// Sidewall ring properties.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Sidewall {
    /// `m_s`: sidewall mass per unit length [kg/m] (Table 1 says kg/rad, E11). Table 1: 10.
    pub mass_per_length_kg_per_m: f64,
    /// `EsIs`: sidewall bending stiffness [N·m²]. Table 2: 38.479.
    pub bending_stiffness_n_m2: f64,
    /// `EsAs`: sidewall extensional stiffness [N]. Not in the paper; default 1e10 (as EA).
    pub extensional_stiffness_n: f64,
}

/// Sidewall spring stiffnesses at the reference pressure p0, per unit circumferential length.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Springs {
    /// `k_sr1`: belt-sidewall radial [N/m²]. Table 2: 7.111e6.
    pub k_sr1_n_per_m2: f64,
    /// `k_sr2`: sidewall-wheel radial [N/m²]. Table 2: 3.957e6.
    pub k_sr2_n_per_m2: f64,
    /// `k_st1`: belt-sidewall tangential (k_sθ1) [N/m²]. Table 2: 1.087e6.
    pub k_st1_n_per_m2: f64,
    /// `k_st2`: sidewall-wheel tangential (k_sθ2) [N/m²]. Table 2: 9.003e6.
    pub k_st2_n_per_m2: f64,
}

/// Coefficients of the linear pressure law, Eq. 47: k(p) = K + (p − p0)·coef.
///
/// Sign (erratum E20): with Table 3 as printed (all coefficients < 0) every sidewall stiffness
/// *rises* as the pressure falls, so family 2 and f_11 rise at low pressure (MODEL.md §7.4, first
/// table). Negating AA..DD (the "flipped" reading) makes every frequency fall with pressure, as
/// Eqs. 45-46 and tyres in general suggest (MODEL.md §7.4, second table). The printed sign is the default.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PressureLawParams {
    /// `p0`: reference (nominal) inflation pressure [Pa]. Table 1: 0.8e6.
    pub reference_pressure_pa: f64,
    /// `AA`: dk_sr1/dp [N/m² per Pa, dimensionless]. Table 3: −6.371.
    pub aa: f64,
    /// `BB`: dk_sr2/dp. Table 3: −1.451.
    pub bb: f64,
    /// `CC`: dk_sθ1/dp. Table 3: −1.537.
    pub cc: f64,
    /// `DD`: dk_sθ2/dp. Table 3: −1.244.
    pub dd: f64,
}

/// Wheel (rim) properties; used when the wheel is free (`WheelBc::Free`) or hub-compliant.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Wheel {
    /// `m_w`: wheel mass [kg]. Not in the paper; placeholder 100 (MODEL.md §7.5).
    pub mass_kg: f64,
    /// `I_w`: wheel polar moment of inertia [kg·m²]. Not in the paper; placeholder 10.
    pub inertia_kg_m2: f64,
    /// `r_w`: radius at which k_sθ2 acts on the wheel [m]. Eq. 17g implies r_w = R_s: `None`
    /// (the key left out of a file) follows R_s; read it with [`TireParams::spring_radius_m`].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub spring_radius_m: Option<f64>,
}

/// Modelling conventions the paper leaves open (MODEL.md §1).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Conventions {
    /// `chi`: 1 = pre-stress also works through ½e² (Eq. 7 literally, default); 0 = printed Eq. 17.
    /// Equivalent to EA → EA + χσ0A; no effect when in-extensible (E7).
    pub chi: f64,
    /// `L1`: length element of the belt-sidewall springs [m per rad]. `None` (the key left out of
    /// a file) follows R (E6); read it with [`TireParams::l1_m`].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub l1_m: Option<f64>,
    /// `L2`: length element of the sidewall-wheel springs [m per rad]. `None` follows R_s (E6);
    /// read it with [`TireParams::l2_m`].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub l2_m: Option<f64>,
}

/// Which damping model `assemble` uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum DampingModel {
    /// No damping (C = 0).
    None,
    /// Rayleigh: C = α·M + β·K(Ω = 0).
    Rayleigh,
    /// Modal: every Ω = 0 undamped mode gets ratio ζ (C = MΦ diag(2ζω) ΦᵀM).
    Modal,
}

/// Damping (not in the paper, MODEL.md §9.6). Default: modal, ζ = 2 % (hammer tests on tyres show a few %).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Damping {
    /// Model selector: `none`, `rayleigh` or `modal`.
    pub model: DampingModel,
    /// `alpha_R`: Rayleigh mass coefficient [1/s].
    pub alpha_r_per_s: f64,
    /// `beta_R`: Rayleigh stiffness coefficient [s].
    pub beta_r_s: f64,
    /// `zeta`: modal damping ratio [-], 0 ≤ ζ < 1.
    pub zeta: f64,
}

/// Plausibility limits of the tire's operating inputs. They do not enter the model; a simulation
/// (the FMU, `ringtire simulate`) warns when an input passes them, because the ring model's
/// assumptions (small deflection, contact with the belt only, a tire used within its rating) no
/// longer hold there.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OperatingLimits {
    /// `h_sec`: section height [m], from the rim seat to the tread surface. A deflection (hub
    /// penetration into the road) beyond it would put the rim on the road. Default 0.396 = R − the
    /// 20-inch rim's radius 0.254 m (GL073A is a 16.00R20).
    #[serde(default = "default_section_height_m")]
    pub section_height_m: f64,
    /// `v_rated`: rated (maximum) speed [m/s]. Default 120 km/h = 33.33 m/s, speed symbol L, the
    /// common rating of heavy truck tires.
    #[serde(default = "default_speed_rating_mps")]
    pub speed_rating_mps: f64,
}

fn default_section_height_m() -> f64 {
    0.65 - 0.254
}

fn default_speed_rating_mps() -> f64 {
    120.0 / 3.6
}

impl Default for OperatingLimits {
    fn default() -> Self {
        Self {
            section_height_m: default_section_height_m(),
            speed_rating_mps: default_speed_rating_mps(),
        }
    }
}

/// Complete parameter set of the ring model. SI units; every field name carries its unit.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TireParams {
    /// Radii and width.
    pub geometry: Geometry,
    /// Belt ring.
    pub belt: Belt,
    /// Sidewall ring.
    pub sidewall: Sidewall,
    /// Sidewall springs at p0.
    pub springs: Springs,
    /// Linear pressure law coefficients (Eq. 47).
    pub pressure_law: PressureLawParams,
    /// Wheel.
    pub wheel: Wheel,
    /// χ, L1, L2.
    pub conventions: Conventions,
    /// Damping model.
    pub damping: Damping,
    /// Optional extensions (all absent by default).
    #[serde(default)]
    pub extensions: Extensions,
    /// Plausibility limits of the operating inputs (defaults when the section is absent).
    #[serde(default)]
    pub limits: OperatingLimits,
}

/// Sidewall spring stiffnesses at one pressure [N/m² per unit length].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SidewallStiffness {
    /// k_sr1 [N/m²].
    pub k_sr1: f64,
    /// k_sr2 [N/m²].
    pub k_sr2: f64,
    /// k_sθ1 [N/m²].
    pub k_st1: f64,
    /// k_sθ2 [N/m²].
    pub k_st2: f64,
}

/// A sidewall pressure law: stiffnesses as a function of the inflation pressure.
pub trait SidewallPressureLaw {
    /// Stiffnesses at pressure `pressure_pa` [Pa] given the values `base` at p0.
    fn stiffness(&self, base: &Springs, pressure_pa: f64) -> SidewallStiffness;
}

/// The pressure laws implemented. New laws (e.g. Eqs. 45-46) add a variant here.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum PressureLaw {
    /// Eq. 47 as printed: k = K + (p − p0)·coef, coef = [AA, BB, CC, DD].
    Linear {
        /// p0 [Pa].
        p0: f64,
        /// [AA, BB, CC, DD] [N/m² per Pa].
        coef: [f64; 4],
    },
    /// Eq. 47 plus (p − p0)²·coef2, coef2 = [AA2, BB2, CC2, DD2] [N/m² per Pa²].
    Quadratic {
        /// p0 [Pa].
        p0: f64,
        /// Linear coefficients.
        coef: [f64; 4],
        /// Quadratic coefficients.
        coef2: [f64; 4],
    },
}

impl SidewallPressureLaw for PressureLaw {
    fn stiffness(&self, base: &Springs, p: f64) -> SidewallStiffness {
        let k0 = [
            base.k_sr1_n_per_m2,
            base.k_sr2_n_per_m2,
            base.k_st1_n_per_m2,
            base.k_st2_n_per_m2,
        ];
        let mut k = [0.0; 4];
        match *self {
            PressureLaw::Linear { p0, coef } => {
                for i in 0..4 {
                    k[i] = k0[i] + (p - p0) * coef[i];
                }
            }
            PressureLaw::Quadratic { p0, coef, coef2 } => {
                let dp = p - p0;
                for i in 0..4 {
                    k[i] = k0[i] + dp * coef[i] + dp * dp * coef2[i];
                }
            }
        }
        SidewallStiffness {
            k_sr1: k[0],
            k_sr2: k[1],
            k_st1: k[2],
            k_st2: k[3],
        }
    }
}

/// Smallest fraction of its reference value (the value at p0) a pressure-dependent sidewall
/// stiffness may reach inside [`TireParams::valid_pressure_range`].
///
/// Eq. 47 is a straight-line fit; far from p0 it extrapolates to springs that vanish and then
/// change sign (with Table 3 as printed, k_sθ1 reaches 0 at 1.51 MPa). A spring at 10 % of its
/// reference already changes the frequencies it governs by up to √10 ≈ 3× from p0 and the
/// static vertical stiffness it carries by up to 10×, well beyond what a linear fit can be trusted
/// for, while a smaller floor would admit pressures where the model's tire is a different,
/// nearly unsupported ring. The floor also keeps every stiffness bounded away from the sign
/// change, so the range is not a round-off question.
pub const MIN_STIFFNESS_FRACTION: f64 = 0.1;

/// Interval of inflation pressures [Pa] in which the parameters' pressure law is usable
/// (see [`TireParams::valid_pressure_range`]). `max_pa` is `f64::INFINITY` when no stiffness
/// falls with pressure.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PressureRange {
    /// Lowest admissible gauge pressure [Pa] (≥ 0).
    pub min_pa: f64,
    /// Highest admissible pressure [Pa] (may be +∞).
    pub max_pa: f64,
    /// Symbol of the stiffness that sets `min_pa` (`"p >= 0"` when the gauge pressure does).
    pub min_limited_by: &'static str,
    /// Symbol of the stiffness that sets `max_pa` (`"none"` when unbounded).
    pub max_limited_by: &'static str,
}

impl PressureRange {
    /// True when `pressure_pa` lies in [min_pa, max_pa].
    pub fn contains(&self, pressure_pa: f64) -> bool {
        pressure_pa >= self.min_pa && pressure_pa <= self.max_pa
    }
}

impl std::fmt::Display for PressureRange {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "[{:.6e}, {:.6e}] Pa (every sidewall stiffness >= {} of its value at p0; lower end set by {}, upper by {})",
            self.min_pa,
            self.max_pa,
            MIN_STIFFNESS_FRACTION,
            self.min_limited_by,
            self.max_limited_by
        )
    }
}

/// Interval of dp = p − p0 around 0 where K + c·dp + c2·dp² ≥ f·K, i.e. where
/// g(dp) = (1 − f)K + c·dp + c2·dp² ≥ 0 with g(0) ≥ 0: (lower, upper), ±∞ when unbounded.
fn stiffness_interval(k_ref: f64, c: f64, c2: f64) -> (f64, f64) {
    let g0 = (1.0 - MIN_STIFFNESS_FRACTION) * k_ref;
    if c2 == 0.0 {
        if c > 0.0 {
            (-g0 / c, f64::INFINITY)
        } else if c < 0.0 {
            (f64::NEG_INFINITY, -g0 / c)
        } else {
            (f64::NEG_INFINITY, f64::INFINITY)
        }
    } else {
        let disc = c * c - 4.0 * c2 * g0;
        if disc < 0.0 {
            // no real root: c2 > 0 (g > 0 everywhere, since g0 ≥ 0)
            return (f64::NEG_INFINITY, f64::INFINITY);
        }
        let sq = disc.sqrt();
        // roots without cancellation: q = −(c + sign(c)·√disc)/2, r1 = q/c2, r2 = g0/q
        let q = -0.5 * (c + if c >= 0.0 { sq } else { -sq });
        let (r1, r2) = if q == 0.0 {
            (0.0, 0.0)
        } else {
            (q / c2, g0 / q)
        };
        let (lo, hi) = if r1 < r2 { (r1, r2) } else { (r2, r1) };
        if c2 > 0.0 {
            // g ≥ 0 outside (lo, hi); 0 is outside, on the side with g0 ≥ 0
            if hi <= 0.0 {
                (hi, f64::INFINITY)
            } else {
                (f64::NEG_INFINITY, lo)
            }
        } else {
            (lo, hi)
        }
    }
}

/// An operating point: inflation pressure and rolling speed. Ω = speed/R [rad/s].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OperatingPoint {
    /// Inflation pressure p [Pa] (enters the belt pre-tension pbR, the follower load and Eq. 47).
    pub pressure_pa: f64,
    /// Rolling speed V [m/s]; spin Ω = V/R, positive = +θ (counter-clockwise).
    pub speed_mps: f64,
}

impl OperatingPoint {
    /// Nominal pressure p0 of `params`, standing tyre.
    pub fn nominal(params: &TireParams) -> Self {
        Self {
            pressure_pa: params.pressure_law.reference_pressure_pa,
            speed_mps: 0.0,
        }
    }
    /// Spin rate Ω = V/R [rad/s].
    pub fn omega(&self, params: &TireParams) -> f64 {
        self.speed_mps / params.geometry.belt_radius_m
    }
    /// Check the operating point is finite, pressure ≥ 0.
    pub fn validate(&self) -> Result<(), crate::error::ModelError> {
        use crate::error::ModelError;
        if !self.pressure_pa.is_finite() || self.pressure_pa < 0.0 {
            return Err(ModelError::OperatingPoint {
                field: "pressure_pa",
                value: self.pressure_pa,
                reason: "must be finite and >= 0",
            });
        }
        if !self.speed_mps.is_finite() {
            return Err(ModelError::OperatingPoint {
                field: "speed_mps",
                value: self.speed_mps,
                reason: "must be finite",
            });
        }
        Ok(())
    }
}

/// Name, unit and meaning of one addressable symbol.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct SymbolInfo {
    /// Symbol as accepted by `set_symbol` (the paper's notation, ASCII).
    pub name: &'static str,
    /// SI unit.
    pub unit: &'static str,
    /// Meaning and TOML location.
    pub doc: &'static str,
}

/// Every symbol accepted by [`TireParams::set_symbol`], with unit and meaning.
pub const SYMBOL_INFO: &[SymbolInfo] = &[
    SymbolInfo {
        name: "R",
        unit: "m",
        doc: "belt ring radius (geometry.belt_radius_m)",
    },
    SymbolInfo {
        name: "R_s",
        unit: "m",
        doc: "sidewall ring radius (geometry.sidewall_radius_m)",
    },
    SymbolInfo {
        name: "b",
        unit: "m",
        doc: "belt width (geometry.belt_width_m)",
    },
    SymbolInfo {
        name: "rhoA",
        unit: "kg/m",
        doc: "belt mass per length (belt.mass_per_length_kg_per_m)",
    },
    SymbolInfo {
        name: "m_s",
        unit: "kg/m",
        doc: "sidewall mass per length (sidewall.mass_per_length_kg_per_m)",
    },
    SymbolInfo {
        name: "EI",
        unit: "N m^2",
        doc: "belt bending stiffness (belt.bending_stiffness_n_m2)",
    },
    SymbolInfo {
        name: "EsIs",
        unit: "N m^2",
        doc: "sidewall bending stiffness (sidewall.bending_stiffness_n_m2)",
    },
    SymbolInfo {
        name: "EA",
        unit: "N",
        doc: "belt extensional stiffness (belt.extensional_stiffness_n)",
    },
    SymbolInfo {
        name: "EsAs",
        unit: "N",
        doc: "sidewall extensional stiffness (sidewall.extensional_stiffness_n)",
    },
    SymbolInfo {
        name: "k_sr1",
        unit: "N/m^2",
        doc: "belt-sidewall radial spring at p0 (springs.k_sr1_n_per_m2)",
    },
    SymbolInfo {
        name: "k_sr2",
        unit: "N/m^2",
        doc: "sidewall-wheel radial spring at p0 (springs.k_sr2_n_per_m2)",
    },
    SymbolInfo {
        name: "k_st1",
        unit: "N/m^2",
        doc: "belt-sidewall tangential spring at p0 (springs.k_st1_n_per_m2)",
    },
    SymbolInfo {
        name: "k_st2",
        unit: "N/m^2",
        doc: "sidewall-wheel tangential spring at p0 (springs.k_st2_n_per_m2)",
    },
    SymbolInfo {
        name: "p0",
        unit: "Pa",
        doc: "reference pressure of Eq. 47 (pressure_law.reference_pressure_pa)",
    },
    SymbolInfo {
        name: "AA",
        unit: "N/m^2/Pa",
        doc: "dk_sr1/dp, Eq. 47 (pressure_law.aa)",
    },
    SymbolInfo {
        name: "BB",
        unit: "N/m^2/Pa",
        doc: "dk_sr2/dp, Eq. 47 (pressure_law.bb)",
    },
    SymbolInfo {
        name: "CC",
        unit: "N/m^2/Pa",
        doc: "dk_st1/dp, Eq. 47 (pressure_law.cc)",
    },
    SymbolInfo {
        name: "DD",
        unit: "N/m^2/Pa",
        doc: "dk_st2/dp, Eq. 47 (pressure_law.dd)",
    },
    SymbolInfo {
        name: "m_w",
        unit: "kg",
        doc: "wheel mass (wheel.mass_kg)",
    },
    SymbolInfo {
        name: "I_w",
        unit: "kg m^2",
        doc: "wheel polar inertia (wheel.inertia_kg_m2)",
    },
    SymbolInfo {
        name: "r_w",
        unit: "m",
        doc: "radius of k_st2 on the wheel (wheel.spring_radius_m)",
    },
    SymbolInfo {
        name: "chi",
        unit: "-",
        doc: "pre-stress strain convention 0..1 (conventions.chi)",
    },
    SymbolInfo {
        name: "L1",
        unit: "m",
        doc: "length element of k_sr1, k_st1 (conventions.l1_m)",
    },
    SymbolInfo {
        name: "L2",
        unit: "m",
        doc: "length element of k_sr2, k_st2 (conventions.l2_m)",
    },
    SymbolInfo {
        name: "alpha_R",
        unit: "1/s",
        doc: "Rayleigh mass coefficient; sets damping.model = rayleigh",
    },
    SymbolInfo {
        name: "beta_R",
        unit: "s",
        doc: "Rayleigh stiffness coefficient; sets damping.model = rayleigh",
    },
    SymbolInfo {
        name: "zeta",
        unit: "-",
        doc: "modal damping ratio; sets damping.model = modal",
    },
    SymbolInfo {
        name: "AA2",
        unit: "N/m^2/Pa^2",
        doc: "quadratic term of k_sr1 (extensions.pressure_nonlinearity.aa2)",
    },
    SymbolInfo {
        name: "BB2",
        unit: "N/m^2/Pa^2",
        doc: "quadratic term of k_sr2 (extensions.pressure_nonlinearity.bb2)",
    },
    SymbolInfo {
        name: "CC2",
        unit: "N/m^2/Pa^2",
        doc: "quadratic term of k_st1 (extensions.pressure_nonlinearity.cc2)",
    },
    SymbolInfo {
        name: "DD2",
        unit: "N/m^2/Pa^2",
        doc: "quadratic term of k_st2 (extensions.pressure_nonlinearity.dd2)",
    },
    SymbolInfo {
        name: "cav_c",
        unit: "m/s",
        doc: "cavity speed of sound (extensions.cavity.speed_of_sound_mps)",
    },
    SymbolInfo {
        name: "cav_R",
        unit: "m",
        doc: "effective cavity radius (extensions.cavity.radius_m)",
    },
    SymbolInfo {
        name: "cav_m",
        unit: "kg/m",
        doc: "cavity modal mass per length (extensions.cavity.modal_mass_kg_per_m)",
    },
    SymbolInfo {
        name: "cav_k",
        unit: "N/m^2",
        doc: "belt-cavity coupling per length (extensions.cavity.coupling_n_per_m2)",
    },
    SymbolInfo {
        name: "cav_gas",
        unit: "-",
        doc: "cavity form: 0 fixed resonator, 1 adiabatic gas duct whose air mass and coupling scale with (p + 101325 Pa)/(p0 + 101325 Pa) (extensions.cavity.gas_law)",
    },
    SymbolInfo {
        name: "eta_s",
        unit: "-",
        doc: "sidewall pre-tension T_s = eta_s p b R_s (extensions.sidewall_pretension.eta_s)",
    },
    SymbolInfo {
        name: "nu_m",
        unit: "kg",
        doc: "belt point mass (extensions.nonuniformity.mass_kg)",
    },
    SymbolInfo {
        name: "nu_angle",
        unit: "rad",
        doc: "belt angle of the nonuniformity (extensions.nonuniformity.angle_rad)",
    },
    SymbolInfo {
        name: "nu_k",
        unit: "N/m",
        doc: "local radial stiffness (extensions.nonuniformity.radial_stiffness_n_per_m)",
    },
    SymbolInfo {
        name: "k_hub",
        unit: "N/m",
        doc: "hub translational stiffness (extensions.hub_compliance.translational_n_per_m)",
    },
    SymbolInfo {
        name: "k_hub_rot",
        unit: "N m/rad",
        doc: "hub rotational stiffness (extensions.hub_compliance.rotational_nm_per_rad)",
    },
    SymbolInfo {
        name: "h_sec",
        unit: "m",
        doc: "section height; deflections beyond it are warned about (limits.section_height_m)",
    },
    SymbolInfo {
        name: "v_rated",
        unit: "m/s",
        doc: "rated speed; speeds beyond it are warned about (limits.speed_rating_mps)",
    },
];

impl SymbolInfo {
    /// The entry of [`SYMBOL_INFO`] named `name`, at compile time: a name that is not a symbol
    /// fails the build (or panics when called at run time; use [`symbol_info`] there).
    pub const fn named(name: &str) -> &'static SymbolInfo {
        let mut i = 0;
        while i < SYMBOL_INFO.len() {
            if const_str_eq(SYMBOL_INFO[i].name, name) {
                return &SYMBOL_INFO[i];
            }
            i += 1;
        }
        panic!("not a symbol of SYMBOL_INFO")
    }

    /// The symbol's value in [`TireParams::gl073a`], the default of every parameter set (for an
    /// extension symbol: the neutral value the extension starts from, see
    /// [`TireParams::get_symbol`]). SI unit [`SymbolInfo::unit`].
    pub fn default_value(&self) -> Result<f64, ParamError> {
        TireParams::gl073a().get_symbol(self.name)
    }
}

/// The entry of [`SYMBOL_INFO`] named `name`, if there is one.
pub fn symbol_info(name: &str) -> Option<&'static SymbolInfo> {
    SYMBOL_INFO.iter().find(|s| s.name == name)
}

const fn const_str_eq(a: &str, b: &str) -> bool {
    let (a, b) = (a.as_bytes(), b.as_bytes());
    if a.len() != b.len() {
        return false;
    }
    let mut i = 0;
    while i < a.len() {
        if a[i] != b[i] {
            return false;
        }
        i += 1;
    }
    true
}

/// The names of [`SYMBOL_INFO`], in its order.
const SYMBOL_NAMES: [&str; SYMBOL_INFO.len()] = {
    let mut names = [""; SYMBOL_INFO.len()];
    let mut i = 0;
    while i < names.len() {
        names[i] = SYMBOL_INFO[i].name;
        i += 1;
    }
    names
};

impl TireParams {
    /// All symbols accepted by `set_symbol`/`get_symbol`: the names of [`SYMBOL_INFO`], in its
    /// order.
    pub const SYMBOLS: &'static [&'static str] = &SYMBOL_NAMES;

    /// The paper's GL073A 16.00R20 tire (Tables 1-3) with the documented choices for the values
    /// the paper lacks: R_s = R, EA = E_sA_s = 1e10 N, m_w = 100 kg, I_w = 10 kg·m², r_w = R_s,
    /// χ = 1, L1 = R, L2 = R_s, modal damping ζ = 0.02.
    pub fn gl073a() -> Self {
        let r = 0.65;
        Self {
            geometry: Geometry {
                belt_radius_m: r,
                sidewall_radius_m: r,
                belt_width_m: 0.35,
            },
            belt: Belt {
                mass_per_length_kg_per_m: 19.64,
                bending_stiffness_n_m2: 48.670,
                extensional_stiffness_n: 1.0e10,
            },
            sidewall: Sidewall {
                mass_per_length_kg_per_m: 10.0,
                bending_stiffness_n_m2: 38.479,
                extensional_stiffness_n: 1.0e10,
            },
            springs: Springs {
                k_sr1_n_per_m2: 7.111e6,
                k_sr2_n_per_m2: 3.957e6,
                k_st1_n_per_m2: 1.087e6,
                k_st2_n_per_m2: 9.003e6,
            },
            pressure_law: PressureLawParams {
                reference_pressure_pa: 0.8e6,
                aa: -6.371,
                bb: -1.451,
                cc: -1.537,
                dd: -1.244,
            },
            wheel: Wheel {
                mass_kg: 100.0,
                inertia_kg_m2: 10.0,
                spring_radius_m: None,
            },
            conventions: Conventions {
                chi: 1.0,
                l1_m: None,
                l2_m: None,
            },
            damping: Damping {
                model: DampingModel::Modal,
                alpha_r_per_s: 0.0,
                beta_r_s: 0.0,
                zeta: 0.02,
            },
            extensions: Extensions::default(),
            limits: OperatingLimits::default(),
        }
    }

    /// Parse and validate a TOML parameter text. Unknown keys are rejected (serde names the key,
    /// with line and column).
    pub fn from_toml_str(s: &str) -> Result<Self, ParamError> {
        Self::from_toml_named(s, "<string>")
    }

    /// Like [`Self::from_toml_str`], with a file name for the messages.
    pub fn from_toml_named(s: &str, file: &str) -> Result<Self, ParamError> {
        let p: TireParams = toml::from_str(s).map_err(|e| ParamError::Toml {
            file: file.to_string(),
            message: e.to_string(),
        })?;
        p.validate()?;
        Ok(p)
    }

    /// Read, parse and validate a TOML parameter file.
    pub fn from_toml_file(path: &Path) -> Result<Self, ParamError> {
        let text = std::fs::read_to_string(path).map_err(|e| ParamError::Io {
            path: path.display().to_string(),
            message: e.to_string(),
        })?;
        Self::from_toml_named(&text, &path.display().to_string())
    }

    /// Serialise to TOML (round-trips exactly through [`Self::from_toml_str`]).
    pub fn to_toml_string(&self) -> String {
        // Serialising plain structs of f64/enums cannot fail; fall back to an explanatory comment.
        toml::to_string(self).unwrap_or_else(|e| format!("# serialisation failed: {e}\n"))
    }

    /// `L1` [m per rad]: the length element of the belt-sidewall springs, R unless set (E6).
    pub fn l1_m(&self) -> f64 {
        self.conventions.l1_m.unwrap_or(self.geometry.belt_radius_m)
    }

    /// `L2` [m per rad]: the length element of the sidewall-wheel springs, R_s unless set (E6).
    pub fn l2_m(&self) -> f64 {
        self.conventions
            .l2_m
            .unwrap_or(self.geometry.sidewall_radius_m)
    }

    /// `r_w` [m]: the radius at which k_sθ2 acts on the wheel, R_s unless set (Eq. 17g).
    pub fn spring_radius_m(&self) -> f64 {
        self.wheel
            .spring_radius_m
            .unwrap_or(self.geometry.sidewall_radius_m)
    }

    /// Pressure law in force: `Quadratic` when `extensions.pressure_nonlinearity` is set.
    pub fn pressure_law(&self) -> PressureLaw {
        let pl = &self.pressure_law;
        let coef = [pl.aa, pl.bb, pl.cc, pl.dd];
        match &self.extensions.pressure_nonlinearity {
            None => PressureLaw::Linear {
                p0: pl.reference_pressure_pa,
                coef,
            },
            Some(q) => PressureLaw::Quadratic {
                p0: pl.reference_pressure_pa,
                coef,
                coef2: [q.aa2, q.bb2, q.cc2, q.dd2],
            },
        }
    }

    /// Sidewall stiffnesses at `pressure_pa` via the pressure law (Eq. 47).
    pub fn sidewall_stiffness(&self, pressure_pa: f64) -> SidewallStiffness {
        self.pressure_law().stiffness(&self.springs, pressure_pa)
    }

    /// The interval of inflation pressures [Pa] containing p0 in which every pressure-dependent
    /// sidewall stiffness of the law in force (k_sr1, k_sr2, k_sθ1, k_sθ2 of Eq. 47, with the
    /// quadratic term of `extensions.pressure_nonlinearity` when present) stays at or above
    /// [`MIN_STIFFNESS_FRACTION`] of its value at p0, intersected with p ≥ 0 (gauge pressure, which
    /// also keeps the belt pre-tension pbR and the `sidewall_pretension` tension η_s·p·b·R_s of a
    /// non-negative η_s non-negative). Computed from the parameters, so it moves with `--set` and
    /// the FMU's parameters. A spring that is zero at p0 is required to stay ≥ 0.
    pub fn valid_pressure_range(&self) -> PressureRange {
        let pl = &self.pressure_law;
        let p0 = pl.reference_pressure_pa;
        let q = self.extensions.pressure_nonlinearity.as_ref();
        let springs = [
            (
                "k_sr1",
                self.springs.k_sr1_n_per_m2,
                pl.aa,
                q.map_or(0.0, |q| q.aa2),
            ),
            (
                "k_sr2",
                self.springs.k_sr2_n_per_m2,
                pl.bb,
                q.map_or(0.0, |q| q.bb2),
            ),
            (
                "k_st1",
                self.springs.k_st1_n_per_m2,
                pl.cc,
                q.map_or(0.0, |q| q.cc2),
            ),
            (
                "k_st2",
                self.springs.k_st2_n_per_m2,
                pl.dd,
                q.map_or(0.0, |q| q.dd2),
            ),
        ];
        let mut r = PressureRange {
            min_pa: 0.0,
            max_pa: f64::INFINITY,
            min_limited_by: "p >= 0",
            max_limited_by: "none",
        };
        for (sym, k, c, c2) in springs {
            let (lo, hi) = stiffness_interval(k, c, c2);
            if p0 + lo > r.min_pa {
                r.min_pa = p0 + lo;
                r.min_limited_by = sym;
            }
            if p0 + hi < r.max_pa {
                r.max_pa = p0 + hi;
                r.max_limited_by = sym;
            }
        }
        r
    }

    /// `Ok` when `pressure_pa` is finite and inside [`Self::valid_pressure_range`]; otherwise an
    /// error that names the pressure and the range.
    pub fn check_pressure(&self, pressure_pa: f64) -> Result<(), crate::error::ModelError> {
        let range = self.valid_pressure_range();
        if pressure_pa.is_finite() && range.contains(pressure_pa) {
            Ok(())
        } else {
            Err(crate::error::ModelError::PressureOutOfRange {
                pressure_pa,
                range: range.to_string(),
            })
        }
    }

    /// Check every value is finite and in its physical range; the error names the TOML field.
    pub fn validate(&self) -> Result<(), ParamError> {
        fn chk(field: &str, v: f64, ok: bool, reason: &'static str) -> Result<(), ParamError> {
            if v.is_finite() && ok {
                Ok(())
            } else {
                Err(ParamError::Invalid {
                    field: field.to_string(),
                    value: v,
                    reason,
                })
            }
        }
        fn pos(field: &str, v: f64) -> Result<(), ParamError> {
            chk(field, v, v > 0.0, "must be finite and > 0")
        }
        fn nonneg(field: &str, v: f64) -> Result<(), ParamError> {
            chk(field, v, v >= 0.0, "must be finite and >= 0")
        }
        fn fin(field: &str, v: f64) -> Result<(), ParamError> {
            chk(field, v, true, "must be finite")
        }
        let g = &self.geometry;
        pos("geometry.belt_radius_m", g.belt_radius_m)?;
        pos("geometry.sidewall_radius_m", g.sidewall_radius_m)?;
        pos("geometry.belt_width_m", g.belt_width_m)?;
        pos(
            "belt.mass_per_length_kg_per_m",
            self.belt.mass_per_length_kg_per_m,
        )?;
        nonneg(
            "belt.bending_stiffness_n_m2",
            self.belt.bending_stiffness_n_m2,
        )?;
        pos(
            "belt.extensional_stiffness_n",
            self.belt.extensional_stiffness_n,
        )?;
        pos(
            "sidewall.mass_per_length_kg_per_m",
            self.sidewall.mass_per_length_kg_per_m,
        )?;
        nonneg(
            "sidewall.bending_stiffness_n_m2",
            self.sidewall.bending_stiffness_n_m2,
        )?;
        pos(
            "sidewall.extensional_stiffness_n",
            self.sidewall.extensional_stiffness_n,
        )?;
        nonneg("springs.k_sr1_n_per_m2", self.springs.k_sr1_n_per_m2)?;
        nonneg("springs.k_sr2_n_per_m2", self.springs.k_sr2_n_per_m2)?;
        nonneg("springs.k_st1_n_per_m2", self.springs.k_st1_n_per_m2)?;
        nonneg("springs.k_st2_n_per_m2", self.springs.k_st2_n_per_m2)?;
        nonneg(
            "pressure_law.reference_pressure_pa",
            self.pressure_law.reference_pressure_pa,
        )?;
        fin("pressure_law.aa", self.pressure_law.aa)?;
        fin("pressure_law.bb", self.pressure_law.bb)?;
        fin("pressure_law.cc", self.pressure_law.cc)?;
        fin("pressure_law.dd", self.pressure_law.dd)?;
        pos("wheel.mass_kg", self.wheel.mass_kg)?;
        pos("wheel.inertia_kg_m2", self.wheel.inertia_kg_m2)?;
        pos("wheel.spring_radius_m", self.spring_radius_m())?;
        let chi = self.conventions.chi;
        chk(
            "conventions.chi",
            chi,
            (0.0..=1.0).contains(&chi),
            "must be in [0, 1]",
        )?;
        pos("conventions.l1_m", self.l1_m())?;
        pos("conventions.l2_m", self.l2_m())?;
        nonneg("damping.alpha_r_per_s", self.damping.alpha_r_per_s)?;
        nonneg("damping.beta_r_s", self.damping.beta_r_s)?;
        let z = self.damping.zeta;
        chk(
            "damping.zeta",
            z,
            (0.0..1.0).contains(&z),
            "must be in [0, 1)",
        )?;
        let e = &self.extensions;
        if let Some(c) = &e.cavity {
            pos("extensions.cavity.speed_of_sound_mps", c.speed_of_sound_mps)?;
            pos("extensions.cavity.radius_m", c.radius_m)?;
            pos(
                "extensions.cavity.modal_mass_kg_per_m",
                c.modal_mass_kg_per_m,
            )?;
            nonneg("extensions.cavity.coupling_n_per_m2", c.coupling_n_per_m2)?;
            chk(
                "extensions.cavity.gas_law",
                c.gas_law,
                c.gas_law == 0.0 || c.gas_law == 1.0,
                "must be 0 (fixed resonator) or 1 (gas duct)",
            )?;
        }
        if let Some(q) = &e.pressure_nonlinearity {
            fin("extensions.pressure_nonlinearity.aa2", q.aa2)?;
            fin("extensions.pressure_nonlinearity.bb2", q.bb2)?;
            fin("extensions.pressure_nonlinearity.cc2", q.cc2)?;
            fin("extensions.pressure_nonlinearity.dd2", q.dd2)?;
        }
        if let Some(s) = &e.sidewall_pretension {
            fin("extensions.sidewall_pretension.eta_s", s.eta_s)?;
        }
        if let Some(u) = &e.nonuniformity {
            nonneg("extensions.nonuniformity.mass_kg", u.mass_kg)?;
            fin("extensions.nonuniformity.angle_rad", u.angle_rad)?;
            nonneg(
                "extensions.nonuniformity.radial_stiffness_n_per_m",
                u.radial_stiffness_n_per_m,
            )?;
        }
        if let Some(h) = &e.hub_compliance {
            nonneg(
                "extensions.hub_compliance.translational_n_per_m",
                h.translational_n_per_m,
            )?;
            nonneg(
                "extensions.hub_compliance.rotational_nm_per_rad",
                h.rotational_nm_per_rad,
            )?;
        }
        pos("limits.section_height_m", self.limits.section_height_m)?;
        pos("limits.speed_rating_mps", self.limits.speed_rating_mps)?;
        Ok(())
    }

    /// Set a parameter by the paper's symbol (SI units). The new set is validated; on error the
    /// parameters are left unchanged and the error names the symbol. Extension symbols enable
    /// their extension (neutral defaults for its other fields); `alpha_R`/`beta_R` select Rayleigh
    /// damping and `zeta` modal damping.
    pub fn set_symbol(&mut self, symbol: &str, value: f64) -> Result<(), ParamError> {
        let mut p = self.clone();
        {
            let slot = p.slot_mut(symbol)?;
            *slot = value;
        }
        match symbol {
            "alpha_R" | "beta_R" => p.damping.model = DampingModel::Rayleigh,
            "zeta" => p.damping.model = DampingModel::Modal,
            _ => {}
        }
        p.validate().map_err(|e| match e {
            ParamError::Invalid {
                field,
                value,
                reason,
            } => ParamError::Invalid {
                field: format!("{symbol} ({field})"),
                value,
                reason,
            },
            other => other,
        })?;
        *self = p;
        Ok(())
    }

    /// Read a parameter by symbol. Extension symbols of a disabled extension return the neutral
    /// default (the value the extension would start from).
    pub fn get_symbol(&self, symbol: &str) -> Result<f64, ParamError> {
        let mut p = self.clone();
        // slot_mut enables the extension on the clone, exposing its default
        p.slot_mut(symbol).map(|v| *v)
    }

    fn slot_mut(&mut self, symbol: &str) -> Result<&mut f64, ParamError> {
        let e = &mut self.extensions;
        Ok(match symbol {
            "R" => &mut self.geometry.belt_radius_m,
            "R_s" => &mut self.geometry.sidewall_radius_m,
            "b" => &mut self.geometry.belt_width_m,
            "rhoA" => &mut self.belt.mass_per_length_kg_per_m,
            "m_s" => &mut self.sidewall.mass_per_length_kg_per_m,
            "EI" => &mut self.belt.bending_stiffness_n_m2,
            "EsIs" => &mut self.sidewall.bending_stiffness_n_m2,
            "EA" => &mut self.belt.extensional_stiffness_n,
            "EsAs" => &mut self.sidewall.extensional_stiffness_n,
            "k_sr1" => &mut self.springs.k_sr1_n_per_m2,
            "k_sr2" => &mut self.springs.k_sr2_n_per_m2,
            "k_st1" => &mut self.springs.k_st1_n_per_m2,
            "k_st2" => &mut self.springs.k_st2_n_per_m2,
            "p0" => &mut self.pressure_law.reference_pressure_pa,
            "AA" => &mut self.pressure_law.aa,
            "BB" => &mut self.pressure_law.bb,
            "CC" => &mut self.pressure_law.cc,
            "DD" => &mut self.pressure_law.dd,
            "m_w" => &mut self.wheel.mass_kg,
            "I_w" => &mut self.wheel.inertia_kg_m2,
            "r_w" => self
                .wheel
                .spring_radius_m
                .get_or_insert(self.geometry.sidewall_radius_m),
            "chi" => &mut self.conventions.chi,
            "L1" => self
                .conventions
                .l1_m
                .get_or_insert(self.geometry.belt_radius_m),
            "L2" => self
                .conventions
                .l2_m
                .get_or_insert(self.geometry.sidewall_radius_m),
            "alpha_R" => &mut self.damping.alpha_r_per_s,
            "beta_R" => &mut self.damping.beta_r_s,
            "zeta" => &mut self.damping.zeta,
            "AA2" => {
                &mut e
                    .pressure_nonlinearity
                    .get_or_insert_with(PressureNonlinearity::default)
                    .aa2
            }
            "BB2" => {
                &mut e
                    .pressure_nonlinearity
                    .get_or_insert_with(PressureNonlinearity::default)
                    .bb2
            }
            "CC2" => {
                &mut e
                    .pressure_nonlinearity
                    .get_or_insert_with(PressureNonlinearity::default)
                    .cc2
            }
            "DD2" => {
                &mut e
                    .pressure_nonlinearity
                    .get_or_insert_with(PressureNonlinearity::default)
                    .dd2
            }
            "cav_c" => {
                &mut e
                    .cavity
                    .get_or_insert_with(Cavity::default)
                    .speed_of_sound_mps
            }
            "cav_R" => &mut e.cavity.get_or_insert_with(Cavity::default).radius_m,
            "cav_m" => {
                &mut e
                    .cavity
                    .get_or_insert_with(Cavity::default)
                    .modal_mass_kg_per_m
            }
            "cav_k" => {
                &mut e
                    .cavity
                    .get_or_insert_with(Cavity::default)
                    .coupling_n_per_m2
            }
            "cav_gas" => &mut e.cavity.get_or_insert_with(Cavity::default).gas_law,
            "eta_s" => {
                &mut e
                    .sidewall_pretension
                    .get_or_insert_with(SidewallPretension::default)
                    .eta_s
            }
            "nu_m" => {
                &mut e
                    .nonuniformity
                    .get_or_insert_with(Nonuniformity::default)
                    .mass_kg
            }
            "nu_angle" => {
                &mut e
                    .nonuniformity
                    .get_or_insert_with(Nonuniformity::default)
                    .angle_rad
            }
            "nu_k" => {
                &mut e
                    .nonuniformity
                    .get_or_insert_with(Nonuniformity::default)
                    .radial_stiffness_n_per_m
            }
            "k_hub" => {
                &mut e
                    .hub_compliance
                    .get_or_insert_with(HubCompliance::default)
                    .translational_n_per_m
            }
            "k_hub_rot" => {
                &mut e
                    .hub_compliance
                    .get_or_insert_with(HubCompliance::default)
                    .rotational_nm_per_rad
            }
            "h_sec" => &mut self.limits.section_height_m,
            "v_rated" => &mut self.limits.speed_rating_mps,
            _ => return Err(ParamError::UnknownSymbol(symbol.to_string())),
        })
    }
}

impl Default for TireParams {
    fn default() -> Self {
        Self::gl073a()
    }
}
