//! Least-squares complex exponential (LSCE), the paper's Section 3.2, Eq. 18-29.
//!
//! 1. Impulse response h(kΔt) by inverse real FFT of the FRF, zero-padded down to 0 Hz
//!    (Eq. 18-19); Δt = 1/(2 f_max), as in sdypy-EMA.
//! 2. For model order n (2n AR coefficients, the sdypy-EMA convention), the Hankel system
//!    Eq. 24-25, rows k = 0..L−2n−2 of every channel stacked (all channels share the poles),
//!    solved in least squares (Eq. 26) through its normal equations.
//! 3. Roots V_r of the AR polynomial Eq. 27 (companion-matrix eigenvalues), poles
//!    s_r = ln V_r / Δt (Eq. 28): f_r = |s_r|/2π, ζ_r = −Re s_r/|s_r|.
//! 4. Residues A_r by least squares on h(kΔt) = Σ A_r V_r^k (Eq. 29): [`time_residues`].
//!
//! Speed: the normal matrix of order n is a sub-block of lag sums
//! Σ_c Σ_k h_c(k+i) h_c(k+j) = S_|i−j|(K+min(i,j)) − S_|i−j|(min(i,j)) with running lag
//! products S_d(m) = Σ_c Σ_{k<m} h_c(k) h_c(k+d), built once for all orders in
//! O(channels · L · 2n_max); each order then costs one (2n)×(2n) Cholesky solve and one
//! companion eigenvalue problem, and the orders run in parallel (rayon). sdypy-EMA instead
//! builds and solves the full (channels·L)×2n Hankel least squares for every order.
//!
//! References: Brown, Allemang, Zimmerman & Mergeay, SAE 790221 (1979); Maia & Silva,
//! *Theoretical and Experimental Modal Analysis* (1997), §4.3.

use crate::error::IdentError;
use crate::frf::FrfSet;
use nalgebra::{DMatrix, DVector};
use num_complex::Complex64;
use rayon::prelude::*;
use rustfft::FftPlanner;
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// Impulse responses of all channels on a common time step.
#[derive(Debug, Clone, PartialEq)]
pub struct Irf {
    /// Time step Δt (s) = 1/(2 f_max).
    pub dt: f64,
    /// `h[c][k]` = h_c(kΔt), numpy `irfft` scaling (1/L).
    pub h: Vec<Vec<f64>>,
}

/// A continuous-time pole s (rad/s) with its frequency and damping ratio.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Pole {
    pub re: f64,
    pub im: f64,
    /// f = |s|/2π (Hz), undamped natural frequency.
    pub freq_hz: f64,
    /// ζ = −Re s/|s|.
    pub damping_ratio: f64,
}

impl Pole {
    pub fn from_s(s: Complex64) -> Self {
        let w = s.norm();
        Self {
            re: s.re,
            im: s.im,
            freq_hz: w / (2.0 * PI),
            damping_ratio: -s.re / w,
        }
    }
    /// From natural frequency (Hz) and damping ratio: s = −ζω + iω√(1−ζ²).
    pub fn from_freq_damping(freq_hz: f64, zeta: f64) -> Self {
        let w = 2.0 * PI * freq_hz;
        Self::from_s(Complex64::new(
            -zeta * w,
            w * (1.0 - zeta * zeta).max(0.0).sqrt(),
        ))
    }
    pub fn s(&self) -> Complex64 {
        Complex64::new(self.re, self.im)
    }
}

/// Poles found at one model order.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct OrderPoles {
    /// Model order n (2n AR coefficients).
    pub order: usize,
    /// Poles with Im s > 0, inside the band and the damping limits, sorted by frequency.
    pub poles: Vec<Pole>,
    /// False when this order's least squares or root finding failed (no poles then).
    #[serde(default = "yes")]
    pub converged: bool,
}

fn yes() -> bool {
    true
}

impl OrderPoles {
    /// The failed order n: its least squares or root finding broke down.
    pub(crate) fn failed(order: usize) -> Self {
        Self {
            order,
            poles: vec![],
            converged: false,
        }
    }

    /// Order n from the discrete-time roots z of its denominator (None: failed), mapped to
    /// continuous poles by `to_s` and kept by [`filter_poles`] within the band up to `f_upper`.
    pub(crate) fn from_roots(
        order: usize,
        roots: Option<Vec<Complex64>>,
        to_s: impl Fn(Complex64) -> Complex64,
        opts: &LsceOptions,
        f_upper: f64,
    ) -> Self {
        let Some(z) = roots else {
            return Self::failed(order);
        };
        Self {
            order,
            poles: filter_poles(
                z.into_iter().map(to_s),
                opts.f_lower,
                f_upper,
                opts.max_damping,
            ),
            converged: true,
        }
    }
}

/// Options of [`lsce_poles`] and [`crate::lscf::lscf_poles`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LsceOptions {
    /// Highest model order n (2n AR coefficients, as sdypy-EMA's `pol_order_high`).
    pub max_order: usize,
    /// Lowest model order computed.
    pub min_order: usize,
    /// Poles with f <= f_lower (Hz) are dropped.
    pub f_lower: f64,
    /// Poles with f >= 0.99 f_upper (Hz) are dropped (sdypy-EMA's rule); None = f_max.
    pub f_upper: Option<f64>,
    /// Poles with ζ <= 0 or ζ > max_damping are dropped.
    pub max_damping: f64,
}

impl Default for LsceOptions {
    fn default() -> Self {
        Self {
            max_order: 40,
            min_order: 1,
            f_lower: 0.0,
            f_upper: None,
            max_damping: 0.2,
        }
    }
}

/// Inverse real FFT of every channel, zero-padded down to 0 Hz (numpy `irfft` convention:
/// L = 2(N−1) samples, imaginary parts at 0 Hz and f_max ignored, scaled by 1/L).
pub fn impulse_response(set: &FrfSet) -> Result<Irf, IdentError> {
    set.validate().map_err(IdentError::Input)?;
    let df = set.df();
    let k0 = (set.freq_hz[0] / df).round();
    if (set.freq_hz[0] - k0 * df).abs() > 1e-6 * df {
        return Err(IdentError::Input(format!(
            "first frequency {} Hz is not a multiple of the step {df} Hz: cannot pad to 0 Hz",
            set.freq_hz[0]
        )));
    }
    let k0 = k0 as usize;
    let nlines = k0 + set.freq_hz.len();
    let l = 2 * (nlines - 1);
    let fft = FftPlanner::<f64>::new().plan_fft_inverse(l);
    let h = set
        .data
        .iter()
        .map(|row| {
            let mut buf = vec![Complex64::new(0.0, 0.0); l];
            for (k, v) in row.iter().enumerate() {
                buf[k0 + k] = *v;
            }
            buf[0].im = 0.0;
            buf[nlines - 1].im = 0.0;
            for k in 1..nlines - 1 {
                buf[l - k] = buf[k].conj();
            }
            fft.process(&mut buf);
            buf.iter().map(|v| v.re / l as f64).collect()
        })
        .collect();
    Ok(Irf {
        dt: 1.0 / (2.0 * set.freq_hz[set.freq_hz.len() - 1]),
        h,
    })
}

/// Running lag products S_d(m) = Σ_c Σ_{k<m} h_c(k) h_c(k+d), d = 0..=dmax, m = 0..=L−d.
struct LagSums {
    s: Vec<Vec<f64>>,
}

impl LagSums {
    fn new(h: &[Vec<f64>], dmax: usize) -> Self {
        let l = h.iter().map(|c| c.len()).min().unwrap_or(0);
        let s = (0..=dmax)
            .into_par_iter()
            .map(|d| {
                let len = l.saturating_sub(d);
                let mut acc = vec![0.0; len];
                for c in h {
                    for k in 0..len {
                        acc[k] += c[k] * c[k + d];
                    }
                }
                let mut out = vec![0.0; len + 1];
                let mut run = 0.0;
                for k in 0..len {
                    run += acc[k];
                    out[k + 1] = run;
                }
                out
            })
            .collect();
        Self { s }
    }
    /// Σ_c Σ_{k=0}^{rows−1} h_c(k+i) h_c(k+j).
    fn gram(&self, i: usize, j: usize, rows: usize) -> f64 {
        let (a, d) = (i.min(j), i.abs_diff(j));
        self.s[d][a + rows] - self.s[d][a]
    }
}

/// Solves the symmetric positive (semi-)definite system G x = b: Cholesky, or a pseudo-inverse
/// from the symmetric eigendecomposition (relative cut 1e-14) when G is numerically singular.
/// None when G or b holds a non-finite entry or the eigen-iteration does not converge within
/// its bound.
pub(crate) fn solve_spd(g: DMatrix<f64>, b: &DVector<f64>) -> Option<DVector<f64>> {
    if g.iter().chain(b.iter()).any(|v| !v.is_finite()) {
        return None;
    }
    if let Some(ch) = g.clone().cholesky() {
        let x = ch.solve(b);
        if x.iter().all(|v| v.is_finite()) {
            return Some(x);
        }
    }
    let cap = SCHUR_SWEEPS_PER_DIM * g.nrows().max(1);
    let eig = g.try_symmetric_eigen(f64::EPSILON, cap)?;
    let lmax = eig.eigenvalues.amax();
    if !(lmax > 0.0) {
        return None;
    }
    let qtb = eig.eigenvectors.transpose() * b;
    let scaled = DVector::from_fn(qtb.len(), |i, _| {
        let l = eig.eigenvalues[i];
        if l > 1e-14 * lmax { qtb[i] / l } else { 0.0 }
    });
    Some(&eig.eigenvectors * scaled)
}

/// Iteration cap of the companion Schur iteration, per matrix dimension. nalgebra's Francis
/// double-shift QR converges in about 2-4 sweeps per eigenvalue on balanced matrices; 60 per
/// dimension is far beyond that and still bounds the work on an input that never converges.
const SCHUR_SWEEPS_PER_DIM: usize = 60;

/// Balances a square matrix in place by diagonal similarity D⁻¹ A D with powers of two
/// (Parlett & Reinsch, 1969): row and column norms of every index are made comparable, which
/// keeps the eigenvalues and lets the QR iteration converge when the AR coefficients span many
/// decades (an outlier sample, a huge dynamic range). At most 100 sweeps.
pub(crate) fn balance(a: &mut DMatrix<f64>) {
    let n = a.nrows();
    for _ in 0..100 {
        let mut converged = true;
        for i in 0..n {
            let (mut c, mut r) = (0.0, 0.0);
            for j in 0..n {
                if j != i {
                    c += a[(j, i)].abs();
                    r += a[(i, j)].abs();
                }
            }
            if c == 0.0 || r == 0.0 || !c.is_finite() || !r.is_finite() {
                continue;
            }
            let s = c + r;
            let mut f = 1.0;
            let (mut cc, mut rr) = (c, r);
            while cc < rr / 2.0 {
                cc *= 2.0;
                rr /= 2.0;
                f *= 2.0;
            }
            while cc >= rr * 2.0 {
                cc /= 2.0;
                rr *= 2.0;
                f /= 2.0;
            }
            if (cc + rr) < 0.95 * s {
                converged = false;
                for j in 0..n {
                    a[(i, j)] /= f;
                    a[(j, i)] *= f;
                }
            }
        }
        if converged {
            break;
        }
    }
}

/// Eigenvalues of a real square matrix with bounded work: balanced ([`balance`]), then a real
/// Schur decomposition capped at `SCHUR_SWEEPS_PER_DIM` · n iterations; if that does not
/// converge, the unbalanced matrix once more with the same cap. None when the matrix holds a
/// non-finite entry or neither converges.
pub(crate) fn bounded_eigenvalues(m: &DMatrix<f64>) -> Option<Vec<Complex64>> {
    if m.iter().any(|v| !v.is_finite()) {
        return None;
    }
    let cap = SCHUR_SWEEPS_PER_DIM * m.nrows().max(1);
    let mut b = m.clone();
    balance(&mut b);
    for cand in [b, m.clone()] {
        if let Some(schur) = cand.try_schur(f64::EPSILON, cap) {
            let ev: Vec<Complex64> = schur.complex_eigenvalues().iter().copied().collect();
            if ev.iter().all(|z| z.re.is_finite() && z.im.is_finite()) {
                return Some(ev);
            }
        }
    }
    None
}

/// Roots of the monic polynomial z^m + c[m−1] z^{m−1} + … + c[0] (companion eigenvalues,
/// [`bounded_eigenvalues`]). None when the root finding does not converge or a coefficient is
/// not finite.
pub(crate) fn monic_roots(c: &[f64]) -> Option<Vec<Complex64>> {
    let m = c.len();
    if m == 0 {
        return Some(vec![]);
    }
    let mut comp = DMatrix::<f64>::zeros(m, m);
    for j in 0..m {
        comp[(0, j)] = -c[m - 1 - j];
    }
    for i in 1..m {
        comp[(i, i - 1)] = 1.0;
    }
    bounded_eigenvalues(&comp)
}

/// Keeps Im s > 0 poles inside the band and damping limits, sorted by frequency.
pub(crate) fn filter_poles(
    s: impl IntoIterator<Item = Complex64>,
    f_lower: f64,
    f_upper: f64,
    max_damping: f64,
) -> Vec<Pole> {
    let mut out: Vec<Pole> = s
        .into_iter()
        .filter(|s| s.re.is_finite() && s.im.is_finite() && s.im > 0.0)
        .map(Pole::from_s)
        .filter(|p| {
            p.freq_hz > f_lower
                && p.freq_hz < 0.99 * f_upper
                && p.damping_ratio > 0.0
                && p.damping_ratio <= max_damping
        })
        .collect();
    out.sort_by(|a, b| a.freq_hz.total_cmp(&b.freq_hz));
    out
}

/// LSCE poles for every model order `min_order..=max_order` (Eq. 24-28).
pub fn lsce_poles(irf: &Irf, opts: &LsceOptions) -> Result<Vec<OrderPoles>, IdentError> {
    let l = irf.h.iter().map(|c| c.len()).min().unwrap_or(0);
    let nmax = opts.max_order.max(1);
    if irf.h.is_empty() || l <= 4 * nmax {
        return Err(IdentError::IrfTooShort {
            len: l,
            order: nmax,
            need: 4 * nmax,
        });
    }
    if !(irf.dt > 0.0) {
        return Err(IdentError::Input(format!(
            "time step {} s is not positive",
            irf.dt
        )));
    }
    let f_upper = opts.f_upper.unwrap_or(1.0 / (2.0 * irf.dt));
    let lags = LagSums::new(&irf.h, 2 * nmax);
    let orders: Vec<usize> = (opts.min_order.max(1)..=nmax).collect();
    let res: Vec<OrderPoles> = orders
        .par_iter()
        .map(|&n| {
            let nq = 2 * n;
            let rows = l - nq - 1; // sdypy-EMA: nt = L − 2n − 1 rows per channel
            let g = DMatrix::from_fn(nq, nq, |i, j| lags.gram(i, j, rows));
            let b = DVector::from_fn(nq, |i, _| -lags.gram(i, nq, rows));
            let roots = solve_spd(g, &b).and_then(|beta| monic_roots(beta.as_slice()));
            OrderPoles::from_roots(n, roots, |z| z.ln() / irf.dt, opts, f_upper)
        })
        .collect();
    Ok(res)
}

/// Time-domain residues, Eq. 29: least squares of h_c(kΔt) = Σ_r 2 Re(A_r V_r^k), k = 0..K−1
/// over the first `samples` IRF samples (0 = all), for the given poles (Im s > 0).
/// Returns `A[c][r]` (complex, in the IRF's units).
pub fn time_residues(
    irf: &Irf,
    poles: &[Pole],
    samples: usize,
) -> Result<Vec<Vec<Complex64>>, IdentError> {
    let l = irf.h.iter().map(|c| c.len()).min().unwrap_or(0);
    let k = if samples == 0 { l } else { samples.min(l) };
    let m = poles.len();
    if k < 2 * m + 1 {
        return Err(IdentError::IrfTooShort {
            len: k,
            order: m,
            need: 2 * m,
        });
    }
    let v: Vec<Complex64> = poles.iter().map(|p| (p.s() * irf.dt).exp()).collect();
    let mut a = DMatrix::<f64>::zeros(k, 2 * m);
    for (r, vr) in v.iter().enumerate() {
        let mut p = Complex64::new(1.0, 0.0);
        for t in 0..k {
            // 2 Re(A V^t) = 2 (a Re V^t − b Im V^t)
            a[(t, 2 * r)] = 2.0 * p.re;
            a[(t, 2 * r + 1)] = -2.0 * p.im;
            p *= vr;
        }
    }
    let qr = a.clone().qr();
    let rmat = qr.r();
    let q = qr.q();
    irf.h
        .iter()
        .map(|h| {
            let y = DVector::from_fn(k, |i, _| h[i]);
            let x = rmat
                .solve_upper_triangular(&(q.transpose() * y))
                .ok_or_else(|| IdentError::Singular("time-domain residues (Eq. 29)".into()))?;
            Ok((0..m)
                .map(|r| Complex64::new(x[2 * r], x[2 * r + 1]))
                .collect())
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::frf::{ChannelMeta, Point, Quantity};

    /// Receptance of a sum of modes A_r/(iω−s_r) + conj.
    pub(crate) fn synth(freq: &[f64], poles: &[Pole], res: &[Complex64]) -> Vec<Complex64> {
        freq.iter()
            .map(|f| {
                let iw = Complex64::new(0.0, 2.0 * PI * f);
                poles
                    .iter()
                    .zip(res)
                    .map(|(p, a)| a / (iw - p.s()) + a.conj() / (iw - p.s().conj()))
                    .sum()
            })
            .collect()
    }

    #[test]
    fn two_modes_exact_data_recovered() {
        let freq: Vec<f64> = (0..1025).map(|k| k as f64 * 0.5).collect();
        let poles = [
            Pole::from_freq_damping(60.0, 0.02),
            Pole::from_freq_damping(150.0, 0.01),
        ];
        let res = [Complex64::new(0.0, -1.0), Complex64::new(0.3, -0.5)];
        let set = FrfSet {
            channels: vec![ChannelMeta {
                name: "a".into(),
                response: Point::belt_radial(0.0),
                reference: Point::belt_radial(0.0),
                quantity: Quantity::Receptance,
                pressure_pa: 0.0,
                speed_mps: 0.0,
            }],
            data: vec![synth(&freq, &poles, &res)],
            freq_hz: freq,
        };
        let irf = impulse_response(&set).unwrap();
        let o = LsceOptions {
            max_order: 10,
            min_order: 2,
            ..Default::default()
        };
        let all = lsce_poles(&irf, &o).unwrap();
        // Order 10 (20 AR coefficients) fits the band-limited IRF; both modes within 1e-4.
        let last = &all.last().unwrap().poles;
        for p in &poles {
            let best = last
                .iter()
                .min_by(|a, b| {
                    (a.freq_hz - p.freq_hz)
                        .abs()
                        .total_cmp(&(b.freq_hz - p.freq_hz).abs())
                })
                .unwrap();
            assert!(
                (best.freq_hz / p.freq_hz - 1.0).abs() < 1e-4,
                "{best:?} vs {p:?}"
            );
            assert!(
                (best.damping_ratio / p.damping_ratio - 1.0).abs() < 1e-2,
                "{best:?} vs {p:?}"
            );
        }
    }

    #[test]
    fn time_residues_eq29_give_residue_ratios() {
        // Channel 2 has exactly −2× the residues of channel 1: the Eq. 29 least squares must
        // return that ratio for both poles (the absolute scale carries the IRF's 1/L factor).
        let freq: Vec<f64> = (0..1025).map(|k| k as f64 * 0.5).collect();
        let poles = [
            Pole::from_freq_damping(60.0, 0.02),
            Pole::from_freq_damping(150.0, 0.01),
        ];
        let res = [Complex64::new(0.2, -1.0), Complex64::new(0.3, -0.5)];
        let res2: Vec<Complex64> = res.iter().map(|a| a * -2.0).collect();
        let meta = |n: &str| ChannelMeta {
            name: n.into(),
            response: Point::belt_radial(0.0),
            reference: Point::belt_radial(0.0),
            quantity: Quantity::Receptance,
            pressure_pa: 0.0,
            speed_mps: 0.0,
        };
        let set = FrfSet {
            channels: vec![meta("a"), meta("b")],
            data: vec![synth(&freq, &poles, &res), synth(&freq, &poles, &res2)],
            freq_hz: freq,
        };
        let irf = impulse_response(&set).unwrap();
        let a = time_residues(&irf, &poles, 400).unwrap();
        for r in 0..2 {
            let ratio = a[1][r] / a[0][r];
            assert!((ratio - Complex64::new(-2.0, 0.0)).norm() < 1e-6, "{ratio}");
            // and the phase of the residue is the synthesised one (up to the real IRF scale)
            let ph = (a[0][r] / res[r]).arg();
            assert!(ph.abs() < 2e-2, "pole {r}: phase error {ph}");
        }
    }

    #[test]
    fn bounded_root_finding_is_exact_on_wide_range_and_refuses_nan() {
        // (z − 1e-6)(z − 1)(z − 1e6) = z³ − (1e6 + 1 + 1e-6) z² + (1e6 + 1 + 1e-6) z − 1:
        // roots twelve decades apart; balancing keeps each to its own relative accuracy.
        let e = 1e6 + 1.0 + 1e-6;
        let mut z = monic_roots(&[-1.0, e, -e]).unwrap();
        z.sort_by(|a, b| a.norm().total_cmp(&b.norm()));
        for (got, want) in z.iter().zip([1e-6, 1.0, 1e6]) {
            assert!((got - want).norm() < 1e-6 * want, "{got} vs {want}");
        }
        assert!(monic_roots(&[1.0, f64::NAN]).is_none());
        assert!(monic_roots(&[1.0, f64::INFINITY]).is_none());
        // The balanced matrix has the same eigenvalues as the original (similarity).
        let m = DMatrix::from_row_slice(3, 3, &[1.0, 1e8, 0.0, 1e-8, 2.0, 1e8, 0.0, 1e-8, 3.0]);
        let mut b = m.clone();
        balance(&mut b);
        let mut ev: Vec<f64> = bounded_eigenvalues(&m)
            .unwrap()
            .iter()
            .map(|z| z.re)
            .collect();
        ev.sort_by(f64::total_cmp);
        let mut eb: Vec<f64> = bounded_eigenvalues(&b)
            .unwrap()
            .iter()
            .map(|z| z.re)
            .collect();
        eb.sort_by(f64::total_cmp);
        for (x, y) in ev.iter().zip(&eb) {
            assert!((x - y).abs() < 1e-9, "{ev:?} vs {eb:?}");
        }
    }

    #[test]
    fn lag_sum_gram_matches_direct_sum() {
        let h = vec![
            (0..50).map(|k| (k as f64 * 0.3).sin()).collect::<Vec<_>>(),
            (0..50).map(|k| (k as f64 * 0.17).cos()).collect(),
        ];
        let lags = LagSums::new(&h, 8);
        for (i, j, rows) in [(0, 0, 40), (2, 5, 41), (7, 1, 40), (8, 8, 42)] {
            let direct: f64 = h
                .iter()
                .map(|c| (0..rows).map(|k| c[k + i] * c[k + j]).sum::<f64>())
                .sum();
            assert!((lags.gram(i, j, rows) - direct).abs() < 1e-12 * direct.abs().max(1.0));
        }
    }
}
