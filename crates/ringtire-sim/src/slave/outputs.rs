//! Outputs: the hub part (forces, hub motion, deflection), computed by every step from the
//! blocks n = 0, 1, and the deferred detail (energy, sensors, contact patch), evaluated on the
//! first read after a step with the inputs that step used.

use super::*;
use crate::contact::Road;
use crate::kern;
use crate::linear::dot4;

impl TireSlave {
    /// All outputs at the current state and inputs.
    pub(super) fn refresh(&mut self) {
        self.update_hub_outputs();
        self.refresh_detail();
    }

    /// The hub side of the outputs at the current state (forces, hub motion, deflection): blocks
    /// n = 0, 1 only, no contact evaluation, so a master that reads only these every
    /// communication step does not pay for the rest. Marks the rest (sensors, patch, energy)
    /// stale and records the inputs of this state for its deferred evaluation.
    #[inline(always)]
    pub(super) fn update_hub_outputs(&mut self) {
        let inp = self.inputs;
        let motion_in = self.cfg.coupling == HubCoupling::MotionIn;
        let hub = self.hub_springs();
        // the prescribed hub now (relative to the frame along x)
        let (wx, wz, vz) = (self.hub_x_rel_m, self.hub_z_now_m, self.hub_vz_now_mps);
        let out = &mut self.outputs;
        for b in self.blocks.iter().take(2) {
            let nf = b.ring_dim + b.wheel_dim;
            let (qf, vf) = Self::full_coords(b, &self.x, motion_in, wx, wz, vz);
            let wrow = |row: usize| -> f64 {
                let mut v = 0.0;
                for j in 0..nf {
                    v += b.k_full[row * nf + j] * qf[j] + b.c_full[row * nf + j] * vf[j];
                }
                v
            };
            if let Some((k_hub, k_rot)) = hub {
                // compliant hub: the hub feels its springs, stretched by rim − hub (the rim
                // rotation γ is about −Y, the hub's is held at 0 by the prescribed spin)
                if b.n == 1 {
                    out.fx_hub_n = k_hub * (qf[b.ring_dim] - wx);
                    out.fz_hub_n = k_hub * (qf[b.ring_dim + 1] - wz);
                }
                if b.n == 0 {
                    out.my_hub_nm = -k_rot * qf[b.ring_dim];
                }
            } else {
                if b.n == 1 {
                    out.fx_hub_n = -wrow(b.ring_dim);
                    out.fz_hub_n = -wrow(b.ring_dim + 1);
                }
                if b.n == 0 {
                    // tyre torque on γ (about −Y) = −row; My about +Y = +row
                    out.my_hub_nm = wrow(b.ring_dim);
                }
            }
        }
        // hub kinematics
        if motion_in {
            out.hub_x_m = self.hub_x0_m + self.travel_m + wx;
            out.hub_z_m = wz;
            out.hub_vx_mps = inp.hub_vx_mps;
            out.hub_vz_mps = vz;
        } else {
            let b = &self.blocks[1];
            let x = &self.x[b.state_offset..b.state_offset + 2 * b.dim];
            let w = b.ring_dim;
            // a compliant hub is a massless point on the rim springs: offset F/k (statically
            // exact; its velocity offset Ḟ/k is not reported)
            let (ox, oz) = match &self.cfg.params.extensions.hub_compliance {
                Some(h) => (
                    inp.hub_fx_n / h.translational_n_per_m,
                    inp.hub_fz_n / h.translational_n_per_m,
                ),
                None => (0.0, 0.0),
            };
            out.hub_x_m = self.hub_x0_m + self.travel_m + x[w] + ox;
            out.hub_z_m = x[w + 1] + oz;
            out.hub_vx_mps = inp.hub_vx_mps + x[b.dim + w];
            out.hub_vz_mps = x[b.dim + w + 1];
        }
        let mut h0 = inp.road_height_m;
        if let Road::Profile(prof) = &self.cfg.road {
            h0 += prof.height(self.hub_x0_m + self.travel_m);
        }
        out.deflection_m = h0 - out.hub_z_m;
        self.out_inputs = inp;
        self.detail_stale = true;
    }

    /// Full coordinate and velocity vectors of block `b` (wheel-including; the wheel slots hold
    /// rim = hub + the integrated offset e with a compliant hub in motion-in mode, the
    /// prescribed hub with a rigid one, 0 where the wheel is not in the block).
    #[inline(always)]
    pub(super) fn full_coords(
        b: &Block,
        x: &[f64],
        motion_in: bool,
        wx: f64,
        wz: f64,
        vz: f64,
    ) -> ([f64; MAX_DIM], [f64; MAX_DIM]) {
        let d = b.dim;
        let x = &x[b.state_offset..b.state_offset + 2 * d];
        let mut qf = [0.0f64; MAX_DIM];
        let mut vf = [0.0f64; MAX_DIM];
        qf[..d].copy_from_slice(&x[..d]);
        vf[..d].copy_from_slice(&x[d..2 * d]);
        if motion_in && b.n == 1 {
            // with a rigid hub the wheel coordinates are not integrated (d = nr) and their
            // slots are still 0
            qf[b.ring_dim] += wx;
            qf[b.ring_dim + 1] += wz;
            vf[b.ring_dim + 1] += vz;
        }
        (qf, vf)
    }

    /// The rest of the outputs (sensors, contact patch, energy) at the current state, with the
    /// inputs that state was reached with (a caller may already have set the next step's).
    /// Evaluated on demand ([`TireSlave::outputs`]): it costs about one contact evaluation.
    #[inline(always)]
    pub(super) fn update_detail_outputs<const F: bool>(&mut self) {
        if self.x_stale {
            self.sync_physical::<F>();
        }
        let next_inputs = self.inputs;
        self.inputs = self.out_inputs;
        // Contact at the current state (consistent with the state at t + h).
        self.total_forces_from::<F>(false, None);
        // accelerations: only the belt radial rows (cos, sin) feed an output (sensor a_r)
        for b in &self.blocks {
            let s = 2 * b.dim;
            let rows = if b.n == 0 { 1 } else { 2 };
            for &i in &b.coord_index[..rows] {
                self.accel[b.state_offset + b.dim + i] = b.continuous.rhs_row(
                    b.dim + i,
                    &self.x[b.state_offset..b.state_offset + s],
                    &self.force[b.force_offset..b.force_offset + b.dim],
                );
            }
        }
        let mut out = self.outputs;
        // (no patch: both 0)
        out.contact_length_m = 0.0;
        out.contact_center_m = 0.0;
        out.total_energy_j = self.total_energy();
        // (before the sensors' gather: reads a_ut of this evaluation's gather, the same state)
        self.rolling_outputs(&mut out);
        self.sensor_outputs::<F>(&mut out.sensors);
        self.contact_patch(&mut out);
        self.outputs = out;
        self.inputs = next_inputs;
        self.detail_stale = false;
    }

    /// Ring kinetic + elastic energy (fixed-frame Hamiltonian ½q̇ᵀMq̇ + ½qᵀK̃q over the
    /// wheel-including blocks) + hub springs + the tread energy of the last contact evaluation
    /// (J).
    #[inline(always)]
    fn total_energy(&self) -> f64 {
        let motion_in = self.cfg.coupling == HubCoupling::MotionIn;
        let hub = self.hub_springs();
        let (wx, wz, vz) = (self.hub_x_rel_m, self.hub_z_now_m, self.hub_vz_now_mps);
        let mut energy = self.contact_energy_j;
        for b in &self.blocks {
            let nf = b.ring_dim + b.wheel_dim;
            let d = b.dim;
            let (qf, vf) = Self::full_coords(b, &self.x, motion_in, wx, wz, vz);
            // energy ½vᵀMv + ½qᵀK̃q over the wheel-including block (wheel KE when its
            // coordinates are integrated: free wheel or compliant hub)
            // as row sums y = Σ_i q_i K̃[i,:] (vectorises, no per-row reduction), then q·y
            let (mut yk, mut ym) = ([0.0f64; MAX_DIM], [0.0f64; MAX_DIM]);
            for i in 0..nf {
                let (qi, row) = (qf[i], &b.k_full[i * nf..(i + 1) * nf]);
                for (y, kij) in yk[..nf].iter_mut().zip(row) {
                    *y += qi * kij;
                }
            }
            for i in 0..d {
                let (vi, row) = (vf[i], &b.m_full[i * nf..(i + 1) * nf]);
                for (y, mij) in ym[..nf].iter_mut().zip(row) {
                    *y += vi * mij;
                }
            }
            energy += 0.5 * (dot4(&qf[..nf], &yk[..nf]) + dot4(&vf[..nf], &ym[..nf]));
            if let Some((k_hub, k_rot)) = hub {
                if b.n == 1 {
                    let (ex, ez) = (qf[b.ring_dim] - wx, qf[b.ring_dim + 1] - wz);
                    energy += 0.5 * k_hub * (ex * ex + ez * ez);
                }
                if b.n == 0 {
                    let g = qf[b.ring_dim];
                    energy += 0.5 * k_rot * g * g;
                }
            }
        }
        energy
    }

    /// The 16 sensors' belt and sidewall readings from the gathered coefficients (belt radial
    /// acceleration from `accel`).
    #[inline(always)]
    fn sensor_outputs<const F: bool>(&mut self, sensors: &mut [SensorOutputs; 16]) {
        self.gather();
        for b in &self.blocks {
            let x = &self.x[b.state_offset..b.state_offset + 2 * b.dim];
            let acc = &self.accel[b.state_offset..b.state_offset + 2 * b.dim];
            let d = b.dim;
            let ix = &b.coord_index;
            if b.n == 0 {
                self.a_sr[0] = x[ix[4]];
                self.a_st[0] = x[ix[6]];
                self.a_ar[0] = acc[d + ix[0]];
            } else {
                let k = 2 * b.n - 1;
                self.a_sr[k] = x[ix[4]];
                self.a_sr[k + 1] = x[ix[5]];
                self.a_st[k] = x[ix[6]];
                self.a_st[k + 1] = x[ix[7]];
                self.a_ar[k] = acc[d + ix[0]];
                self.a_ar[k + 1] = acc[d + ix[1]];
            }
        }
        let kc = self.n_coeffs;
        // 8 sensors per pass: Σ_k trig_k(φ_i) a_k for the six coefficient vectors
        for h in 0..2 {
            // (no closure here: it would not be inlined into the target-feature caller)
            let (st, j0) = (&self.sensor_trig, 8 * h);
            let ur = kern::col8::<F>(st, 16, j0, &self.a_ur[..kc]);
            let ut = kern::col8::<F>(st, 16, j0, &self.a_ut[..kc]);
            let vr = kern::col8::<F>(st, 16, j0, &self.a_vr[..kc]);
            let ar = kern::col8::<F>(st, 16, j0, &self.a_ar[..kc]);
            let sr = kern::col8::<F>(st, 16, j0, &self.a_sr[..kc]);
            let sst = kern::col8::<F>(st, 16, j0, &self.a_st[..kc]);
            for (l, s) in sensors[8 * h..8 * h + 8].iter_mut().enumerate() {
                *s = SensorOutputs {
                    belt_ur_m: ur[l],
                    belt_ut_m: ut[l],
                    belt_vr_mps: vr[l],
                    belt_ar_mps2: ar[l],
                    side_ur_m: sr[l],
                    side_ut_m: sst[l],
                };
            }
        }
    }

    /// Effective rolling radius, longitudinal slip and contact point from this evaluation (see
    /// [`SlaveOutputs`]): the belt surface speed per unit spin at the contact stations
    /// S_j = −sin φ_j (R + u_r + ∂u_t/∂φ) (the spin's part of the slip velocity), weighted as the
    /// steady brush patch weights it ([`crate::tread`]), with the tread force that balances the
    /// pressure's X component; the contact point is the pressure centroid of the stations' road
    /// points relative to the wheel centre.
    fn rolling_outputs(&mut self, out: &mut SlaveOutputs) {
        let r = self.cfg.params.geometry.belt_radius_m;
        let c = &self.cfg.contact;
        let c_px = c.tread_shear_stiffness_n_per_m3 * self.cfg.params.geometry.belt_width_m;
        let dphi = 2.0 * c.window_half_angle_rad / (c.points - 1) as f64;
        let (kc, kp) = (self.n_coeffs, self.coeff_stride);
        let trig = self.trig_by_station.get();
        let (lo, hi) = self.contact_range;
        let (mut sw, mut sx, mut sz, mut px) = (0.0, 0.0, 0.0, 0.0);
        for j in lo..hi.max(lo) {
            let d = self.penetration_m[j];
            if d <= 0.0 {
                continue;
            }
            // ∂u_t/∂φ = Σ_n n (a_s,n cos nφ − a_c,n sin nφ)
            let t = &trig[j * kp..j * kp + kc];
            let mut dut = 0.0;
            for n in 1..=self.cfg.harmonics {
                let nf = n as f64;
                dut += nf * (self.a_ut[2 * n] * t[2 * n - 1] - self.a_ut[2 * n - 1] * t[2 * n]);
            }
            let ur = d - self.gap_m[j];
            let (sp, cp) = (self.station_sin[j], self.station_cos[j]);
            self.tread.speed_m_per_rad[j] = -sp * (r + ur + dut);
            // the road point on the station's radial line: (R − gap)·(cos φ, sin φ)
            let pw = self.pressure_n_per_m[j] * self.station_weight_m[j];
            let rho = r - self.gap_m[j];
            sw += pw;
            sx += pw * rho * cp;
            sz += pw * rho * sp;
            px += pw * cp;
        }
        let np = self.station_angle_rad.len();
        let omega = self.inputs.wheel_omega_radps;
        let re = self
            .tread
            .rolling_radius(&self.penetration_m[..np], dphi, omega >= 0.0, px, c_px)
            .unwrap_or(r);
        out.effective_rolling_radius_m = re;
        let v = self.inputs.hub_vx_mps;
        out.longitudinal_slip = (omega * re - v) / v.abs().max(SLIP_MIN_SPEED_MPS);
        if sw > 0.0 {
            // the wheel centre in the translating frame
            let hx = out.hub_x_m - self.hub_x0_m - self.travel_m;
            out.contact_point_x_m = sx / sw - hx;
            out.contact_point_z_m = sz / sw - out.hub_z_m;
        } else {
            out.contact_point_x_m = 0.0;
            out.contact_point_z_m = 0.0;
        }
    }

    /// Contact patch length (edges interpolated between stations where δ changes sign) and
    /// pressure centroid, from this evaluation's δ and pressure.
    fn contact_patch(&self, out: &mut SlaveOutputs) {
        let r = self.cfg.params.geometry.belt_radius_m;
        let (mut first, mut last) = (None, None);
        let (mut sw, mut sx) = (0.0, 0.0);
        for j in 0..self.station_angle_rad.len() {
            if self.penetration_m[j] > 0.0 {
                if first.is_none() {
                    first = Some(j);
                }
                last = Some(j);
            }
            sw += self.pressure_n_per_m[j] * self.station_weight_m[j];
            sx += self.pressure_n_per_m[j] * self.station_weight_m[j] * r * self.station_cos[j];
        }
        if let (Some(a), Some(z)) = (first, last) {
            let edge = |i_in: usize, i_out: Option<usize>| -> f64 {
                match i_out {
                    Some(o) => {
                        let (di, dout) = (self.penetration_m[i_in], self.penetration_m[o]);
                        let t = di / (di - dout);
                        self.station_angle_rad[i_in]
                            + t * (self.station_angle_rad[o] - self.station_angle_rad[i_in])
                    }
                    None => self.station_angle_rad[i_in],
                }
            };
            let lo = edge(a, a.checked_sub(1));
            let hi = edge(
                z,
                if z + 1 < self.station_angle_rad.len() {
                    Some(z + 1)
                } else {
                    None
                },
            );
            out.contact_length_m = r * (hi - lo);
        }
        if sw > 0.0 {
            out.contact_center_m = sx / sw;
        }
    }
}
