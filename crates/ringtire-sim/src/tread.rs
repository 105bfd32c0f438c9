//! Brush tread in the contact patch: longitudinal tread deflection carried by the material
//! points moving through the patch, friction-limited, on the fixed-frame station grid.
//!
//! # Model
//! Every contact station j carries the longitudinal deflection `e_j` (m, along +X, the road
//! direction) of the tread element that is at φ_j at this instant: the tip sticks to the road,
//! the base moves with the belt, so along the element's path
//! `De/Dt = −v_slip` (v_slip: the belt material's speed against the road, see [`crate::contact`]),
//! and the tread shear force on the belt per unit belt length is `f = c_px·e` (N/m, along +X),
//! limited by friction: `|f| ≤ μ p` (p the normal pressure per unit length). An element that
//! would exceed the limit slides with `f = ±μ p` (return mapping: the deflection is projected
//! back onto the friction limit, which is exact for a sliding element and needs no
//! regularisation velocity). Elements enter the patch at its leading edge undeflected and
//! stations out of contact carry `e = 0`.
//!
//! `c_px = k_px·b` is the shear stiffness per unit belt length (N/m²), from the per-area tread
//! stiffness `k_px` (N/m³, `ContactParams::tread_shear_stiffness_n_per_m3`) and the belt width b.
//!
//! # Transport
//! The stations are fixed in space; the tread material moves through them with the belt, at the
//! model spin Ω (rad/s, counter-clockwise positive; forward rolling is Ω < 0, material moving
//! from high to low station index at the bottom). One sub-step of h moves the material by
//! `σ = Ω h/Δφ` stations. The update is semi-Lagrangian: the deflection at station j is the
//! one at the departure point `j − σ` (linear interpolation between stations; at most one
//! station per transport cycle, more cycles when |σ| > 1) plus the slip accumulated on the way,
//! `−v_slip,j·h`. At the leading edge the deflection profile is continued linearly to zero at
//! the edge, whose position between the leading station and the next one follows from the
//! penetrations of the two leading stations (linear extrapolation of δ to 0): a departure point
//! beyond the edge means the element entered this step, undeflected, and has slipped only for
//! the part of the step it spent in the patch. In steady rolling this makes the deflection at
//! the stations exactly the brush integral `e(x) = −∫ v_slip dt` along the path for a slip that
//! is uniform over each cell, independent of h.
//!
//! # Steady state, slip stiffness and rolling radius
//! In steady rolling with full adhesion, `e_j = −Σ_{i upstream of j} v_slip,i·T_i/|Ω|`, with
//! `T_i = Δφ` (the leading station: the fraction ψ of Δφ up to the edge), so the tread force
//! `Σ_j w_j f_j = −(c_px/|Ω|) Σ_i v_slip,i·T_i·W_i`, `W_i = Σ_{j downstream of i, in contact} w_j`.
//! With `v_slip,i = v − ω S_i` (ω = −Ω the wheel spin, `S_i` the belt surface speed per unit spin
//! at station i) this vanishes at the effective rolling radius
//! `r_e = v/ω = Σ S_i T_i W_i / Σ T_i W_i` (weights growing from the trailing edge to the leading
//! edge: slip near the leading edge is carried through the whole patch), see [`rolling_radius`].
//! For a uniform slip ratio σ_x = (ω r_e − v)/(ω r_e) over a patch of length 2a the force is
//! the brush-model `F = 2 c_px a² σ_x` at small slip; with a parabolic pressure it follows the
//! Fiala curve `μ F_z (3θσ − 3(θσ)² + (θσ)³)`, `θ = 2 c_px a²/(3 μ F_z)`, up to μF_z ([`fiala`]).

/// One station's tread update (the plain law, shared by the engine's tread pass): departure
/// deflection `e_dep` (m), slip velocity `v_slip` (m/s) acting for `dt` (s), normal pressure
/// `p` (N/m, ≥ 0), shear stiffness `c_px` (N/m² > 0) and friction coefficient `mu`. Returns the
/// new deflection (m) and the shear force on the belt per unit length along +X (N/m).
#[inline(always)]
pub fn station_tread(e_dep: f64, v_slip: f64, dt: f64, p: f64, c_px: f64, mu: f64) -> (f64, f64) {
    let lim = mu * p;
    let f = (c_px * (e_dep - v_slip * dt)).clamp(-lim, lim);
    (f / c_px, f)
}

/// Position of the leading edge beyond the leading station, as a fraction of the station
/// spacing in (0, 1]: δ extrapolated linearly to zero from the leading station (`d_lead` > 0)
/// and its downstream neighbour (`d_down`, ≤ 0 or not larger: no extrapolation, the edge is
/// taken at the next station).
#[inline(always)]
pub fn edge_fraction(d_lead: f64, d_down: f64) -> f64 {
    if d_down > d_lead {
        (d_lead / (d_down - d_lead)).clamp(1e-3, 1.0)
    } else {
        1.0
    }
}

/// Inputs of a tread pass over the stations: penetration δ (m; > 0 in contact), pressure per
/// unit length (N/m) and slip velocity (m/s) per station, all of the same length.
#[derive(Clone, Copy)]
pub struct PatchState<'a> {
    pub delta: &'a [f64],
    pub press: &'a [f64],
    pub vslip: &'a [f64],
}

/// Advance the tread deflections over one sub-step of `h` (s) with the material moving by
/// `sigma` = Ω h/Δφ stations (negative: towards lower indices), over the stations `lo..hi`
/// (every contact station must lie inside; stations outside are left alone, stations inside that
/// are out of contact get 0). `e_old` is the state (m), `e_new` receives the new deflections and
/// `f` the shear force per unit length (N/m) at `lo..hi`. `scratch` (≥ hi − lo + 2 long) holds
/// one transport cycle's start values when more than one cycle is needed (|σ| > 1).
#[allow(clippy::too_many_arguments)]
pub fn advance(
    st: PatchState<'_>,
    e_old: &[f64],
    e_new: &mut [f64],
    f: &mut [f64],
    lo: usize,
    hi: usize,
    sigma: f64,
    h: f64,
    c_px: f64,
    mu: f64,
    scratch: &mut [f64],
) {
    let n = st.delta.len();
    let cycles = (sigma.abs().ceil() as usize).max(1);
    let c = sigma.abs() / cycles as f64;
    let tau = h / cycles as f64;
    // upstream neighbour: where the material comes from
    let up = |j: usize| -> Option<usize> {
        if sigma < 0.0 {
            (j + 1 < n).then_some(j + 1)
        } else {
            j.checked_sub(1)
        }
    };
    let down = |j: usize| -> Option<usize> {
        if sigma < 0.0 {
            j.checked_sub(1)
        } else {
            (j + 1 < n).then_some(j + 1)
        }
    };
    let on = |j: Option<usize>| j.is_some_and(|k| st.delta[k] > 0.0);
    for cyc in 0..cycles {
        // the cycle's start values: the state, then the previous cycle's result
        if cyc > 0 {
            scratch[..hi - lo].copy_from_slice(&e_new[lo..hi]);
        }
        let old = |k: usize| -> f64 { if cyc == 0 { e_old[k] } else { scratch[k - lo] } };
        for j in lo..hi {
            if st.delta[j] <= 0.0 {
                e_new[j] = 0.0;
                f[j] = 0.0;
                continue;
            }
            let (e_dep, frac) = if c == 0.0 {
                (old(j), 1.0)
            } else if on(up(j)) {
                let u = up(j).unwrap_or(j);
                ((1.0 - c) * old(j) + c * old(u), 1.0)
            } else {
                // leading station: the profile continued linearly to 0 at the edge
                let psi = match down(j) {
                    Some(d) if st.delta[d] > 0.0 => edge_fraction(st.delta[j], st.delta[d]),
                    _ => 1.0,
                };
                if c < psi {
                    (old(j) * (psi - c) / psi, 1.0)
                } else {
                    (0.0, psi / c)
                }
            };
            let (e, fj) = station_tread(e_dep, st.vslip[j], tau * frac, st.press[j], c_px, mu);
            e_new[j] = e;
            f[j] = fj;
        }
    }
}

/// Length of belt (m) each station's tread force acts on: its trapezoid weight `w` inside a
/// contact segment; at the segment's ends the half cell towards the edge is replaced by the
/// part up to the edge (fraction ψ of the spacing, [`edge_fraction`]), over which the shear force
/// falls to 0 at the leading edge linearly (elements enter undeflected: ψ/2) and at the trailing
/// edge only where the friction limit μp, falling linearly to 0, cuts it (adhesion ratio
/// r = |f|/μp at the station: ψ(1 − r/2)). Without this the trapezoid sum of the deflection, which
/// is largest at the trailing edge, would be off by up to half a cell there. Stations `lo..hi`;
/// `spin`: the material's angular rate Ω (or anything of its sign; < 0: moving towards lower
/// indices); standing (0), both ends are cut by the friction limit (no element enters).
#[allow(clippy::too_many_arguments)]
pub fn effective_lengths(
    delta: &[f64],
    press: &[f64],
    f: &[f64],
    mu: f64,
    w: &[f64],
    lo: usize,
    hi: usize,
    spin: f64,
    out: &mut [f64],
) {
    let n = delta.len();
    let forward = spin < 0.0;
    let standing = spin == 0.0;
    let on = |k: Option<usize>| k.is_some_and(|k| k < n && delta[k] > 0.0);
    for j in lo..hi {
        if delta[j] <= 0.0 {
            out[j] = 0.0;
            continue;
        }
        let (lower, upper) = (j.checked_sub(1), (j + 1 < n).then_some(j + 1));
        // upstream: where the material comes from
        let (up, down) = if forward {
            (upper, lower)
        } else {
            (lower, upper)
        };
        // leading side (upstream): the deflection falls linearly to 0 at the edge
        let cut = |psi: f64| {
            let lim = mu * press[j];
            let r = if lim > 0.0 {
                (f[j].abs() / lim).min(1.0)
            } else {
                1.0
            };
            psi * (1.0 - 0.5 * r) * w[j]
        };
        let lead = if on(up) {
            0.5 * w[j]
        } else if standing {
            cut(if on(down) {
                edge_fraction(delta[j], delta[down.unwrap_or(j)])
            } else {
                1.0
            })
        } else {
            let psi = if on(down) {
                edge_fraction(delta[j], delta[down.unwrap_or(j)])
            } else {
                1.0
            };
            0.5 * psi * w[j]
        };
        // trailing side (downstream): the friction limit cuts the force down to 0 at the edge
        let trail = if on(down) {
            0.5 * w[j]
        } else {
            cut(if on(up) {
                edge_fraction(delta[j], delta[up.unwrap_or(j)])
            } else {
                1.0
            })
        };
        let len = lead + trail;
        out[j] = len;
    }
}

/// Effective rolling radius (m) of the steady brush patch: the ratio v/ω at which the tread
/// force along X is `fx_other` (N: what the rest of the contact force along X needs for
/// Fx = 0, e.g. Σ w p cos φ to cancel the pressure's X component), for full adhesion, from the
/// stations' penetration δ (m), belt surface speed per unit spin `s` (m/rad) and the lengths
/// `w` (m) their tread forces act on ([`effective_lengths`]), the spin direction `forward` (ω ≥ 0) and `c_px` (N/m²). Each contiguous
/// contact segment is one patch. None without contact.
pub fn rolling_radius(
    delta: &[f64],
    s: &[f64],
    w: &[f64],
    dphi: f64,
    forward: bool,
    fx_other: f64,
    c_px: f64,
) -> Option<f64> {
    let n = delta.len();
    // walk from the trailing end towards the leading end (upstream): W accumulates weights
    let mut prev: Option<usize> = None;
    let (mut wsum, mut num, mut den) = (0.0, 0.0, 0.0);
    for k in 0..n {
        let j = if forward { k } else { n - 1 - k };
        if delta[j] <= 0.0 {
            wsum = 0.0;
            prev = None;
            continue;
        }
        wsum += w[j];
        let next = if forward {
            (j + 1 < n).then_some(j + 1)
        } else {
            j.checked_sub(1)
        };
        let leading = !next.is_some_and(|k| delta[k] > 0.0);
        let t = if leading {
            match prev {
                Some(d) => edge_fraction(delta[j], delta[d]),
                None => 1.0,
            }
        } else {
            1.0
        } * dphi;
        num += s[j] * t * wsum;
        den += t * wsum;
        prev = Some(j);
    }
    if den > 0.0 {
        // −(c/|ω|) Σ (v − ω S) T W = fx_other  ⇒  v/ω = (Σ S T W − sgn(ω) fx_other/c)/Σ T W
        let sgn = if forward { 1.0 } else { -1.0 };
        Some((num - sgn * fx_other / c_px) / den)
    } else {
        None
    }
}

/// The engine's tread over its station grid: the deflection state and the per-evaluation
/// arrays (all `n` = station-stride long; stations out of contact carry 0).
#[derive(Clone, Debug)]
pub(crate) struct TreadPatch {
    /// tread deflection per station (m, along +X): the state
    deflection_m: Vec<f64>,
    /// stations `live.0..live.1` are the only ones whose deflection may be nonzero
    live: (usize, usize),
    /// the deflection after this evaluation (m)
    next_m: Vec<f64>,
    /// shear force on the belt per unit length along +X (N/m) and the belt length it acts on
    /// (m, [`effective_lengths`]), this evaluation
    force_n_per_m: Vec<f64>,
    length_m: Vec<f64>,
    /// belt surface speed per unit wheel spin at the contact stations (m/rad, outputs only)
    pub(crate) speed_m_per_rad: Vec<f64>,
    scratch: Vec<f64>,
}

impl TreadPatch {
    pub(crate) fn new(n: usize) -> Self {
        Self {
            deflection_m: vec![0.0; n],
            live: (0, 0),
            next_m: vec![0.0; n],
            force_n_per_m: vec![0.0; n],
            length_m: vec![0.0; n],
            speed_m_per_rad: vec![0.0; n],
            scratch: vec![0.0; n + 2],
        }
    }

    /// Undeflected tread everywhere (reset).
    pub(crate) fn clear(&mut self) {
        self.deflection_m.fill(0.0);
        self.live = (0, 0);
    }

    /// The deflection state of the first `np` stations (m).
    pub(crate) fn state(&self, np: usize) -> &[f64] {
        &self.deflection_m[..np]
    }

    /// Restore the deflection state of the first stations (m).
    pub(crate) fn restore(&mut self, e: &[f64]) {
        self.deflection_m.fill(0.0);
        self.deflection_m[..e.len()].copy_from_slice(e);
        self.live = (0, e.len());
    }

    /// The tread at the contact stations `lo..hi` (none if lo ≥ hi) given this evaluation's
    /// penetration (m), pressure (N/m) and slip velocity (m/s): the shear force per unit length and its
    /// belt length, added to the station loads along e_r and e_θ (`load_r`, `load_t`, N: the
    /// force along +X is cos φ e_r − sin φ e_θ). With `advance_s` = Some(h) the deflection state
    /// moves on by the sub-step h (material spin `spin` rad/s, station spacing `dphi` rad);
    /// None evaluates the state as it is (outputs).
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn apply(
        &mut self,
        delta: &[f64],
        press: &[f64],
        slip: &[f64],
        cos_phi: &[f64],
        sin_phi: &[f64],
        weight_m: &[f64],
        (lo, hi): (usize, usize),
        spin: f64,
        dphi: f64,
        advance_s: Option<f64>,
        c_px: f64,
        mu: f64,
        load_r: &mut [f64],
        load_t: &mut [f64],
    ) {
        let h = advance_s.unwrap_or(0.0);
        if lo < hi {
            let st = PatchState {
                delta,
                press,
                vslip: slip,
            };
            advance(
                st,
                &self.deflection_m,
                &mut self.next_m,
                &mut self.force_n_per_m,
                lo,
                hi,
                spin * h / dphi,
                h,
                c_px,
                mu,
                &mut self.scratch,
            );
            let f = &self.force_n_per_m;
            effective_lengths(
                delta,
                press,
                f,
                mu,
                weight_m,
                lo,
                hi,
                spin,
                &mut self.length_m,
            );
            for j in lo..hi {
                let fl = f[j] * self.length_m[j];
                load_r[j] += fl * cos_phi[j];
                load_t[j] = -fl * sin_phi[j];
            }
        }
        if advance_s.is_some() {
            let (a, b) = self.live;
            self.deflection_m[a..b].fill(0.0);
            if lo < hi {
                self.deflection_m[lo..hi].copy_from_slice(&self.next_m[lo..hi]);
                self.live = (lo, hi);
            } else {
                self.live = (0, 0);
            }
        }
    }

    /// Shear energy ½ f²/c_px over the belt lengths of the stations `lo..hi` of the last
    /// evaluation (J).
    pub(crate) fn energy_j(&self, (lo, hi): (usize, usize), c_px: f64) -> f64 {
        let mut e = 0.0;
        for j in lo..hi.max(lo) {
            let f = self.force_n_per_m[j];
            e += 0.5 * f * f / c_px * self.length_m[j];
        }
        e
    }

    /// [`rolling_radius`] of the last evaluation, with `speed_m_per_rad` filled at the contact
    /// stations of `delta` (m).
    pub(crate) fn rolling_radius(
        &self,
        delta: &[f64],
        dphi: f64,
        forward: bool,
        fx_tread: f64,
        c_px: f64,
    ) -> Option<f64> {
        let n = delta.len();
        rolling_radius(
            delta,
            &self.speed_m_per_rad[..n],
            &self.length_m[..n],
            dphi,
            forward,
            fx_tread,
            c_px,
        )
    }
}

/// The brush model with a parabolic pressure (Fiala): longitudinal force (N) at the theoretical
/// slip `sigma_x` = (ω r_e − v)/(ω r_e) for shear stiffness `c_px` (N/m²), half patch length `a`
/// (m), load `fz` (N) and friction `mu`; saturates at μ F_z.
pub fn fiala(sigma_x: f64, c_px: f64, a: f64, fz: f64, mu: f64) -> f64 {
    let theta = 2.0 * c_px * a * a / (3.0 * mu * fz);
    let z = (theta * sigma_x).abs();
    if z >= 1.0 {
        return mu * fz * sigma_x.signum();
    }
    mu * fz * (3.0 * z - 3.0 * z * z + z * z * z) * sigma_x.signum()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A straight patch of `n` stations at spacing dx over [−a, a] (parabolic pressure of
    /// total fz, uniform slip velocity g, transport speed `v_belt`) run to steady state with
    /// sub-step h; returns the tread force Σ w f (N) and the deflections.
    #[allow(clippy::too_many_arguments)]
    fn steady_patch(
        n: usize,
        offset: f64,
        a: f64,
        fz: f64,
        g: f64,
        v_belt: f64,
        h: f64,
        c_px: f64,
        mu: f64,
    ) -> (f64, Vec<f64>) {
        // stations x_j = −L + (j + offset)·dx over a window wider than the patch
        let span = 3.0 * a;
        let dx = 2.0 * span / (n - 1) as f64;
        let x: Vec<f64> = (0..n).map(|j| -span + (j as f64 + offset) * dx).collect();
        let delta: Vec<f64> = x.iter().map(|&x| a * a - x * x).collect();
        let press: Vec<f64> = x
            .iter()
            .map(|&x| (0.75 * fz / a * (1.0 - x * x / (a * a))).max(0.0))
            .collect();
        let vslip = vec![g; n];
        let w = vec![dx; n];
        let sigma = -v_belt * h / dx;
        let (mut e, mut e2, mut f, mut scr) =
            (vec![0.0; n], vec![0.0; n], vec![0.0; n], vec![0.0; n + 2]);
        let st = PatchState {
            delta: &delta,
            press: &press,
            vslip: &vslip,
        };
        // long enough for every element to cross the patch several times
        let steps = (8.0 * span / (v_belt * h)).ceil() as usize;
        for _ in 0..steps {
            advance(st, &e, &mut e2, &mut f, 0, n, sigma, h, c_px, mu, &mut scr);
            std::mem::swap(&mut e, &mut e2);
        }
        let mut len = vec![0.0; n];
        effective_lengths(&delta, &press, &f, mu, &w, 0, n, -1.0, &mut len);
        let force: f64 = f.iter().zip(&len).map(|(f, l)| f * l).sum();
        (force, e)
    }

    /// Small slip: the steady force is the brush closed form 2·c_px·a²·σ_x (σ_x = −g/V) within
    /// the patch integration error. With 60 stations over the patch the trapezoid sums of a
    /// linear-in-x deflection are exact; the remaining error is the friction-limited corner at
    /// the trailing edge, where p → 0 (its share of the force is O((θσ)²) = 3e-4 here) and
    /// the edge extrapolation on the parabola (O(dx²/a²)): 0.5 %.
    #[test]
    fn small_slip_matches_brush_closed_form() {
        let (a, fz, mu, c_px, v) = (0.1, 3.0e4, 0.9, 2.0e7, 10.0);
        let sx = 1e-4;
        for &(offset, h) in &[(0.0, 1e-4), (0.37, 1e-4), (0.81, 3e-5), (0.5, 4e-4)] {
            let (f, _) = steady_patch(181, offset, a, fz, -sx * v, v, h, c_px, mu);
            let cf = 2.0 * c_px * a * a * sx;
            assert!(
                (f - cf).abs() < 5e-3 * cf,
                "offset {offset}, h {h}: F = {f}, closed form {cf}"
            );
        }
    }

    /// The whole slip range: the steady force follows the Fiala curve and saturates at μF_z.
    /// Tolerance 1.5 % of μF_z: the discrete patch (60 stations over 2a) resolves the sliding
    /// zone's boundary to a station spacing.
    #[test]
    fn saturation_follows_fiala() {
        let (a, fz, mu, c_px, v) = (0.1, 3.0e4, 0.9, 2.0e7, 10.0);
        for &sx in &[0.002, 0.005, 0.01, 0.02, 0.04, 0.1, -0.01] {
            let (f, _) = steady_patch(181, 0.3, a, fz, -sx * v, v, 1e-4, c_px, mu);
            let fiala = fiala(sx, c_px, a, fz, mu);
            assert!(
                (f - fiala).abs() < 0.015 * mu * fz,
                "σ = {sx}: F = {f}, Fiala {fiala}"
            );
        }
        let (f, _) = steady_patch(181, 0.3, a, fz, -0.5 * v, v, 1e-4, c_px, mu);
        assert!((f - mu * fz).abs() < 1e-3 * mu * fz, "saturated: {f}");
    }

    /// Transport by more than one station per step (|σ| > 1, several cycles) gives the same
    /// steady force as a fine step (the steady state does not depend on h).
    #[test]
    fn large_transport_steps_same_steady_state() {
        let (a, fz, mu, c_px, v) = (0.1, 3.0e4, 0.9, 2.0e7, 10.0);
        let (f1, _) = steady_patch(181, 0.2, a, fz, -0.01 * v, v, 2e-5, c_px, mu);
        let (f2, _) = steady_patch(181, 0.2, a, fz, -0.01 * v, v, 9e-4, c_px, mu);
        assert!((f1 - f2).abs() < 1e-3 * f1.abs(), "{f1} vs {f2}");
    }

    /// Standing still (σ = 0): the deflection integrates the belt's displacement, −∫v_slip dt,
    /// until the friction limit; an element out of contact is reset.
    #[test]
    fn standstill_is_a_spring_until_sliding() {
        let delta = [1e-3, 1e-3, -1e-3];
        let press = [1e4, 1e4, 0.0];
        let vslip = [1e-3, 1.0, 0.0];
        let st = PatchState {
            delta: &delta,
            press: &press,
            vslip: &vslip,
        };
        let (e0, mut e1, mut f) = ([0.0, 0.0, 5e-4], [9.0; 3], [9.0; 3]);
        advance(
            st,
            &e0,
            &mut e1,
            &mut f,
            0,
            3,
            0.0,
            1e-3,
            1e7,
            0.5,
            &mut [0.0; 5],
        );
        assert_eq!(e1[0], -1e-6);
        assert_eq!(f[0], -10.0);
        // limit μp = 5e3 N/m: sliding, e = −μp/c_px
        assert_eq!(f[1], -5e3);
        assert_eq!(e1[1], -5e-4);
        assert_eq!((e1[2], f[2]), (0.0, 0.0));
    }

    /// The rolling radius of a patch with a uniform belt speed S is S (any weights), and the
    /// steady patch run at v = ω·r_e carries no force.
    #[test]
    fn rolling_radius_of_uniform_speed_and_zero_force() {
        let n = 40;
        let delta: Vec<f64> = (0..n)
            .map(|j| {
                let x = j as f64 - 19.3;
                100.0 - x * x
            })
            .collect();
        let s = vec![0.61; n];
        let w = vec![0.01; n];
        let r = rolling_radius(&delta, &s, &w, 0.01, true, 0.0, 1e7).unwrap();
        assert!((r - 0.61).abs() < 1e-14);
        let r = rolling_radius(&delta, &s, &w, 0.01, false, 0.0, 1e7).unwrap();
        assert!((r - 0.61).abs() < 1e-14);
        assert!(rolling_radius(&[-1.0; 4], &s[..4], &w[..4], 0.01, true, 0.0, 1e7).is_none());
    }

    /// A belt speed varying over the patch: running the steady patch with v_slip = v − ω S_j at
    /// v = ω·r_e from [`rolling_radius`] gives zero tread force, while the plain mean of S does
    /// not. r_e takes the trailing station's length at full adhesion (r = 0); the run's own
    /// adhesion ratio there shifts that one length by < ½ψ cell: below 1e-3 of F(mean S).
    #[test]
    fn rolling_radius_zeroes_the_steady_force() {
        let n = 61;
        let (a, dx) = (0.1, 0.006);
        let x: Vec<f64> = (0..n).map(|j| (j as f64 - 30.2) * dx).collect();
        let delta: Vec<f64> = x.iter().map(|&x| a * a - x * x).collect();
        let press: Vec<f64> = delta.iter().map(|&d| 1e8 * d.max(0.0)).collect();
        let s: Vec<f64> = x
            .iter()
            .map(|&x| 0.65 * (1.0 - x * x / (2.0 * 0.65 * 0.65)))
            .collect();
        let w = vec![dx; n];
        let (om, c_px) = (30.0, 2e7);
        let dphi = dx / 0.65;
        let press0 = press.clone();
        let lens = |f: &[f64]| {
            let mut len = vec![0.0; n];
            effective_lengths(&delta, &press0, f, 10.0, &w, 0, n, -1.0, &mut len);
            len
        };
        // full adhesion (μ = 10): the lengths do not depend on the forces
        let len = lens(&vec![0.0; n]);
        let re = rolling_radius(&delta, &s, &len, dphi, true, 0.0, c_px).unwrap();
        let run = |v: f64| -> f64 {
            let vslip: Vec<f64> = s.iter().map(|&s| v - om * s).collect();
            let st = PatchState {
                delta: &delta,
                press: &press,
                vslip: &vslip,
            };
            let (mut e, mut e2, mut f) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
            let h = 1e-4;
            for _ in 0..4000 {
                advance(
                    st,
                    &e,
                    &mut e2,
                    &mut f,
                    0,
                    n,
                    -om * h / dphi,
                    h,
                    c_px,
                    10.0,
                    &mut [0.0; 70],
                );
                std::mem::swap(&mut e, &mut e2);
            }
            f.iter().zip(&lens(&f)).map(|(f, l)| f * l).sum()
        };
        let f0 = run(om * re);
        let mean = s
            .iter()
            .zip(&delta)
            .filter(|(_, d)| **d > 0.0)
            .map(|(s, _)| *s)
            .sum::<f64>()
            / delta.iter().filter(|d| **d > 0.0).count() as f64;
        let fm = run(om * mean);
        assert!(
            f0.abs() < 1e-3 * fm.abs(),
            "F(r_e) = {f0}, F(mean S) = {fm}"
        );
    }
}
