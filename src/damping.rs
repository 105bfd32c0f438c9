//! Damping models (the paper has none, MODEL.md §9.6).
//!
//! * Rayleigh: C = α·M + β·K₀, with K₀ the rotating-frame stiffness at Ω = 0 (structural part:
//!   bending, extension, pressure, springs; no centrifugal terms).
//! * Modal: every undamped Ω = 0 mode of the harmonic gets the same ratio ζ:
//!   C = M Φ diag(2ζω) Φᵀ M with Φ mass-normalised (ΦᵀMΦ = I). Rigid-body modes (ω = 0) get none.
//!
//! Both are material damping, so they act on rates at fixed θ. In the fixed frame
//! (∂t|θ → ∂t|φ + Ω∂φ) this gives C̃ = C and K̃ += Ω·C·D_n, which `harmonic::assemble` adds.
//! C commutes with J (the axisymmetric blocks are αI + βJ and each modal doublet has one ω), so
//! the fixed-frame system stays time-invariant.

use crate::params::{Damping, DampingModel};
use nalgebra::DMatrix;

/// Damping matrix for mass `m` and Ω = 0 stiffness `k0` (same coordinates) [N·s/m].
/// Returns zeros for `DampingModel::None` or if the eigen-decomposition fails.
pub fn damping_matrix(d: &Damping, m: &DMatrix<f64>, k0: &DMatrix<f64>) -> DMatrix<f64> {
    let dim = m.nrows();
    match d.model {
        DampingModel::None => DMatrix::zeros(dim, dim),
        DampingModel::Rayleigh => m * d.alpha_r_per_s + k0 * d.beta_r_s,
        DampingModel::Modal => {
            modal_damping(m, k0, d.zeta).unwrap_or_else(|| DMatrix::zeros(dim, dim))
        }
    }
}

/// C = M Φ diag(2ζω) Φᵀ M from the symmetric generalised problem K₀φ = ω²Mφ.
///
/// With M = LLᵀ and A = L⁻¹K₀L⁻ᵀ = UΛUᵀ this is C = 2ζ·L U Λ^{1/2} Uᵀ Lᵀ. The eigenpairs of A come
/// from [`jacobi_eigen`], which pairs every eigenvalue with its own vector by construction
/// (nalgebra 0.33's `SymmetricEigen` can return eigenvalues in an order that does not match the
/// vector columns, which would hand one mode another mode's damping). ω² < 0 (round-off of a
/// rigid-body mode) is floored to 0: such modes get no damping.
pub fn modal_damping(m: &DMatrix<f64>, k0: &DMatrix<f64>, zeta: f64) -> Option<DMatrix<f64>> {
    if zeta == 0.0 {
        return Some(DMatrix::zeros(m.nrows(), m.ncols()));
    }
    if !m.iter().chain(k0.iter()).all(|v| v.is_finite()) {
        return None;
    }
    let chol = m.clone().cholesky()?;
    let l = chol.l();
    let linv = l.clone().try_inverse()?;
    // symmetrise to kill round-off before the symmetric solver
    let mut a = &linv * k0 * linv.transpose();
    a = (&a + a.transpose()) * 0.5;
    let (lams, u) = jacobi_eigen(a)?;
    let mut diag = DMatrix::zeros(m.nrows(), m.ncols());
    for (i, &lam) in lams.iter().enumerate() {
        diag[(i, i)] = 2.0 * zeta * lam.max(0.0).sqrt();
    }
    let lu = l * u;
    Some(&lu * diag * lu.transpose())
}

/// Eigen-decomposition A = U diag(λ) Uᵀ of a real symmetric matrix by the cyclic Jacobi method
/// (Golub & Van Loan, Alg. 8.5.3): plane rotations applied to A and accumulated in U, so column j
/// of U is the eigenvector of λ_j = A_jj at convergence. Sweeps stop when every off-diagonal entry
/// is below 1e-15·√(|A_ii A_jj|) (or exactly zero), which keeps the small eigenvalues of a
/// stiffness-scaled matrix (ω² spanning 10⁸ here: extension modes) to relative accuracy.
/// `None` if A is not finite or 64 sweeps do not converge (quadratic convergence needs < 10).
pub fn jacobi_eigen(mut a: DMatrix<f64>) -> Option<(Vec<f64>, DMatrix<f64>)> {
    let n = a.nrows();
    if a.ncols() != n || !a.iter().all(|v| v.is_finite()) {
        return None;
    }
    let mut u = DMatrix::<f64>::identity(n, n);
    for _sweep in 0..64 {
        let mut rotated = false;
        for p in 0..n {
            for q in (p + 1)..n {
                let apq = a[(p, q)];
                if apq == 0.0 {
                    continue;
                }
                let (app, aqq) = (a[(p, p)], a[(q, q)]);
                if apq.abs() <= 1e-15 * (app * aqq).abs().sqrt() {
                    a[(p, q)] = 0.0;
                    a[(q, p)] = 0.0;
                    continue;
                }
                rotated = true;
                // rotation angle that zeroes a_pq: t = tan θ, the smaller root
                let theta = (aqq - app) / (2.0 * apq);
                let t = theta.signum() / (theta.abs() + (theta * theta + 1.0).sqrt());
                let t = if theta == 0.0 { 1.0 } else { t };
                let c = 1.0 / (t * t + 1.0).sqrt();
                let s = t * c;
                for k in 0..n {
                    let (akp, akq) = (a[(k, p)], a[(k, q)]);
                    a[(k, p)] = c * akp - s * akq;
                    a[(k, q)] = s * akp + c * akq;
                }
                for k in 0..n {
                    let (apk, aqk) = (a[(p, k)], a[(q, k)]);
                    a[(p, k)] = c * apk - s * aqk;
                    a[(q, k)] = s * apk + c * aqk;
                }
                a[(p, q)] = 0.0;
                a[(q, p)] = 0.0;
                for k in 0..n {
                    let (ukp, ukq) = (u[(k, p)], u[(k, q)]);
                    u[(k, p)] = c * ukp - s * ukq;
                    u[(k, q)] = s * ukp + c * ukq;
                }
            }
        }
        if !rotated {
            let lams = (0..n).map(|i| a[(i, i)]).collect();
            return Some((lams, u));
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    /// UᵀU = I to round-off, every column an eigenvector of its own λ, and the λ those built in,
    /// on a matrix with eigenvalues 1..1e10 (the spread of a block with EA = 1e10) made from a
    /// known orthogonal basis. Forming A in floating point already perturbs it by ~ε·‖A‖ = 1e-6,
    /// hence 1e-6 relative on λ = 1 and a residual bound of ~10ε‖A‖.
    #[test]
    fn jacobi_recovers_known_eigenpairs() {
        let n = 9;
        // orthogonal basis from the QR of a fixed, well-conditioned matrix
        let b = DMatrix::from_fn(n, n, |i, j| {
            ((i * 7 + j * 3) % 11) as f64 + if i == j { 5.0 } else { 0.0 }
        });
        let q = b.qr().q();
        let want: Vec<f64> = (0..n)
            .map(|i| 10f64.powf(i as f64 * 10.0 / (n - 1) as f64))
            .collect();
        let a =
            &q * DMatrix::from_diagonal(&nalgebra::DVector::from_vec(want.clone())) * q.transpose();
        let a = (&a + a.transpose()) * 0.5;
        let (lams, u) = jacobi_eigen(a.clone()).unwrap();
        let orth = (u.transpose() * &u - DMatrix::<f64>::identity(n, n)).amax();
        assert!(orth < 1e-13, "orthogonality {orth}");
        let mut got = lams.clone();
        got.sort_by(f64::total_cmp);
        for (g, w) in got.iter().zip(&want) {
            assert!((g / w - 1.0).abs() < 1e-6, "{g} vs {w}");
        }
        // each column is the eigenvector of its own eigenvalue
        for (j, &lam) in lams.iter().enumerate() {
            let r = (&a * u.column(j) - u.column(j) * lam).norm();
            assert!(r <= 1e-14 * 1e10, "residual {r} of λ = {lam}");
        }
    }
}
