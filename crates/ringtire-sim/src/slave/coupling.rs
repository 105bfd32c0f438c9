//! The hub coupling over a communication step (motion in): the prescribed hub motion as a
//! first-order hold, the step-mean hub forces, and the runaway check with its rollback.
//!
//! # Why a hold of the hub position diverges
//! Held over the step, the hub position jumps by Δz = v·h at every communication point. The
//! ring cannot follow a jump: the hub sees the tyre's direct stiffness K_d (the rim on the
//! sidewall springs, the wheel-z diagonal of K̃ of n = 1: ~26 MN/m for GL073A, against the
//! tyre's quasi-static ~1.4 MN/m), so each jump stores ½K_d Δz² that the master never did work
//! for: a power ½K_d v² h, i.e. a negative damping K_d·h/2 acting on the hub (26 kN·s/m at 2 ms,
//! more than the 20 kN·s/m of a truck suspension). Ramping the hub with its velocity over the
//! step removes the jump to O(a·h²), and reporting the hub forces as their means over the step
//! (impulse / h) makes the work the master does with a force held over the step equal to the
//! work the tyre receives on the ramp: the coupling is passive up to O(h²), whatever K_d.

use super::*;
use crate::linear::{GL, GS, GW};

/// Rates of the prescribed hub motion over the next [`TireSlave::do_step`] (motion in), for a
/// master that gives input derivatives (FMI `fmi2SetRealInputDerivatives`); applied to that
/// step only. Without them the hub moves on from `hub_z_m` with `hub_vz_mps` and with the frame
/// (`hub_vx_mps`) along x.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct HubRates {
    /// d(hub_z)/dt (m/s); `None`: `hub_vz_mps`.
    pub hub_z_mps: Option<f64>,
    /// d(hub_vz)/dt (m/s²): hub_vz ramps with it and hub_z follows the parabola.
    pub hub_vz_mps2: f64,
    /// d(hub_x)/dt (m/s); `None`: `hub_vx_mps` (the hub keeps its place in the frame).
    pub hub_x_mps: Option<f64>,
}

/// The prescribed hub over one step: relative x, z and vz at τ ∈ [0, h] from the step start.
#[derive(Clone, Copy, Debug)]
pub(super) struct HubPath {
    x_rel0_m: f64,
    x_rel_rate_mps: f64,
    z0_m: f64,
    z_rate_mps: f64,
    vz0_mps: f64,
    az_mps2: f64,
}

impl HubPath {
    /// (x_rel, z, vz) at τ (s).
    #[inline(always)]
    pub(super) fn at(&self, tau: f64) -> (f64, f64, f64) {
        (
            self.x_rel0_m + self.x_rel_rate_mps * tau,
            self.z0_m + self.z_rate_mps * tau + 0.5 * self.az_mps2 * tau * tau,
            self.vz0_mps + self.az_mps2 * tau,
        )
    }

    /// Exact means of (x_rel, z, vz) over [0, h].
    pub(super) fn mean(&self, h: f64) -> (f64, f64, f64) {
        (
            self.x_rel0_m + 0.5 * self.x_rel_rate_mps * h,
            self.z0_m + 0.5 * self.z_rate_mps * h + self.az_mps2 * h * h / 6.0,
            self.vz0_mps + 0.5 * self.az_mps2 * h,
        )
    }

    /// The hub moves over the step (the n = 1 hub rows change per sub-step).
    pub(super) fn moving(&self) -> bool {
        self.x_rel_rate_mps != 0.0 || self.z_rate_mps != 0.0 || self.az_mps2 != 0.0
    }
}

/// Trapezoidal sums over a step of the blocks n = 0, 1 (modal coordinates of the exact
/// sub-steps, physical ones of the remainder), for the step-mean hub forces.
#[derive(Clone, Copy, Debug)]
pub(super) struct HubMean {
    z: [[f64; 2 * MAX_DIM]; 2],
    x: [[f64; 2 * MAX_DIM]; 2],
}

impl Default for HubMean {
    fn default() -> Self {
        Self {
            z: [[0.0; 2 * MAX_DIM]; 2],
            x: [[0.0; 2 * MAX_DIM]; 2],
        }
    }
}

/// The dynamic state a runaway step rolls back to (preallocated: no allocation per step).
#[derive(Clone, Debug, Default)]
pub(super) struct Backup {
    x: Vec<f64>,
    z: Vec<f64>,
    groups_z: Vec<f64>,
    travel_m: f64,
    hub_x_rel_m: f64,
    hub_z_now_m: f64,
    hub_vz_now_mps: f64,
    hub_x0_m: f64,
    started: bool,
    outputs: SlaveOutputs,
    out_inputs: SlaveInputs,
    detail_stale: bool,
    x_stale: bool,
    z_valid: bool,
}

impl Backup {
    /// Buffers for `nx` state values and `ngz` grouped modal coordinates.
    pub(super) fn with_len(nx: usize, ngz: usize) -> Self {
        Self {
            x: vec![0.0; nx],
            z: vec![0.0; nx],
            groups_z: vec![0.0; ngz],
            ..Default::default()
        }
    }
}

impl TireSlave {
    /// Rates of the hub motion for the next step only (see [`HubRates`]).
    pub fn set_hub_rates(&mut self, rates: HubRates) {
        self.hub_rates = rates;
    }

    /// The hub path of the step starting now, from the inputs and the rates (which it
    /// consumes). Force in: the hub is not prescribed (a path that does not move).
    pub(super) fn hub_path(&mut self) -> HubPath {
        let r = std::mem::take(&mut self.hub_rates);
        let i = &self.inputs;
        let motion_in = self.cfg.coupling == HubCoupling::MotionIn;
        let x_rate = match (motion_in, r.hub_x_mps) {
            (true, Some(v)) => v - i.hub_vx_mps,
            _ => 0.0,
        };
        HubPath {
            x_rel0_m: self.hub_x_rel_m,
            x_rel_rate_mps: x_rate,
            z0_m: self.hub_z_now_m,
            z_rate_mps: if motion_in {
                r.hub_z_mps.unwrap_or(i.hub_vz_mps)
            } else {
                0.0
            },
            vz0_mps: self.hub_vz_now_mps,
            az_mps2: if motion_in { r.hub_vz_mps2 } else { 0.0 },
        }
    }

    /// The motion-in rows of n = 1 in `force_const`, `force` and the group columns for the hub
    /// at (x_rel, z, vz) (the same operations as `const_forces_at_wx`).
    #[inline(always)]
    pub(super) fn set_hub_rows(&mut self, (wx, wz, vz): (f64, f64, f64)) {
        if self.cfg.coupling != HubCoupling::MotionIn
            || self.blocks.len() < 2
            || self.blocks[1].n != 1
        {
            return;
        }
        let hub = self.hub_springs();
        let b = &self.blocks[1];
        let (fo, nf) = (b.force_offset, b.ring_dim + b.wheel_dim);
        let rows = if hub.is_some() { nf } else { b.ring_dim };
        for r in 0..rows {
            let kx = b.k_full[r * nf + b.ring_dim];
            let kz = b.k_full[r * nf + b.ring_dim + 1];
            let cz = b.c_full[r * nf + b.ring_dim + 1];
            let f = self.force_const_no_hub[r] - (kx * wx + kz * wz + cz * vz);
            self.force_const[fo + r] = f;
            self.force[fo + r] = f;
        }
        let g = &mut self.groups;
        if let Some((gi, l)) = g.lane(1) {
            let fc = &mut g.force_const_cols[gi * GW * GL..(gi + 1) * GW * GL];
            for c in 0..b.input_cols {
                fc[c * GL + l] = self.force_const[fo + c];
            }
        }
    }

    /// The hub at the end of the step from `t_s` by `h_s` along `path`: the recorded hub motion,
    /// the motion-in rows when the hub moved, the time and the hub outputs (the outputs, a
    /// restore and the deferred accelerations see it).
    pub(super) fn hub_at_step_end(&mut self, path: &HubPath, t_s: f64, h_s: f64) {
        let (wx, wz, vz) = path.at(h_s);
        self.hub_x_rel_m = wx;
        self.hub_z_now_m = wz;
        self.hub_vz_now_mps = vz;
        if path.moving() {
            self.set_hub_rows((wx, wz, vz));
        }
        self.time = t_s + h_s;
        self.update_hub_outputs();
    }

    /// Add `w` × the current modal coordinates of blocks n = 0, 1 to the sums.
    #[inline(always)]
    pub(super) fn add_hub_z(&self, acc: &mut HubMean, w: f64) {
        let mut buf = [0.0; 2 * MAX_DIM];
        for (bi, b) in self.blocks.iter().enumerate().take(2) {
            let s = 2 * b.dim;
            let z: &[f64] = if self.groups.lane(bi).is_some() {
                self.groups.get_z(bi, &mut buf[..GS]);
                &buf[..GS]
            } else {
                &self.z[b.state_offset..b.state_offset + s]
            };
            for (a, v) in acc.z[bi][..s].iter_mut().zip(z) {
                *a += w * v;
            }
        }
    }

    /// Add `w` × the current physical coordinates of blocks n = 0, 1 to the sums.
    #[inline(always)]
    pub(super) fn add_hub_x(&self, acc: &mut HubMean, w: f64) {
        for (bi, b) in self.blocks.iter().enumerate().take(2) {
            let s = 2 * b.dim;
            for (a, v) in acc.x[bi][..s]
                .iter_mut()
                .zip(&self.x[b.state_offset..b.state_offset + s])
            {
                *a += w * v;
            }
        }
    }

    /// The hub forces (Fx, Fz, My) of the mean state over a step of `h_s`: x̄ = V z̄ + x̄_rem
    /// from the sums, the hub at its path's mean (the forces are linear in both).
    pub(super) fn hub_mean_forces<const F: bool>(
        &self,
        acc: &HubMean,
        path: &HubPath,
        h_s: f64,
    ) -> [f64; 3] {
        let mut x = [0.0; 2 * MAX_DIM];
        let mut xbar = [0.0; 2 * MAX_DIM];
        let (wx, wz, vz) = path.mean(h_s);
        let mut f = [0.0; 3];
        for (bi, b) in self.blocks.iter().enumerate().take(2) {
            let s = 2 * b.dim;
            match &b.modal {
                Some(m) => m.to_physical_k::<F>(&acc.z[bi][..s], &mut xbar[..s]),
                None => xbar[..s].copy_from_slice(&acc.z[bi][..s]),
            }
            for k in 0..s {
                x[k] = (xbar[k] + acc.x[bi][k]) / h_s;
            }
            let hf = self.hub_force_of(b, &x[..s], wx, wz, vz);
            if b.n == 1 {
                f[0] = hf[0];
                f[1] = hf[1];
            } else {
                f[2] = hf[2];
            }
        }
        f
    }

    /// Hub forces of block `b` (n = 0: My; n = 1: Fx, Fz) from its state `xb` ([q; q̇], 2·dim)
    /// and the hub at (x_rel, z, vz): the formula of `update_hub_outputs`.
    #[inline(always)]
    pub(super) fn hub_force_of(
        &self,
        b: &Block,
        xb: &[f64],
        wx: f64,
        wz: f64,
        vz: f64,
    ) -> [f64; 3] {
        let nf = b.ring_dim + b.wheel_dim;
        let d = b.dim;
        let mut qf = [0.0f64; MAX_DIM];
        let mut vf = [0.0f64; MAX_DIM];
        qf[..d].copy_from_slice(&xb[..d]);
        vf[..d].copy_from_slice(&xb[d..2 * d]);
        if b.n == 1 {
            qf[b.ring_dim] += wx;
            qf[b.ring_dim + 1] += wz;
            vf[b.ring_dim + 1] += vz;
        }
        let wrow = |row: usize| -> f64 {
            let mut v = 0.0;
            for j in 0..nf {
                v += b.k_full[row * nf + j] * qf[j] + b.c_full[row * nf + j] * vf[j];
            }
            v
        };
        let mut f = [0.0; 3];
        match self.hub_springs() {
            Some((k_hub, k_rot)) => {
                if b.n == 1 {
                    f[0] = k_hub * (qf[b.ring_dim] - wx);
                    f[1] = k_hub * (qf[b.ring_dim + 1] - wz);
                } else {
                    f[2] = -k_rot * qf[b.ring_dim];
                }
            }
            None => {
                if b.n == 1 {
                    f[0] = -wrow(b.ring_dim);
                    f[1] = -wrow(b.ring_dim + 1);
                } else {
                    f[2] = wrow(b.ring_dim);
                }
            }
        }
        f
    }

    /// Copy the dynamic state for a rollback (no allocation: the buffers are sized in `new`).
    pub(super) fn save_backup(&mut self) {
        let bk = &mut self.backup;
        bk.x.copy_from_slice(&self.x);
        bk.z.copy_from_slice(&self.z);
        bk.groups_z.copy_from_slice(self.groups.z.get());
        bk.travel_m = self.travel_m;
        bk.hub_x_rel_m = self.hub_x_rel_m;
        bk.hub_z_now_m = self.hub_z_now_m;
        bk.hub_vz_now_mps = self.hub_vz_now_mps;
        bk.hub_x0_m = self.hub_x0_m;
        bk.started = self.started;
        bk.outputs = self.outputs;
        bk.out_inputs = self.out_inputs;
        bk.detail_stale = self.detail_stale;
        bk.x_stale = self.x_stale;
        bk.z_valid = self.z_valid;
    }

    /// Back to the saved state; the contact skip cache starts afresh (a runaway may have left
    /// non-finite drift bounds) and the constant forces follow the restored hub.
    pub(super) fn restore_backup(&mut self) {
        let bk = &self.backup;
        self.x.copy_from_slice(&bk.x);
        self.z.copy_from_slice(&bk.z);
        self.groups.z.get_mut().copy_from_slice(&bk.groups_z);
        self.groups.fresh = false;
        self.travel_m = bk.travel_m;
        self.hub_x_rel_m = bk.hub_x_rel_m;
        self.hub_z_now_m = bk.hub_z_now_m;
        self.hub_vz_now_mps = bk.hub_vz_now_mps;
        self.hub_x0_m = bk.hub_x0_m;
        self.started = bk.started;
        self.outputs = bk.outputs;
        self.out_inputs = bk.out_inputs;
        self.detail_stale = bk.detail_stale;
        self.x_stale = bk.x_stale;
        self.z_valid = bk.z_valid;
        let np = self.station_angle_rad.len();
        self.ur_last_m[..np].fill(f64::INFINITY);
        self.drift_at_m.fill(0.0);
        self.drift_m = 0.0;
        self.a_ur_prev.fill(0.0);
        self.const_forces_at_wx();
    }

    /// `None`, or why the state the step reached is a runaway: a non-finite coordinate, or a
    /// hub force beyond `hub_force_bound_n` (motion in): K_d·R, the force of displacing the hub
    /// by a whole belt radius R against the tyre's direct (instantaneous) hub stiffness K_d, the
    /// stiffest path there is. A larger force means a ring deformation of the order of R, far
    /// outside the small displacements the ring model describes and anything a tyre carries
    /// (GL073A at 0.8 MPa: K_d ≈ 26 MN/m, R = 0.65 m), so the state is not physical any more.
    pub(super) fn runaway(&self, forces: &[f64; 3]) -> Option<String> {
        let finite = |v: &[f64]| v.iter().fold(0.0, |a, x| a + x).is_finite();
        let ungrouped = self.blocks.iter().enumerate().all(|(bi, b)| {
            self.groups.lane(bi).is_some()
                || finite(&self.z[b.state_offset..b.state_offset + 2 * b.dim])
        });
        if !(ungrouped && finite(self.groups.z.get()) && finite(forces)) {
            return Some("the state became non-finite".to_string());
        }
        if self.cfg.coupling == HubCoupling::MotionIn {
            let bound = self.hub_force_bound_n;
            for (name, f) in [("Fx_hub", forces[0]), ("Fz_hub", forces[1])] {
                if f.abs() > bound {
                    return Some(format!(
                        "{name} = {f:.4e} N exceeds {bound:.4e} N, the force of displacing the \
                         hub by a whole belt radius against the tyre's direct hub stiffness \
                         (no tyre load can reach it)"
                    ));
                }
            }
        }
        None
    }

    /// The bound of [`TireSlave::runaway`] for the current matrices: K_d·R, K_d the wheel-z
    /// diagonal of K̃ of n = 1 (N).
    pub(super) fn hub_force_bound(&self) -> f64 {
        let r = self.cfg.params.geometry.belt_radius_m;
        match self.blocks.get(1) {
            Some(b) if b.n == 1 && b.wheel_dim >= 2 => {
                let nf = b.ring_dim + b.wheel_dim;
                let iz = b.ring_dim + 1;
                b.k_full[iz * nf + iz].abs() * r
            }
            _ => f64::INFINITY,
        }
    }
}
