//! Per-harmonic matrices M_n, G_n, C_n, K_n of the corrected Eq. 17 (MODEL.md §5.2-5.4) and their
//! fixed-frame (Eulerian) form (MODEL.md §6).
//!
//! Fields are expanded as f(θ,t) = Σ_n f_c,n(t) cos nθ + f_s,n(t) sin nθ. The matrices are the
//! Lagrangian of MODEL.md §1 integrated over θ (units: M in kg, K in N/m, G and C in N·s/m; the
//! generalised coordinates are Fourier coefficients in m, γ in rad). Equation of motion:
//! M q̈ + (G + C) q̇ + K q = Q.
//!
//! DOF order (rotating frame; in the fixed frame the same names refer to cos nφ / sin nφ):
//! n ≥ 1: `[ur_c, ur_s, ut_c, ut_s, usr_c, usr_s, ust_c, ust_s]`, then `[x*, y*]` (n = 1, wheel
//! free or hub-compliant), then cavity `[a_c, a_s]`. n = 0: `[ur, ut, usr, ust]`, then `[γ]`.
//! In-extensible (`ModelOptions::inextensible`): q = T q_red with u_r = −D_n u_θ and
//! u_sr = −D_n u_sθ; the block then holds `[ut_c, ut_s, ust_c, ust_s, …]` (n = 0: `[ut, ust, …]`)
//! and `reduction` holds T.

use crate::damping;
use crate::params::{OperatingPoint, TireParams};
use nalgebra::{DMatrix, DVector};
use std::f64::consts::PI;

/// Reference frame of the generalised coordinates.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Frame {
    /// Co-rotating with the wheel (material angle θ). Paper's frame.
    #[default]
    Rotating,
    /// Fixed in space (angle φ = θ + Ωt, counter-clockwise from +X), MODEL.md §6.
    Fixed,
}

/// Wheel boundary condition.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum WheelBc {
    /// x* = y* = γ = 0 (Eq. 34).
    #[default]
    Fixed,
    /// Wheel free (mass m_w, inertia I_w): adds x*, y* at n = 1 and γ at n = 0.
    Free,
}

/// Model options shared by `assemble`, `modes` and the FRF.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ModelOptions {
    /// Highest harmonic N (n = 0..=N).
    pub harmonics: usize,
    /// Frame of the coordinates.
    pub frame: Frame,
    /// Wheel boundary condition.
    pub wheel: WheelBc,
    /// Exact in-extensible reduction (MODEL.md §5.4) instead of the extensible rings.
    pub inextensible: bool,
}

impl Default for ModelOptions {
    fn default() -> Self {
        Self {
            harmonics: 8,
            frame: Frame::Rotating,
            wheel: WheelBc::Fixed,
            inextensible: false,
        }
    }
}

/// Physical meaning of a generalised coordinate.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum DofKind {
    /// Belt radial u_r [m].
    BeltR,
    /// Belt tangential u_θ [m].
    BeltT,
    /// Sidewall radial u_sr [m].
    SideR,
    /// Sidewall tangential u_sθ [m].
    SideT,
    /// Wheel centre x* [m] (rotating components; fixed frame: x).
    WheelX,
    /// Wheel centre y* [m].
    WheelY,
    /// Extra wheel rotation γ [rad].
    WheelGamma,
    /// Cavity acoustic coordinate a [m, belt-radial equivalent].
    Cavity,
}

/// Which trigonometric function the coordinate multiplies.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Trig {
    /// cos nθ.
    Cos,
    /// sin nθ.
    Sin,
    /// Not a Fourier coefficient (n = 0 field, wheel, γ).
    Const,
}

/// One generalised coordinate.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Dof {
    /// Field.
    pub kind: DofKind,
    /// Trig function.
    pub trig: Trig,
}

/// Matrices of harmonic n. In the rotating frame K is symmetric and G skew; in the fixed frame
/// K̃ = K + ΩGD + Ω²MD² + ΩCD (the last part, from damping, is skew: circulatory).
#[derive(Debug, Clone, PartialEq)]
pub struct HarmonicBlock {
    /// Harmonic number.
    pub n: usize,
    /// Coordinates of this block (after reduction if in-extensible).
    pub dofs: Vec<Dof>,
    /// Mass matrix [kg], symmetric positive definite.
    pub m: DMatrix<f64>,
    /// Gyroscopic matrix [N·s/m], skew.
    pub g: DMatrix<f64>,
    /// Damping matrix [N·s/m], symmetric.
    pub c: DMatrix<f64>,
    /// Stiffness matrix [N/m].
    pub k: DMatrix<f64>,
    /// Frame of the coordinates.
    pub frame: Frame,
    /// Spin Ω [rad/s].
    pub omega_rad_s: f64,
    /// Full (extensible) coordinates; equals `dofs` when not reduced.
    pub full_dofs: Vec<Dof>,
    /// In-extensible map T (q_full = T q): `None` when not reduced.
    pub reduction: Option<DMatrix<f64>>,
}

/// Scalar coefficients of harmonic n (per radian, before the factor π or 2π), MODEL.md §5.2.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Coeffs {
    pub f: f64,
    pub nf: f64,
    pub rho_b: f64,
    pub rho_s: f64,
    pub krr: f64,
    pub krt: f64,
    pub ktt: f64,
    pub srr: f64,
    pub srt: f64,
    pub stt: f64,
    pub kr1: f64,
    pub kt1: f64,
    pub kr2: f64,
    pub kt2: f64,
}

/// MODEL.md §5.2/5.3 coefficients at pressure p and spin Ω; `inextensible` drops the extensional terms
/// (they vanish identically under the constraint, which makes the reduction exact).
pub(crate) fn coeffs(
    params: &TireParams,
    p: f64,
    omega: f64,
    n: usize,
    inextensible: bool,
) -> Coeffs {
    let g = &params.geometry;
    let (r, rs, b) = (g.belt_radius_m, g.sidewall_radius_m, g.belt_width_m);
    let chi = params.conventions.chi;
    let (l1, l2) = (params.l1_m(), params.l2_m());
    let ks = params.sidewall_stiffness(p);
    let nf = n as f64;
    let n2 = nf * nf;
    let rho_a = params.belt.mass_per_length_kg_per_m;
    let m_s = params.sidewall.mass_per_length_kg_per_m;
    let rho_b = rho_a * r;
    let rho_s = m_s * rs;
    let w2 = omega * omega;
    // Eq. 8: belt pre-tension; sidewall: centrifugal plus optional pre-tension T_s.
    let sigma0 = rho_a * w2 * r * r + p * b * r;
    let ts = params
        .extensions
        .sidewall_pretension
        .as_ref()
        .map_or(0.0, |s| s.eta_s * p * b * rs);
    let sigma_s = m_s * w2 * rs * rs + ts;
    let (a_b, a_s) = if inextensible {
        (0.0, 0.0)
    } else {
        (
            (params.belt.extensional_stiffness_n + chi * sigma0) / r,
            (params.sidewall.extensional_stiffness_n + chi * sigma_s) / rs,
        )
    };
    let c_b = params.belt.bending_stiffness_n_m2 / (r * r * r);
    let c_s = params.sidewall.bending_stiffness_n_m2 / (rs * rs * rs);
    let kr1 = ks.k_sr1 * l1;
    let kt1 = ks.k_st1 * l1;
    let kr2 = ks.k_sr2 * l2;
    let kt2 = ks.k_st2 * l2;
    let tsr = ts / rs;
    Coeffs {
        f: if n == 0 { 2.0 * PI } else { PI },
        nf,
        rho_b,
        rho_s,
        krr: a_b + n2 * n2 * c_b + (n2 - 1.0) * sigma0 / r + kr1,
        krt: a_b + n2 * c_b + rho_b * w2,
        ktt: n2 * (a_b + c_b) + kt1,
        srr: a_s + n2 * n2 * c_s + (n2 - 1.0) * rho_s * w2 + n2 * tsr + kr1 + kr2,
        srt: a_s + n2 * c_s + rho_s * w2 + tsr,
        stt: n2 * (a_s + c_s) + tsr + kt1 + kt2,
        kr1,
        kt1,
        kr2,
        kt2,
    }
}

/// Whether the wheel DOFs are present (wheel free or hub-compliant).
pub(crate) fn wheel_present(params: &TireParams, opts: &ModelOptions) -> bool {
    opts.wheel == WheelBc::Free || params.extensions.hub_compliance.is_some()
}

/// Full (extensible) coordinate list of harmonic n.
pub(crate) fn full_layout(params: &TireParams, opts: &ModelOptions, n: usize) -> Vec<Dof> {
    use DofKind::*;
    let mut d = Vec::with_capacity(12);
    if n == 0 {
        for kind in [BeltR, BeltT, SideR, SideT] {
            d.push(Dof {
                kind,
                trig: Trig::Const,
            });
        }
        if wheel_present(params, opts) {
            d.push(Dof {
                kind: WheelGamma,
                trig: Trig::Const,
            });
        }
    } else {
        for kind in [BeltR, BeltT, SideR, SideT] {
            d.push(Dof {
                kind,
                trig: Trig::Cos,
            });
            d.push(Dof {
                kind,
                trig: Trig::Sin,
            });
        }
        if n == 1 && wheel_present(params, opts) {
            d.push(Dof {
                kind: WheelX,
                trig: Trig::Const,
            });
            d.push(Dof {
                kind: WheelY,
                trig: Trig::Const,
            });
        }
        if params.extensions.cavity.is_some() {
            d.push(Dof {
                kind: Cavity,
                trig: Trig::Cos,
            });
            d.push(Dof {
                kind: Cavity,
                trig: Trig::Sin,
            });
        }
    }
    d
}

/// Add αI + βJ (J = [[0,1],[−1,0]]) at pair block (i, j); for n = 0 (scalars) only α.
#[inline]
fn add_pair(a: &mut DMatrix<f64>, pair: bool, i: usize, j: usize, alpha: f64, beta: f64) {
    a[(i, j)] += alpha;
    if pair {
        a[(i + 1, j + 1)] += alpha;
        a[(i, j + 1)] += beta;
        a[(i + 1, j)] -= beta;
    }
}

/// Undamped rotating-frame (M, G, K) of the full coordinates at (p, Ω).
fn build_mgk(
    params: &TireParams,
    p: f64,
    omega: f64,
    opts: &ModelOptions,
    n: usize,
    dim: usize,
) -> (DMatrix<f64>, DMatrix<f64>, DMatrix<f64>) {
    let c = coeffs(params, p, omega, n, opts.inextensible);
    let pair = n > 0;
    let s = if pair { 2 } else { 1 };
    let (ur, ut, usr, ust) = (0, s, 2 * s, 3 * s);
    let mut m = DMatrix::zeros(dim, dim);
    let mut g = DMatrix::zeros(dim, dim);
    let mut k = DMatrix::zeros(dim, dim);
    let f = c.f;
    let nf = c.nf;
    let w = omega;
    add_pair(&mut m, pair, ur, ur, f * c.rho_b, 0.0);
    add_pair(&mut m, pair, ut, ut, f * c.rho_b, 0.0);
    add_pair(&mut m, pair, usr, usr, f * c.rho_s, 0.0);
    add_pair(&mut m, pair, ust, ust, f * c.rho_s, 0.0);
    add_pair(&mut g, pair, ur, ut, -2.0 * w * f * c.rho_b, 0.0);
    add_pair(&mut g, pair, ut, ur, 2.0 * w * f * c.rho_b, 0.0);
    add_pair(&mut g, pair, usr, ust, -2.0 * w * f * c.rho_s, 0.0);
    add_pair(&mut g, pair, ust, usr, 2.0 * w * f * c.rho_s, 0.0);
    add_pair(&mut k, pair, ur, ur, f * c.krr, 0.0);
    add_pair(&mut k, pair, ur, ut, 0.0, f * nf * c.krt);
    add_pair(&mut k, pair, ut, ur, 0.0, -f * nf * c.krt);
    add_pair(&mut k, pair, ut, ut, f * c.ktt, 0.0);
    add_pair(&mut k, pair, ur, usr, -f * c.kr1, 0.0);
    add_pair(&mut k, pair, usr, ur, -f * c.kr1, 0.0);
    add_pair(&mut k, pair, ut, ust, -f * c.kt1, 0.0);
    add_pair(&mut k, pair, ust, ut, -f * c.kt1, 0.0);
    add_pair(&mut k, pair, usr, usr, f * c.srr, 0.0);
    add_pair(&mut k, pair, usr, ust, 0.0, f * nf * c.srt);
    add_pair(&mut k, pair, ust, usr, 0.0, -f * nf * c.srt);
    add_pair(&mut k, pair, ust, ust, f * c.stt, 0.0);
    let mut next = 4 * s;
    let hub = params.extensions.hub_compliance.as_ref();
    if wheel_present(params, opts) {
        let wp = &params.wheel;
        if n == 0 {
            let iw = next;
            let rw = params.spring_radius_m();
            m[(iw, iw)] += wp.inertia_kg_m2;
            k[(iw, iw)] +=
                2.0 * PI * c.kt2 * rw * rw + hub.map_or(0.0, |h| h.rotational_nm_per_rad);
            k[(ust, iw)] -= 2.0 * PI * c.kt2 * rw;
            k[(iw, ust)] -= 2.0 * PI * c.kt2 * rw;
            next += 1;
        } else if n == 1 {
            let x = next;
            add_pair(&mut m, true, x, x, wp.mass_kg, 0.0);
            add_pair(&mut g, true, x, x, 0.0, -2.0 * w * wp.mass_kg);
            let kww = PI * (c.kr2 + c.kt2) - wp.mass_kg * w * w
                + hub.map_or(0.0, |h| h.translational_n_per_m);
            add_pair(&mut k, true, x, x, kww, 0.0);
            add_pair(&mut k, true, usr, x, -PI * c.kr2, 0.0);
            add_pair(&mut k, true, x, usr, -PI * c.kr2, 0.0);
            add_pair(&mut k, true, ust, x, 0.0, -PI * c.kt2);
            add_pair(&mut k, true, x, ust, 0.0, PI * c.kt2);
            next += 2;
        }
    }
    if n > 0
        && let Some(cav) = &params.extensions.cavity
    {
        let a = next;
        let r = params.geometry.belt_radius_m;
        let t = cav.terms(n, p, params.pressure_law.reference_pressure_pa, f * r);
        add_pair(&mut m, true, a, a, t.m_aa, 0.0);
        add_pair(&mut k, true, a, a, t.k_aa, 0.0);
        add_pair(&mut k, true, a, ur, t.k_au, 0.0);
        add_pair(&mut k, true, ur, a, t.k_au, 0.0);
        add_pair(&mut k, true, ur, ur, t.k_uu, 0.0);
    }
    if let Some(nu) = &params.extensions.nonuniformity {
        let v: [f64; 2] = if pair {
            [(nf * nu.angle_rad).cos(), (nf * nu.angle_rad).sin()]
        } else {
            [1.0, 0.0]
        };
        let len = if pair { 2 } else { 1 };
        for i in 0..len {
            for j in 0..len {
                let vv = v[i] * v[j];
                let dm = nu.mass_kg * vv;
                m[(ur + i, ur + j)] += dm;
                m[(ut + i, ut + j)] += dm;
                g[(ur + i, ut + j)] -= 2.0 * w * dm;
                g[(ut + i, ur + j)] += 2.0 * w * dm;
                k[(ur + i, ur + j)] += nu.radial_stiffness_n_per_m * vv - w * w * dm;
                k[(ut + i, ut + j)] -= w * w * dm;
            }
        }
    }
    (m, g, k)
}

/// In-extensible map T (q_full = T q_red), MODEL.md §5.4.
pub(crate) fn reduction_map(n: usize, full_dim: usize) -> DMatrix<f64> {
    if n == 0 {
        // full [ur, ut, usr, ust, extra..] -> red [ut, ust, extra..]; u_r = u_sr = 0.
        let red = full_dim - 2;
        let mut t = DMatrix::zeros(full_dim, red);
        t[(1, 0)] = 1.0;
        t[(3, 1)] = 1.0;
        for e in 4..full_dim {
            t[(e, e - 2)] = 1.0;
        }
        t
    } else {
        let nf = n as f64;
        let red = full_dim - 4;
        let mut t = DMatrix::zeros(full_dim, red);
        // u_r = −nJ u_θ: ur_c = −n ut_s, ur_s = +n ut_c.
        for (r_i, t_full, t_red) in [(0usize, 2usize, 0usize), (4, 6, 2)] {
            t[(r_i, t_red + 1)] = -nf;
            t[(r_i + 1, t_red)] = nf;
            t[(t_full, t_red)] = 1.0;
            t[(t_full + 1, t_red + 1)] = 1.0;
        }
        for e in 8..full_dim {
            t[(e, e - 4)] = 1.0;
        }
        t
    }
}

/// D_n = blockdiag(nJ) over the (c, s) pairs of the given coordinates.
pub(crate) fn d_matrix(n: usize, dofs: &[Dof]) -> DMatrix<f64> {
    let dim = dofs.len();
    let mut d = DMatrix::zeros(dim, dim);
    if n == 0 {
        return d;
    }
    let nf = n as f64;
    let mut i = 0;
    while i + 1 < dim {
        let paired = (dofs[i].trig == Trig::Cos && dofs[i + 1].trig == Trig::Sin)
            || (dofs[i].kind == DofKind::WheelX && dofs[i + 1].kind == DofKind::WheelY);
        if paired {
            d[(i, i + 1)] = nf;
            d[(i + 1, i)] = -nf;
            i += 2;
        } else {
            i += 1;
        }
    }
    d
}

/// Assemble harmonic n (MODEL.md §5.2-5.4, MODEL.md §6) at operating point `op`, with the damping model of
/// `params.damping` (Rayleigh / modal, built at Ω = 0, see [`crate::damping`]).
///
/// Parameters are assumed validated (`TireParams::validate`); non-finite inputs give non-finite
/// matrices, never a panic.
pub fn assemble(
    params: &TireParams,
    op: &OperatingPoint,
    opts: &ModelOptions,
    n: usize,
) -> HarmonicBlock {
    let omega = op.omega(params);
    let full_dofs = full_layout(params, opts, n);
    let dim = full_dofs.len();
    let (mut m, mut g, mut k) = build_mgk(params, op.pressure_pa, omega, opts, n, dim);
    let needs_k0 = params.damping.model != crate::params::DampingModel::None;
    let mut k0 = if needs_k0 {
        if omega == 0.0 {
            Some(k.clone())
        } else {
            Some(build_mgk(params, op.pressure_pa, 0.0, opts, n, dim).2)
        }
    } else {
        None
    };
    let (dofs, reduction) = if opts.inextensible {
        let t = reduction_map(n, dim);
        let tt = t.transpose();
        m = &tt * &m * &t;
        g = &tt * &g * &t;
        k = &tt * &k * &t;
        k0 = k0.map(|k0| &tt * &k0 * &t);
        let dofs = reduced_layout(&full_dofs, n);
        (dofs, Some(t))
    } else {
        (full_dofs.clone(), None)
    };
    let mut c = match &k0 {
        Some(k0) => damping::damping_matrix(&params.damping, &m, k0),
        None => DMatrix::zeros(m.nrows(), m.ncols()),
    };
    if n > 0
        && params.extensions.nonuniformity.is_none()
        && params.damping.model == crate::params::DampingModel::Modal
    {
        // The exact modal C commutes with J; the arbitrary basis the eigen-solver picks inside a
        // degenerate doublet leaves round-off that does not. Project it out: C = ½(C + JᵀCJ).
        let j = d_matrix(1, &dofs);
        c = (&c + j.transpose() * &c * &j) * 0.5;
    }
    if opts.frame == Frame::Fixed && n > 0 && omega != 0.0 {
        let d = d_matrix(n, &dofs);
        let md = &m * &d;
        let gd = &g * &d;
        let cd = &c * &d;
        let md2 = &md * &d;
        k += gd * omega + md2 * (omega * omega) + cd * omega;
        g += md * (2.0 * omega);
    }
    HarmonicBlock {
        n,
        dofs,
        m,
        g,
        c,
        k,
        frame: opts.frame,
        omega_rad_s: omega,
        full_dofs,
        reduction,
    }
}

fn reduced_layout(full: &[Dof], n: usize) -> Vec<Dof> {
    let skip = if n == 0 { 1 } else { 2 };
    let mut out = Vec::with_capacity(full.len());
    let mut i = 0;
    while i < full.len() {
        let d = full[i];
        if matches!(d.kind, DofKind::BeltR | DofKind::SideR) {
            i += skip;
            continue;
        }
        out.push(d);
        i += 1;
    }
    out
}

/// Generalised force of a belt load at angle `angle_rad` [rad] (fixed-frame angle φ; in the
/// rotating frame, the material angle at t = 0): radial `radial_n` [N] (outward positive) and
/// tangential `tangential_n` [N] (+θ positive), spread uniformly over ±`half_width_rad`
/// (0 = point load). Per MODEL.md §6: Q = F·sinc_n·[cos nφ, sin nφ] on (ur_c, ur_s), F on ur at n = 0.
/// The road reaction is a radial force F = −F_z.
pub fn belt_load_vector(
    block: &HarmonicBlock,
    radial_n: f64,
    tangential_n: f64,
    angle_rad: f64,
    half_width_rad: f64,
) -> DVector<f64> {
    let n = block.n as f64;
    let x = n * half_width_rad;
    let sinc = if x.abs() < 1e-8 {
        1.0 - x * x / 6.0
    } else {
        x.sin() / x
    };
    let (cs, sn) = ((n * angle_rad).cos() * sinc, (n * angle_rad).sin() * sinc);
    let mut q = DVector::zeros(block.full_dofs.len());
    for (i, d) in block.full_dofs.iter().enumerate() {
        let f = match d.kind {
            DofKind::BeltR => radial_n,
            DofKind::BeltT => tangential_n,
            _ => continue,
        };
        q[i] = f * match d.trig {
            Trig::Cos => cs,
            Trig::Sin => sn,
            Trig::Const => 1.0,
        };
    }
    match &block.reduction {
        Some(t) => t.tr_mul(&q),
        None => q,
    }
}

/// Row r such that the displacement of field `kind` at angle `angle_rad` (same angle convention
/// as [`belt_load_vector`]) contributed by this harmonic is r · q. Wheel and γ rows ignore the
/// angle. A kind absent from the block gives a zero row.
pub fn output_row(block: &HarmonicBlock, kind: DofKind, angle_rad: f64) -> DVector<f64> {
    let n = block.n as f64;
    let (cs, sn) = ((n * angle_rad).cos(), (n * angle_rad).sin());
    let mut r = DVector::zeros(block.full_dofs.len());
    for (i, d) in block.full_dofs.iter().enumerate() {
        if d.kind == kind {
            r[i] = match d.trig {
                Trig::Cos => cs,
                Trig::Sin => sn,
                Trig::Const => 1.0,
            };
        }
    }
    match &block.reduction {
        Some(t) => t.tr_mul(&r),
        None => r,
    }
}
