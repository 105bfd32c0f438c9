//! `cavity`: the air cavity's acoustic modes (one per n ≥ 1 at ω = n·c/R_cav, nearly pressure
//! independent) couple to the belt's radial motion and repel the structural modes of the same n.
//! The paper sees structure-cavity peaks at 120 and 240 Hz (n = 1, 2) that its model lacks
//! (docs/MODEL.md §9 item 9).

use super::{Cause, DataSummary};
use crate::fitting::FreeParam;
use crate::model::TireModel;

pub struct CavityCause;

/// Cavity ring radius as a fraction of R (GL073A: 0.7·0.65 m gives c/(2πR_cav) = 120 Hz at c = 343 m/s).
pub const CAVITY_RADIUS_RATIO: f64 = 0.7;
/// Modal air mass per unit length, kg/m (air at ~0.8 MPa gauge in a ~0.05 m² cross-section).
pub const CAVITY_MASS: f64 = 0.5;

impl CavityCause {
    /// Largest coupling for which the n = 1 stiffness stays positive definite with margin.
    pub fn k_max(base: &TireModel) -> f64 {
        let w = 343.0 / (CAVITY_RADIUS_RATIO * base.r);
        0.8 * ((base.k_sr1 + base.k_st1) * CAVITY_MASS * w * w).sqrt()
    }
}

impl Cause for CavityCause {
    fn name(&self) -> &'static str {
        "cavity"
    }
    fn description(&self) -> &'static str {
        "air-cavity acoustic modes coupled to the belt: an extra mode near n·c/(2πR_cav) per harmonic that repels structural modes of the same n, nearly independent of pressure"
    }
    fn parameters(&self, base: &TireModel, _d: &DataSummary) -> Vec<FreeParam> {
        // R_cav and the air mass are fixed: only c/R_cav and k²/m are identifiable from frequencies.
        // Up to the positive-definiteness limit itself (k_max without its 0.8 margin): the
        // measured tyre's springs may be stiffer than the base values, which allows more.
        vec![
            FreeParam::linear("cav_c", 200.0, 520.0),
            FreeParam::linear("cav_k", 0.0, Self::k_max(base) / 0.8),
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
        ] {
            let _ = model.set_symbol(s, v);
        }
    }
}
