//! Eigen-analysis per harmonic: frequencies, damping ratios, complex shapes and labels.
//!
//! Method. Axisymmetric blocks (no nonuniformity) have every 2×2 sub-block of the form αI + βJ,
//! so harmonic n ≥ 1 is solved in complex form z = q_c + i·q_s (αI + βJ ↦ α − iβ), halving the
//! size. A root λ with Im λ > 0 is then a wave ∝ cos(nθ − ωt), i.e. **forward** (travelling with
//! +θ, the spin direction, D§4); Im λ < 0 is backward. At Ω = 0 both signs are the same standing
//! doublet and are reported once (direction 0). Directions are those of the block's frame: in
//! the fixed frame λ̃ = λ + inΩ (exact, D§6), so a rotating-frame backward wave slower than nΩ
//! travels forward in space and is reported as forward there. n = 0, and blocks broken by the nonuniformity
//! extension, are solved in real form (direction 0).
//! [`modes`] uses the complex state-space form and a Schur decomposition (handles damping,
//! fixed frame, wheel free). [`structural_frequencies`] (fitter fast path, undamped) uses the
//! Hermitian-definite linearisation of the gyroscopic problem when K ≻ 0 and falls back to
//! `modes` otherwise.
//!
//! Reported frequency f = |λ|/2π (undamped natural frequency for modal damping at Ω = 0), damping
//! ratio ζ = −Re λ/|λ|. Rigid-body (zero) modes, |λ| below 1e-6 of the block's frequency scale,
//! are **skipped**.
//!
//! Labels: family 0 if more than half of the kinetic energy is in wheel or cavity coordinates
//! (label "wheel"/"cavity"), or if the mode is mainly extensional (|u_r + u_θ'|² large: the
//! ring-stretching modes of the extensible model, label "extensional"); otherwise family 1 if
//! belt and sidewall move in phase (Re⟨u_belt, u_side⟩ ≥ 0, Eq. 40 with corrected signs) and 2
//! if in anti-phase.

use crate::error::ModelError;
use crate::harmonic::{DofKind, Frame, HarmonicBlock, ModelOptions, Trig, assemble, wheel_present};
use crate::params::{OperatingPoint, TireParams};
use nalgebra::{DMatrix, DVector};
use num_complex::Complex;

type C64 = Complex<f64>;

/// One mode of one harmonic.
#[derive(Debug, Clone, PartialEq)]
pub struct Mode {
    /// Harmonic number n.
    pub n: usize,
    /// 1 = belt and sidewall in phase, 2 = anti-phase, 0 = wheel, cavity or extensional mode.
    pub family: u8,
    /// 0 standing (Ω = 0, n = 0, or symmetry broken), +1 forward (with +θ), −1 backward.
    pub direction: i8,
    /// Natural frequency |λ|/2π [Hz] in the block's frame.
    pub freq_hz: f64,
    /// Damping ratio −Re λ/|λ| [-].
    pub damping_ratio: f64,
    /// Complex shape over the block's coordinates (`HarmonicBlock::dofs`): q(t) = Re(shape·e^{λt}),
    /// normalised so the largest entry is 1 (real).
    pub shape: DVector<C64>,
    /// Human-readable label, e.g. `n3 f1 fwd`, `n1 cavity`.
    pub label: String,
}

/// Frequency-only result of the fast path.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ModeKey {
    /// Harmonic number.
    pub n: usize,
    /// Family as in [`Mode`].
    pub family: u8,
    /// Direction as in [`Mode`].
    pub direction: i8,
    /// Frequency [Hz].
    pub freq_hz: f64,
}

/// All modes for n = 0..=N, sorted by (n, frequency). Invalid input gives an empty list; use
/// [`try_modes`] to get the reason.
pub fn modes(params: &TireParams, op: &OperatingPoint, opts: &ModelOptions) -> Vec<Mode> {
    try_modes(params, op, opts).unwrap_or_default()
}

/// Like [`modes`], validating the parameters and the operating point first.
pub fn try_modes(
    params: &TireParams,
    op: &OperatingPoint,
    opts: &ModelOptions,
) -> Result<Vec<Mode>, ModelError> {
    params.validate()?;
    op.validate()?;
    let mut out = Vec::new();
    for n in 0..=opts.harmonics {
        let block = assemble(params, op, opts, n);
        out.extend(block_modes(&block)?);
    }
    Ok(out)
}

/// Modes of one assembled block (any frame, damping included), sorted by frequency.
pub fn block_modes(block: &HarmonicBlock) -> Result<Vec<Mode>, ModelError> {
    let n = block.n;
    let dim = block.m.nrows();
    let gc = &block.g + &block.c;
    let cf = if n > 0 {
        complex_form(block, &gc)
    } else {
        None
    };
    let (mm, gg, kk, complex) = match cf {
        Some((m, g, k)) => (m, g, k, true),
        None => (to_c(&block.m), to_c(&gc), to_c(&block.k), false),
    };
    // Fixed frame, complex form: undo the exact transformation of D§6 (D_n ↦ d = −in), solve
    // in the rotating frame, where K is usually positive definite, and shift λ by +inΩ.
    let mut shift = C64::new(0.0, 0.0);
    let (gg, kk) = if complex && block.frame == Frame::Fixed && block.omega_rad_s != 0.0 {
        let w = block.omega_rad_s;
        let d = C64::new(0.0, -(n as f64));
        let cc = complex_form_one(&block.c).ok_or(ModelError::Eigen { n })?;
        let g_rot = &gg - &mm * (d * 2.0 * w);
        let k_rot = &kk - &g_rot * (d * w) - &mm * (d * d * w * w) - &cc * (d * w);
        shift = C64::new(0.0, n as f64 * w);
        (g_rot, k_rot)
    } else {
        (gg, kk)
    };
    let undamped = block.c.iter().all(|v| *v == 0.0);
    let (mut lams, vecs) =
        solve_quadratic(&mm, &gg, &kk, undamped).ok_or(ModelError::Eigen { n })?;
    for l in lams.iter_mut() {
        *l += shift;
    }
    let scale = freq_scale(&block.m, &block.k);
    let standing = block.omega_rad_s == 0.0 || !complex || n == 0;
    let mut out = Vec::new();
    for (lam, z) in lams.iter().zip(vecs.iter()) {
        let mag = lam.norm();
        if !mag.is_finite() || mag < 1e-6 * (scale + n as f64 * block.omega_rad_s.abs()) {
            continue;
        }
        let direction: i8 = if standing {
            if lam.im <= 0.0 {
                continue;
            }
            0
        } else if lam.im > 0.0 {
            1
        } else {
            -1
        };
        // real-coordinate shape
        let mut shape = DVector::<C64>::zeros(dim);
        if complex {
            for i in 0..dim / 2 {
                shape[2 * i] = z[i];
                shape[2 * i + 1] = -C64::i() * z[i];
            }
        } else {
            shape.copy_from(z);
        }
        normalise(&mut shape);
        let (family, kind) = classify(block, &shape);
        let dir_s = match direction {
            1 => " fwd",
            -1 => " bwd",
            _ => "",
        };
        let label = match kind {
            Some(k) => format!("n{n} {k}{dir_s}"),
            None => format!("n{n} f{family}{dir_s}"),
        };
        out.push(Mode {
            n,
            family,
            direction,
            freq_hz: mag / (2.0 * std::f64::consts::PI),
            damping_ratio: -lam.re / mag,
            shape,
            label,
        });
    }
    out.sort_by(|a, b| a.freq_hz.total_cmp(&b.freq_hz));
    Ok(out)
}

fn to_c(a: &DMatrix<f64>) -> DMatrix<C64> {
    a.map(|v| C64::new(v, 0.0))
}

fn freq_scale(m: &DMatrix<f64>, k: &DMatrix<f64>) -> f64 {
    let kmax = k.iter().fold(0.0f64, |a, v| a.max(v.abs()));
    let mmin = (0..m.nrows())
        .map(|i| m[(i, i)].abs())
        .fold(f64::INFINITY, f64::min);
    if mmin > 0.0 && kmax > 0.0 {
        (kmax / mmin).sqrt()
    } else {
        1.0
    }
}

/// Complex form of one pair-structured matrix.
fn complex_form_one(a: &DMatrix<f64>) -> Option<DMatrix<C64>> {
    let dim = a.nrows();
    if dim % 2 != 0 {
        return None;
    }
    let h = dim / 2;
    let scale = a
        .iter()
        .fold(0.0f64, |s, v| s.max(v.abs()))
        .max(f64::MIN_POSITIVE);
    let mut out = DMatrix::<C64>::zeros(h, h);
    for i in 0..h {
        for j in 0..h {
            let (a00, a01, a10, a11) = (
                a[(2 * i, 2 * j)],
                a[(2 * i, 2 * j + 1)],
                a[(2 * i + 1, 2 * j)],
                a[(2 * i + 1, 2 * j + 1)],
            );
            if (a00 - a11).abs() + (a01 + a10).abs() > 1e-12 * scale {
                return None;
            }
            out[(i, j)] = C64::new(0.5 * (a00 + a11), -0.5 * (a01 - a10));
        }
    }
    Some(out)
}

/// Eigenpairs (λ, z) of (λ²M + λG + K) z = 0 for Hermitian M ≻ 0 and K (G = gyroscopic + damping).
///
/// If K ≻ 0 the problem is first projected on the undamped modes (KΦ = MΦΛ, ΦᴴMΦ = I) and written
/// in the balanced state y = [Λ^½η; η̇]: A = [[0, Λ^½], [−Λ^½, −ΦᴴGΦ]]. For G = 0 the roots are
/// ±i√Λ directly; for an undamped gyroscopic G, A is skew-Hermitian and iA is solved with the
/// Hermitian eigen-solver; otherwise with a complex Schur form. The balanced state keeps ‖A‖ at
/// ω_max rather than ω_max², so stiff extensional terms (EA = 1e12 N) cost no accuracy. If K is
/// not positive definite (free wheel, spin softening) the plain state-space form is used.
pub(crate) fn solve_quadratic(
    m: &DMatrix<C64>,
    g: &DMatrix<C64>,
    k: &DMatrix<C64>,
    undamped: bool,
) -> Option<(Vec<C64>, Vec<DVector<C64>>)> {
    let h = m.nrows();
    if !m
        .iter()
        .chain(g.iter())
        .chain(k.iter())
        .all(|v| v.re.is_finite() && v.im.is_finite())
    {
        return None;
    }
    let l = m.clone().cholesky()?.unpack();
    let linv = l.solve_lower_triangular(&DMatrix::<C64>::identity(h, h))?;
    let mut ks = &linv * k * linv.adjoint();
    ks = (&ks + ks.adjoint()) * C64::new(0.5, 0.0);
    let Some((evals, evecs)) = herm_eig(ks) else {
        return state_space_eig(m, g, k);
    };
    let lmax = evals.iter().fold(0.0f64, |a, v| a.max(v.abs()));
    if evals.iter().any(|&v| v.is_nan() || v <= 1e-13 * lmax) {
        return state_space_eig(m, g, k);
    }
    let phi = linv.adjoint() * &evecs;
    let sq: Vec<f64> = evals.iter().map(|v| v.sqrt()).collect();
    let gh = phi.adjoint() * g * &phi;
    let gmax = gh.iter().fold(0.0f64, |a, v| a.max(v.norm()));
    let mut lams = Vec::with_capacity(2 * h);
    let mut vecs = Vec::with_capacity(2 * h);
    if gmax == 0.0 {
        for (i, &w) in sq.iter().enumerate() {
            let z = phi.column(i).into_owned();
            lams.push(C64::new(0.0, w));
            vecs.push(z.clone());
            lams.push(C64::new(0.0, -w));
            vecs.push(z);
        }
        return Some((lams, vecs));
    }
    let mut a = DMatrix::<C64>::zeros(2 * h, 2 * h);
    for i in 0..h {
        a[(i, h + i)] = C64::new(sq[i], 0.0);
        a[(h + i, i)] = C64::new(-sq[i], 0.0);
        for j in 0..h {
            a[(h + i, h + j)] = -gh[(i, j)];
        }
    }
    let (ls, ys): (Vec<C64>, DMatrix<C64>) = if undamped {
        // A skew-Hermitian ⇒ iA Hermitian with real eigenvalues μ, λ = −iμ
        let mut ia = a * C64::i();
        ia = (&ia + ia.adjoint()) * C64::new(0.5, 0.0);
        let (mu, vecs) = herm_eig(ia)?;
        (mu.iter().map(|&mu| C64::new(0.0, -mu)).collect(), vecs)
    } else {
        schur_eigvecs(a)?
    };
    for (c, lam) in ls.into_iter().enumerate() {
        let mut eta = DVector::<C64>::zeros(h);
        for i in 0..h {
            eta[i] = ys[(i, c)] / sq[i];
        }
        lams.push(lam);
        vecs.push(&phi * eta);
    }
    Some((lams, vecs))
}

/// Hermitian eigen-decomposition with eigenvalues recomputed as Rayleigh quotients of the
/// returned vectors (nalgebra 0.33's complex `SymmetricEigen` can return the eigenvalues in an
/// order that does not match the vector columns) and a residual check.
fn herm_eig(a: DMatrix<C64>) -> Option<(Vec<f64>, DMatrix<C64>)> {
    let anorm = a.iter().fold(0.0f64, |s, v| s.max(v.norm()));
    let e = nalgebra::SymmetricEigen::try_new(a.clone(), 1e-15, 10_000)?;
    let v = e.eigenvectors;
    let av = &a * &v;
    let mut vals = Vec::with_capacity(a.nrows());
    for j in 0..a.nrows() {
        let col = v.column(j);
        let acol = av.column(j);
        let nn = col.norm_squared();
        let lam = col.dotc(&acol).re / nn;
        let res = (acol - col * C64::new(lam, 0.0)).norm() / nn.sqrt();
        if res.is_nan() || res > 1e-9 * anorm.max(f64::MIN_POSITIVE) {
            return None;
        }
        vals.push(lam);
    }
    Some((vals, v))
}

/// Complex form of a pair-structured block, or `None` if some 2×2 sub-block is not αI + βJ.
fn complex_form(
    block: &HarmonicBlock,
    gc: &DMatrix<f64>,
) -> Option<(DMatrix<C64>, DMatrix<C64>, DMatrix<C64>)> {
    Some((
        complex_form_one(&block.m)?,
        complex_form_one(gc)?,
        complex_form_one(&block.k)?,
    ))
}

/// Eigenpairs of M z̈ + G z' + K z = 0 via the state-space matrix and a complex Schur form.
/// Returns (λ, z) with z the displacement part of each eigenvector.
pub(crate) fn state_space_eig(
    m: &DMatrix<C64>,
    g: &DMatrix<C64>,
    k: &DMatrix<C64>,
) -> Option<(Vec<C64>, Vec<DVector<C64>>)> {
    let h = m.nrows();
    let (lams, v) = state_space_full(m, g, k)?;
    let vecs = (0..lams.len())
        .map(|c| v.view((0, c), (h, 1)).column(0).into_owned())
        .collect();
    Some((lams, vecs))
}

/// State-space eigenvalues λ and right eigenvectors (columns of V, state x = [z; ż]).
pub(crate) fn state_space_full(
    m: &DMatrix<C64>,
    g: &DMatrix<C64>,
    k: &DMatrix<C64>,
) -> Option<(Vec<C64>, DMatrix<C64>)> {
    let h = m.nrows();
    if !m
        .iter()
        .chain(g.iter())
        .chain(k.iter())
        .all(|v| v.re.is_finite() && v.im.is_finite())
    {
        return None;
    }
    let lu = m.clone().lu();
    let mk = lu.solve(k)?;
    let mg = lu.solve(g)?;
    let mut a = DMatrix::<C64>::zeros(2 * h, 2 * h);
    for i in 0..h {
        a[(i, h + i)] = C64::new(1.0, 0.0);
        for j in 0..h {
            a[(h + i, j)] = -mk[(i, j)];
            a[(h + i, h + j)] = -mg[(i, j)];
        }
    }
    schur_eigvecs(a)
}

/// Eigenvalues and right eigenvectors (columns) of a general complex matrix via Schur form
/// and triangular back-substitution.
pub(crate) fn schur_eigvecs(a: DMatrix<C64>) -> Option<(Vec<C64>, DMatrix<C64>)> {
    let dim = a.nrows();
    let schur = nalgebra::Schur::try_new(a, 1e-15, 100_000)?;
    let (q, t) = schur.unpack();
    let tnorm = t
        .iter()
        .fold(0.0f64, |s, v| s.max(v.norm()))
        .max(f64::MIN_POSITIVE);
    let mut lams = Vec::with_capacity(dim);
    let mut ymat = DMatrix::<C64>::zeros(dim, dim);
    for kk in 0..dim {
        let lam = t[(kk, kk)];
        ymat[(kk, kk)] = C64::new(1.0, 0.0);
        for i in (0..kk).rev() {
            let mut s = C64::new(0.0, 0.0);
            for j in i + 1..=kk {
                s += t[(i, j)] * ymat[(j, kk)];
            }
            let mut den = t[(i, i)] - lam;
            if den.norm() < 1e-14 * tnorm {
                den = C64::new(1e-14 * tnorm, 0.0);
            }
            ymat[(i, kk)] = -s / den;
        }
        lams.push(lam);
    }
    Some((lams, q * ymat))
}

fn normalise(v: &mut DVector<C64>) {
    let mut best = 0;
    let mut bmag = 0.0;
    for (i, x) in v.iter().enumerate() {
        if x.norm() > bmag {
            bmag = x.norm();
            best = i;
        }
    }
    if bmag > 0.0 {
        let s = v[best];
        for x in v.iter_mut() {
            *x /= s;
        }
    }
}

/// Family and optional special kind of a mode from its real-coordinate shape.
pub(crate) fn classify(block: &HarmonicBlock, shape: &DVector<C64>) -> (u8, Option<&'static str>) {
    // kinetic-energy shares (diagonal of M)
    let mut e_ring = 0.0;
    let mut e_wheel = 0.0;
    let mut e_cav = 0.0;
    for (i, d) in block.dofs.iter().enumerate() {
        let e = block.m[(i, i)] * shape[i].norm_sqr();
        match d.kind {
            DofKind::WheelX | DofKind::WheelY | DofKind::WheelGamma => e_wheel += e,
            DofKind::Cavity => e_cav += e,
            _ => e_ring += e,
        }
    }
    let tot = e_ring + e_wheel + e_cav;
    if e_cav > 0.5 * tot {
        return (0, Some("cavity"));
    }
    if e_wheel > 0.5 * tot {
        return (0, Some("wheel"));
    }
    let full = match &block.reduction {
        Some(t) => t.map(|v| C64::new(v, 0.0)) * shape,
        None => shape.clone(),
    };
    // per field: (cos, sin) complex amplitudes
    let mut f = [[C64::new(0.0, 0.0); 2]; 4];
    for (i, d) in block.full_dofs.iter().enumerate() {
        let idx = match d.kind {
            DofKind::BeltR => 0,
            DofKind::BeltT => 1,
            DofKind::SideR => 2,
            DofKind::SideT => 3,
            _ => continue,
        };
        let slot = if d.trig == Trig::Sin { 1 } else { 0 };
        f[idx][slot] = full[i];
    }
    let nf = block.n as f64;
    // extension e = u_r + u_θ' ; u_θ' on (c, s) = n·(s, −c)
    let ext = |r: usize, t: usize| -> (f64, f64) {
        let e0 = f[r][0] + f[t][1] * nf;
        let e1 = f[r][1] - f[t][0] * nf;
        let num = e0.norm_sqr() + e1.norm_sqr();
        let den = f[r][0].norm_sqr()
            + f[r][1].norm_sqr()
            + (f[t][0].norm_sqr() + f[t][1].norm_sqr()) * (nf * nf).max(1.0);
        (num, den)
    };
    let (nb, db) = ext(0, 1);
    let (ns, ds) = ext(2, 3);
    if nb + ns > 0.5 * (db + ds) {
        return (0, Some("extensional"));
    }
    let mut ip = 0.0;
    for x in 0..2 {
        for (b, sd) in f[x].iter().zip(f[x + 2].iter()) {
            ip += (b.conj() * sd).re;
        }
    }
    (if ip >= 0.0 { 1 } else { 2 }, None)
}

/// Frequency, label and structural energy share of one mode ([`structural_modes`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StructuralMode {
    /// n, family, direction and frequency as in [`structural_frequencies`].
    pub key: ModeKey,
    /// Share of the modal kinetic energy (diagonal of M, as the family classifier weighs it) in
    /// the belt and sidewall coordinates [-]: 1 without wheel or cavity DOFs, < 0.5 for a wheel
    /// or cavity mode (family 0).
    pub structural_fraction: f64,
}

/// Fast path for fitters: undamped frequencies and labels of all harmonics into `out` (cleared
/// first), sorted by (n, frequency) like [`modes`].
///
/// For the axisymmetric model with the wheel fixed and no cavity (the paper's model, extensible
/// or not) each harmonic is solved in real arithmetic: the phase change z = diag(1, i, 1, i)·z'
/// makes the complex form real symmetric, Ω = 0 is a symmetric eigenproblem and Ω ≠ 0 the
/// Hermitian-definite linearisation (K' ≻ 0) with fixed-size matrices and no heap use; families
/// are then labelled by order within each n and direction (f_n1 < f_n2 < extensional), which is
/// what the shape classifier of [`modes`] gives for these models (tested). In-extensible at
/// Ω = 0, the other models (hub compliance or wheel free, cavity, nonuniformity) are still real
/// symmetric problems of at most 4 coordinates per cos/sin member, solved with eigenvectors by
/// Jacobi rotations and labelled by the classifier's rules (tested against [`modes`]).
/// Otherwise (extensible with those models, Ω ≠ 0 with them, or K' not positive definite) the
/// harmonic goes through [`block_modes`] with damping switched off.
pub fn structural_frequencies(
    params: &TireParams,
    op: &OperatingPoint,
    opts: &ModelOptions,
    out: &mut Vec<ModeKey>,
) {
    out.clear();
    structural_impl(params, op, opts, &mut |k, _| out.push(k));
}

/// [`structural_frequencies`] with each mode's structural kinetic-energy share (for a fitter
/// that must tell structural from wheel/cavity modes quantitatively).
pub fn structural_modes(
    params: &TireParams,
    op: &OperatingPoint,
    opts: &ModelOptions,
    out: &mut Vec<StructuralMode>,
) {
    out.clear();
    structural_impl(params, op, opts, &mut |key, structural_fraction| {
        out.push(StructuralMode {
            key,
            structural_fraction,
        })
    });
}

fn structural_impl(
    params: &TireParams,
    op: &OperatingPoint,
    opts: &ModelOptions,
    push: &mut dyn FnMut(ModeKey, f64),
) {
    if params.validate().is_err() || op.validate().is_err() {
        return;
    }
    let simple = !wheel_present(params, opts)
        && params.extensions.cavity.is_none()
        && params.extensions.nonuniformity.is_none();
    let mut undamped: Option<TireParams> = None;
    let mut scratch: Vec<ModeKey> = Vec::with_capacity(8);
    for n in 0..=opts.harmonics {
        if simple {
            // scratch: a harmonic that falls back must not leave partial results behind
            scratch.clear();
            if fast::harmonic(params, op, opts, n, &mut scratch) {
                for &k in &scratch {
                    push(k, 1.0);
                }
                continue;
            }
        }
        if !simple && fast::inextensible_static(params, op, opts, n, push) {
            continue;
        }
        let p = match params.damping.model {
            crate::params::DampingModel::None => params,
            _ => &*undamped.get_or_insert_with(|| {
                let mut p = params.clone();
                p.damping.model = crate::params::DampingModel::None;
                p
            }),
        };
        let block = assemble(p, op, opts, n);
        if let Ok(ms) = block_modes(&block) {
            for m in &ms {
                push(
                    ModeKey {
                        n: m.n,
                        family: m.family,
                        direction: m.direction,
                        freq_hz: m.freq_hz,
                    },
                    structural_share(&block, &m.shape),
                );
            }
        }
    }
}

/// Share of Σ M_ii |shape_i|² in belt and sidewall coordinates (the weights of [`classify`]).
fn structural_share(block: &HarmonicBlock, shape: &DVector<C64>) -> f64 {
    let (mut ring, mut tot) = (0.0, 0.0);
    for (i, d) in block.dofs.iter().enumerate() {
        let e = block.m[(i, i)] * shape[i].norm_sqr();
        tot += e;
        if matches!(
            d.kind,
            DofKind::BeltR | DofKind::BeltT | DofKind::SideR | DofKind::SideT
        ) {
            ring += e;
        }
    }
    if tot > 0.0 { ring / tot } else { 1.0 }
}

#[allow(clippy::needless_range_loop)] // dense small-matrix kernels read best with indices
mod fast {
    use super::ModeKey;
    use crate::harmonic::{Frame, ModelOptions, coeffs};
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
    /// `None` if QL does not converge (non-finite input).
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
    /// (u_r = −nV, D§5.4), plus the wheel coordinate (x* at n = 1, γ at n = 0; hub compliance or
    /// wheel free) and the cavity amplitude a (n ≥ 1), with the terms of `harmonic::assemble`:
    /// cavity ½k(a − u_r)² + ½m(nc/R_cav)²a² (per length, ×πR), wheel springs k_sr2, k_sθ2 (+ hub).
    /// A nonuniformity (Δm, k at θ0) splits the cos/sin pair: rotating the angle origin to θ0
    /// (which leaves the axisymmetric part unchanged) puts Δm on u_θ of one member (shape A) and
    /// Δm, k on u_r of the other (shape B: n²Δm, n²k on V), each solved as its own real system.
    /// Labels as the shape classifier of `modes`: family 0 when the wheel or the cavity alone
    /// holds more than half of Σ M_ii x_i², else 1 if V·V_s ≥ 0 (belt and sidewall in phase), 2.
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
        let nf = n as f64;
        let f = c.f;
        // phase-changed 4×4 (ur, ut', usr, ust') as in `harmonic`, reduced by ur = −nV, usr = −nV_s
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
        let mut d = 2;
        // 0 ring, 1 wheel, 2 cavity (the classifier's energy groups)
        let mut extra = [0u8; 4];
        let e = &params.extensions;
        if crate::harmonic::wheel_present(params, opts) && n <= 1 {
            let wp = &params.wheel;
            let hub = e.hub_compliance.as_ref();
            if n == 0 {
                let rw = params.spring_radius_m();
                mm[d] = wp.inertia_kg_m2;
                kk[d][d] =
                    2.0 * PI * c.kt2 * rw * rw + hub.map_or(0.0, |h| h.rotational_nm_per_rad);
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
            extra[d] = 1;
            d += 1;
        }
        if let (Some(cav), true) = (e.cavity.as_ref(), n >= 1) {
            let r = params.geometry.belt_radius_m;
            let wc = nf * cav.speed_of_sound_mps / cav.radius_m;
            let mc = f * r * cav.modal_mass_kg_per_m;
            let kc = f * r * cav.coupling_n_per_m2;
            mm[d] = mc;
            kk[d][d] = mc * wc * wc + kc;
            // −k·a·u_r with u_r = −nV
            kk[0][d] = nf * kc;
            kk[d][0] = nf * kc;
            kk[0][0] += nf * nf * kc;
            extra[d] = 2;
            d += 1;
        }
        if spinning {
            return spinning_modes(&kk, &hh, &mm, &extra, d, n, omega, opts.frame, push);
        }
        // (Δm on V, Δk on V) per reported member
        let mut variants = [(0.0f64, 0.0f64); 2];
        let count = match (e.nonuniformity.as_ref(), n) {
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
        // Equal members (n = 1 without a spring, or Δm = k = 0) stay a degenerate doublet,
        // which `modes` reports once.
        let count = if count == 2 && variants[0] == variants[1] {
            1
        } else {
            count
        };
        let scale = {
            let kmax = kk.iter().flatten().fold(0.0f64, |s, v| s.max(v.abs()));
            let mmin = mm[..d].iter().fold(f64::INFINITY, |s, v| s.min(*v));
            (kmax / mmin).sqrt()
        };
        let mut found = [(0.0f64, 0u8, 0.0f64); 8];
        let mut len = 0;
        for &(dm, dk) in &variants[..count] {
            let mut mv = mm;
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
                    e[extra[i] as usize] += v[i][col] * v[i][col];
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
                    direction: 0,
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
    /// rotating frame; the fixed frame adds nΩ (D§6). `false` if K is not positive definite.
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
        let mut found = [(0.0f64, 0u8, 0i8, 0.0f64); 8];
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
                if wf > 0.0 { 1 } else { -1 },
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
    /// of V·V_s, by the rules of `classify`: family 0 when the cavity or the wheel alone holds
    /// more than half, else 1 (in phase, V·V_s ≥ 0) or 2.
    fn label(e: [f64; 3], in_phase: f64) -> (f64, u8) {
        let tot = e[0] + e[1] + e[2];
        let share = if tot > 0.0 { e[0] / tot } else { 1.0 };
        let family = if e[2] > 0.5 * tot || e[1] > 0.5 * tot {
            0
        } else if in_phase >= 0.0 {
            1
        } else {
            2
        };
        (share, family)
    }

    /// Cyclic Jacobi on the leading d×d of the symmetric `a`: on return the diagonal holds the
    /// eigenvalues and the columns of `v` the orthonormal eigenvectors. `false` on non-finite
    /// input or no convergence in 60 sweeps.
    fn jacobi<const N: usize>(a: &mut [[f64; N]; N], v: &mut [[f64; N]; N], d: usize) -> bool {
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
        let mut roots = [f64::NAN; 8];
        let count;
        if opts.inextensible {
            // u_r' = −n u_θ', u_sr' = −n u_sθ' in the phase-changed coordinates (D§5.4)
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
                let Some(ev) = sym_eigenvalues(&mut arr) else {
                    return false;
                };
                roots[0] = ev[0].max(0.0).sqrt();
                roots[1] = ev[1].max(0.0).sqrt();
                count = 2;
            } else {
                let mut r = [0.0; 4];
                let k2a = [[k2[(0, 0)], k2[(0, 1)]], [k2[(1, 0)], k2[(1, 1)]]];
                let h2a = [[h2[(0, 0)], h2[(0, 1)]], [h2[(1, 0)], h2[(1, 1)]]];
                if !lin_roots(&k2a, &h2a, &m2, &mut r) {
                    return false;
                }
                roots[..4].copy_from_slice(&r);
                count = 4;
            }
        } else if omega == 0.0 {
            let mut a = k;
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
            let Some(ev) = sym_eigenvalues(&mut arr) else {
                return false;
            };
            for i in 0..4 {
                roots[i] = ev[i].max(0.0).sqrt();
            }
            count = 4;
        } else {
            let mut ka = [[0.0f64; 4]; 4];
            let mut ha = [[0.0f64; 4]; 4];
            for i in 0..4 {
                for j in 0..4 {
                    ka[i][j] = k[(i, j)];
                    ha[i][j] = hm[(i, j)];
                }
            }
            if !lin_roots(&ka, &ha, &md, &mut roots) {
                return false;
            }
            count = 8;
        }
        let roots = &mut roots[..count];
        roots.sort_by(|a, b| a.abs().total_cmp(&b.abs()));
        let standing = omega == 0.0 || n == 0;
        let shift = if opts.frame == Frame::Fixed && n > 0 {
            nf * omega
        } else {
            0.0
        };
        let scale = (k.iter().fold(0.0f64, |s, v| s.max(v.abs())) / md[0].min(md[2])).sqrt()
            + nf * omega.abs();
        let start = out.len();
        let (mut fwd_rank, mut bwd_rank) = (0u8, 0u8);
        for &w in roots.iter() {
            if !w.is_finite() {
                return false;
            }
            let direction: i8 = if standing {
                if w <= 0.0 {
                    continue;
                }
                0
            } else if w > 0.0 {
                1
            } else {
                -1
            };
            let rank = if direction >= 0 {
                &mut fwd_rank
            } else {
                &mut bwd_rank
            };
            *rank += 1;
            let family = if *rank <= 2 { *rank } else { 0 };
            let wf = if standing { w } else { w + shift };
            if wf.abs() < 1e-6 * scale {
                continue;
            }
            let direction = if standing {
                0
            } else if wf > 0.0 {
                1
            } else {
                -1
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
}

#[cfg(test)]
#[allow(clippy::needless_range_loop)]
mod tests {
    use super::fast::sym_eigenvalues;
    use nalgebra::SMatrix;

    /// Fast path vs `modes` at one point; returns the number of modes compared.
    fn compare_one(
        p: &crate::params::TireParams,
        op: &crate::params::OperatingPoint,
        opts: &crate::harmonic::ModelOptions,
        ctx: &str,
    ) -> usize {
        use super::{ModeKey, StructuralMode, modes, structural_frequencies, structural_modes};
        let mut q = p.clone();
        q.damping.model = crate::params::DampingModel::None;
        let mut full = modes(&q, op, opts);
        let mut fast: Vec<ModeKey> = Vec::new();
        structural_frequencies(p, op, opts, &mut fast);
        let mut with_share: Vec<StructuralMode> = Vec::new();
        structural_modes(p, op, opts, &mut with_share);
        assert_eq!(full.len(), fast.len(), "{ctx}\n{full:?}\n{fast:?}");
        assert_eq!(fast.len(), with_share.len(), "{ctx}");
        // ties (n = 1 in the fixed frame: no split) may come in either order
        full.sort_by(|a, b| {
            (a.n, a.family, a.direction)
                .cmp(&(b.n, b.family, b.direction))
                .then(a.freq_hz.total_cmp(&b.freq_hz))
        });
        fast.sort_by(|a, b| {
            (a.n, a.family, a.direction)
                .cmp(&(b.n, b.family, b.direction))
                .then(a.freq_hz.total_cmp(&b.freq_hz))
        });
        with_share.sort_by(|a, b| {
            let (a, b) = (a.key, b.key);
            (a.n, a.family, a.direction)
                .cmp(&(b.n, b.family, b.direction))
                .then(a.freq_hz.total_cmp(&b.freq_hz))
        });
        // Independent reference at rest: nalgebra's real symmetric solver on L⁻¹KL⁻ᵀ of the
        // assembled block. Both are backward stable, so they agree to ~ε·(f_max/f)² (a stiff
        // hub or cavity mode sets f_max).
        let reference: Option<Vec<Vec<f64>>> = (op.speed_mps == 0.0).then(|| {
            (0..=opts.harmonics)
                .map(|n| {
                    let b = crate::harmonic::assemble(&q, op, opts, n);
                    let li = b.m.clone().cholesky().unwrap().l().try_inverse().unwrap();
                    let a = &li * &b.k * li.transpose();
                    let a = (&a + a.transpose()) * 0.5;
                    a.symmetric_eigen()
                        .eigenvalues
                        .iter()
                        .map(|l| l.max(0.0).sqrt() / (2.0 * std::f64::consts::PI))
                        .collect()
                })
                .collect()
        });
        for ((a, b), c) in full.iter().zip(&fast).zip(&with_share) {
            assert_eq!(
                (a.n, a.family, a.direction),
                (b.n, b.family, b.direction),
                "{ctx}: {} vs {b:?}",
                a.label
            );
            if let Some(reference) = &reference {
                let fmax = reference.iter().flatten().fold(0.0f64, |s, v| s.max(*v));
                let near = reference[b.n]
                    .iter()
                    .fold(f64::INFINITY, |s, r| s.min((r - b.freq_hz).abs()));
                let tol = 1e-12_f64.max(4.0 * f64::EPSILON * (fmax / b.freq_hz).powi(2));
                assert!(
                    near / b.freq_hz < tol,
                    "{ctx}: {b:?} vs reference {:?}",
                    reference[b.n]
                );
            }
            assert!(
                ((a.freq_hz - b.freq_hz) / a.freq_hz).abs() < 1e-9,
                "{ctx}: {} {} vs {b:?}",
                a.label,
                a.freq_hz
            );
            assert_eq!(c.key, *b, "{ctx}");
            // the share of `modes`' shape (the energy weights of its classifier)
            let block = crate::harmonic::assemble(&q, op, opts, a.n);
            let share = super::structural_share(&block, &a.shape);
            assert!(
                (c.structural_fraction - share).abs() < 1e-6,
                "{ctx}: {} share {} vs {share}",
                a.label,
                c.structural_fraction
            );
            if a.label.contains("cavity") || a.label.contains("wheel") {
                assert!(c.structural_fraction < 0.5, "{ctx}: {}", a.label);
            }
            assert!(
                (0.0..=1.0 + 1e-12).contains(&c.structural_fraction),
                "{ctx}"
            );
        }
        full.len()
    }

    /// The in-extensible fast path with extensions (cavity, hub compliance, free wheel,
    /// nonuniformity, their combinations and their neutral "enabled but off" points; at rest and
    /// spinning, rotating and fixed frame) gives the labels of `modes`, frequencies within 1e-9
    /// of `modes` (and at rest of an independent real symmetric solve of the assembled block),
    /// and a structural share that is 1 without extra DOFs and < 0.5 exactly for the modes
    /// `modes` labels wheel or cavity. (Extensible blocks with extensions, and a spinning
    /// nonuniformity, go through `block_modes` itself.)
    #[test]
    fn inextensible_static_fast_path_equals_modes_for_extensions() {
        use crate::harmonic::{Frame, ModelOptions, WheelBc};
        use crate::params::{OperatingPoint, TireParams};
        let sets: [&[(&str, f64)]; 9] = [
            &[("cav_k", 3e5), ("cav_R", 0.45), ("cav_m", 0.5)],
            &[("k_hub", 5e7), ("k_hub_rot", 2e6)],
            &[("nu_m", 2.0), ("nu_k", 4e5), ("nu_angle", 0.7)],
            &[("cav_k", 2e5), ("k_hub", 1e8), ("eta_s", 0.2)],
            &[("cav_k", 1e5), ("nu_m", 1.5), ("k_hub", 3e7)],
            &[("k_hub", 0.0), ("k_hub_rot", 0.0)],
            &[("AA2", 2e-6), ("cav_c", 300.0)],
            &[("nu_k", 3e5)],
            &[("nu_m", 0.0), ("cav_k", 0.0), ("k_hub", 1e11)],
        ];
        let mut checked = 0;
        for (case, set) in sets.iter().enumerate() {
            let mut p = TireParams::gl073a();
            for (s, v) in set.iter() {
                p.set_symbol(s, *v).unwrap();
            }
            for wheel in [WheelBc::Fixed, WheelBc::Free] {
                for (speed, frame) in [
                    (0.0, Frame::Rotating),
                    (60.0 / 3.6, Frame::Rotating),
                    (60.0 / 3.6, Frame::Fixed),
                ] {
                    let opts = ModelOptions {
                        inextensible: true,
                        wheel,
                        frame,
                        ..ModelOptions::default()
                    };
                    for pressure in [0.3e6, 0.8e6] {
                        let op = OperatingPoint {
                            pressure_pa: pressure,
                            speed_mps: speed,
                        };
                        let ctx = format!("case {case} {opts:?} p={pressure} v={speed}");
                        checked += compare_one(&p, &op, &opts, &ctx);
                    }
                }
            }
        }
        assert!(checked > 500, "{checked}");
    }

    #[test]
    fn tridiagonal_ql_matches_nalgebra_on_random_and_degenerate_matrices() {
        // deterministic pseudo-random symmetric 8×8 matrices, plus a doubly degenerate one
        let mut seed = 12345u64;
        let mut rnd = || {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((seed >> 11) as f64 / (1u64 << 53) as f64) - 0.5
        };
        for case in 0..20 {
            let mut a = [[0.0f64; 8]; 8];
            for i in 0..8 {
                for j in 0..=i {
                    let v = if case == 0 {
                        if i == j { (i / 2) as f64 } else { 0.0 }
                    } else {
                        rnd() * 10f64.powi((i % 4) as i32)
                    };
                    a[i][j] = v;
                    a[j][i] = v;
                }
            }
            let m = SMatrix::<f64, 8, 8>::from_fn(|i, j| a[i][j]);
            let mut want: Vec<f64> = m.symmetric_eigenvalues().iter().copied().collect();
            let mut got: Vec<f64> = sym_eigenvalues(&mut a).unwrap().to_vec();
            want.sort_by(f64::total_cmp);
            got.sort_by(f64::total_cmp);
            let scale = want.iter().fold(0.0f64, |s, v| s.max(v.abs()));
            for (g, w) in got.iter().zip(want.iter()) {
                assert!(
                    (g - w).abs() <= 1e-12 * scale,
                    "case {case}: {got:?} vs {want:?}"
                );
            }
        }
        let mut bad = [[f64::NAN, 1.0], [1.0, 0.0]];
        assert!(sym_eigenvalues(&mut bad).is_none());
    }
}
