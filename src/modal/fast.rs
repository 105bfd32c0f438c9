//! Small fixed-size real solves of the undamped (gyroscopic) per-harmonic problem for the
//! fitters' fast path.

#![allow(clippy::needless_range_loop)] // dense small-matrix kernels read best with indices

use super::ModeKey;
use crate::extensions::{Cavity, Nonuniformity};
use crate::harmonic::{Coeffs, Frame, ModelOptions, coeffs};
use crate::mode_class::{Direction, Family};
use crate::params::{OperatingPoint, TireParams};
use nalgebra::{Matrix2, Matrix4, SMatrix};

use std::f64::consts::PI;

type Matrix4x2 = SMatrix<f64, 4, 2>;

/// W = L⁻¹ (lower triangular) of the Cholesky factor K = LLᵀ of the leading d × d block of
/// the symmetric `k` (entries beyond d stay 0); `None` if that block is not positive definite.
fn chol_inv<const H: usize>(k: &[[f64; H]; H], d: usize) -> Option<[[f64; H]; H]> {
    let mut l = [[0.0f64; H]; H];
    for i in 0..d {
        for j in 0..=i {
            let mut sum = k[i][j];
            for p in 0..j {
                sum -= l[i][p] * l[j][p];
            }
            if i == j {
                if sum.is_nan() || sum <= 0.0 {
                    return None;
                }
                l[i][i] = sum.sqrt();
            } else {
                l[i][j] = sum / l[j][j];
            }
        }
    }
    // forward substitution, column by column
    let mut w = [[0.0f64; H]; H];
    for c in 0..d {
        for i in c..d {
            let mut sum = if i == c { 1.0 } else { 0.0 };
            for p in c..i {
                sum -= l[i][p] * w[p][c];
            }
            w[i][c] = sum / l[i][i];
        }
    }
    Some(w)
}

/// Roots ω of (K + ωH − ω²M)z = 0 for real symmetric K ≻ 0, H, and diagonal M ≻ 0 via
/// μ = 1/ω of [[−H, M], [M, 0]] x = μ blockdiag(K, M) x (Hermitian-definite): with K = LLᵀ,
/// the symmetric matrix [[−L⁻¹HL⁻ᵀ, L⁻¹M^½], [M^½L⁻ᵀ, 0]] has eigenvalues μ.
/// `false` if K is not positive definite.
fn lin_roots<const H: usize, const H2: usize>(
    k: &[[f64; H]; H],
    hm: &[[f64; H]; H],
    mdiag: &[f64; H],
    out: &mut [f64; H2],
) -> bool {
    // W = L⁻¹ with K = LLᵀ
    let Some(w) = chol_inv(k, H) else {
        return false;
    };
    // WH
    let mut wh = [[0.0f64; H]; H];
    for i in 0..H {
        for j in 0..H {
            let mut sum = 0.0;
            for p in 0..=i {
                sum += w[i][p] * hm[p][j];
            }
            wh[i][j] = sum;
        }
    }
    let mut c = [[0.0f64; H2]; H2];
    for i in 0..H {
        for j in 0..=i {
            let mut sum = 0.0;
            for p in 0..=j {
                sum += wh[i][p] * w[j][p];
            }
            c[i][j] = -sum;
            c[j][i] = -sum;
        }
        for j in 0..=i {
            let v = w[i][j] * mdiag[j].sqrt();
            c[i][H + j] = v;
            c[H + j][i] = v;
        }
    }
    let Some(mu) = sym_eigenvalues(&mut c) else {
        return false;
    };
    for (o, m) in out.iter_mut().zip(mu.iter()) {
        *o = if *m != 0.0 { 1.0 / m } else { f64::INFINITY };
    }
    true
}

/// Eigenvalues of a small real symmetric matrix (destroyed): Householder tridiagonalisation
/// and implicit QL with Wilkinson-type shifts (tred2/tqli, eigenvalues only), no heap.
/// `None` if QL does not converge (non-finite input). Kept hand-written: nalgebra's fixed-size
/// symmetric solver was measured slower on the fitters' fast path.
pub(super) fn sym_eigenvalues<const N: usize>(a: &mut [[f64; N]; N]) -> Option<[f64; N]> {
    let n = N;
    let mut d = [0.0f64; N];
    let mut e = [0.0f64; N];
    for i in (1..n).rev() {
        let l = i - 1;
        let mut h = 0.0;
        if l > 0 {
            let scale: f64 = (0..=l).map(|k| a[i][k].abs()).sum();
            if scale == 0.0 {
                e[i] = a[i][l];
            } else {
                for k in 0..=l {
                    a[i][k] /= scale;
                    h += a[i][k] * a[i][k];
                }
                let f = a[i][l];
                let g = if f >= 0.0 { -h.sqrt() } else { h.sqrt() };
                e[i] = scale * g;
                h -= f * g;
                a[i][l] = f - g;
                let mut ff = 0.0;
                for j in 0..=l {
                    let mut g = 0.0;
                    for k in 0..=j {
                        g += a[j][k] * a[i][k];
                    }
                    for k in j + 1..=l {
                        g += a[k][j] * a[i][k];
                    }
                    e[j] = g / h;
                    ff += e[j] * a[i][j];
                }
                let hh = ff / (h + h);
                for j in 0..=l {
                    let f = a[i][j];
                    let g = e[j] - hh * f;
                    e[j] = g;
                    for k in 0..=j {
                        a[j][k] -= f * e[k] + g * a[i][k];
                    }
                }
            }
        } else {
            e[i] = a[i][l];
        }
        d[i] = h;
    }
    for i in 0..n {
        d[i] = a[i][i];
    }
    for i in 1..n {
        e[i - 1] = e[i];
    }
    e[n - 1] = 0.0;
    for l in 0..n {
        let mut iter = 0;
        loop {
            let mut m = l;
            while m + 1 < n {
                let dd = d[m].abs() + d[m + 1].abs();
                if e[m].abs() <= f64::EPSILON * dd {
                    break;
                }
                m += 1;
            }
            if m == l {
                break;
            }
            iter += 1;
            if iter > 60 || !d[l].is_finite() {
                return None;
            }
            let mut g = (d[l + 1] - d[l]) / (2.0 * e[l]);
            let mut r = (g * g + 1.0).sqrt(); // hypot() is slow; no overflow at these scales
            g = d[m] - d[l] + e[l] / (g + r.copysign(g));
            let (mut s, mut c, mut p) = (1.0f64, 1.0f64, 0.0f64);
            let mut i = m;
            let mut underflow = false;
            while i > l {
                i -= 1;
                let f = s * e[i];
                let b = c * e[i];
                r = (f * f + g * g).sqrt();
                e[i + 1] = r;
                if r == 0.0 {
                    d[i + 1] -= p;
                    e[m] = 0.0;
                    underflow = true;
                    break;
                }
                s = f / r;
                c = g / r;
                g = d[i + 1] - p;
                r = (d[i] - g) * s + 2.0 * c * b;
                p = s * r;
                d[i + 1] = g + p;
                g = c * r - b;
            }
            if underflow {
                continue;
            }
            d[l] -= p;
            e[l] = g;
            e[m] = 0.0;
        }
    }
    Some(d)
}

/// In-extensible, any extension, without assembling: the real half-size system of
/// the phase-changed coordinates of [`harmonic`] reduced to (V, V_s) = (u_θ, u_sθ) amplitudes
/// (u_r = −nV, MODEL.md §5.4), plus the wheel coordinate (x* at n = 1, γ at n = 0; hub compliance or
/// wheel free) and the cavity amplitude a (n ≥ 1), with the terms of `harmonic::assemble`:
/// cavity `Cavity::terms` (per length, ×πR), wheel springs k_sr2, k_sθ2 (+ hub).
/// A nonuniformity (Δm, k at θ0) splits the cos/sin pair: rotating the angle origin to θ0
/// (which leaves the axisymmetric part unchanged) puts Δm on u_θ of one member (shape A) and
/// Δm, k on u_r of the other (shape B: n²Δm, n²k on V), each solved as its own real system.
/// Labels as the shape classifier of `modes`: `Family::Other` when the wheel or the cavity alone
/// holds more than half of Σ M_ii x_i², else in phase if V·V_s ≥ 0, else anti-phase.
/// Spinning (Ω ≠ 0, n ≥ 1) adds the gyroscopic terms (belt, sidewall, wheel; the cavity air
/// co-rotates without Coriolis) and goes through [`spinning_modes`]; n = 0 has none after the
/// reduction. `false` (nothing pushed) when not applicable or not solvable here.
pub(super) fn inextensible_static(
    params: &TireParams,
    op: &OperatingPoint,
    opts: &ModelOptions,
    n: usize,
    push: &mut dyn FnMut(ModeKey, f64),
) -> bool {
    let omega = op.omega(params);
    let spinning = omega != 0.0 && n > 0;
    // A spinning nonuniformity has no exact modal form (frozen mass, `block_modes`).
    if !opts.inextensible || (omega != 0.0 && params.extensions.nonuniformity.is_some()) {
        return false;
    }
    let c = coeffs(params, op.pressure_pa, omega, n, true);
    let mut sys = Reduced::ring(&c, n, omega, spinning);
    let e = &params.extensions;
    if crate::harmonic::wheel_present(params, opts) && n <= 1 {
        sys.add_wheel(params, &c, n, omega);
    }
    if let (Some(cav), true) = (e.cavity.as_ref(), n >= 1) {
        sys.add_cavity(params, cav, c.f, n, op.pressure_pa);
    }
    if spinning {
        return spinning_modes(
            &sys.kk, &sys.hh, &sys.mm, &sys.extra, sys.d, n, omega, opts.frame, push,
        );
    }
    let (variants, count) = nonuniformity_members(e.nonuniformity.as_ref(), n);
    static_modes(&sys, &variants[..count], n, push)
}

/// The real reduced system of one in-extensible harmonic on its leading `d` coordinates
/// (V, V_s, then the wheel and cavity coordinates that are present): stiffness `kk`,
/// gyroscopic `hh`, diagonal mass `mm`, and each coordinate's energy group `extra`
/// (0 ring, 1 wheel, 2 cavity: the classifier's groups).
struct Reduced {
    kk: [[f64; 4]; 4],
    hh: [[f64; 4]; 4],
    mm: [f64; 4],
    extra: [u8; 4],
    d: usize,
}

impl Reduced {
    /// Belt and sidewall: the phase-changed 4×4 (u_r, u_θ', u_sr, u_sθ') of [`harmonic`]
    /// reduced by u_r = −nV, u_sr = −nV_s; the gyroscopic part only when `spinning`.
    fn ring(c: &Coeffs, n: usize, omega: f64, spinning: bool) -> Self {
        let nf = n as f64;
        let f = c.f;
        let k4 = [
            [c.krr, nf * c.krt, -c.kr1, 0.0],
            [nf * c.krt, c.ktt, 0.0, -c.kt1],
            [-c.kr1, 0.0, c.srr, nf * c.srt],
            [0.0, -c.kt1, nf * c.srt, c.stt],
        ];
        let t = [[-nf, 0.0], [1.0, 0.0], [0.0, -nf], [0.0, 1.0]];
        let mut kk = [[0.0f64; 4]; 4];
        for i in 0..2 {
            for j in 0..2 {
                let mut sum = 0.0;
                for p in 0..4 {
                    for q in 0..4 {
                        sum += t[p][i] * k4[p][q] * t[q][j];
                    }
                }
                kk[i][j] = f * sum;
            }
        }
        // gyroscopic H = i·G' of the phase-changed form (as `harmonic`), reduced the same way
        let mut hh = [[0.0f64; 4]; 4];
        if spinning {
            let (hb, hs) = (2.0 * omega * c.rho_b * f, 2.0 * omega * c.rho_s * f);
            let h4 = [
                [0.0, hb, 0.0, 0.0],
                [hb, 0.0, 0.0, 0.0],
                [0.0, 0.0, 0.0, hs],
                [0.0, 0.0, hs, 0.0],
            ];
            for i in 0..2 {
                for j in 0..2 {
                    let mut sum = 0.0;
                    for p in 0..4 {
                        for q in 0..4 {
                            sum += t[p][i] * h4[p][q] * t[q][j];
                        }
                    }
                    hh[i][j] = sum;
                }
            }
        }
        let mut mm = [0.0f64; 4];
        mm[0] = f * c.rho_b * (1.0 + nf * nf);
        mm[1] = f * c.rho_s * (1.0 + nf * nf);
        Reduced {
            kk,
            hh,
            mm,
            extra: [0u8; 4],
            d: 2,
        }
    }

    /// The wheel coordinate (n ≤ 1): rotation γ at n = 0, translation x* at n = 1, on the
    /// wheel springs k_sr2, k_sθ2 and the hub compliance if any.
    fn add_wheel(&mut self, params: &TireParams, c: &Coeffs, n: usize, omega: f64) {
        let nf = n as f64;
        let d = self.d;
        let (kk, hh, mm) = (&mut self.kk, &mut self.hh, &mut self.mm);
        let wp = &params.wheel;
        let hub = params.extensions.hub_compliance.as_ref();
        if n == 0 {
            let rw = params.spring_radius_m();
            mm[d] = wp.inertia_kg_m2;
            kk[d][d] = 2.0 * PI * c.kt2 * rw * rw + hub.map_or(0.0, |h| h.rotational_nm_per_rad);
            kk[1][d] = -2.0 * PI * c.kt2 * rw;
        } else {
            mm[d] = wp.mass_kg;
            kk[d][d] = PI * (c.kr2 + c.kt2) - wp.mass_kg * omega * omega
                + hub.map_or(0.0, |h| h.translational_n_per_m);
            // wheel Coriolis −2Ωm_w J on (x*, y*) ↦ H = −2Ωm_w
            hh[d][d] = -2.0 * omega * wp.mass_kg;
            // usr = −nV_s couples through −πk_r2, ust' = V_s through the J-term πk_θ2
            kk[1][d] = PI * (nf * c.kr2 + c.kt2);
        }
        kk[d][1] = kk[1][d];
        self.extra[d] = 1;
        self.d += 1;
    }

    /// The cavity amplitude a (n ≥ 1): the terms of `Cavity::terms` (fixed resonator
    /// ½k(a − u_r)² + ½m(nc/R_cav)²a², or the gas duct) at gauge pressure `pressure_pa`, with
    /// the length factor `f` × the belt radius.
    fn add_cavity(
        &mut self,
        params: &TireParams,
        cav: &Cavity,
        f: f64,
        n: usize,
        pressure_pa: f64,
    ) {
        let nf = n as f64;
        let d = self.d;
        let r = params.geometry.belt_radius_m;
        let t = cav.terms(
            n,
            pressure_pa,
            params.pressure_law.reference_pressure_pa,
            f * r,
        );
        self.mm[d] = t.m_aa;
        self.kk[d][d] = t.k_aa;
        // K_au·a·u_r with u_r = −nV
        self.kk[0][d] = -nf * t.k_au;
        self.kk[d][0] = -nf * t.k_au;
        self.kk[0][0] += nf * nf * t.k_uu;
        self.extra[d] = 2;
        self.d += 1;
    }
}

/// (Δm on V, Δk on V) of each cos/sin member a nonuniformity splits (shape A: Δm on u_θ;
/// shape B: n²Δm, n²k), and how many are distinct: equal members (n = 1 without a spring,
/// or Δm = k = 0) stay a degenerate doublet, which `modes` reports once.
fn nonuniformity_members(nu: Option<&Nonuniformity>, n: usize) -> ([(f64, f64); 2], usize) {
    let nf = n as f64;
    let mut variants = [(0.0f64, 0.0f64); 2];
    let count = match (nu, n) {
        (Some(u), 0) => {
            variants[0] = (u.mass_kg, 0.0);
            1
        }
        (Some(u), _) => {
            variants[0] = (u.mass_kg, 0.0);
            variants[1] = (nf * nf * u.mass_kg, nf * nf * u.radial_stiffness_n_per_m);
            2
        }
        (None, _) => 1,
    };
    let count = if count == 2 && variants[0] == variants[1] {
        1
    } else {
        count
    };
    (variants, count)
}

/// Modes at rest of each member (Δm, Δk) of `sys`: Jacobi on M^-½KM^-½, labelled by the
/// kinetic energy groups, pushed in ascending frequency. `false` (nothing pushed) on a
/// non-positive mass or a failed solve.
fn static_modes(
    sys: &Reduced,
    members: &[(f64, f64)],
    n: usize,
    push: &mut dyn FnMut(ModeKey, f64),
) -> bool {
    let (kk, mm, d) = (&sys.kk, &sys.mm, sys.d);
    let scale = {
        let kmax = kk.iter().flatten().fold(0.0f64, |s, v| s.max(v.abs()));
        let mmin = mm[..d].iter().fold(f64::INFINITY, |s, v| s.min(*v));
        (kmax / mmin).sqrt()
    };
    let mut found = [(0.0f64, Family::Other, 0.0f64); 8];
    let mut len = 0;
    for &(dm, dk) in members {
        let mut mv = *mm;
        mv[0] += dm;
        let mut a = [[0.0f64; 4]; 4];
        for i in 0..d {
            if mv[i].is_nan() || mv[i] <= 0.0 {
                return false;
            }
            for j in 0..d {
                let kij = kk[i][j] + if i == 0 && j == 0 { dk } else { 0.0 };
                a[i][j] = kij / (mv[i] * mv[j]).sqrt();
            }
        }
        let mut v = [[0.0f64; 4]; 4];
        if !jacobi(&mut a, &mut v, d) {
            return false;
        }
        for col in 0..d {
            let lam = a[col][col];
            if !lam.is_finite() {
                return false;
            }
            if lam <= 0.0 || lam.sqrt() < 1e-6 * scale {
                continue;
            }
            // x = M^-½ v; energies M_ii x_i² = v_i²
            let mut e = [0.0f64; 3];
            for i in 0..d {
                e[sys.extra[i] as usize] += v[i][col] * v[i][col];
            }
            let (share, family) = label(e, v[0][col] * v[1][col]);
            found[len] = (lam.sqrt() / (2.0 * PI), family, share);
            len += 1;
        }
    }
    let found = &mut found[..len];
    found.sort_by(|x, y| x.0.total_cmp(&y.0));
    for &(freq_hz, family, share) in found.iter() {
        push(
            ModeKey {
                n,
                family,
                direction: Direction::Standing,
                freq_hz,
            },
            share,
        );
    }
    true
}

/// Rotating in-extensible harmonic n ≥ 1 with wheel and/or cavity coordinates: roots ω of
/// (K + ωH − ω²M)z = 0 through the Hermitian-definite linearisation of [`lin_roots`]
/// (K ≻ 0), solved with eigenvectors by Jacobi so that the modes can be labelled as the
/// classifier of `modes` does (displacement z = L⁻ᵀy₁). ω > 0 travels forward in the
/// rotating frame; the fixed frame adds nΩ (MODEL.md §6). `false` if K is not positive definite.
#[allow(clippy::too_many_arguments)]
fn spinning_modes(
    kk: &[[f64; 4]; 4],
    hh: &[[f64; 4]; 4],
    mm: &[f64; 4],
    extra: &[u8; 4],
    d: usize,
    n: usize,
    omega: f64,
    frame: Frame,
    push: &mut dyn FnMut(ModeKey, f64),
) -> bool {
    let Some(w) = chol_inv(kk, d) else {
        return false;
    };
    // C = [[−W H Wᵀ, W M^½], [M^½ Wᵀ, 0]] (2d × 2d, symmetric), eigenvalues μ = 1/ω
    let mut cm = [[0.0f64; 8]; 8];
    for i in 0..d {
        for j in 0..d {
            let mut sum = 0.0;
            for p in 0..=i {
                for q in 0..=j {
                    sum += w[i][p] * hh[p][q] * w[j][q];
                }
            }
            cm[i][j] = -sum;
        }
        for j in 0..=i {
            let v = w[i][j] * mm[j].sqrt();
            cm[i][d + j] = v;
            cm[d + j][i] = v;
        }
    }
    for i in 0..d {
        for j in 0..i {
            let v = 0.5 * (cm[i][j] + cm[j][i]);
            cm[i][j] = v;
            cm[j][i] = v;
        }
    }
    let mut v = [[0.0f64; 8]; 8];
    if !jacobi(&mut cm, &mut v, 2 * d) {
        return false;
    }
    let nf = n as f64;
    let shift = if frame == Frame::Fixed {
        nf * omega
    } else {
        0.0
    };
    let scale = {
        let kmax = kk.iter().flatten().fold(0.0f64, |s, x| s.max(x.abs()));
        let mmin = mm[..d].iter().fold(f64::INFINITY, |s, x| s.min(*x));
        (kmax / mmin).sqrt() + nf * omega.abs()
    };
    let mut found = [(0.0f64, Family::Other, Direction::Standing, 0.0f64); 8];
    let mut len = 0;
    for col in 0..2 * d {
        let mu = cm[col][col];
        if !mu.is_finite() {
            return false;
        }
        if mu == 0.0 {
            continue;
        }
        let wf = 1.0 / mu + shift;
        if wf.abs() < 1e-6 * scale {
            continue;
        }
        // z = Wᵀ y₁; kinetic weights M_ii z_i²
        let mut z = [0.0f64; 4];
        for (i, zi) in z.iter_mut().enumerate().take(d) {
            for p in i..d {
                *zi += w[p][i] * v[p][col];
            }
        }
        let mut e = [0.0f64; 3];
        for i in 0..d {
            e[extra[i] as usize] += mm[i] * z[i] * z[i];
        }
        let (share, family) = label(e, z[0] * z[1]);
        found[len] = (
            wf.abs() / (2.0 * PI),
            family,
            if wf > 0.0 {
                Direction::Forward
            } else {
                Direction::Backward
            },
            share,
        );
        len += 1;
    }
    let found = &mut found[..len];
    found.sort_by(|x, y| x.0.total_cmp(&y.0));
    for &(freq_hz, family, direction, share) in found.iter() {
        push(
            ModeKey {
                n,
                family,
                direction,
                freq_hz,
            },
            share,
        );
    }
    true
}

/// Structural share and family from the kinetic energies [ring, wheel, cavity] and the sign
/// of V·V_s, by the rules of `classify`: `Family::Other` when the cavity or the wheel alone holds
/// more than half, else in phase (V·V_s ≥ 0) or anti-phase.
fn label(e: [f64; 3], in_phase: f64) -> (f64, Family) {
    let tot = e[0] + e[1] + e[2];
    let share = if tot > 0.0 { e[0] / tot } else { 1.0 };
    let family = if e[2] > 0.5 * tot || e[1] > 0.5 * tot {
        Family::Other
    } else if in_phase >= 0.0 {
        Family::InPhase
    } else {
        Family::AntiPhase
    };
    (share, family)
}

/// Cyclic Jacobi on the leading d×d of the symmetric `a`: on return the diagonal holds the
/// eigenvalues and the columns of `v` the orthonormal eigenvectors. `false` on non-finite
/// input or no convergence in 60 sweeps. Kept hand-written: measured on this path, nalgebra's
/// fixed-size `SymmetricEigen` missed the bound ‖Av − λv‖ ≤ 1e-13‖A‖ its test asserts for this.
pub(super) fn jacobi<const N: usize>(
    a: &mut [[f64; N]; N],
    v: &mut [[f64; N]; N],
    d: usize,
) -> bool {
    for i in 0..d {
        for j in 0..d {
            v[i][j] = if i == j { 1.0 } else { 0.0 };
        }
    }
    for _ in 0..60 {
        let mut off = 0.0;
        let mut diag = 0.0;
        for i in 0..d {
            diag += a[i][i] * a[i][i];
            for j in i + 1..d {
                off += a[i][j] * a[i][j];
            }
        }
        if !(off.is_finite() && diag.is_finite()) {
            return false;
        }
        if off <= 1e-32 * diag || off == 0.0 {
            return true;
        }
        for p in 0..d {
            for q in p + 1..d {
                let apq = a[p][q];
                if apq == 0.0 {
                    continue;
                }
                let theta = (a[q][q] - a[p][p]) / (2.0 * apq);
                let t = if theta.is_finite() {
                    theta.signum() / (theta.abs() + (theta * theta + 1.0).sqrt())
                } else {
                    0.0
                };
                if t == 0.0 {
                    a[p][q] = 0.0;
                    a[q][p] = 0.0;
                    continue;
                }
                let c = 1.0 / (t * t + 1.0).sqrt();
                let s = t * c;
                for k in 0..d {
                    let (akp, akq) = (a[k][p], a[k][q]);
                    a[k][p] = c * akp - s * akq;
                    a[k][q] = s * akp + c * akq;
                }
                for k in 0..d {
                    let (apk, aqk) = (a[p][k], a[q][k]);
                    a[p][k] = c * apk - s * aqk;
                    a[q][k] = s * apk + c * aqk;
                }
                a[p][q] = 0.0;
                a[q][p] = 0.0;
                for row in v.iter_mut().take(d) {
                    let (vkp, vkq) = (row[p], row[q]);
                    row[p] = c * vkp - s * vkq;
                    row[q] = s * vkp + c * vkq;
                }
            }
        }
    }
    false
}

/// Push the modes of harmonic n; false if this harmonic needs the general path.
pub(super) fn harmonic(
    params: &TireParams,
    op: &OperatingPoint,
    opts: &ModelOptions,
    n: usize,
    out: &mut Vec<ModeKey>,
) -> bool {
    let omega = op.omega(params);
    let c = coeffs(params, op.pressure_pa, omega, n, opts.inextensible);
    let nf = n as f64;
    let (k, hm, md) = phase_changed(&c, nf, omega);
    let mut roots = [f64::NAN; 8];
    let count = if opts.inextensible {
        inextensible_roots(&k, &hm, &md, nf, omega, &mut roots)
    } else if omega == 0.0 {
        extensible_static_roots(&k, &md, &mut roots)
    } else {
        extensible_spinning_roots(&k, &hm, &md, &mut roots)
    };
    let Some(count) = count else {
        return false;
    };
    let scale =
        (k.iter().fold(0.0f64, |s, v| s.max(v.abs())) / md[0].min(md[2])).sqrt() + nf * omega.abs();
    push_roots(&mut roots[..count], n, omega, opts.frame, scale, out)
}

/// Stiffness K, gyroscopic H = i·G' and diagonal mass of the phase-changed coordinates
/// (u_r, u_θ', u_sr, u_sθ') of harmonic n, with the factor `c.f`.
fn phase_changed(c: &Coeffs, nf: f64, omega: f64) -> (Matrix4<f64>, Matrix4<f64>, [f64; 4]) {
    let f = c.f;
    #[rustfmt::skip]
    let k = Matrix4::new(
        c.krr, nf * c.krt, -c.kr1, 0.0,
        nf * c.krt, c.ktt, 0.0, -c.kt1,
        -c.kr1, 0.0, c.srr, nf * c.srt,
        0.0, -c.kt1, nf * c.srt, c.stt,
    ) * f;
    let mut hm = Matrix4::zeros();
    hm[(0, 1)] = 2.0 * omega * c.rho_b * f;
    hm[(1, 0)] = hm[(0, 1)];
    hm[(2, 3)] = 2.0 * omega * c.rho_s * f;
    hm[(3, 2)] = hm[(2, 3)];
    let md = [c.rho_b * f, c.rho_b * f, c.rho_s * f, c.rho_s * f];
    (k, hm, md)
}

/// Roots ω of the in-extensible reduction u_r' = −n u_θ', u_sr' = −n u_sθ' (MODEL.md §5.4):
/// 2 at rest (ω ≥ 0), 4 spinning (signed). `None` if not solvable here.
fn inextensible_roots(
    k: &Matrix4<f64>,
    hm: &Matrix4<f64>,
    md: &[f64; 4],
    nf: f64,
    omega: f64,
    roots: &mut [f64; 8],
) -> Option<usize> {
    #[rustfmt::skip]
    let t = Matrix4x2::new(-nf, 0.0, 1.0, 0.0, 0.0, -nf, 0.0, 1.0);
    let k2: Matrix2<f64> = t.transpose() * k * t;
    let h2: Matrix2<f64> = t.transpose() * hm * t;
    let m2 = [md[0] * (1.0 + nf * nf), md[2] * (1.0 + nf * nf)];
    if omega == 0.0 {
        let a = Matrix2::new(
            k2[(0, 0)] / m2[0],
            k2[(0, 1)] / (m2[0] * m2[1]).sqrt(),
            k2[(1, 0)] / (m2[0] * m2[1]).sqrt(),
            k2[(1, 1)] / m2[1],
        );
        let mut arr = [[a[(0, 0)], a[(0, 1)]], [a[(1, 0)], a[(1, 1)]]];
        let ev = sym_eigenvalues(&mut arr)?;
        roots[0] = ev[0].max(0.0).sqrt();
        roots[1] = ev[1].max(0.0).sqrt();
        Some(2)
    } else {
        let mut r = [0.0; 4];
        let k2a = [[k2[(0, 0)], k2[(0, 1)]], [k2[(1, 0)], k2[(1, 1)]]];
        let h2a = [[h2[(0, 0)], h2[(0, 1)]], [h2[(1, 0)], h2[(1, 1)]]];
        if !lin_roots(&k2a, &h2a, &m2, &mut r) {
            return None;
        }
        roots[..4].copy_from_slice(&r);
        Some(4)
    }
}

/// The 4 roots ω ≥ 0 of the extensible block at rest: eigenvalues of M^-½KM^-½.
fn extensible_static_roots(k: &Matrix4<f64>, md: &[f64; 4], roots: &mut [f64; 8]) -> Option<usize> {
    let mut a = *k;
    for i in 0..4 {
        for j in 0..4 {
            a[(i, j)] /= (md[i] * md[j]).sqrt();
        }
    }
    let mut arr = [[0.0f64; 4]; 4];
    for i in 0..4 {
        for j in 0..4 {
            arr[i][j] = 0.5 * (a[(i, j)] + a[(j, i)]);
        }
    }
    let ev = sym_eigenvalues(&mut arr)?;
    for i in 0..4 {
        roots[i] = ev[i].max(0.0).sqrt();
    }
    Some(4)
}

/// The 8 signed roots ω of the spinning extensible block through [`lin_roots`].
fn extensible_spinning_roots(
    k: &Matrix4<f64>,
    hm: &Matrix4<f64>,
    md: &[f64; 4],
    roots: &mut [f64; 8],
) -> Option<usize> {
    let mut ka = [[0.0f64; 4]; 4];
    let mut ha = [[0.0f64; 4]; 4];
    for i in 0..4 {
        for j in 0..4 {
            ka[i][j] = k[(i, j)];
            ha[i][j] = hm[(i, j)];
        }
    }
    if !lin_roots(&ka, &ha, md, roots) {
        return None;
    }
    Some(8)
}

/// Pushes the modes of the roots ω (rad/s, signed when spinning) of harmonic n in ascending
/// frequency: family by rank within each travel direction (in phase, anti-phase, then other),
/// the fixed frame shifted by nΩ, roots below 1e-6·`scale` (rigid-body) dropped. `false` on a
/// non-finite root.
fn push_roots(
    roots: &mut [f64],
    n: usize,
    omega: f64,
    frame: Frame,
    scale: f64,
    out: &mut Vec<ModeKey>,
) -> bool {
    let nf = n as f64;
    roots.sort_by(|a, b| a.abs().total_cmp(&b.abs()));
    let standing = omega == 0.0 || n == 0;
    let shift = if frame == Frame::Fixed && n > 0 {
        nf * omega
    } else {
        0.0
    };
    let start = out.len();
    let (mut fwd_rank, mut bwd_rank) = (0u8, 0u8);
    for &w in roots.iter() {
        if !w.is_finite() {
            return false;
        }
        // standing roots are the positive ones: ranked with the forward ones
        let backward = if standing {
            if w <= 0.0 {
                continue;
            }
            false
        } else {
            w <= 0.0
        };
        let rank = if backward {
            &mut bwd_rank
        } else {
            &mut fwd_rank
        };
        *rank += 1;
        let family = match *rank {
            1 => Family::InPhase,
            2 => Family::AntiPhase,
            _ => Family::Other,
        };
        let wf = if standing { w } else { w + shift };
        if wf.abs() < 1e-6 * scale {
            continue;
        }
        let direction = if standing {
            Direction::Standing
        } else if wf > 0.0 {
            Direction::Forward
        } else {
            Direction::Backward
        };
        out.push(ModeKey {
            n,
            family,
            direction,
            freq_hz: wf.abs() / (2.0 * PI),
        });
    }
    out[start..].sort_by(|a, b| a.freq_hz.total_cmp(&b.freq_hz));
    true
}
