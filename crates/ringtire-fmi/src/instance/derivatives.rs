//! Directional derivatives (fmi2GetDirectionalDerivative).

use super::{CallResult, Instance, err};
use crate::variables::{Binding, Causality, VarType};

impl Instance {
    /// dv_unknown = J · dv_known, J = ∂y/∂u at the current communication point: what
    /// fmi2GetReal of the outputs returns after fmi2SetReal of the inputs. The outputs belong to
    /// the state reached by the last step (the hub forces are that step's means) and change
    /// only with the next fmi2DoStep, so J = 0, as the ModelStructure declares (no output
    /// depends on an input). The inputs act through the step: its sensitivity is a
    /// get-state / step / set-state probe for the master.
    pub fn directional_derivative(
        &mut self,
        unknowns: &[u32],
        knowns: &[u32],
        dv_known: &[f64],
        dv_unknown: &mut [f64],
    ) -> CallResult {
        for vr in unknowns {
            let v = self.lookup(VarType::Real, *vr)?;
            if v.causality != Causality::Output {
                return Err(err(format!(
                    "unknown {} (vr {vr}) is not an output",
                    v.name
                )));
            }
        }
        for vr in knowns {
            let v = self.lookup(VarType::Real, *vr)?;
            if !matches!(v.binding, Binding::Input(_)) || v.causality != Causality::Input {
                return Err(err(format!("known {} (vr {vr}) is not an input", v.name)));
            }
        }
        for x in dv_known {
            if !x.is_finite() {
                return Err(err(format!("dvKnown value {x} is not finite")));
            }
        }
        dv_unknown.iter_mut().for_each(|x| *x = 0.0);
        Ok(())
    }
}
