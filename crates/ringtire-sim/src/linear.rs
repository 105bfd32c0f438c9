//! Exact discretisation of one linear block `M q̈ + (G + C) q̇ + K q = f(t)` (MODEL.md §6, fixed frame).
//!
//! State `x = [q; q̇]`, `ẋ = A x + B f` with `A = [[0, I], [−M⁻¹K, −M⁻¹(G+C)]]`, `B = [0; M⁻¹]`.
//! Over a step h with the input `f(t) = f0 + (t/h)(f1 − f0)`:
//! `x(h) = Φ x0 + Γ0 f0 + Γ1 (f1 − f0)/h` with `Φ = e^{Ah}`, `Γ0 = ∫₀ʰ e^{As} ds B`,
//! `Γ1 = ∫₀ʰ e^{As}(h − s) ds B`, all read off one augmented exponential (Van Loan 1978):
//! `exp([[A, B, 0], [0, 0, I], [0, 0, 0]] h) = [[Φ, Γ0, Γ1], [0, I, hI], [0, 0, I]]`.
//! The free response is exact up to round-off for any h, so no step-size stability limit exists.

use crate::expm::{ExpmError, ExpmScratch, expm};
use crate::kern::Aligned;
use nalgebra::DMatrix;

/// Continuous-time block in first-order form, stored dense row-major.
#[derive(Clone, Debug)]
pub struct ContinuousBlock {
    /// Number of generalised coordinates d; the state has 2d entries.
    pub d: usize,
    /// A (2d × 2d).
    pub a: Vec<f64>,
    /// B (2d × d).
    pub b: Vec<f64>,
}

impl ContinuousBlock {
    /// Build from M, G + C (velocity matrix) and K. Fails if M is singular.
    pub fn new(m: &DMatrix<f64>, gc: &DMatrix<f64>, k: &DMatrix<f64>) -> Option<Self> {
        let d = m.nrows();
        let minv = m.clone().try_inverse()?;
        let mk = &minv * k;
        let mg = &minv * gc;
        let s = 2 * d;
        let mut a = vec![0.0; s * s];
        let mut b = vec![0.0; s * d];
        for i in 0..d {
            a[i * s + d + i] = 1.0;
            for j in 0..d {
                a[(d + i) * s + j] = -mk[(i, j)];
                a[(d + i) * s + d + j] = -mg[(i, j)];
                b[(d + i) * d + j] = minv[(i, j)];
            }
        }
        Some(Self { d, a, b })
    }

    /// ẋ = A x + B f, written into `dx`.
    #[inline]
    pub fn rhs(&self, x: &[f64], f: &[f64], dx: &mut [f64]) {
        let d = self.d;
        let s = 2 * d;
        // upper half: q̇
        dx[..d].copy_from_slice(&x[d..s]);
        for i in d..s {
            let row = &self.a[i * s..(i + 1) * s];
            let brow = &self.b[i * d..(i + 1) * d];
            dx[i] = dot4(row, &x[..s]) + dot4(brow, &f[..d]);
        }
    }

    /// Row i ≥ d of ẋ = A x + B f (an acceleration).
    #[inline(always)]
    pub fn rhs_row(&self, i: usize, x: &[f64], f: &[f64]) -> f64 {
        let (d, s) = (self.d, 2 * self.d);
        dot4(&self.a[i * s..(i + 1) * s], &x[..s]) + dot4(&self.b[i * d..(i + 1) * d], &f[..d])
    }

    /// Largest |eigenvalue| bound of A (its ∞-norm), used to size explicit reference steps.
    pub fn norm_inf(&self) -> f64 {
        let s = 2 * self.d;
        (0..s)
            .map(|i| {
                self.a[i * s..(i + 1) * s]
                    .iter()
                    .map(|x| x.abs())
                    .sum::<f64>()
            })
            .fold(0.0, f64::max)
    }
}

/// Dot product with four independent partial sums (breaks the add-latency chain). Always
/// inlined and written on exact chunks (no bounds checks); same summation order as the plain
/// loop `s_{k mod 4} += a_k b_k`, tail into s_0, result (s0 + s1) + (s2 + s3).
#[inline(always)]
pub fn dot4(a: &[f64], b: &[f64]) -> f64 {
    let n = a.len().min(b.len());
    let (a, b) = (&a[..n], &b[..n]);
    let (ca, cb) = (a.chunks_exact(4), b.chunks_exact(4));
    let (ra, rb) = (ca.remainder(), cb.remainder());
    let (mut s0, mut s1, mut s2, mut s3) = (0.0, 0.0, 0.0, 0.0);
    for (x, y) in ca.zip(cb) {
        s0 += x[0] * y[0];
        s1 += x[1] * y[1];
        s2 += x[2] * y[2];
        s3 += x[3] * y[3];
    }
    for (x, y) in ra.iter().zip(rb) {
        s0 += x * y;
    }
    (s0 + s1) + (s2 + s3)
}

/// Discrete step matrices of one block for one step size.
#[derive(Clone, Debug)]
pub struct DiscreteBlock {
    /// d (coordinates).
    pub d: usize,
    /// Step size h (s) these matrices belong to.
    pub h: f64,
    /// Φ (2d × 2d) row-major.
    pub phi: Vec<f64>,
    /// Γ0 (2d × d).
    pub gam0: Vec<f64>,
    /// Γ1 (2d × d) (first-order hold term).
    pub gam1: Vec<f64>,
    /// Φ, Γ0, Γ1 stored by columns (transposed), for the vectorisable column-axpy step.
    phit: Vec<f64>,
    g0t: Vec<f64>,
    g1t: Vec<f64>,
}

impl DiscreteBlock {
    /// Zero-sized holder, filled by [`DiscreteBlock::compute`].
    pub fn with_dim(d: usize) -> Self {
        let s = 2 * d;
        Self {
            d,
            h: f64::NAN,
            phi: vec![0.0; s * s],
            gam0: vec![0.0; s * d],
            gam1: vec![0.0; s * d],
            phit: vec![0.0; s * s],
            g0t: vec![0.0; s * d],
            g1t: vec![0.0; s * d],
        }
    }

    /// Scratch dimension needed by [`DiscreteBlock::compute`]: 2d + 2d (augmented matrix).
    pub fn aug_dim(d: usize) -> usize {
        4 * d
    }

    /// Fill Φ, Γ0, Γ1 for step `h` via the augmented exponential. `aug` must hold
    /// `(4d)²` entries; no allocation.
    pub fn compute(
        &mut self,
        cb: &ContinuousBlock,
        h: f64,
        aug: &mut [f64],
        scratch: &mut ExpmScratch,
    ) -> Result<(), ExpmError> {
        let d = cb.d;
        let s = 2 * d;
        let na = s + 2 * d;
        let aug = &mut aug[..na * na];
        aug.fill(0.0);
        // Balance: work with x' = [q; q̇/σ], σ = sqrt(‖M⁻¹K‖∞), so that the stiff membrane terms
        // (EA/R ≫ EI/R³) do not inflate the norm and the number of squarings (Higham's
        // over-scaling); undone exactly below.
        let mut sig: f64 = 0.0;
        for i in d..s {
            sig = sig.max(cb.a[i * s..i * s + d].iter().map(|v| v.abs()).sum::<f64>());
        }
        let sig = if sig > 0.0 { sig.sqrt() } else { 1.0 };
        for i in 0..s {
            let si = if i < d { 1.0 } else { 1.0 / sig };
            for j in 0..s {
                let sj = if j < d { 1.0 } else { sig };
                aug[i * na + j] = cb.a[i * s + j] * h * si * sj;
            }
            for j in 0..d {
                aug[i * na + s + j] = cb.b[i * d + j] * h * si;
            }
        }
        for i in 0..d {
            aug[(s + i) * na + s + d + i] = h;
        }
        expm(na, aug, scratch)?;
        for i in 0..s {
            let si = if i < d { 1.0 } else { sig };
            for j in 0..s {
                let sj = if j < d { 1.0 } else { 1.0 / sig };
                self.phi[i * s + j] = aug[i * na + j] * si * sj;
            }
            for j in 0..d {
                self.gam0[i * d + j] = aug[i * na + s + j] * si;
                self.gam1[i * d + j] = aug[i * na + s + d + j] * si;
            }
        }
        for i in 0..s {
            for j in 0..s {
                self.phit[j * s + i] = self.phi[i * s + j];
            }
            for j in 0..d {
                self.g0t[j * s + i] = self.gam0[i * d + j];
                self.g1t[j * s + i] = self.gam1[i * d + j];
            }
        }
        self.h = h;
        Ok(())
    }

    /// `out = Φ x + Γ0 f0 (+ Γ1 (f1 − f0)/h)`; only the first `ncol` input columns are used
    /// (the rest of `f` must be zero). `f1 = None` is a zero-order hold.
    #[inline]
    pub fn step(&self, x: &[f64], f0: &[f64], f1: Option<&[f64]>, ncol: usize, out: &mut [f64]) {
        // Column axpy form: independent lanes per row, so the compiler vectorises it (a row-dot
        // form is bound by the latency of one serial accumulation).
        let d = self.d;
        let s = 2 * d;
        let out = &mut out[..s];
        out.fill(0.0);
        for j in 0..s {
            let xj = x[j];
            let col = &self.phit[j * s..(j + 1) * s];
            for (o, c) in out.iter_mut().zip(col) {
                *o += c * xj;
            }
        }
        for j in 0..ncol {
            let mut fj = f0[j];
            if fj == 0.0 && f1.is_none() {
                continue;
            }
            let col = &self.g0t[j * s..(j + 1) * s];
            for (o, c) in out.iter_mut().zip(col) {
                *o += c * fj;
            }
            if let Some(f1) = f1 {
                fj = (f1[j] - f0[j]) / self.h;
                let col = &self.g1t[j * s..(j + 1) * s];
                for (o, c) in out.iter_mut().zip(col) {
                    *o += c * fj;
                }
            }
        }
    }
}

/// Classical RK4 on the same continuous block: the independent reference integrator.
/// `f(t)` is evaluated at t, t + h/2, t + h. Scratch `k` needs 5·2d entries.
pub fn rk4_step<F: Fn(f64, &mut [f64])>(
    cb: &ContinuousBlock,
    x: &mut [f64],
    t: f64,
    h: f64,
    force: F,
    fbuf: &mut [f64],
    k: &mut [f64],
) {
    let s = 2 * cb.d;
    let (k1, rest) = k.split_at_mut(s);
    let (k2, rest) = rest.split_at_mut(s);
    let (k3, rest) = rest.split_at_mut(s);
    let (k4, tmp) = rest.split_at_mut(s);
    force(t, fbuf);
    cb.rhs(x, fbuf, k1);
    for i in 0..s {
        tmp[i] = x[i] + 0.5 * h * k1[i];
    }
    force(t + 0.5 * h, fbuf);
    cb.rhs(&tmp[..s], fbuf, k2);
    for i in 0..s {
        tmp[i] = x[i] + 0.5 * h * k2[i];
    }
    cb.rhs(&tmp[..s], fbuf, k3);
    for i in 0..s {
        tmp[i] = x[i] + h * k3[i];
    }
    force(t + h, fbuf);
    cb.rhs(&tmp[..s], fbuf, k4);
    for i in 0..s {
        x[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
    }
}

/// Exact quadratic integral over one free step: returns `W` (2d × 2d) with
/// `∫₀ʰ x(t)ᵀ Q x(t) dt = x0ᵀ W x0` for `ẋ = A x` (Van Loan 1978:
/// `exp([[−Aᵀ, Q], [0, A]] h) = [[F11, F12], [0, F22]]`, `W = F22ᵀ F12`).
/// Used for the exact dissipated work `∫ q̇ᵀ C q̇ dt` (`Q = [[0, 0], [0, C]]`).
pub fn quadratic_integral(cb: &ContinuousBlock, q: &[f64], h: f64) -> Result<Vec<f64>, ExpmError> {
    let s = 2 * cb.d;
    let n = 2 * s;
    let mut e = vec![0.0; n * n];
    for i in 0..s {
        for j in 0..s {
            e[i * n + j] = -cb.a[j * s + i] * h;
            e[i * n + s + j] = q[i * s + j] * h;
            e[(s + i) * n + s + j] = cb.a[i * s + j] * h;
        }
    }
    let mut scr = ExpmScratch::new(n);
    expm(n, &mut e, &mut scr)?;
    let mut w = vec![0.0; s * s];
    for i in 0..s {
        for j in 0..s {
            let mut v = 0.0;
            for k in 0..s {
                // F22ᵀ[i,k] = F22[k,i]
                v += e[(s + k) * n + s + i] * e[k * n + s + j];
            }
            w[i * s + j] = v;
        }
    }
    Ok(w)
}

/// Modal (real block-diagonal) form of one block's exact zero-order-hold step.
///
/// `A = V Λ V⁻¹` with the complex-conjugate eigenpairs `α ± iβ` written as real 2×2 blocks
/// `[[α, β], [−β, α]]` on the columns `[Re v, Im v]` (real eigenvalues are paired as diagonal
/// 2×2 blocks). In modal coordinates `z = V⁻¹ x` the step is
/// `z ← E z + (V⁻¹ Γ0) f` with `E = blockdiag(e^{αh} [[cos βh, sin βh], [−sin βh, cos βh]])`:
/// 6 flops per pair instead of 4s per pair for the dense Φ. Same physics as
/// [`DiscreteBlock::step`] (Φ = V E V⁻¹); the construction is checked against the dense Φ entry
/// by entry and refused (`None`) when the block is defective or V ill-conditioned (e.g. the
/// rigid-body modes of a free wheel), in which case the caller keeps the dense step.
#[derive(Clone, Debug)]
pub struct ModalBlock {
    /// State dimension s = 2d.
    pub s: usize,
    /// Input columns used.
    pub ncol: usize,
    /// V (s × s, row-major): x = V z.
    pub v: Vec<f64>,
    /// V by columns (`vc[k·s + i] = V[i][k]`), for the vector form of x = V z.
    vc: Aligned,
    /// V⁻¹ (s × s, row-major).
    pub vinv: Vec<f64>,
    /// Per 2×2 pair p: E entries [e00, e01, e10, e11].
    e: Vec<[f64; 4]>,
    /// E as two diagonals for the vector step: `(E z)_i = ea_i z_i + eb_i z_{i xor 1}`.
    ea: Aligned,
    eb: Aligned,
    /// V⁻¹ Γ0 stored by columns (ncol columns of length s).
    g0t: Aligned,
}

impl ModalBlock {
    /// Build from the continuous block and its exact discrete step (same h), using only the
    /// first `ncol` input columns. `mk` = (M, K) of the block, used to work in energy
    /// coordinates; `None` if the eigenbasis does not reproduce Φ to 1e-11.
    pub fn new(
        cb: &ContinuousBlock,
        disc: &DiscreteBlock,
        ncol: usize,
        mk: Option<(&DMatrix<f64>, &DMatrix<f64>)>,
    ) -> Option<Self> {
        use nalgebra::Complex;
        let s = 2 * cb.d;
        let h = disc.h;
        let (smat, sinv) = Self::balancing(cb, mk);
        let af = DMatrix::from_row_slice(s, s, &cb.a);
        let a = &sinv * af * &smat;
        let ac = a.map(|x| Complex::new(x, 0.0));
        let (t, vc, small) = Self::complex_eigenvectors(ac)?;
        let (v, e) = Self::real_basis(&t, &vc, small, h)?;
        let vinv = v.clone().try_inverse()?;
        if !Self::reproduces_phi(&v, &vinv, &e, &smat, &sinv, disc) {
            return None;
        }
        // back to the physical state: V = S V', V⁻¹ = V'⁻¹ S⁻¹
        let v = &smat * v;
        let vinv = vinv * &sinv;
        let g0 = DMatrix::from_row_slice(s, cb.d, &disc.gam0);
        let g0m = &vinv * g0;
        let mut g0t = vec![0.0; s * ncol];
        for j in 0..ncol {
            for i in 0..s {
                g0t[j * s + i] = g0m[(i, j)];
            }
        }
        Some(Self {
            s,
            ncol,
            v: v.transpose().as_slice().to_vec(),
            vc: Aligned::from_slice(v.as_slice()),
            vinv: vinv.transpose().as_slice().to_vec(),
            ea: Aligned::from_slice(&e.iter().flat_map(|e| [e[0], e[3]]).collect::<Vec<_>>()),
            eb: Aligned::from_slice(&e.iter().flat_map(|e| [e[1], e[2]]).collect::<Vec<_>>()),
            e,
            g0t: Aligned::from_slice(&g0t),
        })
    }

    /// The balancing S (and S⁻¹) of the state, x = S y.
    fn balancing(
        cb: &ContinuousBlock,
        mk: Option<(&DMatrix<f64>, &DMatrix<f64>)>,
    ) -> (DMatrix<f64>, DMatrix<f64>) {
        let s = 2 * cb.d;
        let d = cb.d;
        // Energy coordinates x = S y, q = L_K⁻ᵀ y₁, q̇ = L_M⁻ᵀ y₂ (K_sym = L_K L_Kᵀ, M = L_M L_Mᵀ):
        // there the undamped gyroscopic A is skew-symmetric, so its eigenvectors are orthonormal
        // and V well conditioned (cond ≈ 1 instead of ~1e3 for a plain q/q̇ scaling). Fallback if
        // K is not positive definite: x' = [q; q̇/σ] as in `DiscreteBlock::compute`.
        let mut smat = DMatrix::<f64>::zeros(s, s);
        let mut sinv = DMatrix::<f64>::zeros(s, s);
        let energy = mk.and_then(|(m, k)| {
            let ks = (k + k.transpose()) * 0.5;
            let lk = ks.cholesky()?.l();
            let lm = m.clone().cholesky()?.l();
            let lkti = lk.transpose().try_inverse()?;
            let lmti = lm.transpose().try_inverse()?;
            Some((lk.transpose(), lkti, lm.transpose(), lmti))
        });
        match energy {
            Some((lkt, lkti, lmt, lmti)) => {
                smat.view_mut((0, 0), (d, d)).copy_from(&lkti);
                smat.view_mut((d, d), (d, d)).copy_from(&lmti);
                sinv.view_mut((0, 0), (d, d)).copy_from(&lkt);
                sinv.view_mut((d, d), (d, d)).copy_from(&lmt);
            }
            None => {
                let mut sig: f64 = 0.0;
                for i in d..s {
                    sig = sig.max(cb.a[i * s..i * s + d].iter().map(|v| v.abs()).sum::<f64>());
                }
                let sig = if sig > 0.0 { sig.sqrt() } else { 1.0 };
                for i in 0..s {
                    let si = if i < d { 1.0 } else { sig };
                    smat[(i, i)] = si;
                    sinv[(i, i)] = 1.0 / si;
                }
            }
        }
        (smat, sinv)
    }

    /// Schur form T of the (balanced) A and the complex eigenvectors Q·Y of A, Y those of T;
    /// `small` is the magnitude below which T's entries count as 0.
    #[allow(clippy::type_complexity)]
    fn complex_eigenvectors(
        ac: DMatrix<nalgebra::Complex<f64>>,
    ) -> Option<(
        DMatrix<nalgebra::Complex<f64>>,
        DMatrix<nalgebra::Complex<f64>>,
        f64,
    )> {
        use nalgebra::Complex;
        let s = ac.nrows();
        let (q, t) = nalgebra::Schur::try_new(ac, 1e-15, 10_000)?.unpack();
        let tn = t.iter().map(|z| z.norm()).fold(0.0, f64::max);
        let small = 1e-14 * tn.max(f64::MIN_POSITIVE);
        // eigenvectors of the triangular T by back substitution (LAPACK trevc style)
        let mut y = nalgebra::DMatrix::<Complex<f64>>::zeros(s, s);
        for k in 0..s {
            let lk = t[(k, k)];
            y[(k, k)] = Complex::new(1.0, 0.0);
            for i in (0..k).rev() {
                let mut acc = Complex::new(0.0, 0.0);
                for j in i + 1..=k {
                    acc += t[(i, j)] * y[(j, k)];
                }
                let mut den = t[(i, i)] - lk;
                if den.norm() < small {
                    den = Complex::new(small, 0.0);
                }
                y[(i, k)] = -acc / den;
            }
        }
        let vc = &q * &y;
        Some((t, vc, small))
    }

    /// The real modal basis V (columns [Re v, Im v] per conjugate pair, then the real
    /// eigenvalues in consecutive pairs) and the 2×2 step blocks E over h; `None` when the
    /// eigenvalues do not fill the columns in pairs.
    #[allow(clippy::type_complexity)]
    fn real_basis(
        t: &DMatrix<nalgebra::Complex<f64>>,
        vc: &DMatrix<nalgebra::Complex<f64>>,
        small: f64,
        h: f64,
    ) -> Option<(DMatrix<f64>, Vec<[f64; 4]>)> {
        let s = t.nrows();
        let mut v = DMatrix::<f64>::zeros(s, s);
        let mut e = Vec::with_capacity(s / 2);
        let mut reals: Vec<(usize, f64)> = Vec::new();
        let mut col = 0;
        for k in 0..s {
            let l = t[(k, k)];
            let tol = 1e-9 * l.norm().max(small);
            let vk = vc.column(k);
            if l.im > tol {
                if col + 2 > s {
                    return None;
                }
                let nrm = vk.iter().map(|z| z.norm_sqr()).sum::<f64>().sqrt();
                for i in 0..s {
                    v[(i, col)] = vk[i].re / nrm;
                    v[(i, col + 1)] = vk[i].im / nrm;
                }
                let (sn, cs) = (l.im * h).sin_cos();
                // A conservative (gyroscopic) block has purely imaginary eigenvalues; a real part
                // at round-off level (|α| ≤ 1e-12|λ|, i.e. ζ ≤ 1e-12) is taken as exactly 0 so
                // that the step conserves energy over long runs.
                let re = if l.re.abs() <= 1e-12 * l.norm() {
                    0.0
                } else {
                    l.re
                };
                let g = (re * h).exp();
                e.push([g * cs, g * sn, -g * sn, g * cs]);
                col += 2;
            } else if l.im.abs() <= tol {
                // real eigenvalue: remove the arbitrary complex phase of its eigenvector
                let (imax, _) = vk.iter().enumerate().fold((0, 0.0), |b, (i, z)| {
                    if z.norm() > b.1 { (i, z.norm()) } else { b }
                });
                let ph = vk[imax] / vk[imax].norm();
                let nrm = vk.iter().map(|z| z.norm_sqr()).sum::<f64>().sqrt();
                if col >= s {
                    return None;
                }
                for i in 0..s {
                    v[(i, col)] = (vk[i] / ph).re / nrm;
                }
                reals.push((col, l.re));
                col += 1;
            }
        }
        if col != s || !reals.len().is_multiple_of(2) {
            return None;
        }
        // real eigenvalues must sit in consecutive column pairs: move them to the end
        if !reals.is_empty() {
            let npairs_c = e.len();
            let mut order: Vec<usize> = Vec::with_capacity(s);
            let rset: Vec<usize> = reals.iter().map(|r| r.0).collect();
            order.extend((0..s).filter(|c| !rset.contains(c)));
            order.extend(rset.iter().copied());
            debug_assert_eq!(order.len(), 2 * npairs_c + reals.len());
            v = DMatrix::from_fn(s, s, |i, j| v[(i, order[j])]);
            for p in reals.chunks(2) {
                e.push([(p[0].1 * h).exp(), 0.0, 0.0, (p[1].1 * h).exp()]);
            }
        }
        Some((v, e))
    }

    /// Whether V E V⁻¹ reproduces the dense Φ of `disc` (balanced by S) to 1e-11.
    fn reproduces_phi(
        v: &DMatrix<f64>,
        vinv: &DMatrix<f64>,
        e: &[[f64; 4]],
        smat: &DMatrix<f64>,
        sinv: &DMatrix<f64>,
        disc: &DiscreteBlock,
    ) -> bool {
        let s = v.nrows();
        // check V E V⁻¹ = Φ entry by entry, scaled by the row and column magnitudes of Φ
        let mut ev = DMatrix::<f64>::zeros(s, s);
        for (p, ep) in e.iter().enumerate() {
            let (i, j) = (2 * p, 2 * p + 1);
            ev[(i, i)] = ep[0];
            ev[(i, j)] = ep[1];
            ev[(j, i)] = ep[2];
            ev[(j, j)] = ep[3];
        }
        // check V' E V'⁻¹ = Φ' = S⁻¹ Φ S (balanced, entries O(1)) entry by entry
        let phim = v * ev * vinv;
        let phis = sinv * DMatrix::from_row_slice(s, s, &disc.phi) * smat;
        let scale = phis.abs().max();
        let err = (&phim - &phis).abs().max();
        !(err.is_nan() || err > 1e-11 * scale)
    }

    /// `out = E z + (V⁻¹ Γ0) f` (zero-order hold), first `ncol` entries of `f`.
    #[inline]
    pub fn step(&self, z: &[f64], f: &[f64], out: &mut [f64]) {
        self.step_k::<false>(z, f, out);
    }

    /// [`ModalBlock::step`], fused multiply-add when `F` (see [`crate::kern`]). The common
    /// sizes (s = 8, 16) run with the state in registers.
    #[inline(always)]
    pub(crate) fn step_k<const F: bool>(&self, z: &[f64], f: &[f64], out: &mut [f64]) {
        match self.s {
            16 => self.step_n::<F, 16>(z, f, out),
            8 => self.step_n::<F, 8>(z, f, out),
            _ => self.step_any::<F>(z, f, out),
        }
    }

    /// [`ModalBlock::step_k`] overwriting z (the new state is built in registers): halves the
    /// state's share of the cache footprint of a sub-step. Needs s ≤ 32 (16 coordinates).
    #[inline(always)]
    pub(crate) fn step_inplace_k<const F: bool>(&self, z: &mut [f64], f: &[f64]) {
        match self.s {
            16 => {
                let mut o = [0.0; 16];
                self.step_n::<F, 16>(z, f, &mut o);
                z[..16].copy_from_slice(&o);
            }
            8 => {
                let mut o = [0.0; 8];
                self.step_n::<F, 8>(z, f, &mut o);
                z[..8].copy_from_slice(&o);
            }
            // in place (no copy back: a memcpy call for a variable length)
            _ => self.step_any_inplace::<F>(z, f),
        }
    }

    #[inline(always)]
    fn step_n<const F: bool, const S: usize>(&self, z: &[f64], f: &[f64], out: &mut [f64]) {
        use crate::kern::mla;
        let (ea, eb, z) = (&self.ea.get()[..S], &self.eb.get()[..S], &z[..S]);
        let mut o = [0.0; S];
        for i in 0..S {
            o[i] = mla::<F>(ea[i], z[i], eb[i] * z[i ^ 1]);
        }
        // odd input columns into a second sum: halves the FMA latency chain
        let mut o2 = [0.0; S];
        let (mut g2, mut f2) = (
            self.g0t.get().chunks_exact(2 * S),
            f[..self.ncol].chunks_exact(2),
        );
        for (col, ff) in (&mut g2).zip(&mut f2) {
            for i in 0..S {
                o[i] = mla::<F>(col[i], ff[0], o[i]);
                o2[i] = mla::<F>(col[S + i], ff[1], o2[i]);
            }
        }
        if let [fl] = f2.remainder() {
            let col = g2.remainder();
            for i in 0..S {
                o[i] = mla::<F>(col[i], *fl, o[i]);
            }
        }
        for i in 0..S {
            o[i] += o2[i];
        }
        out[..S].copy_from_slice(&o);
    }

    /// [`Self::step_any`] in place, same operations.
    #[inline(always)]
    fn step_any_inplace<const F: bool>(&self, z: &mut [f64], f: &[f64]) {
        use crate::kern::mla;
        let s = self.s;
        let z = &mut z[..s];
        for (zz, e) in z.chunks_exact_mut(2).zip(&self.e) {
            let (a, b) = (zz[0], zz[1]);
            zz[0] = mla::<F>(e[0], a, e[1] * b);
            zz[1] = mla::<F>(e[2], a, e[3] * b);
        }
        for (col, &fj) in self.g0t.get().chunks_exact(s).zip(&f[..self.ncol]) {
            if fj == 0.0 {
                continue;
            }
            for (o, c) in z.iter_mut().zip(col) {
                *o = mla::<F>(*c, fj, *o);
            }
        }
    }

    #[inline(always)]
    fn step_any<const F: bool>(&self, z: &[f64], f: &[f64], out: &mut [f64]) {
        use crate::kern::mla;
        let s = self.s;
        let (out, z) = (&mut out[..s], &z[..s]);
        for ((o, zz), e) in out.chunks_exact_mut(2).zip(z.chunks_exact(2)).zip(&self.e) {
            o[0] = mla::<F>(e[0], zz[0], e[1] * zz[1]);
            o[1] = mla::<F>(e[2], zz[0], e[3] * zz[1]);
        }
        for (col, &fj) in self.g0t.get().chunks_exact(s).zip(&f[..self.ncol]) {
            if fj == 0.0 {
                continue;
            }
            for (o, c) in out.iter_mut().zip(col) {
                *o = mla::<F>(*c, fj, *o);
            }
        }
    }

    /// x = V z.
    pub fn to_physical(&self, z: &[f64], x: &mut [f64]) {
        let s = self.s;
        for i in 0..s {
            x[i] = dot4(&self.v[i * s..(i + 1) * s], &z[..s]);
        }
    }

    /// [`ModalBlock::to_physical`] as column sums (vectorises), fused when `F`.
    #[inline(always)]
    pub(crate) fn to_physical_k<const F: bool>(&self, z: &[f64], x: &mut [f64]) {
        match self.s {
            16 => self.to_physical_n::<F, 16>(z, x),
            8 => self.to_physical_n::<F, 8>(z, x),
            _ => self.to_physical(z, x),
        }
    }

    #[inline(always)]
    fn to_physical_n<const F: bool, const S: usize>(&self, z: &[f64], x: &mut [f64]) {
        use crate::kern::mla;
        let mut o = [0.0; S];
        for (col, &zk) in self.vc.get().chunks_exact(S).zip(&z[..S]) {
            for i in 0..S {
                o[i] = mla::<F>(col[i], zk, o[i]);
            }
        }
        x[..S].copy_from_slice(&o);
    }

    /// [`ModalBlock::to_physical_k`] of a grouped block (s = [`GS`]), z read from its lane of the
    /// group (`zg[j·8 + lane]`); same operation order (bit-identical).
    #[inline(always)]
    pub(crate) fn to_physical_lane<const F: bool>(&self, zg: &[f64], lane: usize, x: &mut [f64]) {
        use crate::kern::mla;
        let mut o = [0.0; GS];
        for (col, zr) in self.vc.get()[..GS * GS]
            .chunks_exact(GS)
            .zip(zg[..GS * GL].chunks_exact(GL))
        {
            let zk = zr[lane];
            for i in 0..GS {
                o[i] = mla::<F>(col[i], zk, o[i]);
            }
        }
        x[..GS].copy_from_slice(&o);
    }

    /// z = V⁻¹ x.
    pub fn to_modal(&self, x: &[f64], z: &mut [f64]) {
        let s = self.s;
        for i in 0..s {
            z[i] = dot4(&self.vinv[i * s..(i + 1) * s], &x[..s]);
        }
    }

    /// Physical entry i of x = V z (one row).
    #[inline]
    pub fn row(&self, i: usize) -> &[f64] {
        &self.v[i * self.s..(i + 1) * self.s]
    }
}

/// Lanes of a block group: eight modal blocks side by side, one per vector lane.
pub(crate) const GL: usize = crate::kern::LANES;
/// State dimension of a grouped block (8 coordinates: belt and sidewall u_r, u_θ, cos and sin).
pub(crate) const GS: usize = 16;
/// Input columns of a grouped block (the belt loads act on coordinates 0..4).
pub(crate) const GC: usize = 4;
/// Gather rows of a grouped block (cos, sin each): belt u_r, u̇_r and w = u̇_θ + Ω ∂u_θ/∂φ
/// (the slip's tangential rate; its rows depend on Ω and are rebuilt when the spin changes).
pub(crate) const GR: usize = 6;
/// Table entries of one group, by state pair p (states 2p, 2p + 1): a block of arrays
/// `[2·8]` (the pair's two states × 8 lanes) for the E diagonals ea, eb, the [`GC`] V⁻¹Γ0
/// columns and the [`GR`] gather rows of V; see [`gidx`]. Streamed in order by the step.
pub(crate) const GTAB: usize = (2 + GC + GR) * GS * GL;
/// Input columns of the wide group (the one holding n = 1: hub loads on all 8 coordinates).
pub(crate) const GW: usize = 8;
/// Table entries of the wide group ([`GTAB`] with [`GW`] input columns).
pub(crate) const GTAB_W: usize = (2 + GW + GR) * GS * GL;

/// Index in a group table with `nc` input columns of array `a` (0: ea, 1: eb, 2..2 + nc: the
/// V⁻¹Γ0 columns, then the gather rows), state j, lane l.
#[inline(always)]
pub(crate) fn gidx(nc: usize, a: usize, j: usize, l: usize) -> usize {
    (j / 2) * (2 + nc + GR) * 2 * GL + a * 2 * GL + (j % 2) * GL + l
}

/// Exact zero-order-hold sub-step `z ← E z + V⁻¹Γ0 f` of eight modal blocks held lane-wise
/// (`z[j·8 + l]`: state j of lane l's block), `f[i]` the load on the table's input column i
/// ([`GC`] columns, [`GW`] when `W`: the wide group's table). Lanes are blocks: no broadcasts,
/// no per-block dispatch. The operation order per block is that of [`ModalBlock::step_k`]
/// (bit-identical results). When `G`, also the gather of the new state (as [`group_gather`],
/// bit-identical to it) into `out`, while each state pair is in registers.
#[inline(always)]
pub(crate) fn group_step<const F: bool, const G: bool, const W: bool>(
    tab: &[f64],
    f: [&[f64; GL]; GW],
    z: &mut [f64],
    out: &mut [f64; GR * GL],
) {
    use crate::kern::mla;
    const P: usize = 2 * GL;
    let nc = if W { GW } else { GC };
    let pb = (2 + nc + GR) * P;
    let [f0, f1, f2, f3, f4, f5, f6, f7] = f;
    // gather partial sums: row r, even (a) and odd (b) states
    let (mut a0, mut a1, mut a2) = ([0.0; GL], [0.0; GL], [0.0; GL]);
    let (mut a3, mut a4, mut a5) = ([0.0; GL], [0.0; GL], [0.0; GL]);
    let (mut b0, mut b1, mut b2) = ([0.0; GL], [0.0; GL], [0.0; GL]);
    let (mut b3, mut b4, mut b5) = ([0.0; GL], [0.0; GL], [0.0; GL]);
    // one 2×2 pair (states 2p, 2p + 1) per pass, its table block contiguous
    for (zp, t) in z[..GS * GL]
        .chunks_exact_mut(P)
        .zip(tab[..GS / 2 * pb].chunks_exact(pb))
    {
        let (ea, eb) = (&t[..P], &t[P..2 * P]);
        let (g0, g1, g2, g3) = (
            &t[2 * P..3 * P],
            &t[3 * P..4 * P],
            &t[4 * P..5 * P],
            &t[5 * P..6 * P],
        );
        // the wide group's columns 4..8 (empty otherwise, never read)
        let (g4, g5, g6, g7) = if W {
            (
                &t[6 * P..7 * P],
                &t[7 * P..8 * P],
                &t[8 * P..9 * P],
                &t[9 * P..10 * P],
            )
        } else {
            (&t[..0], &t[..0], &t[..0], &t[..0])
        };
        let rows = &t[(2 + nc) * P..pb];
        let mut oa = [0.0; GL];
        let mut ob = [0.0; GL];
        for i in 0..GL {
            let (a, b) = (zp[i], zp[GL + i]);
            let (k, m) = (i, GL + i);
            let (mut x, mut y) = (mla::<F>(ea[k], a, eb[k] * b), mla::<F>(ea[m], b, eb[m] * a));
            // odd columns into a second sum, as in `step_n`
            x = mla::<F>(g0[k], f0[i], x);
            y = mla::<F>(g0[m], f0[i], y);
            let (mut x2, mut y2) = (mla::<F>(g1[k], f1[i], 0.0), mla::<F>(g1[m], f1[i], 0.0));
            x = mla::<F>(g2[k], f2[i], x);
            y = mla::<F>(g2[m], f2[i], y);
            x2 = mla::<F>(g3[k], f3[i], x2);
            y2 = mla::<F>(g3[m], f3[i], y2);
            if W {
                x = mla::<F>(g4[k], f4[i], x);
                y = mla::<F>(g4[m], f4[i], y);
                x2 = mla::<F>(g5[k], f5[i], x2);
                y2 = mla::<F>(g5[m], f5[i], y2);
                x = mla::<F>(g6[k], f6[i], x);
                y = mla::<F>(g6[m], f6[i], y);
                x2 = mla::<F>(g7[k], f7[i], x2);
                y2 = mla::<F>(g7[m], f7[i], y2);
            }
            oa[i] = x + x2;
            ob[i] = y + y2;
        }
        zp[..GL].copy_from_slice(&oa);
        zp[GL..].copy_from_slice(&ob);
        if G {
            let (q0, q1, q2) = (&rows[..P], &rows[P..2 * P], &rows[2 * P..3 * P]);
            let (q3, q4, q5) = (
                &rows[3 * P..4 * P],
                &rows[4 * P..5 * P],
                &rows[5 * P..6 * P],
            );
            for i in 0..GL {
                let (x, y) = (oa[i], ob[i]);
                a0[i] = mla::<F>(q0[i], x, a0[i]);
                b0[i] = mla::<F>(q0[GL + i], y, b0[i]);
                a1[i] = mla::<F>(q1[i], x, a1[i]);
                b1[i] = mla::<F>(q1[GL + i], y, b1[i]);
                a2[i] = mla::<F>(q2[i], x, a2[i]);
                b2[i] = mla::<F>(q2[GL + i], y, b2[i]);
                a3[i] = mla::<F>(q3[i], x, a3[i]);
                b3[i] = mla::<F>(q3[GL + i], y, b3[i]);
                a4[i] = mla::<F>(q4[i], x, a4[i]);
                b4[i] = mla::<F>(q4[GL + i], y, b4[i]);
                a5[i] = mla::<F>(q5[i], x, a5[i]);
                b5[i] = mla::<F>(q5[GL + i], y, b5[i]);
            }
        }
    }
    if G {
        for i in 0..GL {
            out[i] = a0[i] + b0[i];
            out[GL + i] = a1[i] + b1[i];
            out[2 * GL + i] = a2[i] + b2[i];
            out[3 * GL + i] = a3[i] + b3[i];
            out[4 * GL + i] = a4[i] + b4[i];
            out[5 * GL + i] = a5[i] + b5[i];
        }
    }
}

/// The [`GR`] gather rows of eight lane-wise blocks: `out[r·8 + l] = Σ_j V_r[j] z_j` (even and
/// odd j in two sums, as [`crate::kern::gather8`]: bit-identical to it); `W`: the wide table.
/// Three rows per pass (six partial sums: no spills with 16 AVX2 registers either).
#[inline(always)]
pub(crate) fn group_gather<const F: bool, const W: bool>(
    tab: &[f64],
    z: &[f64],
    out: &mut [f64; GR * GL],
) {
    use crate::kern::mla;
    const P: usize = 2 * GL;
    const H: usize = GR / 2;
    let nc = if W { GW } else { GC };
    let pb = (2 + nc + GR) * P;
    for (h, o) in out.chunks_exact_mut(H * GL).enumerate() {
        let (mut a0, mut a1, mut a2) = ([0.0; GL], [0.0; GL], [0.0; GL]);
        let (mut b0, mut b1, mut b2) = ([0.0; GL], [0.0; GL], [0.0; GL]);
        for (zp, t) in z[..GS * GL]
            .chunks_exact(P)
            .zip(tab[..GS / 2 * pb].chunks_exact(pb))
        {
            let rows = &t[(2 + nc + h * H) * P..(2 + nc + (h + 1) * H) * P];
            let (q0, q1, q2) = (&rows[..P], &rows[P..2 * P], &rows[2 * P..3 * P]);
            for i in 0..GL {
                let (x, y) = (zp[i], zp[GL + i]);
                a0[i] = mla::<F>(q0[i], x, a0[i]);
                b0[i] = mla::<F>(q0[GL + i], y, b0[i]);
                a1[i] = mla::<F>(q1[i], x, a1[i]);
                b1[i] = mla::<F>(q1[GL + i], y, b1[i]);
                a2[i] = mla::<F>(q2[i], x, a2[i]);
                b2[i] = mla::<F>(q2[GL + i], y, b2[i]);
            }
        }
        for i in 0..GL {
            o[i] = a0[i] + b0[i];
            o[GL + i] = a1[i] + b1[i];
            o[2 * GL + i] = a2[i] + b2[i];
        }
    }
}

impl ModalBlock {
    /// The E diagonals ea, eb (s long) and the V⁻¹Γ0 columns (`ncol` columns of s), for the
    /// lane-wise group tables.
    pub(crate) fn step_tables(&self) -> (&[f64], &[f64], &[f64]) {
        (self.ea.get(), self.eb.get(), self.g0t.get())
    }
}
