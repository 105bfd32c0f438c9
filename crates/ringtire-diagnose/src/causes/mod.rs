//! The catalogue of physical causes the diagnosis can name. A new cause is one file implementing
//! [`Cause`] plus one line in [`catalogue`].

use crate::fitting::FreeParam;
use crate::model::TireModel;

mod cavity;
mod hub_compliance;
mod nonuniformity;
mod pressure_nonlinearity;
mod ring_coupling;
mod sidewall_pretension;

pub use cavity::CavityCause;
pub use hub_compliance::HubComplianceCause;
pub use nonuniformity::NonuniformityCause;
pub use pressure_nonlinearity::PressureNonlinearityCause;
pub use ring_coupling::RingCouplingCause;
pub use sidewall_pretension::SidewallPretensionCause;

/// What a cause may look at to decide whether it can be judged on this data set.
#[derive(Clone, Debug, Default)]
pub struct DataSummary {
    /// Number of distinct inflation pressures.
    pub pressures: usize,
    /// Number of structural rows (family 1 or 2).
    pub rows: usize,
    /// Some (operating point, n, family, direction) has two or more measured rows.
    pub has_doublets: bool,
    /// Rows with n = 0 (torsion) are present.
    pub has_n0: bool,
    /// Rows with n = 1 are present.
    pub has_n1: bool,
    /// Highest measured n.
    pub max_n: usize,
}

/// A physical effect missing from the baseline model, realised as a model extension with a few
/// parameters.
pub trait Cause: Sync + Send {
    /// Stable name used in report.json (`effect`, `verdict`).
    fn name(&self) -> &'static str;
    /// One sentence for report.md: the physics and its signature in the data.
    fn description(&self) -> &'static str;
    /// The cause's own free parameters (symbols of the core model), bounds set from the base tyre.
    fn parameters(&self, base: &TireModel, data: &DataSummary) -> Vec<FreeParam>;
    /// Whether the data can say anything about this cause (e.g. ≥ 4 pressures for a quadratic
    /// pressure law, doublets for a nonuniformity).
    fn applies(&self, base: &TireModel, data: &DataSummary) -> bool;
    /// Switches the extension on at its nested "off" point (so the fit starts from the baseline).
    fn enable(&self, model: &mut TireModel);
    /// Multiplier of the DE population and generations for causes with a multimodal landscape
    /// (e.g. the cavity frequency crossing structural modes). Default 1.
    fn search_effort(&self) -> usize {
        1
    }
    /// Profile scan for the extended fit: (index into [`Cause::parameters`], unit-box grid).
    /// At each grid value the baseline is refitted by LM with that parameter held, so a baseline
    /// that absorbed part of the effect cannot hide the true basin. Default: none (DE only).
    fn profile(&self) -> Option<(usize, Vec<f64>)> {
        None
    }
    /// Baseline parameters that the cause adds besides its own (e.g. the ring's Eq. 47 terms for
    /// its tangential springs). Default: none.
    fn extra_baseline(&self, _base: &TireModel, _data: &DataSummary) -> Vec<FreeParam> {
        Vec::new()
    }
}

/// The registry: every cause the diagnosis tries, in a fixed order.
pub fn catalogue() -> Vec<Box<dyn Cause>> {
    vec![
        Box::new(CavityCause),
        Box::new(PressureNonlinearityCause),
        Box::new(SidewallPretensionCause),
        Box::new(NonuniformityCause),
        Box::new(HubComplianceCause),
        Box::new(RingCouplingCause),
    ]
}
