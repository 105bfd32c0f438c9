//! The modal model the diagnosis fits, by the paper's symbols: a thin adapter onto the core.
//!
//! [`TireModel`] holds the parameters the diagnosis fits (the same symbols as
//! `ringtire::TireParams::set_symbol`, ARCHITECTURE.md) and evaluates them with the core's
//! physics, so the fitted model is the model the FMU runs:
//! * `Ring`: [`TireModel::to_params`] → `ringtire::modal::structural_modes` with the exact
//!   in-extensible reduction (Eqs. 37-39, MODEL.md §5.4), wheel fixed (Eq. 34) unless the hub-compliance
//!   extension adds the wheel DOFs, the Eq. 47 pressure law, and every extension of
//!   `ringtire::extensions` (cavity, quadratic pressure law, sidewall pre-tension, nonuniformity,
//!   hub compliance) as assembled by `ringtire::harmonic::assemble`. Speed > 0: fixed (Eulerian)
//!   frame, i.e. the frequencies a stationary sensor sees (MODEL.md §6); n = 0 stays standing, and a
//!   spinning nonuniformity is the core's frozen-mass approximation (standing modes only).
//! * `Beam`: `ringtire::beam::BeamParams` (Eq. 1, corrected per E21) with the Eq. 47 springs;
//!   radial only, no rotation, no extension terms (Eq. 1 has none).
//!
//! Geometry convention of this crate: R_s = L1 = L2 = r_w = R (MODEL.md §8 default). Units: SI;
//! frequencies in Hz.

use nalgebra::{DMatrix, DVector};
use ringtire::beam::BeamParams;
use ringtire::harmonic::{Frame, ModelOptions, WheelBc};
use ringtire::modal::structural_modes;
use ringtire::modal_table::{Direction, Family};
use ringtire::params::{DampingModel, SymbolInfo};
use ringtire::{OperatingPoint, TireParams};
use serde::{Deserialize, Serialize};

use crate::error::DiagnoseError;

/// Which structural model is evaluated: the identification's type.
pub use ringtire_ident::fit::ModelKind;

/// Air-cavity extension: one acoustic mode per harmonic n ≥ 1 near ω = n·c/R_cav, coupled to the
/// belt radial displacement, as in the core's `extensions::Cavity` (MODEL.md §11): either
/// the fixed resonator (`gas_law` = 0: spring energy ½k(a − u_r)², N/m² per unit belt length, no
/// pressure dependence) or the adiabatic gas duct (`gas_law` = 1: air mass and coupling ∝
/// p + p_atm, uncoupled mode exactly at n·c/R_cav). It repels the structural modes of the same n.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Cavity {
    /// Speed of sound in the cavity air, m/s (symbol `cav_c`).
    pub c: f64,
    /// Mean radius of the cavity ring, m (symbol `cav_R`).
    pub r: f64,
    /// Modal air mass per unit length, kg/m (symbol `cav_m`).
    pub m: f64,
    /// Belt-radial to cavity coupling stiffness, N/m² (symbol `cav_k`; gas duct: at p0).
    pub k: f64,
    /// Form: 0 fixed resonator, 1 gas duct (symbol `cav_gas`).
    pub gas_law: f64,
}

/// Local belt irregularity (splice, valve, sensor) at material angle `angle`: point mass `m` (kg)
/// and point radial stiffness `k` (N/m). It splits every degenerate cos/sin pair n ≥ 1 into a
/// doublet; to first order the harmonics stay uncoupled (inter-harmonic coupling is second order).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Nonuniformity {
    /// Point mass, kg (symbol `nu_m`).
    pub m: f64,
    /// Angle of the irregularity, rad (symbol `nu_angle`); it moves the nodal lines only, so it is
    /// not identifiable from frequencies.
    pub angle: f64,
    /// Point radial stiffness, N/m (symbol `nu_k`).
    pub k: f64,
}

/// Compliant hub: the wheel (mass `m_w`, inertia `I_w`) is held by springs instead of being fixed
/// (Eq. 34 relaxed). Adds the wheel DOF to n = 1 (x*, y*) and n = 0 (γ).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct HubCompliance {
    /// Translational hub stiffness, N/m (symbol `k_hub`).
    pub k: f64,
    /// Rotational hub stiffness, N·m/rad (symbol `k_hub_rot`).
    pub k_rot: f64,
}

/// Extensions, all off by default (the paper's model). Setting any of their symbols enables it.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Extensions {
    pub cavity: Option<Cavity>,
    /// Quadratic Eq. 47 term: k = K + (p − p0)·coef + (p − p0)²·coef2; `[AA2, BB2, CC2, DD2]`
    /// for `[k_sr1, k_sr2, k_st1, k_st2]`, N/m² per Pa².
    pub pressure_nonlinearity: Option<[f64; 4]>,
    /// Sidewall pre-tension T_s = η_s·p·b·R (A5 relaxed); dimensionless η_s (symbol `eta_s`).
    pub sidewall_pretension: Option<f64>,
    pub nonuniformity: Option<Nonuniformity>,
    pub hub_compliance: Option<HubCompliance>,
}

/// Parameters of the reduced modal model, by the paper's symbols (SI units, MODEL.md §1).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TireModel {
    /// Tyre name, for reports.
    pub name: String,
    pub kind: ModelKind,
    /// Belt width b, m.
    pub b: f64,
    /// Belt radius R, m (R_s = R, MODEL.md §8).
    pub r: f64,
    /// Belt mass per unit length ρA, kg/m.
    pub rho_a: f64,
    /// Sidewall mass per unit length m_s, kg/m (E11).
    pub m_s: f64,
    /// Belt bending stiffness EI, N·m² (E12).
    pub ei: f64,
    /// Sidewall bending stiffness E_sI_s, N·m².
    pub es_is: f64,
    /// Sidewall springs at p0, N/m² per unit length: k_sr1, k_sr2, k_sθ1, k_sθ2.
    pub k_sr1: f64,
    pub k_sr2: f64,
    pub k_st1: f64,
    pub k_st2: f64,
    /// Reference pressure of Eq. 47, Pa.
    pub p0: f64,
    /// Eq. 47 coefficients (dimensionless, N/m² per Pa), Table 3 signs as printed (E20).
    pub aa: f64,
    pub bb: f64,
    pub cc: f64,
    pub dd: f64,
    /// Wheel mass, kg, and polar inertia, kg·m² (only used by `hub_compliance`; MODEL.md §7.5 placeholders).
    pub m_w: f64,
    pub i_w: f64,
    /// Highest harmonic evaluated.
    pub harmonics: usize,
    pub ext: Extensions,
}

/// One predicted mode.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct PredMode {
    pub n: usize,
    /// In phase (belt and sidewall), anti-phase, or other (wheel, cavity); serialised as the
    /// table's code 1, 2, 0.
    pub family: Family,
    /// Travelling direction in the fixed frame; serialised as 0, +1, −1.
    pub direction: Direction,
    pub freq_hz: f64,
    /// Fraction of modal kinetic energy in the belt and sidewall (1 for a purely structural mode).
    pub structural_fraction: f64,
}

/// Every symbol [`TireModel::set_symbol`] accepts, in the order [`TireModel::symbol_map`] lists
/// them: the core's entries (name, unit, meaning, default of `ringtire::params::SYMBOL_INFO`).
pub const SYMBOLS: &[&SymbolInfo] = &[
    SymbolInfo::named("b"),
    SymbolInfo::named("R"),
    SymbolInfo::named("rhoA"),
    SymbolInfo::named("m_s"),
    SymbolInfo::named("EI"),
    SymbolInfo::named("EsIs"),
    SymbolInfo::named("k_sr1"),
    SymbolInfo::named("k_sr2"),
    SymbolInfo::named("k_st1"),
    SymbolInfo::named("k_st2"),
    SymbolInfo::named("p0"),
    SymbolInfo::named("AA"),
    SymbolInfo::named("BB"),
    SymbolInfo::named("CC"),
    SymbolInfo::named("DD"),
    SymbolInfo::named("m_w"),
    SymbolInfo::named("I_w"),
    SymbolInfo::named("cav_c"),
    SymbolInfo::named("cav_R"),
    SymbolInfo::named("cav_m"),
    SymbolInfo::named("cav_k"),
    SymbolInfo::named("cav_gas"),
    SymbolInfo::named("AA2"),
    SymbolInfo::named("BB2"),
    SymbolInfo::named("CC2"),
    SymbolInfo::named("DD2"),
    SymbolInfo::named("eta_s"),
    SymbolInfo::named("nu_m"),
    SymbolInfo::named("nu_angle"),
    SymbolInfo::named("nu_k"),
    SymbolInfo::named("k_hub"),
    SymbolInfo::named("k_hub_rot"),
];

const DEFAULT_CAVITY: Cavity = Cavity {
    c: 343.0,
    r: 0.45,
    m: 0.5,
    k: 0.0,
    gas_law: 0.0,
};
const DEFAULT_NU: Nonuniformity = Nonuniformity {
    m: 0.0,
    angle: 0.0,
    k: 0.0,
};
/// A practically rigid hub (so enabling the extension alone changes nothing measurable).
const RIGID_HUB: HubCompliance = HubCompliance {
    k: 1e12,
    k_rot: 1e12,
};

impl TireModel {
    /// The paper's GL073A heavy-load radial tyre: Table 1 geometry, Table 2 (ring column)
    /// stiffnesses, Table 3 pressure coefficients, p0 = 0.8 MPa, wheel placeholders of MODEL.md §7.5.
    pub fn gl073a() -> Self {
        Self {
            name: "GL073A".into(),
            kind: ModelKind::Ring,
            b: 0.35,
            r: 0.65,
            rho_a: 19.64,
            m_s: 10.0,
            ei: 48.670,
            es_is: 38.479,
            k_sr1: 7.111e6,
            k_sr2: 3.957e6,
            k_st1: 1.087e6,
            k_st2: 9.003e6,
            p0: 8e5,
            aa: -6.371,
            bb: -1.451,
            cc: -1.537,
            dd: -1.244,
            m_w: 100.0,
            i_w: 10.0,
            harmonics: 8,
            ext: Extensions::default(),
        }
    }

    /// A smaller truck tyre (about 9.5R17.5 class; parameters defined here, not from the paper):
    /// smaller radius and width, lighter belt, stiffer bending per radius⁴, softer springs.
    /// Its modes lie higher than GL073A's (≈ 70-300 Hz), with a different family-1/family-2 spacing.
    pub fn small_truck() -> Self {
        Self {
            name: "ST-9.5R17.5".into(),
            kind: ModelKind::Ring,
            b: 0.22,
            r: 0.40,
            rho_a: 9.8,
            m_s: 4.6,
            ei: 14.0,
            es_is: 6.5,
            k_sr1: 5.2e6,
            k_sr2: 2.9e6,
            k_st1: 0.82e6,
            k_st2: 5.6e6,
            p0: 7e5,
            aa: -3.9,
            bb: -1.1,
            cc: -0.95,
            dd: -0.8,
            m_w: 35.0,
            i_w: 2.2,
            harmonics: 8,
            ext: Extensions::default(),
        }
    }

    /// Sets a parameter by its symbol; an extension symbol enables that extension (others of
    /// the same extension keep their defaults). Rejects unknown symbols and non-finite values.
    pub fn set_symbol(&mut self, symbol: &str, v: f64) -> Result<(), DiagnoseError> {
        if !v.is_finite() {
            return Err(DiagnoseError::Param {
                symbol: symbol.into(),
                reason: format!("value {v} is not finite"),
            });
        }
        let e = &mut self.ext;
        match symbol {
            "b" => self.b = v,
            "R" => self.r = v,
            "rhoA" => self.rho_a = v,
            "m_s" => self.m_s = v,
            "EI" => self.ei = v,
            "EsIs" => self.es_is = v,
            "k_sr1" => self.k_sr1 = v,
            "k_sr2" => self.k_sr2 = v,
            "k_st1" => self.k_st1 = v,
            "k_st2" => self.k_st2 = v,
            "p0" => self.p0 = v,
            "AA" => self.aa = v,
            "BB" => self.bb = v,
            "CC" => self.cc = v,
            "DD" => self.dd = v,
            "m_w" => self.m_w = v,
            "I_w" => self.i_w = v,
            "cav_c" => e.cavity.get_or_insert(DEFAULT_CAVITY).c = v,
            "cav_R" => e.cavity.get_or_insert(DEFAULT_CAVITY).r = v,
            "cav_m" => e.cavity.get_or_insert(DEFAULT_CAVITY).m = v,
            "cav_k" => e.cavity.get_or_insert(DEFAULT_CAVITY).k = v,
            "cav_gas" => e.cavity.get_or_insert(DEFAULT_CAVITY).gas_law = v,
            "AA2" => e.pressure_nonlinearity.get_or_insert([0.0; 4])[0] = v,
            "BB2" => e.pressure_nonlinearity.get_or_insert([0.0; 4])[1] = v,
            "CC2" => e.pressure_nonlinearity.get_or_insert([0.0; 4])[2] = v,
            "DD2" => e.pressure_nonlinearity.get_or_insert([0.0; 4])[3] = v,
            "eta_s" => e.sidewall_pretension = Some(v),
            "nu_m" => e.nonuniformity.get_or_insert(DEFAULT_NU).m = v,
            "nu_angle" => e.nonuniformity.get_or_insert(DEFAULT_NU).angle = v,
            "nu_k" => e.nonuniformity.get_or_insert(DEFAULT_NU).k = v,
            "k_hub" => e.hub_compliance.get_or_insert(RIGID_HUB).k = v,
            "k_hub_rot" => e.hub_compliance.get_or_insert(RIGID_HUB).k_rot = v,
            _ => {
                return Err(DiagnoseError::Param {
                    symbol: symbol.into(),
                    reason: "unknown symbol".into(),
                });
            }
        }
        Ok(())
    }

    /// Reads a parameter by its symbol; an extension symbol of a disabled extension is an error.
    pub fn get_symbol(&self, symbol: &str) -> Result<f64, DiagnoseError> {
        let e = &self.ext;
        let off = || DiagnoseError::Param {
            symbol: symbol.into(),
            reason: "extension not enabled".into(),
        };
        Ok(match symbol {
            "b" => self.b,
            "R" => self.r,
            "rhoA" => self.rho_a,
            "m_s" => self.m_s,
            "EI" => self.ei,
            "EsIs" => self.es_is,
            "k_sr1" => self.k_sr1,
            "k_sr2" => self.k_sr2,
            "k_st1" => self.k_st1,
            "k_st2" => self.k_st2,
            "p0" => self.p0,
            "AA" => self.aa,
            "BB" => self.bb,
            "CC" => self.cc,
            "DD" => self.dd,
            "m_w" => self.m_w,
            "I_w" => self.i_w,
            "cav_c" => e.cavity.ok_or_else(off)?.c,
            "cav_R" => e.cavity.ok_or_else(off)?.r,
            "cav_m" => e.cavity.ok_or_else(off)?.m,
            "cav_k" => e.cavity.ok_or_else(off)?.k,
            "cav_gas" => e.cavity.ok_or_else(off)?.gas_law,
            "AA2" => e.pressure_nonlinearity.ok_or_else(off)?[0],
            "BB2" => e.pressure_nonlinearity.ok_or_else(off)?[1],
            "CC2" => e.pressure_nonlinearity.ok_or_else(off)?[2],
            "DD2" => e.pressure_nonlinearity.ok_or_else(off)?[3],
            "eta_s" => e.sidewall_pretension.ok_or_else(off)?,
            "nu_m" => e.nonuniformity.ok_or_else(off)?.m,
            "nu_angle" => e.nonuniformity.ok_or_else(off)?.angle,
            "nu_k" => e.nonuniformity.ok_or_else(off)?.k,
            "k_hub" => e.hub_compliance.ok_or_else(off)?.k,
            "k_hub_rot" => e.hub_compliance.ok_or_else(off)?.k_rot,
            _ => {
                return Err(DiagnoseError::Param {
                    symbol: symbol.into(),
                    reason: "unknown symbol".into(),
                });
            }
        })
    }

    /// Symbol → value of every parameter that is in use (extension symbols only when enabled).
    pub fn symbol_map(&self) -> Vec<(String, f64)> {
        SYMBOLS
            .iter()
            .filter_map(|s| {
                self.get_symbol(s.name)
                    .ok()
                    .map(|v| (s.name.to_string(), v))
            })
            .collect()
    }

    /// Sidewall springs at pressure p (Pa), Eq. 47 plus the optional quadratic term:
    /// `[k_sr1, k_sr2, k_st1, k_st2]` in N/m².
    pub fn springs(&self, p: f64) -> [f64; 4] {
        let dp = p - self.p0;
        let q = self.ext.pressure_nonlinearity.unwrap_or([0.0; 4]);
        [
            self.k_sr1 + dp * self.aa + dp * dp * q[0],
            self.k_sr2 + dp * self.bb + dp * dp * q[1],
            self.k_st1 + dp * self.cc + dp * dp * q[2],
            self.k_st2 + dp * self.dd + dp * dp * q[3],
        ]
    }

    /// The core parameter set of this model (Ring kind only): every symbol of [`SYMBOLS`] in use
    /// set through `TireParams::set_symbol` on top of the GL073A defaults, with R_s = L1 = L2 =
    /// r_w = R and no damping (the diagnosis fits frequencies). Errors name the symbol.
    pub fn to_params(&self) -> Result<TireParams, DiagnoseError> {
        let mut p = TireParams::gl073a();
        p.damping.model = DampingModel::None;
        let set = |p: &mut TireParams, s: &str, v: f64| {
            p.set_symbol(s, v).map_err(|e| DiagnoseError::Param {
                symbol: s.into(),
                reason: e.to_string(),
            })
        };
        for s in ["R", "R_s", "L1", "L2", "r_w"] {
            set(&mut p, s, self.r)?;
        }
        // SYMBOLS in use (what `symbol_map` lists), without allocating names.
        for s in SYMBOLS.iter().map(|s| s.name).filter(|s| *s != "R") {
            if let Ok(v) = self.get_symbol(s) {
                set(&mut p, s, v)?;
            }
        }
        Ok(p)
    }

    /// The model of a core parameter set (kind Ring, `harmonics` = 8): every symbol of [`SYMBOLS`]
    /// read through `TireParams::get_symbol`; extension symbols only when the extension is enabled
    /// in `params`. Rejects a set this crate cannot represent (R_s, L1, L2 or r_w ≠ R).
    pub fn from_params(params: &TireParams, name: &str) -> Result<TireModel, DiagnoseError> {
        let r = params.geometry.belt_radius_m;
        for s in ["R_s", "L1", "L2", "r_w"] {
            let v = params.get_symbol(s).map_err(|e| DiagnoseError::Param {
                symbol: s.into(),
                reason: e.to_string(),
            })?;
            if !crate::table::same(v, r) {
                return Err(DiagnoseError::Param {
                    symbol: s.into(),
                    reason: format!(
                        "{v} m differs from R = {r} m (this crate assumes R_s = L1 = L2 = r_w = R)"
                    ),
                });
            }
        }
        let e = &params.extensions;
        let enabled = |s: &str| match s {
            "cav_c" | "cav_R" | "cav_m" | "cav_k" | "cav_gas" => e.cavity.is_some(),
            "AA2" | "BB2" | "CC2" | "DD2" => e.pressure_nonlinearity.is_some(),
            "eta_s" => e.sidewall_pretension.is_some(),
            "nu_m" | "nu_angle" | "nu_k" => e.nonuniformity.is_some(),
            "k_hub" | "k_hub_rot" => e.hub_compliance.is_some(),
            _ => true,
        };
        let mut m = TireModel::gl073a();
        m.name = name.into();
        for s in SYMBOLS.iter().map(|s| s.name).filter(|s| enabled(s)) {
            let v = params.get_symbol(s).map_err(|e| DiagnoseError::Param {
                symbol: (*s).into(),
                reason: e.to_string(),
            })?;
            m.set_symbol(s, v)?;
        }
        Ok(m)
    }

    /// Core model options of this crate at rolling speed `speed_mps`: in-extensible, wheel
    /// fixed (the hub-compliance extension adds the wheel on its own), fixed frame when rolling.
    pub fn model_options(&self, speed_mps: f64) -> ModelOptions {
        ModelOptions {
            harmonics: self.harmonics,
            frame: if speed_mps != 0.0 {
                Frame::Fixed
            } else {
                Frame::Rotating
            },
            wheel: WheelBc::Fixed,
            inextensible: true,
        }
    }

    /// The beam of Eq. 1 at pressure `p_pa` with the Eq. 47 (+ quadratic) springs k_sr1, k_sr2.
    pub fn beam_params(&self, p_pa: f64) -> BeamParams {
        let k = self.springs(p_pa);
        BeamParams {
            radius_m: self.r,
            sidewall_radius_m: self.r,
            belt_width_m: self.b,
            belt_mass_kg_per_m: self.rho_a,
            sidewall_mass_kg_per_m: self.m_s,
            ei_n_m2: self.ei,
            es_is_n_m2: self.es_is,
            k_r1_n_per_m2: k[0],
            k_r2_n_per_m2: k[1],
            pressure_pa: p_pa,
        }
    }

    /// All modes n = 0..=harmonics at pressure `p_pa` (Pa) and speed `speed_mps` (m/s), sorted
    /// by (n, frequency). A parameter set the core rejects (e.g. a negative stiffness) gives no
    /// modes, and a harmonic whose stiffness is not positive definite loses its soft modes; the
    /// fitter penalises the rows left without a partner. Never panics.
    pub fn modes(&self, p_pa: f64, speed_mps: f64) -> Vec<PredMode> {
        self.modes_at(&[(p_pa, speed_mps)])
            .pop()
            .unwrap_or_default()
    }

    /// [`TireModel::modes`] at several operating points (pressure Pa, speed m/s), converting the
    /// parameters to the core set once.
    pub fn modes_at(&self, ops: &[(f64, f64)]) -> Vec<Vec<PredMode>> {
        match self.kind {
            ModelKind::Ring => {
                let Ok(params) = self.to_params() else {
                    return vec![Vec::new(); ops.len()];
                };
                let mut keys = Vec::with_capacity(4 * (self.harmonics + 1));
                ops.iter()
                    .map(|&(pressure_pa, speed_mps)| {
                        let op = OperatingPoint {
                            pressure_pa,
                            speed_mps,
                        };
                        structural_modes(&params, &op, &self.model_options(speed_mps), &mut keys);
                        keys.iter()
                            .map(|m| PredMode {
                                n: m.key.n,
                                family: m.key.family,
                                direction: m.key.direction,
                                freq_hz: m.key.freq_hz,
                                structural_fraction: m.structural_fraction,
                            })
                            .collect()
                    })
                    .collect()
            }
            ModelKind::Beam => ops.iter().map(|&(p, _)| self.beam_modes(p)).collect(),
        }
    }

    /// Eq. 1 modes at pressure `p_pa` (standing: Eq. 1 has no rotation terms).
    fn beam_modes(&self, p_pa: f64) -> Vec<PredMode> {
        let beam = self.beam_params(p_pa);
        let mut out = Vec::with_capacity(2 * (self.harmonics + 1));
        for n in 0..=self.harmonics {
            let (f1, f2) = beam.frequencies(n);
            for (family, f) in [(Family::InPhase, f1), (Family::AntiPhase, f2)] {
                if f.is_finite() && f > 0.0 {
                    out.push(PredMode {
                        n,
                        family,
                        direction: Direction::Standing,
                        freq_hz: f,
                        structural_fraction: 1.0,
                    });
                }
            }
        }
        out
    }

    /// The core parameter file of this model (`extended_params.toml`, loadable by the FMU and
    /// the CLI): [`TireModel::to_params`] with the core's default damping (modal, ζ = 2 %)
    /// instead of none. The beam of Eq. 1 has no core parameter file.
    pub fn to_core_toml(&self) -> Result<String, DiagnoseError> {
        if self.kind != ModelKind::Ring {
            return Err(DiagnoseError::Param {
                symbol: "model".into(),
                reason: "the beam of Eq. 1 is not a TireParams model".into(),
            });
        }
        let mut p = self.to_params()?;
        p.damping = TireParams::gl073a().damping;
        Ok(p.to_toml_string())
    }

    /// Radial point receptance systems of harmonic n at pressure p and rest, for the FRF
    /// ([`crate::frf`]): the core block (Ring: `assemble`, in-extensible, undamped; Beam: Eq. 1
    /// per unit length) in a basis where M = I and the radial load/response vector r (belt
    /// radial at θ = 0, at the irregularity's angle when there is one) is |r|·e₀, so
    /// H = radial_gain·[(K − ω²M)⁻¹]₀₀ = rᵀ(K − ω²M)⁻¹r exactly (m/N). Empty when the core
    /// rejects the parameters.
    pub(crate) fn systems(&self, n: usize, p: f64) -> Vec<System> {
        match self.kind {
            ModelKind::Beam => {
                let (k11, k12, k22) = self.beam_params(p).stiffness(n);
                let len = if n == 0 { 2.0 } else { 1.0 } * std::f64::consts::PI * self.r;
                vec![System {
                    k: vec![vec![k11, k12], vec![k12, k22]],
                    m: vec![self.rho_a, self.m_s],
                    radial_gain: 1.0 / len,
                }]
            }
            ModelKind::Ring => {
                let Ok(params) = self.to_params() else {
                    return Vec::new();
                };
                let op = OperatingPoint {
                    pressure_pa: p,
                    speed_mps: 0.0,
                };
                let block = ringtire::assemble(&params, &op, &self.model_options(0.0), n);
                let angle = params
                    .extensions
                    .nonuniformity
                    .as_ref()
                    .map_or(0.0, |u| u.angle_rad);
                let r = ringtire::output_row(&block, ringtire::DofKind::BeltR, angle);
                unit_mass_system(&block.m, &block.k, &r)
                    .into_iter()
                    .collect()
            }
        }
    }
}

/// (K, M, r) → (QL⁻¹KL⁻ᵀQᵀ, I, |L⁻¹r|²) with M = LLᵀ and Q the Householder reflection taking
/// L⁻¹r to |L⁻¹r|·e₀. `None` if M is not positive definite or r has no component.
fn unit_mass_system(m: &DMatrix<f64>, k: &DMatrix<f64>, r: &DVector<f64>) -> Option<System> {
    let d = m.nrows();
    let l = m.clone().cholesky()?.unpack();
    let linv = l.solve_lower_triangular(&DMatrix::identity(d, d))?;
    let kh = &linv * k * linv.transpose();
    let rh = &linv * r;
    let norm = rh.norm();
    if !(norm > 0.0 && norm.is_finite()) {
        return None;
    }
    // Householder: v = r̂ − |r̂|e₀ (or r̂ + |r̂|e₀ for stability), Q = I − 2vvᵀ/vᵀv maps r̂ to ∓|r̂|e₀;
    // the sign of e₀ does not matter for [·]₀₀.
    let mut v = rh.clone();
    v[0] += norm.copysign(rh[0]);
    let vv = v.norm_squared();
    let q = DMatrix::identity(d, d) - (&v * v.transpose()) * (2.0 / vv);
    let kt = &q * kh * &q;
    Some(System {
        k: (0..d)
            .map(|i| (0..d).map(|j| 0.5 * (kt[(i, j)] + kt[(j, i)])).collect())
            .collect(),
        m: vec![1.0; d],
        radial_gain: norm * norm,
    })
}

/// One per-harmonic radial receptance system (see [`TireModel::systems`]): stiffness `k` and
/// diagonal mass `m` in a basis where the radial point load acts on coordinate 0 alone, and
/// `radial_gain` that turns coordinate 0's dynamic compliance into the receptance (m/N).
pub(crate) struct System {
    pub k: Vec<Vec<f64>>,
    pub m: Vec<f64>,
    pub radial_gain: f64,
}

#[cfg(test)]
mod tests {
    use super::*;

    fn find(ms: &[PredMode], n: usize, fam: Family) -> f64 {
        ms.iter()
            .find(|m| m.n == n && m.family == fam)
            .map(|m| m.freq_hz)
            .unwrap_or(f64::NAN)
    }

    /// MODEL.md §7.1 (Eq. 39 at 0.8 MPa), printed to 0.01 Hz: tolerance 0.006 Hz (half the last digit + rounding).
    #[test]
    fn eq39_matches_derivation_table_7_1() {
        let t = TireModel::gl073a();
        let ms = t.modes(8e5, 0.0);
        let f1 = [
            35.26, 54.61, 63.98, 77.82, 94.06, 110.60, 126.10, 139.67, 151.11,
        ];
        let f2 = [
            160.37, 170.59, 180.01, 184.87, 189.18, 194.68, 202.53, 213.67, 228.44,
        ];
        for n in 0..=8 {
            assert!(
                (find(&ms, n, Family::InPhase) - f1[n]).abs() < 0.006,
                "n={n} fam1 {}",
                find(&ms, n, Family::InPhase)
            );
            assert!(
                (find(&ms, n, Family::AntiPhase) - f2[n]).abs() < 0.006,
                "n={n} fam2 {}",
                find(&ms, n, Family::AntiPhase)
            );
        }
    }

    /// MODEL.md §7.4 Eq. 47 with Table 3 as printed, at 0.3 MPa.
    #[test]
    fn pressure_law_matches_table_7_4() {
        let t = TireModel::gl073a();
        let k = t.springs(3e5);
        assert!((k[0] - 1.0296e7).abs() < 0.00006e7);
        let ms = t.modes(3e5, 0.0);
        let f1 = [61.48, 63.76, 68.55, 76.00, 85.22, 95.69, 107.14, 119.42];
        let f2 = [
            193.82, 209.08, 214.71, 217.75, 220.24, 222.93, 226.22, 230.41,
        ];
        for n in 1..=8 {
            assert!(
                (find(&ms, n, Family::InPhase) - f1[n - 1]).abs() < 0.006,
                "n={n}"
            );
            assert!(
                (find(&ms, n, Family::AntiPhase) - f2[n - 1]).abs() < 0.006,
                "n={n}"
            );
        }
    }

    /// MODEL.md §7.3: fixed-frame split at 60 km/h.
    #[test]
    fn rotation_split_matches_table_7_3() {
        let t = TireModel::gl073a();
        let ms = t.modes(8e5, 60.0 / 3.6);
        let get = |n: usize, fam: Family, dir: Direction| {
            ms.iter()
                .find(|m| m.n == n && m.family == fam && m.direction == dir)
                .unwrap()
                .freq_hz
        };
        assert!((get(8, Family::InPhase, Direction::Backward) - 122.75).abs() < 0.006);
        assert!((get(8, Family::InPhase, Direction::Forward) - 186.03).abs() < 0.006);
        assert!((get(3, Family::AntiPhase, Direction::Forward) - 194.93).abs() < 0.006);
    }

    /// MODEL.md §7.5: free wheel (k_hub = 0) with m_w = 100 kg, I_w = 10 kg m² gives 76.28/181.57 Hz at
    /// n = 1 and 55.61/251.43 Hz at n = 0; the rigid-body mode (0 Hz) is not reported (core rule).
    #[test]
    fn free_hub_matches_table_7_5() {
        let mut t = TireModel::gl073a();
        t.set_symbol("k_hub", 0.0).unwrap();
        t.set_symbol("k_hub_rot", 0.0).unwrap();
        let ms = t.modes(8e5, 0.0);
        let near = |n: usize, f: f64| {
            ms.iter()
                .filter(|m| m.n == n)
                .map(|m| (m.freq_hz - f).abs())
                .fold(f64::INFINITY, f64::min)
        };
        for (n, f) in [(1, 76.28), (1, 181.57), (0, 55.61), (0, 251.43)] {
            assert!(near(n, f) < 0.006, "n={n} {f}: {ms:?}");
        }
        assert!(ms.iter().all(|m| m.freq_hz > 0.5), "no rigid-body mode");
    }

    /// A rigid hub (default when enabled) leaves the structural modes unchanged to 1e-4 relative.
    #[test]
    fn rigid_hub_is_the_fixed_wheel_limit() {
        let base = TireModel::gl073a().modes(6e5, 0.0);
        let mut t = TireModel::gl073a();
        t.set_symbol("k_hub", 1e12).unwrap();
        let ext = t.modes(6e5, 0.0);
        for n in 0..=8 {
            for fam in [Family::InPhase, Family::AntiPhase] {
                let (a, b) = (find(&base, n, fam), find(&ext, n, fam));
                assert!(((a - b) / a).abs() < 1e-4, "n={n} fam={fam} {a} {b}");
            }
        }
    }

    /// A point mass splits each n ≥ 2 pair (at n = 1 both shapes carry the same mass: u_θ = V or
    /// u_r = V at the point), lowers both members, and leaves n = 0 single.
    #[test]
    fn nonuniformity_splits_pairs() {
        let mut t = TireModel::gl073a();
        t.set_symbol("nu_m", 2.0).unwrap();
        let ms = t.modes(8e5, 0.0);
        let base = TireModel::gl073a().modes(8e5, 0.0);
        for n in 2..=8 {
            let fs: Vec<f64> = ms
                .iter()
                .filter(|m| m.n == n && m.family == Family::InPhase)
                .map(|m| m.freq_hz)
                .collect();
            assert_eq!(fs.len(), 2);
            assert!((fs[0] - fs[1]).abs() > 1e-3 * fs[0], "n={n} {fs:?}");
            assert!(fs.iter().all(|&f| f < find(&base, n, Family::InPhase)));
        }
        assert_eq!(
            ms.iter()
                .filter(|m| m.n == 0 && m.family == Family::InPhase)
                .count(),
            1
        );
    }

    #[test]
    fn unknown_symbol_and_nan_are_rejected() {
        let mut t = TireModel::gl073a();
        assert!(t.set_symbol("k_sr9", 1.0).is_err());
        assert!(t.set_symbol("EI", f64::NAN).is_err());
        assert!(t.get_symbol("cav_k").is_err());
    }

    /// `to_params` and `from_params` are inverse on every symbol (extensions enabled), and
    /// the small truck keeps R_s = L1 = L2 = r_w = R in the core set.
    #[test]
    fn params_round_trip_every_symbol() {
        let mut t = TireModel::small_truck();
        for (s, v) in [
            ("cav_c", 330.0),
            ("cav_R", 0.3),
            ("cav_m", 0.4),
            ("cav_k", 1e5),
            ("cav_gas", 1.0),
            ("AA2", 1e-6),
            ("BB2", -2e-7),
            ("CC2", 3e-7),
            ("DD2", 4e-7),
            ("eta_s", 0.2),
            ("nu_m", 1.0),
            ("nu_angle", 0.3),
            ("nu_k", 2e5),
            ("k_hub", 4e7),
            ("k_hub_rot", 3e6),
        ] {
            t.set_symbol(s, v).unwrap();
        }
        let p = t.to_params().unwrap();
        for s in ["R_s", "L1", "L2", "r_w"] {
            assert_eq!(p.get_symbol(s).unwrap(), t.r, "{s}");
        }
        for s in SYMBOLS.iter().map(|s| s.name) {
            assert_eq!(p.get_symbol(s).unwrap(), t.get_symbol(s).unwrap(), "{s}");
        }
        let back = TireModel::from_params(&p, &t.name).unwrap();
        assert_eq!(back, t);
        let mut bad = p.clone();
        bad.set_symbol("L1", 0.5).unwrap();
        assert!(TireModel::from_params(&bad, "x").is_err());
    }

    /// The beam kind evaluates the core's Eq. 1 (`ringtire::beam`) with the Eq. 47 springs.
    #[test]
    fn beam_is_the_core_eq1() {
        let mut t = TireModel::gl073a();
        t.kind = ModelKind::Beam;
        let ms = t.modes(5e5, 0.0);
        let b = t.beam_params(5e5);
        for n in 0..=8 {
            let (f1, f2) = b.frequencies(n);
            assert_eq!(find(&ms, n, Family::InPhase), f1);
            assert_eq!(find(&ms, n, Family::AntiPhase), f2);
        }
        assert_eq!(b.k_r1_n_per_m2, t.springs(5e5)[0]);
    }

    /// The FRF systems reproduce the undamped radial point receptance rᵀ(K − ω²M)⁻¹r of the
    /// core's assembled block (`ringtire::assemble`, belt-radial output row at θ = 0), solved
    /// directly by LU, at frequencies between resonances, with a cavity and a non-uniformity.
    #[test]
    fn frf_systems_equal_direct_solution() {
        let mut t = TireModel::gl073a();
        t.set_symbol("cav_k", 2e5).unwrap();
        t.set_symbol("nu_m", 1.0).unwrap();
        let p = t.to_params().unwrap();
        let op = OperatingPoint {
            pressure_pa: 6e5,
            speed_mps: 0.0,
        };
        for n in 0..=4 {
            let block = ringtire::assemble(&p, &op, &t.model_options(0.0), n);
            let r = ringtire::output_row(&block, ringtire::DofKind::BeltR, 0.0);
            let sys = t.systems(n, 6e5);
            if n == 0 {
                // In-extensible: u_r = 0 at n = 0, no radial receptance.
                assert!(r.iter().all(|v| *v == 0.0) && sys.is_empty());
                continue;
            }
            for f in [20.0, 97.3, 143.0] {
                let w2 = (2.0 * std::f64::consts::PI * f).powi(2);
                let a = &block.k - &block.m * w2;
                let direct = r.dot(&a.lu().solve(&r).unwrap());
                let via: f64 = sys
                    .iter()
                    .map(|s| {
                        let d = s.m.len();
                        let a = DMatrix::from_fn(d, d, |i, j| {
                            s.k[i][j] - if i == j { w2 * s.m[i] } else { 0.0 }
                        });
                        let mut e0 = DVector::zeros(d);
                        e0[0] = 1.0;
                        s.radial_gain * a.lu().solve(&e0).unwrap()[0]
                    })
                    .sum();
                assert!(
                    ((via - direct) / direct).abs() < 1e-8,
                    "n={n} f={f}: {via} vs {direct}"
                );
            }
        }
    }
}
