//! The independent reference integrator: classical RK4 on ẋ = A x + B f(x) with the contact
//! evaluated at every stage (the dense-step baseline of the cross-checks and benchmarks).

use super::coupling::HubMean;
use super::*;

impl TireSlave {
    #[inline(always)]
    pub(super) fn do_step_reference_impl<const F: bool>(
        &mut self,
        t_s: f64,
        h_s: f64,
        n_sub: usize,
    ) -> Result<(), SimError> {
        if !(h_s.is_finite() && h_s > 0.0) || n_sub == 0 {
            return Err(SimError::Step {
                message: format!("reference step h = {h_s}, n_sub = {n_sub}"),
            });
        }
        if let Err(e) = self.begin_step(t_s) {
            self.hub_rates = HubRates::default();
            return Err(e);
        }
        let path = self.hub_path();
        let moving = path.moving();
        if self.x_stale {
            self.sync_physical::<F>();
        }
        let h = h_s / n_sub as f64;
        let nx = self.x.len();
        let v = self.inputs.hub_vx_mps;
        // trapezoidal sums of blocks n = 0, 1 for the step-mean hub forces (as `do_step`)
        let mut acc = HubMean::default();
        for k in 0..n_sub {
            let s0 = self.travel_m;
            let tau0 = k as f64 * h;
            self.add_hub_x(&mut acc, 0.5 * h);
            self.rk4[..nx].copy_from_slice(&self.x);
            for stage in 0..4 {
                if moving {
                    let c = [0.0, 0.5, 0.5, 1.0][stage];
                    self.set_hub_rows(path.at(tau0 + c * h));
                }
                // the tread deflection moves on once per sub-step, at its start (as in the
                // exact step); the other stages see that state
                self.total_forces_from::<F>(false, (stage == 0).then_some(h));
                let ko = (stage + 1) * nx;
                for b in &self.blocks {
                    let s = 2 * b.dim;
                    let (head, tail) = self.rk4.split_at_mut(ko);
                    let _ = head;
                    b.continuous.rhs(
                        &self.x[b.state_offset..b.state_offset + s],
                        &self.force[b.force_offset..b.force_offset + b.dim],
                        &mut tail[b.state_offset..b.state_offset + s],
                    );
                }
                let c = if stage == 2 { 1.0 } else { 0.5 };
                if stage < 3 {
                    for i in 0..nx {
                        self.x[i] = self.rk4[i] + c * h * self.rk4[ko + i];
                    }
                    self.travel_m = s0 + c * h * v;
                }
            }
            for i in 0..nx {
                self.x[i] = self.rk4[i]
                    + h / 6.0
                        * (self.rk4[nx + i]
                            + 2.0 * self.rk4[2 * nx + i]
                            + 2.0 * self.rk4[3 * nx + i]
                            + self.rk4[4 * nx + i]);
            }
            self.travel_m = s0 + h * v;
            self.add_hub_x(&mut acc, 0.5 * h);
        }
        self.z_valid = false;
        self.hub_at_step_end(&path, t_s, h_s);
        if self.cfg.coupling == HubCoupling::MotionIn {
            let [fx, fz, my] = self.hub_mean_forces::<F>(&acc, &path, h_s);
            self.outputs.fx_hub_n = fx;
            self.outputs.fz_hub_n = fz;
            self.outputs.my_hub_nm = my;
        }
        Ok(())
    }
}
