//! Eigen-analysis per harmonic: frequencies, damping ratios, complex shapes and labels.
//!
//! Method. Axisymmetric blocks (no nonuniformity) have every 2×2 sub-block of the form αI + βJ,
//! so harmonic n ≥ 1 is solved in complex form z = q_c + i·q_s (αI + βJ ↦ α − iβ), halving the
//! size. A root λ with Im λ > 0 is then a wave ∝ cos(nθ − ωt), i.e. **forward** (travelling with
//! +θ, the spin direction, MODEL.md §4); Im λ < 0 is backward. At Ω = 0 both signs are the same standing
//! doublet and are reported once ([`Direction::Standing`]). Directions are those of the block's frame: in
//! the fixed frame λ̃ = λ + inΩ (exact, MODEL.md §6), so a rotating-frame backward wave slower than nΩ
//! travels forward in space and is reported as forward there. n = 0, and blocks broken by the nonuniformity
//! extension, are solved in real form (standing).
//! [`modes`] uses the complex state-space form and a Schur decomposition (handles damping,
//! fixed frame, wheel free). [`structural_frequencies`] (fitter fast path, undamped) uses the
//! Hermitian-definite linearisation of the gyroscopic problem when K ≻ 0 and falls back to
//! `modes` otherwise.
//!
//! Reported frequency f = |λ|/2π (undamped natural frequency for modal damping at Ω = 0), damping
//! ratio ζ = −Re λ/|λ|. Rigid-body (zero) modes, |λ| below 1e-6 of the block's frequency scale,
//! are **skipped**.
//!
//! Labels: [`Family::Other`] if more than half of the kinetic energy is in wheel or cavity coordinates
//! (label "wheel"/"cavity"), or if the mode is mainly extensional (|u_r + u_θ'|² large: the
//! ring-stretching modes of the extensible model, label "extensional"); otherwise
//! [`Family::InPhase`] if belt and sidewall move in phase (Re⟨u_belt, u_side⟩ ≥ 0, Eq. 40 with
//! corrected signs) and [`Family::AntiPhase`] if not.

use crate::error::ModelError;
use crate::harmonic::{Frame, HarmonicBlock, ModelOptions, assemble};
use crate::mode_class::{Direction, Family};
use crate::params::{OperatingPoint, TireParams};
use nalgebra::{DMatrix, DVector};
use num_complex::Complex;

type C64 = Complex<f64>;

/// One mode of one harmonic.
#[derive(Debug, Clone, PartialEq)]
pub struct Mode {
    /// Harmonic number n.
    pub n: usize,
    /// Belt and sidewall in phase or in anti-phase; [`Family::Other`] for a wheel, cavity or
    /// extensional mode.
    pub family: Family,
    /// Standing (Ω = 0, n = 0, or symmetry broken), forward (with +θ) or backward, in the
    /// block's frame.
    pub direction: Direction,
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
    pub family: Family,
    /// Direction as in [`Mode`].
    pub direction: Direction,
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
    // Fixed frame, complex form: undo the exact transformation of MODEL.md §6 (D_n ↦ d = −in), solve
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
        let direction = if standing {
            if lam.im <= 0.0 {
                continue;
            }
            Direction::Standing
        } else if lam.im > 0.0 {
            Direction::Forward
        } else {
            Direction::Backward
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
            Direction::Forward => " fwd",
            Direction::Backward => " bwd",
            Direction::Standing => "",
        };
        let label = match kind {
            Some(k) => format!("n{n} {k}{dir_s}"),
            None => format!("n{n} f{}{dir_s}", family.code()),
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
    if !dim.is_multiple_of(2) {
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

mod classify;
mod fast;
mod structural;

pub(crate) use classify::classify;
pub use structural::{StructuralMode, structural_frequencies, structural_modes};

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
            let share = super::structural::structural_share(&block, &a.shape);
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

    /// d×d symmetric test matrices: a doubly degenerate diagonal one and pseudo-random ones
    /// with rows scaled over four decades (as the stiff wheel/cavity rows are).
    fn symmetric_cases(d: usize) -> Vec<[[f64; 8]; 8]> {
        let mut seed = 987654321u64 + d as u64;
        let mut rnd = || {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((seed >> 11) as f64 / (1u64 << 53) as f64) - 0.5
        };
        (0..12)
            .map(|case| {
                let mut a = [[0.0f64; 8]; 8];
                for i in 0..d {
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
                a
            })
            .collect()
    }

    /// Eigenvalues of the leading d×d by the hand-written tridiagonal QL (an independent
    /// formulation), ascending.
    fn ql_eigenvalues(a: &[[f64; 8]; 8], d: usize) -> Vec<f64> {
        fn sized<const D: usize>(a: &[[f64; 8]; 8]) -> Vec<f64> {
            let mut m = [[0.0f64; D]; D];
            for i in 0..D {
                m[i].copy_from_slice(&a[i][..D]);
            }
            sym_eigenvalues(&mut m).unwrap().to_vec()
        }
        let mut ev = match d {
            2 => sized::<2>(a),
            3 => sized::<3>(a),
            4 => sized::<4>(a),
            5 => sized::<5>(a),
            6 => sized::<6>(a),
            7 => sized::<7>(a),
            _ => sized::<8>(a),
        };
        ev.sort_by(f64::total_cmp);
        ev
    }

    /// Cyclic Jacobi's eigenpairs of the leading d×d (inside 4×4 and 8×8 storage, as the fast
    /// path calls it) satisfy ‖Av − λv‖ ≤ 1e-13‖A‖ and VᵀV = I to 1e-13, and their eigenvalues equal
    /// the tridiagonal QL's to 1e-12‖A‖. A backward-stable solver of an n ≤ 8 matrix leaves
    /// residuals of a few n·ε‖A‖ ≈ 1e-15‖A‖ (and eigenvalue errors of the same size, the
    /// matrices being symmetric), so both bounds hold with a wide margin yet fail for any
    /// wrong pair. Non-finite input is refused.
    #[test]
    fn jacobi_leading_block_eigenpairs_have_small_residuals() {
        use super::fast::jacobi;
        fn check<const N: usize>(full: &[[f64; 8]; 8], d: usize, ctx: &str) {
            let mut a = [[0.0f64; N]; N];
            for i in 0..d {
                a[i].copy_from_slice(&full[i][..N]);
            }
            let orig = a;
            let mut v = [[0.0f64; N]; N];
            assert!(jacobi(&mut a, &mut v, d), "{ctx}");
            let norm = (0..d)
                .map(|i| (0..d).map(|j| orig[i][j].abs()).sum::<f64>())
                .fold(0.0f64, f64::max)
                .max(f64::MIN_POSITIVE);
            let mut lams: Vec<f64> = (0..d).map(|i| a[i][i]).collect();
            for col in 0..d {
                for i in 0..d {
                    let av: f64 = (0..d).map(|j| orig[i][j] * v[j][col]).sum();
                    let r = (av - lams[col] * v[i][col]).abs();
                    assert!(r <= 1e-13 * norm, "{ctx}: residual {r:e} col {col}");
                }
                for other in 0..d {
                    let dot: f64 = (0..d).map(|i| v[i][col] * v[i][other]).sum();
                    let want = if col == other { 1.0 } else { 0.0 };
                    assert!(
                        (dot - want).abs() <= 1e-13,
                        "{ctx}: VᵀV[{col}][{other}] = {dot}"
                    );
                }
            }
            lams.sort_by(f64::total_cmp);
            let want = ql_eigenvalues(full, d);
            for (g, w) in lams.iter().zip(&want) {
                assert!((g - w).abs() <= 1e-12 * norm, "{ctx}: {lams:?} vs {want:?}");
            }
        }
        for d in 2..=8 {
            for (case, full) in symmetric_cases(d).iter().enumerate() {
                let ctx = format!("d = {d}, case {case}");
                if d <= 4 {
                    check::<4>(full, d, &ctx);
                }
                check::<8>(full, d, &ctx);
            }
        }
        let mut bad = [[1.0, f64::NAN], [f64::NAN, 0.0]];
        let mut v = [[0.0f64; 2]; 2];
        assert!(!jacobi(&mut bad, &mut v, 2));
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
