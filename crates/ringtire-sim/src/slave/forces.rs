//! Generalised forces: the part constant over a communication step (belt load, hub springs
//! and dampers driven by the prescribed hub motion, hub loads in force-in mode), the gather of
//! the belt coefficient vectors from x or from the modal coordinates, and the total force of a
//! sub-step (constant part + contact).

use super::*;
use crate::kern;
use crate::linear::{self, GC, GL, GR, GS, GW, gidx};

impl TireSlave {
    /// Generalised forces constant over the communication step: belt load and (motion-in) the
    /// wheel springs/dampers acting on the ring from the prescribed hub motion.
    pub(super) fn const_forces(&mut self) {
        self.hub_x_rel_m = self.inputs.hub_x_m - self.hub_x0_m - self.travel_m;
        self.hub_z_now_m = self.inputs.hub_z_m;
        self.hub_vz_now_mps = self.inputs.hub_vz_mps;
        self.const_forces_at_wx();
    }

    /// `force_const` from the inputs and the recorded hub motion `hub_x_rel_m`, `hub_z_now_m`,
    /// `hub_vz_now_mps` (also after a restore or a reset, where the deferred belt accelerations
    /// need the loads of the state's step).
    pub(super) fn const_forces_at_wx(&mut self) {
        let i = self.inputs;
        let (wx, wz, vz) = (self.hub_x_rel_m, self.hub_z_now_m, self.hub_vz_now_mps);
        let key = [
            i.belt_load_radial_n,
            i.belt_load_tangential_n,
            i.hub_fx_n,
            i.hub_fz_n,
            i.hub_my_nm,
        ]
        .map(f64::to_bits);
        if self.force_const_key == Some(key) {
            // only the motion-in wheel terms of n = 1 moved: those rows (same operations as
            // below) and that block's group columns (`force` is rewritten from `force_const`
            // below)
            self.set_hub_rows((wx, wz, vz));
        } else {
            self.const_forces_all();
            self.force_const_key = Some(key);
        }
        // force = force_const except on the belt-load coordinates, which `total_forces_from` rewrites
        self.force.copy_from_slice(&self.force_const);
        self.spin_rows();
    }

    /// All of `force_const` and the group columns (and `force_const_no_hub`).
    pub(super) fn const_forces_all(&mut self) {
        self.force_const.iter_mut().for_each(|v| *v = 0.0);
        let i = self.inputs;
        let hw = self.cfg.belt_load_half_width_rad;
        let motion_in = self.cfg.coupling == HubCoupling::MotionIn;
        let hub = self.hub_springs();
        let (wx, wz, vz) = (self.hub_x_rel_m, self.hub_z_now_m, self.hub_vz_now_mps);
        for b in &self.blocks {
            let fo = b.force_offset;
            let n = b.n as f64;
            let sinc = if hw > 0.0 && b.n > 0 {
                (n * hw).sin() / (n * hw)
            } else {
                1.0
            };
            let ix = &b.coord_index;
            if b.n == 0 {
                self.force_const[fo + ix[0]] += i.belt_load_radial_n;
                self.force_const[fo + ix[2]] += i.belt_load_tangential_n;
            } else {
                // trig of the fixed load angle, precomputed in `new`
                let (s, c) = (self.load_trig[2 * b.n], self.load_trig[2 * b.n - 1]);
                self.force_const[fo + ix[0]] += sinc * i.belt_load_radial_n * c;
                self.force_const[fo + ix[1]] += sinc * i.belt_load_radial_n * s;
                self.force_const[fo + ix[2]] += sinc * i.belt_load_tangential_n * c;
                self.force_const[fo + ix[3]] += sinc * i.belt_load_tangential_n * s;
            }
            let nf = b.ring_dim + b.wheel_dim;
            if motion_in && b.n == 1 {
                // f = −K̃_{:,w} w − C_{:,w} ẇ, w = (x_rel, z), ẇ = (0, vz), on the ring (rigid hub)
                // or on the ring and the rim offset e = rim − hub (compliant hub: the hub springs
                // act on e alone, so a stiff hub tends to the rigid one)
                let rows = if hub.is_some() { nf } else { b.ring_dim };
                self.force_const_no_hub[..rows].copy_from_slice(&self.force_const[fo..fo + rows]);
                for r in 0..rows {
                    let kx = b.k_full[r * nf + b.ring_dim];
                    let kz = b.k_full[r * nf + b.ring_dim + 1];
                    let cz = b.c_full[r * nf + b.ring_dim + 1];
                    self.force_const[fo + r] -= kx * wx + kz * wz + cz * vz;
                }
            }
            if !motion_in {
                if b.n == 1 {
                    self.force_const[fo + b.ring_dim] += i.hub_fx_n;
                    self.force_const[fo + b.ring_dim + 1] += i.hub_fz_n;
                }
                if b.n == 0 {
                    // γ is counter-clockwise in φ (about −Y): torque on γ = −My.
                    self.force_const[fo + b.ring_dim] -= i.hub_my_nm;
                }
            }
        }
        let g = &mut self.groups;
        for (k, b) in self.blocks[g.first_block..g.first_block + g.block_count]
            .iter()
            .enumerate()
        {
            let (gi, l) = (k / GL, k % GL);
            let fc = &mut g.force_const_cols[gi * GW * GL..(gi + 1) * GW * GL];
            for c in 0..b.input_cols {
                fc[c * GL + l] = self.force_const[b.force_offset + c];
            }
        }
    }

    /// The w rows of the group tables for the current spin input (when it changed).
    pub(super) fn spin_rows(&mut self) {
        let g = &mut self.groups;
        // rows of w = u̇_θ + Ω ∂u_θ/∂φ for the spin input: (cos, sin) = (v_c + Ωn u_s, v_s − Ωn u_c)
        let om = -self.inputs.wheel_omega_radps;
        if om.to_bits() != g.w_rows_spin_radps.to_bits() && g.block_count > 0 {
            for (k, b) in self.blocks[g.first_block..g.first_block + g.block_count]
                .iter()
                .enumerate()
            {
                let (r, l) = (g.tab_range(k / GL), k % GL);
                let nc = if g.wide && k < GL { GW } else { GC };
                let t = &mut g.tables.get_mut()[r];
                let (gv8, on) = (b.gather_cols.get(), om * b.n as f64);
                for j in 0..GS {
                    let v = &gv8[j * 8..j * 8 + 8];
                    t[gidx(nc, 2 + nc + 4, j, l)] = v[6] + on * v[3];
                    t[gidx(nc, 2 + nc + 5, j, l)] = v[7] - on * v[2];
                }
            }
            g.w_rows_spin_radps = om;
            g.fresh = false;
        }
    }

    /// As [`Self::gather`], from the modal coordinates, and a_w: the grouped harmonics by
    /// [`linear::group_gather`] unless the previous sub-step's fused gather is still `fresh`,
    /// the others by their 8 belt rows of V ([`kern::gather8`]).
    #[inline(always)]
    pub(super) fn gather_modal<const F: bool>(&mut self) {
        let (b0, nb) = (self.groups.first_block, self.groups.block_count);
        if !self.groups.fresh {
            for g in 0..self.groups.count() {
                let mut out = [0.0; GR * GL];
                let (tab, z) = (
                    &self.groups.tables.get()[self.groups.tab_range(g)],
                    &self.groups.z.get()[g * GS * GL..(g + 1) * GS * GL],
                );
                if self.groups.wide && g == 0 {
                    linear::group_gather::<F, true>(tab, z, &mut out);
                } else {
                    linear::group_gather::<F, false>(tab, z, &mut out);
                }
                let first = b0 + g * GL;
                let nl = GL.min(b0 + nb - first);
                scatter_rows(
                    &out,
                    2 * first - 1,
                    nl,
                    &mut self.a_ur,
                    &mut self.a_vr,
                    &mut self.a_w,
                );
            }
        }
        let om = -self.inputs.wheel_omega_radps;
        let n = self.blocks.len();
        let (before, after) = (&self.blocks[..b0.min(n)], &self.blocks[(b0 + nb).min(n)..]);
        for b in before.iter().chain(after) {
            let s = 2 * b.dim;
            let gv = kern::gather8::<F>(
                b.gather_cols.get(),
                &self.z[b.state_offset..b.state_offset + s],
            );
            let g = |i: usize| gv[i];
            if b.n == 0 {
                self.a_ur[0] = g(0);
                self.a_ut[0] = g(2);
                self.a_vr[0] = g(4);
                self.a_vt[0] = g(6);
                self.a_w[0] = g(6);
            } else {
                let (k, nf) = (2 * b.n - 1, b.n as f64);
                self.a_ur[k] = g(0);
                self.a_ur[k + 1] = g(1);
                self.a_ut[k] = g(2);
                self.a_ut[k + 1] = g(3);
                self.a_vr[k] = g(4);
                self.a_vr[k + 1] = g(5);
                self.a_vt[k] = g(6);
                self.a_vt[k + 1] = g(7);
                // as in `contact_forces` for the state x
                self.a_w[k] = g(6) + om * nf * g(3);
                self.a_w[k + 1] = g(7) - om * nf * g(2);
            }
        }
    }

    /// Gather the belt coefficient vectors (ur, vr, ut, vt) from the state.
    #[inline]
    pub(super) fn gather(&mut self) {
        self.groups.fresh = false;
        for b in &self.blocks {
            let x = &self.x[b.state_offset..b.state_offset + 2 * b.dim];
            let d = b.dim;
            let ix = &b.coord_index;
            if b.n == 0 {
                self.a_ur[0] = x[ix[0]];
                self.a_ut[0] = x[ix[2]];
                self.a_vr[0] = x[d + ix[0]];
                self.a_vt[0] = x[d + ix[2]];
            } else {
                let k = 2 * b.n - 1;
                self.a_ur[k] = x[ix[0]];
                self.a_ur[k + 1] = x[ix[1]];
                self.a_ut[k] = x[ix[2]];
                self.a_ut[k + 1] = x[ix[3]];
                self.a_vr[k] = x[d + ix[0]];
                self.a_vr[k + 1] = x[d + ix[1]];
                self.a_vt[k] = x[d + ix[2]];
                self.a_vt[k + 1] = x[d + ix[3]];
            }
        }
    }

    /// Total generalised force at the current state: constant part + contact, gathering the
    /// belt state from z (`modal`) or from x; `advance_s` = Some(h): the tread deflection moves
    /// on by the sub-step h (None: evaluated as it is).
    #[inline(always)]
    pub(super) fn total_forces_from<const F: bool>(&mut self, modal: bool, advance_s: Option<f64>) {
        self.contact_forces::<F>(modal, advance_s);
        // the grouped blocks take force_const + q in `substep_modal`: `force` only for the others there
        let n = self.blocks.len();
        let (b0, e) = if modal {
            (
                (self.groups.first_block).min(n),
                (self.groups.first_block + self.groups.block_count).min(n),
            )
        } else {
            (n, n)
        };
        for b in self.blocks[..b0].iter().chain(&self.blocks[e..]) {
            // the other coordinates of `force` hold force_const already (`const_forces_at_wx`)
            let (f, fc, ix) = (
                &mut self.force[b.force_offset..],
                &self.force_const[b.force_offset..],
                &b.coord_index,
            );
            if b.n == 0 {
                f[ix[0]] = fc[ix[0]] + self.q_r[0];
                f[ix[2]] = fc[ix[2]] + self.q_t[0];
            } else {
                let k = 2 * b.n - 1;
                f[ix[0]] = fc[ix[0]] + self.q_r[k];
                f[ix[1]] = fc[ix[1]] + self.q_r[k + 1];
                f[ix[2]] = fc[ix[2]] + self.q_t[k];
                f[ix[3]] = fc[ix[3]] + self.q_t[k + 1];
            }
        }
    }
}

/// Interleave one group's gathered rows (`out[r·8 + lane]`, r = u_r, u̇_r, w by cos, sin) into
/// the coefficient vectors from index `k0` (= 2n − 1 of its first harmonic), `nl` lanes.
#[inline(always)]
pub(super) fn scatter_rows(
    out: &[f64; GR * GL],
    k0: usize,
    nl: usize,
    a_ur: &mut [f64],
    a_vr: &mut [f64],
    a_w: &mut [f64],
) {
    for (q, a) in [a_ur, a_vr, a_w].into_iter().enumerate() {
        let (rc, rs) = (
            &out[2 * q * GL..(2 * q + 1) * GL],
            &out[(2 * q + 1) * GL..(2 * q + 2) * GL],
        );
        if nl == GL {
            // straight into the fixed-length target (no staging array: one store-to-load
            // round trip less on the path to the station pass)
            let t: &mut [f64; 2 * GL] = (&mut a[k0..k0 + 2 * GL]).try_into().unwrap();
            for l in 0..GL {
                t[2 * l] = rc[l];
                t[2 * l + 1] = rs[l];
            }
        } else {
            let mut t = [0.0; 2 * GL];
            for l in 0..GL {
                t[2 * l] = rc[l];
                t[2 * l + 1] = rs[l];
            }
            a[k0..k0 + 2 * nl].copy_from_slice(&t[..2 * nl]);
        }
    }
}
