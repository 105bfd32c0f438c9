//! The contact pass of the engine: belt state at the stations → penetration, pressure and slip
//! velocity (lane-wise), then the brush tread's shear force at the contact stations
//! ([`crate::tread`]: deflection carried through the patch, friction-limited) → generalised
//! loads q_r, q_t on the belt harmonics. The station law is evaluated lane-wise (`lanes`, 8 to
//! 24 stations per pass, branch-free); it is the same law, operation for operation, as the plain
//! per-station [`crate::contact::station_load`], which the tests of this file compare it
//! against; the tread pass is the plain [`crate::tread::advance`] itself. On the hot path a
//! conservative drift bound skips the stations that cannot touch.

use super::*;
use crate::contact::Road;
use crate::kern;

/// Constants of the station law for one contact evaluation (SI units; `om` = −wheel spin,
/// `dr` = the drift bound at this evaluation).
#[derive(Clone, Copy)]
pub(super) struct Law {
    /// radial tread stiffness per unit belt length k_t (N/m²)
    tread_stiffness_n_per_m2: f64,
    /// radial tread damping per unit belt length c_t (N·s/m²)
    tread_damping_ns_per_m2: f64,
    /// model spin Ω = −wheel spin (rad/s)
    spin_radps: f64,
    /// forward speed of the fixed frame (m/s)
    frame_speed_mps: f64,
    /// belt radius R (m)
    belt_radius_m: f64,
    /// the contact skip's drift bound at this evaluation (m)
    drift_bound_m: f64,
}

/// Disjoint borrows of the per-station vectors (`station_stride` long) and the belt coefficients
/// (`n_coeffs` long) for the station passes of `contact_forces`.
pub(super) struct Stations<'a> {
    penetration_m: &'a mut [f64],
    pressure_n_per_m: &'a mut [f64],
    ur_last_m: &'a mut [f64],
    drift_at_m: &'a mut [f64],
    station_load_r_n: &'a mut [f64],
    station_slip_mps: &'a mut [f64],
    station_energy_j: &'a mut [f64],
    gap_m: &'a [f64],
    road_slope: &'a [f64],
    station_inv_sin: &'a [f64],
    station_sin: &'a [f64],
    station_cos: &'a [f64],
    station_weight_m: &'a [f64],
    trig_by_harmonic: &'a [f64],
    trig_recurrence: &'a [f64],
    station_stride: usize,
    a_ur: &'a [f64],
    a_vr: &'a [f64],
    a_w: &'a [f64],
    law: Law,
}

impl Stations<'_> {
    /// One branch-free pass over the W stations j0..j0 + W (W a multiple of 8, j0 + W ≤
    /// station_stride): u_r, u̇_r and w, then the bound cache, δ, pressure, slip velocity and the
    /// normal station loads (selects, no branches; lanes that are not candidates keep their state).
    /// AVX-512: trig values by recurrence from the table's cos φ, sin φ rows; AVX2: the same values
    /// from `trig_recurrence`, 8 stations per lane loop; baseline: from the table (its results are
    /// the committed reference; same per-station sums either way, and the same for any W). Returns
    /// the number of candidates evaluated.
    #[inline(always)]
    fn pass<const F: bool, const W: usize>(&mut self, j0: usize, wide: bool, modal: bool) -> u64 {
        let (tt, pp) = (self.trig_by_harmonic, self.station_stride);
        let (a_ur, a_vr, a_w) = (self.a_ur, self.a_vr, self.a_w);
        let (c1, s1) = (&tt[pp..2 * pp], &tt[2 * pp..3 * pp]);
        if F && !wide {
            // AVX2: trig values from the table, 8 stations at a time straight into their lane
            // loop (no pass's results held in registers across the next one)
            let mut evaluated = 0;
            for h in 0..W / kern::LANES {
                let j = j0 + h * kern::LANES;
                let (u, v, wv) = kern::trig_tab8::<F>(self.trig_recurrence, pp, j, a_ur, a_vr, a_w);
                evaluated += self.loads::<F, { kern::LANES }>(j, &u, &v, &wv, modal);
            }
            return evaluated;
        }
        let (u, v, wv) = if F {
            kern::trig_eval_wide::<F, W>(c1, s1, j0, a_ur, a_vr, a_w)
        } else {
            let (mut u, mut v, mut wv) = ([0.0; W], [0.0; W], [0.0; W]);
            for h in 0..W / kern::LANES {
                let (o, s) = (j0 + h * kern::LANES, h * kern::LANES..(h + 1) * kern::LANES);
                u[s.clone()].copy_from_slice(&kern::col8::<F>(tt, pp, o, a_ur));
                let (vh, wh) = kern::col8x2::<F>(tt, pp, o, a_vr, a_w);
                v[s.clone()].copy_from_slice(&vh);
                wv[s].copy_from_slice(&wh);
            }
            (u, v, wv)
        };
        self.loads::<F, W>(j0, &u, &v, &wv, modal)
    }

    /// The lane loop at the W stations j0..j0 + W given u_r, u̇_r and w there.
    #[inline(always)]
    fn loads<const F: bool, const W: usize>(
        &mut self,
        j0: usize,
        u: &[f64; W],
        v: &[f64; W],
        wv: &[f64; W],
        modal: bool,
    ) -> u64 {
        // fixed-length views (no bounds checks in the lane loop, which vectorises)
        let s = j0..j0 + W;
        let dl: &mut [f64; W] = (&mut self.penetration_m[s.clone()]).try_into().unwrap();
        let pr: &mut [f64; W] = (&mut self.pressure_n_per_m[s.clone()]).try_into().unwrap();
        let ul: &mut [f64; W] = (&mut self.ur_last_m[s.clone()]).try_into().unwrap();
        let da: &mut [f64; W] = (&mut self.drift_at_m[s.clone()]).try_into().unwrap();
        let qr: &mut [f64; W] = (&mut self.station_load_r_n[s.clone()]).try_into().unwrap();
        let vs: &mut [f64; W] = (&mut self.station_slip_mps[s.clone()]).try_into().unwrap();
        let en: &mut [f64; W] = (&mut self.station_energy_j[s.clone()]).try_into().unwrap();
        let g: &[f64; W] = self.gap_m[s.clone()].try_into().unwrap();
        let dh: &[f64; W] = self.road_slope[s.clone()].try_into().unwrap();
        let is: &[f64; W] = self.station_inv_sin[s.clone()].try_into().unwrap();
        let sp: &[f64; W] = self.station_sin[s.clone()].try_into().unwrap();
        let cp: &[f64; W] = self.station_cos[s.clone()].try_into().unwrap();
        let ww: &[f64; W] = self.station_weight_m[s].try_into().unwrap();
        lanes::<W>(
            u, v, wv, dl, pr, ul, da, qr, vs, en, g, dh, is, sp, cp, ww, self.law, modal,
        )
    }
}

/// First index and last index + 1 of the entries > 0 of `d` (length a multiple of 8; None if
/// there are none): whole 8-entry chunks skipped by a vectorised max, a scalar search only
/// inside the first and the last chunk that holds one.
#[inline(always)]
fn positive_range(d: &[f64]) -> Option<(usize, usize)> {
    // max by select (`maxpd`; a NaN entry is skipped, not positive); a fn, not a closure, as
    // the kernels' rule is
    #[inline(always)]
    fn any(ch: &[f64]) -> bool {
        let mut m = [f64::NEG_INFINITY; kern::LANES];
        for (i, x) in ch.iter().enumerate() {
            let k = i % kern::LANES;
            m[k] = if *x > m[k] { *x } else { m[k] };
        }
        m.iter().any(|&x| x > 0.0)
    }
    debug_assert!(
        d.len().is_multiple_of(kern::LANES),
        "length {} not padded",
        d.len()
    );
    let l = kern::LANES;
    let cf = d.chunks_exact(l).position(any)?;
    let lo = l * cf + d[l * cf..].iter().position(|&x| x > 0.0)?;
    let cb = d.chunks_exact(l).rposition(any)?;
    let hi = l * cb + 1 + d[l * cb..l * cb + l].iter().rposition(|&x| x > 0.0)?;
    Some((lo, hi))
}

/// The lane loop of [`Stations::pass`]. A function of its own so that the arrays are
/// parameters: `&mut` parameters are `noalias` for LLVM (struct fields are not), otherwise
/// the vectorised loop starts with runtime overlap checks of every pair of its 16 arrays
/// (~8 % of the sub-step).
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn lanes<const W: usize>(
    u: &[f64; W],
    v: &[f64; W],
    wv: &[f64; W],
    dl: &mut [f64; W],
    pr: &mut [f64; W],
    ul: &mut [f64; W],
    da: &mut [f64; W],
    qr: &mut [f64; W],
    vs: &mut [f64; W],
    en: &mut [f64; W],
    g: &[f64; W],
    dh: &[f64; W],
    is: &[f64; W],
    sp: &[f64; W],
    cp: &[f64; W],
    ww: &[f64; W],
    law: Law,
    modal: bool,
) -> u64 {
    let Law {
        tread_stiffness_n_per_m2: kt,
        tread_damping_ns_per_m2: ct,
        spin_radps: om,
        frame_speed_mps: vframe,
        belt_radius_m: r,
        drift_bound_m: dr,
    } = law;
    let mut evaluated = 0u64;
    for i in 0..W {
        let c = dl[i] > 0.0;
        evaluated += c as u64;
        let ur = u[i];
        if modal {
            // the bound chains along hot-path states only (a_ur_prev is one of them)
            ul[i] = if c { ur } else { ul[i] };
            da[i] = if c { dr } else { da[i] };
        }
        let d = if c { ur + g[i] } else { dl[i] };
        dl[i] = d;
        // no `if` around the expensive parts (LLVM would turn it into a branch and
        // the loop would stay scalar): off-contact stations get p = 0 by a 0/1
        // factor (exact for the others), hence zero loads; δ⁺ zeroes the energy
        let on = (d > 0.0) as u8 as f64;
        let vr = v[i];
        // δ̇ at the fixed station: u̇_r − ḣ/sinφ, ḣ = h'(X)·v (road moving under the tyre)
        let ddelta = vr - dh[i] * vframe * is[i];
        let p = (kt * d + ct * ddelta).max(0.0) * on;
        pr[i] = p;
        let dp = d.max(0.0);
        en[i] = 0.5 * kt * dp * dp * ww[i];
        // slip velocity of the belt material against the road (drives the tread shear) and the
        // normal load; the tread pass adds the shear loads at the contact stations
        vs[i] = vframe - sp[i] * (om * (r + ur) + wv[i]) + cp[i] * vr;
        qr[i] = -p * ww[i];
    }
    evaluated
}

impl TireSlave {
    /// Station loop: fills q_r, q_t (generalised coefficients), δ and the pressure. In
    /// phases, each a straight loop that vectorises: gather the belt coefficients; road gap per
    /// station; skip bound; one pass per 16 stations (24 for a 17..24 remainder) over the range
    /// the bound leaves (u_r, u̇_r, w, δ, pressure, slip velocity, normal loads); the tread
    /// pass over the contact stations (shear loads; with `advance_s` = Some(h) the tread
    /// deflection moves on by the sub-step h, None: the state as it is, for the outputs);
    /// projection of the contact range.
    #[inline(always)]
    pub(super) fn contact_forces<const F: bool>(&mut self, modal: bool, advance_s: Option<f64>) {
        self.contact_energy_j = 0.0;
        if !self.cfg.contact.enabled {
            self.contact_off();
            return;
        }
        if modal {
            self.gather_modal::<F>();
        } else {
            self.gather();
            self.slip_coefficients();
        }
        if modal {
            self.advance_drift_bound();
        }
        self.road_gaps(modal);
        self.station_pass::<F>(modal, advance_s);
    }

    /// Contact switched off: no loads, no station in contact.
    fn contact_off(&mut self) {
        self.q_r.fill(0.0);
        self.q_t.fill(0.0);
        self.penetration_m.fill(f64::NEG_INFINITY);
        self.pressure_n_per_m.fill(0.0);
    }

    /// a_w from a_vt, a_ut of the gather from x (the modal gather fills a_w itself).
    #[inline(always)]
    fn slip_coefficients(&mut self) {
        let om = -self.inputs.wheel_omega_radps;
        // slip needs u̇_t + Ω ∂u_t/∂φ = Σ t_k (a_vt + Ω D a_ut)_k: one dot per station (the
        // modal gather filled a_w itself, from rows of V that include Ω D)
        self.a_w[0] = self.a_vt[0];
        for n in 1..=self.cfg.harmonics {
            let nf = n as f64;
            self.a_w[2 * n - 1] = self.a_vt[2 * n - 1] + om * nf * self.a_ut[2 * n];
            self.a_w[2 * n] = self.a_vt[2 * n] - om * nf * self.a_ut[2 * n - 1];
        }
    }

    /// Hot path: advance the drift bound of the contact skip by Σ_k |Δa_ur,k| since the last
    /// sub-step.
    #[inline(always)]
    fn advance_drift_bound(&mut self) {
        let (kc, kp) = (self.n_coeffs, self.coeff_stride);
        // Skip test (hot path): |u_r(φ) now − u_r(φ) then| ≤ Σ_k |Δa_ur,k| since |trig| ≤ 1, so
        // a station whose bound R + u_r,then + drift + (R − h)/sinφ is ≤ 0 cannot touch and
        // contributes exactly nothing; only it skips the projection. Off the hot path
        // (outputs, RK4) every station is evaluated (exact δ for the patch edges).
        // 8 partial sums (no serial add chain), a_ur_prev updated in the same pass; the
        // padding beyond kc is 0 in both
        // chunks start where the groups' scatter stores start (index 2·first_block − 1): a load
        // spanning two stores (a_ur[0] and a group's first) cannot be forwarded and waits
        let o = if self.groups.block_count > 0 {
            (2 * self.groups.first_block - 1) % kern::LANES
        } else {
            0
        };
        let mut acc = [0.0; kern::LANES];
        let (a, b) = (&self.a_ur[..kp], &mut self.a_ur_prev[..kp]);
        for i in 0..o {
            acc[i] = (a[i] - b[i]).abs();
            b[i] = a[i];
        }
        let (mut ca, mut cb) = (
            a[o..].chunks_exact(kern::LANES),
            b[o..].chunks_exact_mut(kern::LANES),
        );
        for (a, b) in (&mut ca).zip(&mut cb) {
            for i in 0..kern::LANES {
                acc[i] += (a[i] - b[i]).abs();
            }
            b.copy_from_slice(a);
        }
        // the rest up to kc (beyond it both are padding zeros)
        let m = kc.saturating_sub(kp - ca.remainder().len());
        for (i, (a, b)) in ca.remainder()[..m]
            .iter()
            .zip(cb.into_remainder())
            .enumerate()
        {
            acc[i] += (a - *b).abs();
            *b = *a;
        }
        // pairwise: the bound below waits for this sum
        let dd = ((acc[0] + acc[1]) + (acc[2] + acc[3])) + ((acc[4] + acc[5]) + (acc[6] + acc[7]));
        // + 1 nm for the round-off of the station dot products
        self.drift_m += dd + 1e-9;
    }

    /// Road gap R + (R − h_j)/sin φ_j and road slope per station for this evaluation.
    #[inline(always)]
    fn road_gaps(&mut self, modal: bool) {
        let c = &self.cfg.contact;
        let r = self.cfg.params.geometry.belt_radius_m;
        let inp = &self.inputs;
        // tan only where it is used (the profile road's gaps; the flat road's are from begin_step)
        let slope = if matches!(self.cfg.road, Road::Profile(_)) {
            inp.road_slope_rad.tan()
        } else {
            0.0
        };
        let cell = r * 2.0 * c.window_half_angle_rad / (c.points - 1) as f64;
        let base = self.hub_x0_m + self.travel_m;
        let np = self.station_angle_rad.len();
        // road height h_j = road_height + tan(slope)·x_j (+ profile cell mean) and the gap; a
        // flat road's gaps are constant over a communication step: on the hot path they were
        // computed by `begin_step`
        match &self.cfg.road {
            Road::Flat => {
                if !modal {
                    self.flat_gaps();
                }
            }
            Road::Profile(prof) => {
                // stations are ordered by x_j = R cos φ_j (increasing): a monotone cursor
                let mut hint = self.road_hint;
                for j in 0..np {
                    let xj = r * self.station_cos[j];
                    let (ph, pd) = prof.cell_mean_from(base + xj, cell, &mut hint);
                    let h = inp.road_height_m + slope * xj + ph;
                    self.gap_m[j] = r + (r - h) * self.station_inv_sin[j];
                    self.road_slope[j] = pd;
                }
                self.road_hint = hint;
            }
        }
    }

    /// The station law at the candidate stations (16/24-station passes over the range the skip
    /// bound leaves), the tread at the contact stations, then the projection of the station
    /// loads onto the belt harmonics q_r, q_t.
    #[inline(always)]
    fn station_pass<const F: bool>(&mut self, modal: bool, advance_s: Option<f64>) {
        let (lo, hi) = self.candidate_range(modal);
        let delta_hi = self.evaluate_candidates::<F>(lo, hi, modal);
        // contact stations: δ > 0 (an excluded station's δ is its bound ≤ 0, and so is every
        // station from hi on up to the padding's −∞)
        let np = self.station_angle_rad.len();
        let (clo, chi) = match positive_range(&self.penetration_m[lo..delta_hi]) {
            Some((l, h)) => (lo + l, lo + h),
            None => (np, 0),
        };
        self.contact_range = (clo, chi);
        self.tread_and_projection::<F>((clo, chi), modal, advance_s);
    }

    /// δ before the station pass and zero pressures at every station; returns the range
    /// [lo, hi) of the candidate stations (δ > 0). Hot path: δ = the skip bound (an excluded
    /// station keeps it, ≤ 0); otherwise δ = +∞ at every station. Both loops vectorise.
    #[inline(always)]
    fn candidate_range(&mut self, modal: bool) -> (usize, usize) {
        let np = self.station_angle_rad.len();
        // Station arrays are pp long; the padding stations j ≥ np have gap = δ = −∞.
        let pp = self.station_stride;
        let dr = self.drift_m;
        let delta = &mut self.penetration_m[..pp];
        let (ur_last, drift_at) = (&self.ur_last_m[..pp], &self.drift_at_m[..pp]);
        let gap = &self.gap_m[..pp];
        if modal && self.skip_enabled {
            for ((d, &g), (&ul, &da)) in delta
                .iter_mut()
                .zip(gap)
                .zip(ur_last.iter().zip(drift_at.iter()))
            {
                *d = g + ul + (dr - da);
            }
        } else {
            delta[..np].fill(f64::INFINITY);
            delta[np..].fill(f64::NEG_INFINITY);
        }
        self.pressure_n_per_m[..pp].fill(0.0);
        // (δ at the padding stations np.. is −∞)
        positive_range(&delta[..kern::padded(np)]).unwrap_or((np, np))
    }

    /// The station law at the candidate stations [lo, hi) in passes of 16 stations (one of 24
    /// where 17..24 are left: the usual ~20-station patch in 24 lanes instead of 32); returns
    /// the end of the padded range in which the contact stations lie.
    #[inline(always)]
    fn evaluate_candidates<const F: bool>(&mut self, lo: usize, hi: usize, modal: bool) -> usize {
        let kc = self.n_coeffs;
        let c = &self.cfg.contact;
        // From here on only disjoint field borrows (pointers and lengths stay in registers).
        let pp = self.station_stride;
        // 32 vector registers (AVX-512): one 16-station trig pass; AVX2: blocks of 8
        let wide = self.kernels == Kernels::Avx512;
        let (tt, tr) = (self.trig_by_harmonic.get(), self.trig_recurrence.get());
        let mut st = Stations {
            penetration_m: &mut self.penetration_m[..pp],
            pressure_n_per_m: &mut self.pressure_n_per_m[..pp],
            ur_last_m: &mut self.ur_last_m[..pp],
            drift_at_m: &mut self.drift_at_m[..pp],
            station_load_r_n: &mut self.station_load_r_n[..pp],
            station_slip_mps: &mut self.station_slip_mps[..pp],
            station_energy_j: &mut self.station_energy_j[..pp],
            gap_m: &self.gap_m[..pp],
            road_slope: &self.road_slope[..pp],
            station_inv_sin: &self.station_inv_sin[..pp],
            station_sin: &self.station_sin[..pp],
            station_cos: &self.station_cos[..pp],
            station_weight_m: &self.station_weight_m[..pp],
            trig_by_harmonic: tt,
            trig_recurrence: tr,
            station_stride: pp,
            a_ur: &self.a_ur[..kc],
            a_vr: &self.a_vr[..kc],
            a_w: &self.a_w[..kc],
            law: Law {
                tread_stiffness_n_per_m2: c.tread_stiffness_n_per_m2,
                tread_damping_ns_per_m2: c.tread_damping_ns_per_m2,
                spin_radps: -self.inputs.wheel_omega_radps,
                frame_speed_mps: self.inputs.hub_vx_mps,
                belt_radius_m: self.cfg.params.geometry.belt_radius_m,
                drift_bound_m: self.drift_m,
            },
        };
        let mut evaluated = 0u64;
        let mut j0 = lo;
        while j0 < hi {
            if hi - j0 > 16 && hi - j0 <= 24 {
                evaluated += st.pass::<F, 24>(j0, wide, modal);
                j0 += 24;
            } else {
                evaluated += st.pass::<F, 16>(j0, wide, modal);
                j0 += 16;
            }
        }
        self.station_eval_count += evaluated;
        lo + kern::padded(hi - lo)
    }

    /// The brush tread at the contact stations [clo, chi) (shear loads q_t written, q_r added
    /// to), the patch energy for the detail outputs, then the projection of the station loads
    /// onto the belt harmonics q_r, q_t.
    #[inline(always)]
    fn tread_and_projection<const F: bool>(
        &mut self,
        (clo, chi): (usize, usize),
        modal: bool,
        advance_s: Option<f64>,
    ) {
        let kp = self.coeff_stride;
        let c = &self.cfg.contact;
        let om = -self.inputs.wheel_omega_radps;
        let c_px = c.tread_shear_stiffness_n_per_m3 * self.cfg.params.geometry.belt_width_m;
        let mu = c.friction_mu;
        let dphi = 2.0 * c.window_half_angle_rad / (c.points - 1) as f64;
        let pp = self.station_stride;
        let wide = self.kernels == Kernels::Avx512;
        let (c_qr, c_qt) = (
            &mut self.station_load_r_n[..pp],
            &mut self.station_load_t_n[..pp],
        );
        let (sinp, cosp) = (&self.station_sin[..pp], &self.station_cos[..pp]);
        self.tread.apply(
            &self.penetration_m[..pp],
            &self.pressure_n_per_m[..pp],
            &self.station_slip_mps[..pp],
            cosp,
            sinp,
            &self.station_weight_m[..pp],
            (clo, chi),
            om,
            dphi,
            advance_s,
            c_px,
            mu,
            c_qr,
            c_qt,
        );
        if clo < chi {
            // in station order (exact zeros between contact stations); only the detail outputs
            // read it, after their own evaluation off the hot path
            if !modal {
                let mut e = 0.0;
                for x in &self.station_energy_j[clo..chi] {
                    e += x;
                }
                self.contact_energy_j = e + self.tread.energy_j((clo, chi), c_px);
            }
            kern::project::<F>(
                self.trig_by_station.get(),
                kp,
                clo..chi,
                c_qr,
                c_qt,
                &mut self.q_r,
                &mut self.q_t,
                wide,
            );
        } else {
            // (the projection overwrites all kp coefficients)
            self.q_r.fill(0.0);
            self.q_t.fill(0.0);
        }
    }
}

#[cfg(test)]
mod tests {

    use super::{Law, lanes};
    use crate::contact::{ContactParams, StationMotion, StationState, station_load};

    /// xorshift64*: uniform in [lo, hi).
    struct Rng(u64);
    impl Rng {
        fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
            self.0 ^= self.0 >> 12;
            self.0 ^= self.0 << 25;
            self.0 ^= self.0 >> 27;
            let u = (self.0.wrapping_mul(0x2545_f491_4f6c_dd1d) >> 11) as f64 / (1u64 << 53) as f64;
            lo + (hi - lo) * u
        }
    }

    /// The lane pass against the plain [`station_load`], station by station, for every
    /// width the engine uses (W = 16, 24; AVX2's 8-station blocks), over 20 000 random
    /// stations: half in contact, rising and falling roads, both spin signs.
    ///
    /// Penetration, slip velocity and tread energy: the same operations in the same order, so
    /// equal to the bit. Pressure: one operation differs, ḣ·(1/sin φ) in the lanes against
    /// ḣ/sin φ (≤ 2 ulp of that term, then carried through c_t and one sum), so the bound is
    /// 8 ε of the terms' sum k_t|δ| + c_t(|u̇_r| + |ḣ/sin φ|); the normal load −p·w carries it
    /// (plus one rounding of the product).
    #[test]
    fn lane_pass_equals_the_plain_station_law() {
        const N: usize = 24;
        let eps = f64::EPSILON;
        let mut rng = Rng(0x9e37_79b9_7f4a_7c15);
        for trial in 0..20_000 / N {
            let c = ContactParams {
                tread_stiffness_n_per_m2: rng.uniform(1e6, 5e7),
                tread_damping_ns_per_m2: rng.uniform(0.0, 3e4),
                friction_mu: rng.uniform(0.0, 1.2),
                slip_regularisation_mps: rng.uniform(0.01, 0.2),
                ..ContactParams::default()
            };
            let m = StationMotion {
                belt_radius_m: rng.uniform(0.3, 0.8),
                spin_radps: rng.uniform(-80.0, 80.0),
                frame_speed_mps: rng.uniform(-30.0, 30.0),
            };
            let st: Vec<StationState> = (0..N)
                .map(|_| {
                    let phi = -0.5 * std::f64::consts::PI + rng.uniform(-0.5, 0.5);
                    StationState {
                        belt_ur_m: rng.uniform(-0.03, 0.03),
                        belt_vr_mps: rng.uniform(-2.0, 2.0),
                        belt_w_mps: rng.uniform(-2.0, 2.0),
                        road_gap_m: rng.uniform(-0.04, 0.03),
                        road_slope: rng.uniform(-0.3, 0.3),
                        sin_phi: phi.sin(),
                        cos_phi: phi.cos(),
                    }
                })
                .collect();
            let weight = rng.uniform(1e-3, 2e-2);
            let law = Law {
                tread_stiffness_n_per_m2: c.tread_stiffness_n_per_m2,
                tread_damping_ns_per_m2: c.tread_damping_ns_per_m2,
                spin_radps: m.spin_radps,
                frame_speed_mps: m.frame_speed_mps,
                belt_radius_m: m.belt_radius_m,
                drift_bound_m: 0.0,
            };
            let col =
                |f: fn(&StationState) -> f64| -> [f64; N] { std::array::from_fn(|j| f(&st[j])) };
            let (u, v, w) = (
                col(|s| s.belt_ur_m),
                col(|s| s.belt_vr_mps),
                col(|s| s.belt_w_mps),
            );
            let (g, dh) = (col(|s| s.road_gap_m), col(|s| s.road_slope));
            let (sp, cp) = (col(|s| s.sin_phi), col(|s| s.cos_phi));
            let is = col(|s| 1.0 / s.sin_phi);
            let ww = [weight; N];
            // (W) as the engine instantiates them, at station offsets within the 24
            for (name, run) in [("W16", 0usize), ("W24", 1), ("W8 x 3", 4)] {
                let mut dl = [f64::INFINITY; N];
                let mut pr = [0.0; N];
                let (ul, da) = ([0.0; N], [0.0; N]);
                let (mut qr, mut vs, mut en) = ([0.0; N], [0.0; N], [0.0; N]);
                macro_rules! pass {
                    ($w:expr, $j0:expr) => {{
                        let r = $j0..$j0 + $w;
                        let a = |x: &[f64; N]| -> [f64; $w] { x[r.clone()].try_into().unwrap() };
                        let (mut dl8, mut pr8, mut ul8, mut da8) = (a(&dl), a(&pr), a(&ul), a(&da));
                        let (mut qr8, mut vs8, mut en8) = (a(&qr), a(&vs), a(&en));
                        let n = lanes::<$w>(
                            &a(&u),
                            &a(&v),
                            &a(&w),
                            &mut dl8,
                            &mut pr8,
                            &mut ul8,
                            &mut da8,
                            &mut qr8,
                            &mut vs8,
                            &mut en8,
                            &a(&g),
                            &a(&dh),
                            &a(&is),
                            &a(&sp),
                            &a(&cp),
                            &a(&ww),
                            law,
                            false,
                        );
                        assert_eq!(n, $w as u64, "every station is a candidate");
                        dl[r.clone()].copy_from_slice(&dl8);
                        pr[r.clone()].copy_from_slice(&pr8);
                        qr[r.clone()].copy_from_slice(&qr8);
                        vs[r.clone()].copy_from_slice(&vs8);
                        en[r.clone()].copy_from_slice(&en8);
                        let _ = (ul8, da8);
                    }};
                }
                let covered = match run {
                    0 => {
                        pass!(16, 0);
                        16
                    }
                    1 => {
                        pass!(24, 0);
                        24
                    }
                    _ => {
                        pass!(8, 0);
                        pass!(8, 8);
                        pass!(8, 16);
                        24
                    }
                };
                for j in 0..covered {
                    let s = &st[j];
                    let p = station_load(&c, &m, s);
                    let ctx = format!("{name} trial {trial} station {j}: {s:?}");
                    assert_eq!(dl[j].to_bits(), p.penetration_m.to_bits(), "δ {ctx}");
                    assert_eq!(
                        en[j].to_bits(),
                        (p.energy_j_per_m * weight).to_bits(),
                        "energy {ctx}"
                    );
                    let rise = (s.road_slope * m.frame_speed_mps / s.sin_phi).abs();
                    let p_scale = law.tread_stiffness_n_per_m2 * p.penetration_m.abs()
                        + law.tread_damping_ns_per_m2 * (s.belt_vr_mps.abs() + rise);
                    let dp = 8.0 * eps * p_scale;
                    assert!((pr[j] - p.pressure_n_per_m).abs() <= dp, "p {ctx}");
                    let dq = (dp + 2.0 * eps * p.pressure_n_per_m) * weight;
                    assert!((qr[j] - p.radial_n_per_m * weight).abs() <= dq, "q_r {ctx}");
                    assert_eq!(vs[j].to_bits(), p.slip_mps.to_bits(), "v_slip {ctx}");
                }
            }
        }
    }
    #[test]
    fn positive_range_matches_a_search_from_both_ends() {
        // patterns of n entries: each bit set → positive, else 0, −∞ or NaN in turn
        for (n, pat) in [8usize, 16, 24, 32].into_iter().flat_map(|n| {
            [
                0u32,
                1,
                0x80_0000,
                0x81,
                0x100,
                0xff00,
                0x0f_f0f0,
                0xff_ffff,
                0x1_0001,
                1 << 31,
            ]
            .map(|p| (n, if n < 32 { p & ((1 << n) - 1) } else { p }))
        }) {
            let d: Vec<f64> = (0..n)
                .map(|i| match (pat >> i & 1, i % 3) {
                    (1, _) => 1e-9 * (i + 1) as f64,
                    (_, 0) => 0.0,
                    (_, 1) => f64::NEG_INFINITY,
                    _ => f64::NAN,
                })
                .collect();
            let lo = d.iter().position(|&x| x > 0.0);
            let e = lo.map(|l| (l, n - d.iter().rev().position(|&x| x > 0.0).unwrap()));
            assert_eq!(super::positive_range(&d), e, "{n} {pat:x}");
        }
    }
}
