//! `sidewall_pretension`: the inflation pressure also tensions the sidewall ring (the paper
//! assumes it does not: docs/MODEL.md assumption A5). T_s = η_s·p·b·R adds (T_s/R²)(n² − 1)² to
//! the sidewall stiffness of Eq. 37 (pre-tension alone, A4), so it grows with p and with n.

use super::{Cause, DataSummary};
use crate::fitting::FreeParam;
use crate::model::TireModel;

pub struct SidewallPretensionCause;

impl Cause for SidewallPretensionCause {
    fn name(&self) -> &'static str {
        "sidewall_pretension"
    }
    fn description(&self) -> &'static str {
        "the inflation pressure also pre-tensions the sidewall ring (assumption A5 fails): an extra sidewall stiffness eta_s*p*b/R*(n^2-1)^2 rising with pressure and order"
    }
    fn parameters(&self, _base: &TireModel, _d: &DataSummary) -> Vec<FreeParam> {
        vec![FreeParam::linear("eta_s", 0.0, 2.0)]
    }
    fn profile(&self) -> Option<(usize, Vec<f64>)> {
        Some((0, vec![0.02, 0.05, 0.1, 0.2, 0.35, 0.6, 1.0]))
    }
    fn applies(&self, _base: &TireModel, d: &DataSummary) -> bool {
        d.pressures >= 2 && d.max_n >= 2
    }
    fn enable(&self, model: &mut TireModel) {
        let _ = model.set_symbol("eta_s", 0.0);
    }
}
