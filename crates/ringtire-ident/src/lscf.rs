//! Least-squares complex frequency-domain estimator (LSCF, Guillaume et al., IMAC 2003;
//! Verboven 2002, §4), the common-denominator form with the reduced normal equations.
//!
//! Model per channel c on the lines ω_k: H_c(ω_k) ≈ B_c(Ω_k)/A(Ω_k), Ω_k = e^{−iω_kΔt},
//! Δt = 1/(2 f_max), polynomials of degree 2n with real coefficients and a common monic
//! denominator A. With unit weights the blocks R = Re ΓᴴΓ, S_c = −Re Γᴴ diag(H_c) Γ and
//! T_c = Re Γᴴ diag|H_c|² Γ are Toeplitz in the lag j−i, so they are built once from lag
//! sums for the highest order and every lower order is a leading sub-block. The numerators
//! are eliminated: M = Σ_c (T_c − S_cᵀ R⁻¹ S_c), then M α = 0 with α_{2n} = 1. Poles:
//! s = −ln z/Δt for the roots z of A.

use crate::error::IdentError;
use crate::frf::FrfSet;
use crate::lsce::{LsceOptions, OrderPoles, bounded_eigenvalues, monic_roots, solve_spd};
use nalgebra::{DMatrix, DVector};
use num_complex::Complex64;
use rayon::prelude::*;
use std::f64::consts::PI;

/// The frequency grid and lag basis shared by LSCF and pLSCF: sample time Δt = 1/(2 f_max) [s],
/// the lines at or above `f_lower`, Ω_k = e^{−iω_kΔt}, and r(d) = Σ_k cos(ω_k Δt d) for
/// d = 0..=2·max_order.
struct LagGrid {
    fmax: f64,
    dt: f64,
    lines: Vec<usize>,
    nmax: usize,
    dmax: usize,
    omega: Vec<Complex64>,
    r: Vec<f64>,
}

impl LagGrid {
    fn new(set: &FrfSet, opts: &LsceOptions) -> Result<Self, IdentError> {
        let fmax = set.freq_hz[set.freq_hz.len() - 1];
        let dt = 1.0 / (2.0 * fmax);
        let lines: Vec<usize> = (0..set.freq_hz.len())
            .filter(|&k| set.freq_hz[k] >= opts.f_lower)
            .collect();
        let nmax = opts.max_order.max(1);
        let dmax = 2 * nmax;
        if lines.len() <= 2 * dmax {
            return Err(IdentError::IrfTooShort {
                len: lines.len(),
                order: nmax,
                need: 2 * dmax,
            });
        }
        let omega: Vec<Complex64> = lines
            .iter()
            .map(|&k| Complex64::from_polar(1.0, -2.0 * PI * set.freq_hz[k] * dt))
            .collect();
        let mut r = vec![0.0; dmax + 1];
        for om in &omega {
            let mut p = Complex64::new(1.0, 0.0);
            for rd in r.iter_mut() {
                *rd += p.re;
                p *= om;
            }
        }
        Ok(Self {
            fmax,
            dt,
            lines,
            nmax,
            dmax,
            omega,
            r,
        })
    }
}

/// LSCF poles for model orders `min_order..=max_order` (2n denominator coefficients).
pub fn lscf_poles(set: &FrfSet, opts: &LsceOptions) -> Result<Vec<OrderPoles>, IdentError> {
    set.validate().map_err(IdentError::Input)?;
    let grid = LagGrid::new(set, opts)?;
    let (dt, dmax, r) = (grid.dt, grid.dmax, &grid.r);
    // Lag sums: t(d) = Σ_c Σ |H|² cos(ω dt d), s_c(d) = −Re Σ H Ω^d (r(d) in LagGrid).
    // s_c indexed by d + dmax, d in −dmax..=dmax.
    let per_channel: Vec<(Vec<f64>, Vec<f64>)> = set
        .data
        .par_iter()
        .map(|row| {
            let mut s = vec![0.0; 2 * dmax + 1];
            let mut t = vec![0.0; dmax + 1];
            for (li, &k) in grid.lines.iter().enumerate() {
                let h = row[k];
                let h2 = h.norm_sqr();
                let om = grid.omega[li];
                let mut p = h;
                let mut q = h;
                let mut c = Complex64::new(1.0, 0.0);
                for d in 0..=dmax {
                    s[dmax + d] -= p.re;
                    if d > 0 {
                        s[dmax - d] -= q.re;
                    }
                    t[d] += h2 * c.re;
                    p *= om;
                    q *= om.conj();
                    c *= om;
                }
            }
            (s, t)
        })
        .collect();
    let mut tsum = vec![0.0; dmax + 1];
    for (_, t) in &per_channel {
        for (a, b) in tsum.iter_mut().zip(t) {
            *a += b;
        }
    }
    let f_upper = opts.f_upper.unwrap_or(grid.fmax);
    let orders: Vec<usize> = (opts.min_order.max(1)..=grid.nmax).collect();
    let out: Vec<OrderPoles> = orders
        .par_iter()
        .map(|&n| {
            let m = 2 * n + 1;
            let rm = DMatrix::from_fn(m, m, |i, j| r[i.abs_diff(j)]);
            let Some(ch) = rm.cholesky() else {
                return OrderPoles::failed(n);
            };
            let mut mm = DMatrix::from_fn(m, m, |i, j| tsum[i.abs_diff(j)]);
            for (s, _) in &per_channel {
                // S[i,j] = s(j − i)
                let sc = DMatrix::from_fn(m, m, |i, j| {
                    if j >= i {
                        s[dmax + (j - i)]
                    } else {
                        s[dmax - (i - j)]
                    }
                });
                let mut x = sc.clone();
                ch.l().solve_lower_triangular_mut(&mut x);
                mm -= x.transpose() * x;
            }
            let a = mm.view((0, 0), (m - 1, m - 1)).into_owned();
            let b = DVector::from_fn(m - 1, |i, _| -mm[(i, m - 1)]);
            let roots = solve_spd(a, &b).and_then(|alpha| monic_roots(alpha.as_slice()));
            OrderPoles::from_roots(n, roots, |z| -z.ln() / dt, opts, f_upper)
        })
        .collect();
    Ok(out)
}

/// Poly-reference LSCF (Peeters, Van der Auweraer, Guillaume & Leuridan, Shock Vib. 11, 2004):
/// right matrix-fraction model H_o(ω) = B_o(Ω) A(Ω)⁻¹ per response point o, with an
/// N_i × N_i matrix denominator (N_i references) of degree n, real coefficients, α_n = I.
/// Reduced normal equations M = Σ_o (T_o − S_oᵀ R⁻¹ S_o) as in [`lscf_poles`] (Toeplitz lag
/// sums, now with cross-reference products); poles are the eigenvalues of the block companion
/// matrix, so a double mode (two references) appears as two poles. Channels are grouped by
/// response point; every response point needs an FRF for every reference.
pub fn plscf_poles(set: &FrfSet, opts: &LsceOptions) -> Result<Vec<OrderPoles>, IdentError> {
    set.validate().map_err(IdentError::Input)?;
    let (ni, groups) = reference_groups(set)?;
    let grid = LagGrid::new(set, opts)?;
    let sums: Vec<OutSums> = groups
        .par_iter()
        .map(|g| output_lag_sums(set, &grid, g))
        .collect();
    let f_upper = opts.f_upper.unwrap_or(grid.fmax);
    let orders: Vec<usize> = (opts.min_order.max(1)..=grid.nmax).collect();
    Ok(orders
        .par_iter()
        .map(|&n| {
            let roots = plscf_denominator(&grid, &sums, ni, n)
                .and_then(|alpha| bounded_eigenvalues(&block_companion(&alpha, ni, n)));
            OrderPoles::from_roots(n, roots, |z| -z.ln() / grid.dt, opts, f_upper)
        })
        .collect())
}

/// The number of references N_i and, per response point o, the channel index of each
/// reference a (`groups[o][a]`); an error when a response point lacks a reference.
fn reference_groups(set: &FrfSet) -> Result<(usize, Vec<Vec<usize>>), IdentError> {
    use crate::frf::Point;
    let same = |a: &Point, b: &Point| {
        a.ring == b.ring && a.direction == b.direction && (a.angle_deg - b.angle_deg).abs() < 1e-9
    };
    let mut refs: Vec<Point> = Vec::new();
    let mut outs: Vec<Point> = Vec::new();
    for c in &set.channels {
        if !refs.iter().any(|r| same(r, &c.reference)) {
            refs.push(c.reference);
        }
        if !outs.iter().any(|r| same(r, &c.response)) {
            outs.push(c.response);
        }
    }
    let ni = refs.len();
    let mut groups = vec![vec![usize::MAX; ni]; outs.len()];
    for (ci, c) in set.channels.iter().enumerate() {
        let o = outs.iter().position(|r| same(r, &c.response)).unwrap_or(0);
        let a = refs.iter().position(|r| same(r, &c.reference)).unwrap_or(0);
        groups[o][a] = ci;
    }
    if let Some(o) = groups.iter().position(|g| g.contains(&usize::MAX)) {
        return Err(IdentError::Input(format!(
            "pLSCF: response point {:?} lacks an FRF for some reference",
            outs[o]
        )));
    }
    Ok((ni, groups))
}

/// Lag sums of one response point: s[a][d+dmax] = −Re Σ H_a Ω^d;
/// t[a][b][d+dmax] = Re Σ conj(H_a) H_b Ω^d, d in −dmax..=dmax.
type OutSums = (Vec<Vec<f64>>, Vec<Vec<Vec<f64>>>);

/// [`OutSums`] of the response point whose channels per reference are `group`.
fn output_lag_sums(set: &FrfSet, grid: &LagGrid, group: &[usize]) -> OutSums {
    let (ni, dmax) = (group.len(), grid.dmax);
    let mut s = vec![vec![0.0; 2 * dmax + 1]; ni];
    let mut t = vec![vec![vec![0.0; 2 * dmax + 1]; ni]; ni];
    for (li, &k) in grid.lines.iter().enumerate() {
        let om = grid.omega[li];
        let h: Vec<Complex64> = group.iter().map(|&c| set.data[c][k]).collect();
        let mut pw = Complex64::new(1.0, 0.0);
        for d in 0..=dmax {
            let pc = pw.conj();
            for a in 0..ni {
                s[a][dmax + d] -= (h[a] * pw).re;
                if d > 0 {
                    s[a][dmax - d] -= (h[a] * pc).re;
                }
                for b in 0..ni {
                    let x = h[a].conj() * h[b];
                    t[a][b][dmax + d] += (x * pw).re;
                    if d > 0 {
                        t[a][b][dmax - d] += (x * pc).re;
                    }
                }
            }
            pw *= om;
        }
    }
    (s, t)
}

/// The denominator coefficients α = [α_0; …; α_{n−1}] (N_i-row blocks, α_n = I) of order n
/// from the reduced normal equations M = Σ_o (T_o − S_oᵀ R⁻¹ S_o); None when R or the
/// leading block of M is not positive definite.
fn plscf_denominator(
    grid: &LagGrid,
    sums: &[OutSums],
    ni: usize,
    n: usize,
) -> Option<DMatrix<f64>> {
    let (dmax, r) = (grid.dmax, &grid.r);
    let m = n + 1; // polynomial degree n in the matrix case (n·N_i poles)
    let rm = DMatrix::from_fn(m, m, |i, j| r[i.abs_diff(j)]);
    let ch = rm.cholesky()?;
    let sz = m * ni;
    let idx = |i: usize, j: usize| -> usize {
        if j >= i {
            dmax + (j - i)
        } else {
            dmax - (i - j)
        }
    };
    let mut mm = DMatrix::<f64>::zeros(sz, sz);
    for (s, t) in sums {
        // column (j, b) ordering: j * ni + b
        let sc = DMatrix::from_fn(m, sz, |i, col| s[col % ni][idx(i, col / ni)]);
        let tc = DMatrix::from_fn(sz, sz, |row, col| {
            t[row % ni][col % ni][idx(row / ni, col / ni)]
        });
        let mut x = sc;
        ch.l().solve_lower_triangular_mut(&mut x);
        mm += tc - x.transpose() * x;
    }
    let k = n * ni;
    let a = mm.view((0, 0), (k, k)).into_owned();
    let b = -mm.view((0, k), (k, ni)).into_owned();
    let chm = a.cholesky()?;
    Some(chm.solve(&b))
}

/// Block companion matrix of the monic matrix polynomial with coefficients `alpha`: top block
/// row [−α_{n−1}ᵀ … −α_0ᵀ], identity sub-diagonal.
fn block_companion(alpha: &DMatrix<f64>, ni: usize, n: usize) -> DMatrix<f64> {
    let k = n * ni;
    let mut comp = DMatrix::<f64>::zeros(k, k);
    for jb in 0..n {
        let src = n - 1 - jb; // α_src
        for p in 0..ni {
            for q in 0..ni {
                comp[(p, jb * ni + q)] = -alpha[(src * ni + q, p)];
            }
        }
    }
    for i in ni..k {
        comp[(i, i - ni)] = 1.0;
    }
    comp
}
