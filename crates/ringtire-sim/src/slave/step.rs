//! The exact step: input checks, per-step setup (rebuild on a pressure or spin change, constant
//! forces, flat-road gaps), the sub-step loop in modal coordinates with a dense remainder
//! sub-step, and the x ↔ z conversions.

use super::coupling::HubMean;
use super::forces::scatter_rows;
use super::*;
use crate::contact::Road;
use crate::linear::{self, GL, GR, GS, GW};

impl TireSlave {
    pub(super) fn check_inputs(&self) -> Result<(), SimError> {
        let i = &self.inputs;
        let all = [
            ("hub_x_m", i.hub_x_m),
            ("hub_z_m", i.hub_z_m),
            ("hub_vx_mps", i.hub_vx_mps),
            ("hub_vz_mps", i.hub_vz_mps),
            ("wheel_omega_radps", i.wheel_omega_radps),
            ("hub_fx_n", i.hub_fx_n),
            ("hub_fz_n", i.hub_fz_n),
            ("hub_my_nm", i.hub_my_nm),
            ("belt_load_radial_n", i.belt_load_radial_n),
            ("belt_load_tangential_n", i.belt_load_tangential_n),
            ("road_height_m", i.road_height_m),
            ("road_slope_rad", i.road_slope_rad),
            ("inflation_pressure_pa", i.inflation_pressure_pa),
        ];
        for (field, value) in all {
            if !value.is_finite() {
                return Err(SimError::Input { field, value });
            }
        }
        if i.inflation_pressure_pa < 0.0 {
            return Err(SimError::Input {
                field: "inflation_pressure_pa",
                value: i.inflation_pressure_pa,
            });
        }
        if i.road_slope_rad.abs() >= 1.0 {
            return Err(SimError::Input {
                field: "road_slope_rad",
                value: i.road_slope_rad,
            });
        }
        Ok(())
    }

    /// What every step does first, for both integrators: check that `t_s` continues the slave
    /// time (1e-9 relative), validate the inputs, rebuild the blocks when pressure or spin moved
    /// beyond their tolerances, and refresh the input-constant forces.
    pub(super) fn begin_step(&mut self, t_s: f64) -> Result<(), SimError> {
        if !t_s.is_finite() || (t_s - self.time).abs() > 1e-9 * self.time.abs().max(1.0) {
            return Err(SimError::Step {
                message: format!("t = {t_s} does not match the slave time {}", self.time),
            });
        }
        self.check_inputs()?;
        if !self.started {
            self.hub_x0_m = self.inputs.hub_x_m;
            self.started = true;
        }
        let p = self.inputs.inflation_pressure_pa;
        let om = -self.inputs.wheel_omega_radps;
        if (p - self.built_pressure_pa).abs() > self.cfg.pressure_tolerance_pa
            || (om - self.built_spin_radps).abs() > self.cfg.spin_tolerance_radps
        {
            // outside the pressure law's valid range the sidewall springs soften towards zero
            crate::sweep::check_pressure(&self.cfg.params, p)?;
            self.rebuild(p, om)?;
        }
        self.const_forces();
        if matches!(self.cfg.road, Road::Flat) {
            self.flat_gaps();
        }
        Ok(())
    }

    /// Station gaps R + (R − h_j)/sin φ_j of the flat road, h_j = road_height + tan(slope)·x_j.
    /// Recomputed only when the road inputs changed (they rarely do; the gaps are otherwise
    /// constant, and the road is fixed by the configuration).
    pub(super) fn flat_gaps(&mut self) {
        // they depend on these two inputs only (tan and a station pass per step otherwise)
        let key = (
            self.inputs.road_height_m.to_bits(),
            self.inputs.road_slope_rad.to_bits(),
        );
        if self.flat_key == Some(key) {
            return;
        }
        self.flat_key = Some(key);
        let r = self.cfg.params.geometry.belt_radius_m;
        let slope = self.inputs.road_slope_rad.tan();
        for j in 0..self.station_angle_rad.len() {
            let h = self.inputs.road_height_m + slope * (r * self.station_cos[j]);
            self.gap_m[j] = r + (r - h) * self.station_inv_sin[j];
            self.road_slope[j] = 0.0;
        }
    }

    #[inline(always)]
    pub(super) fn do_step_impl<const F: bool>(
        &mut self,
        t_s: f64,
        h_s: f64,
    ) -> Result<(), SimError> {
        if !(h_s.is_finite() && h_s > 0.0) {
            self.hub_rates = HubRates::default();
            return Err(SimError::Step {
                message: format!("step size h = {h_s} must be finite and > 0"),
            });
        }
        if let Err(e) = self.begin_step(t_s) {
            self.hub_rates = HubRates::default();
            return Err(e);
        }
        self.save_backup();
        let path = self.hub_path();
        let moving = path.moving();
        self.ensure_modal();
        let ratio = h_s / self.h_int;
        let nr = ratio.round();
        let (nfull, rem) = if (ratio - nr).abs() <= 1e-9 * ratio.max(1.0) {
            (nr as u64, 0.0)
        } else {
            let nf = ratio.floor();
            (nf as u64, h_s - nf * self.h_int)
        };
        // trapezoidal sums of blocks n = 0, 1 for the step-mean hub forces
        let mut acc = HubMean::default();
        self.add_hub_z(&mut acc, 0.5 * self.h_int);
        let mut tau = 0.0;
        for _ in 0..nfull {
            if moving {
                // the hub at the sub-step's midpoint (the contact is held over it likewise)
                self.set_hub_rows(path.at(tau + 0.5 * self.h_int));
            }
            self.substep_modal::<F>(self.h_int);
            tau += self.h_int;
            self.add_hub_z(&mut acc, self.h_int);
        }
        self.add_hub_z(&mut acc, -0.5 * self.h_int);
        if rem > 0.0 {
            // a master's steps differ by round-off: reuse the matrices within 1e-9·h_int
            if (self.remainder_h_s - rem).abs().is_nan()
                || (self.remainder_h_s - rem).abs() > 1e-9 * self.h_int
            {
                for bi in 0..self.blocks.len() {
                    let b = &mut self.blocks[bi];
                    if let Err(e) = b.remainder.compute(
                        &b.continuous,
                        rem,
                        &mut self.expm_aug,
                        &mut self.expm_scratch,
                    ) {
                        self.remainder_h_s = f64::NAN;
                        self.restore_backup();
                        return Err(SimError::Numerics {
                            message: format!("expm remainder step: {e:?}"),
                        });
                    }
                }
                self.remainder_h_s = rem;
            }
            if moving {
                self.set_hub_rows(path.at(tau + 0.5 * rem));
            }
            self.sync_physical::<F>();
            self.add_hub_x(&mut acc, 0.5 * rem);
            self.substep::<F>(true, rem);
            self.add_hub_x(&mut acc, 0.5 * rem);
            self.z_valid = false;
            self.ensure_modal();
        }
        // x = V z only where the hub outputs read it; the rest on demand
        let hub_blocks = self.blocks.len().min(2);
        self.sync_physical_blocks::<F>(0..hub_blocks);
        self.x_stale = hub_blocks < self.blocks.len();
        let mean = if self.cfg.coupling == HubCoupling::MotionIn {
            Some(self.hub_mean_forces::<F>(&acc, &path, h_s))
        } else {
            None
        };
        let check = mean.unwrap_or([0.0; 3]);
        if let Some(why) = self.runaway(&check) {
            self.restore_backup();
            return Err(SimError::Diverged {
                message: format!(
                    "in the step from t = {t_s} s by h = {h_s} s: {why}; the slave is back at \
                     t = {t_s} s (a smaller communication step, or check the inputs)"
                ),
            });
        }
        self.hub_at_step_end(&path, t_s, h_s);
        if let Some([fx, fz, my]) = mean {
            self.outputs.fx_hub_n = fx;
            self.outputs.fz_hub_n = fz;
            self.outputs.my_hub_nm = my;
        }
        Ok(())
    }

    /// Modal coordinates from x where they are stale.
    pub(super) fn ensure_modal(&mut self) {
        if self.z_valid {
            return;
        }
        for b in &self.blocks {
            let r = b.state_offset..b.state_offset + 2 * b.dim;
            match &b.modal {
                Some(m) => m.to_modal(&self.x[r.clone()], &mut self.z[r]),
                None => self.z[r.clone()].copy_from_slice(&self.x[r]),
            }
        }
        self.load_group_z();
        self.z_valid = true;
    }

    /// The grouped blocks' modal coordinates from their slices of `z`.
    pub(super) fn load_group_z(&mut self) {
        self.groups.fresh = false;
        let (b0, nb) = (self.groups.first_block, self.groups.block_count);
        for (bi, b) in self.blocks.iter().enumerate().skip(b0).take(nb) {
            self.groups
                .set_z(bi, &self.z[b.state_offset..b.state_offset + GS]);
        }
    }

    /// x = V z for every block.
    #[inline(always)]
    pub(super) fn sync_physical<const F: bool>(&mut self) {
        self.sync_physical_blocks::<F>(0..self.blocks.len());
        self.x_stale = false;
    }

    /// x = V z for the blocks with these indices (n).
    #[inline(always)]
    pub(super) fn sync_physical_blocks<const F: bool>(&mut self, which: std::ops::Range<usize>) {
        blocks_to_physical::<F>(&self.blocks, &self.groups, &self.z, &mut self.x, which);
    }

    #[inline(always)]
    pub(super) fn physical_into_k<const F: bool>(&self, x: &mut [f64]) {
        blocks_to_physical::<F>(&self.blocks, &self.groups, &self.z, x, 0..self.blocks.len());
    }

    /// One exact sub-step of `h_int` in modal coordinates (contact gathered from z).
    #[inline(always)]
    pub(super) fn substep_modal<const F: bool>(&mut self, h: f64) {
        self.total_forces_from::<F>(true, Some(h));
        let (b0, nb) = (self.groups.first_block, self.groups.block_count);
        let gather = self.cfg.contact.enabled;
        for g in 0..self.groups.count() {
            // this group's belt loads by lane (the coefficient vectors interleave cos, sin)
            let first = b0 + g * GL;
            let nl = GL.min(b0 + nb - first);
            let k0 = 2 * first - 1;
            let (mut tr, mut tq) = ([0.0; 2 * GL], [0.0; 2 * GL]);
            if nl == GL {
                tr.copy_from_slice(&self.q_r[k0..k0 + 2 * GL]);
                tq.copy_from_slice(&self.q_t[k0..k0 + 2 * GL]);
            } else {
                tr[..2 * nl].copy_from_slice(&self.q_r[k0..k0 + 2 * nl]);
                tq[..2 * nl].copy_from_slice(&self.q_t[k0..k0 + 2 * nl]);
            }
            let fc = &self.groups.force_const_cols[g * GW * GL..(g + 1) * GW * GL];
            let (mut f0, mut f1, mut f2, mut f3) = ([0.0; GL], [0.0; GL], [0.0; GL], [0.0; GL]);
            for l in 0..GL {
                f0[l] = fc[l] + tr[2 * l];
                f1[l] = fc[GL + l] + tr[2 * l + 1];
                f2[l] = fc[2 * GL + l] + tq[2 * l];
                f3[l] = fc[3 * GL + l] + tq[2 * l + 1];
            }
            // the wide group's other (constant) inputs
            let (mut f4, mut f5, mut f6, mut f7) = ([0.0; GL], [0.0; GL], [0.0; GL], [0.0; GL]);
            let wide = self.groups.wide && g == 0;
            if wide {
                f4.copy_from_slice(&fc[4 * GL..5 * GL]);
                f5.copy_from_slice(&fc[5 * GL..6 * GL]);
                f6.copy_from_slice(&fc[6 * GL..7 * GL]);
                f7.copy_from_slice(&fc[7 * GL..8 * GL]);
            }
            let f = [&f0, &f1, &f2, &f3, &f4, &f5, &f6, &f7];
            let (tab, zg) = (
                &self.groups.tables.get()[self.groups.tab_range(g)],
                &mut self.groups.z.get_mut()[g * GS * GL..(g + 1) * GS * GL],
            );
            let mut out = [0.0; GR * GL];
            // with `gather`, the next sub-step's gather, the new state in registers
            match (gather, wide) {
                (true, false) => linear::group_step::<F, true, false>(tab, f, zg, &mut out),
                (true, true) => linear::group_step::<F, true, true>(tab, f, zg, &mut out),
                (false, false) => linear::group_step::<F, false, false>(tab, f, zg, &mut out),
                (false, true) => linear::group_step::<F, false, true>(tab, f, zg, &mut out),
            }
            if gather {
                scatter_rows(&out, k0, nl, &mut self.a_ur, &mut self.a_vr, &mut self.a_w);
            }
        }
        self.groups.fresh = gather;
        // the ungrouped blocks only (ranges, not a test per block)
        let n = self.blocks.len();
        let (before, after) = (&self.blocks[..b0.min(n)], &self.blocks[(b0 + nb).min(n)..]);
        for b in before.iter().chain(after) {
            let s = 2 * b.dim;
            let r = b.state_offset..b.state_offset + s;
            let f = &self.force[b.force_offset..b.force_offset + b.dim];
            match &b.modal {
                Some(m) => m.step_inplace_k::<F>(&mut self.z[r], f),
                None => {
                    b.discrete.step(
                        &self.z[r.clone()],
                        f,
                        None,
                        b.input_cols,
                        &mut self.z_next[r.clone()],
                    );
                    self.z[r.clone()].copy_from_slice(&self.z_next[r]);
                }
            }
        }
        self.travel_m += self.inputs.hub_vx_mps * h;
    }

    /// Dense exact sub-step on x (reference path and odd remainder steps).
    #[inline(always)]
    pub(super) fn substep<const F: bool>(&mut self, odd: bool, h: f64) {
        self.total_forces_from::<F>(false, Some(h));
        for b in &self.blocks {
            let s = 2 * b.dim;
            let disc = if odd { &b.remainder } else { &b.discrete };
            disc.step(
                &self.x[b.state_offset..b.state_offset + s],
                &self.force[b.force_offset..b.force_offset + b.dim],
                None,
                b.input_cols,
                &mut self.x_next[b.state_offset..b.state_offset + s],
            );
        }
        std::mem::swap(&mut self.x, &mut self.x_next);
        self.travel_m += self.inputs.hub_vx_mps * h;
    }
}

/// x = V z (dense blocks: x = z) for the blocks with indices `which`, at their offsets in the
/// full vectors; grouped blocks straight from their group's lane (their slices of `z` are
/// stale; a copy first would stall the loads on store forwarding).
#[inline(always)]
pub(super) fn blocks_to_physical<const F: bool>(
    blocks: &[Block],
    grp: &Groups,
    z: &[f64],
    x: &mut [f64],
    which: std::ops::Range<usize>,
) {
    for (bi, b) in blocks
        .iter()
        .enumerate()
        .skip(which.start)
        .take(which.len())
    {
        let r = b.state_offset..b.state_offset + 2 * b.dim;
        match (&b.modal, grp.lane(bi)) {
            (Some(m), Some((g, l))) => {
                m.to_physical_lane::<F>(&grp.z.get()[g * GS * GL..(g + 1) * GS * GL], l, &mut x[r])
            }
            (Some(m), None) => m.to_physical_k::<F>(&z[r.clone()], &mut x[r]),
            (None, _) => x[r.clone()].copy_from_slice(&z[r]),
        }
    }
}
