//! Least-squares frequency domain (LSFD) residues and mode shapes for given poles.
//!
//! Each channel is first turned into a receptance, H_rec = H/(iω)^k (k from its quantity;
//! the 0 Hz line is skipped), then fitted with
//! H_rec(ω) = Σ_r [A_r/(iω−s_r) + Ā_r/(iω−s̄_r)] + U − L/ω²,
//! complex residues A_r (m/N·rad/s), upper residual U and lower residual L. The design matrix
//! is common to all channels: one QR, all channels solved together.
//!
//! Multiple references: the residues of pole r form a matrix over (response point,
//! reference); its SVD gives the multiplicity (double modes of the axisymmetric tire have two
//! significant singular values) and the shapes (left singular vectors).

use crate::error::IdentError;
use crate::frf::{FrfSet, Point};
use crate::lsce::Pole;
use nalgebra::{DMatrix, DVector};
use num_complex::Complex64;
use std::f64::consts::PI;

/// Residues of all channels for the selected poles.
#[derive(Debug, Clone, PartialEq)]
pub struct Residues {
    pub poles: Vec<Pole>,
    /// `a[c][r]`: receptance residue of channel c, pole r.
    pub a: Vec<Vec<Complex64>>,
    /// Upper residual per channel (m/N).
    pub upper: Vec<Complex64>,
    /// Lower residual per channel (m/N·(rad/s)²).
    pub lower: Vec<Complex64>,
    /// Relative fit error |H − H_fit| / |H| over the band, per channel.
    pub fit_error: Vec<f64>,
}

/// Fits residues on the lines `f_lo <= f <= f_hi` (Hz).
pub fn lsfd(set: &FrfSet, poles: &[Pole], f_lo: f64, f_hi: f64) -> Result<Residues, IdentError> {
    set.validate().map_err(IdentError::Input)?;
    let lines: Vec<usize> = (0..set.freq_hz.len())
        .filter(|&k| set.freq_hz[k] > 0.0 && set.freq_hz[k] >= f_lo && set.freq_hz[k] <= f_hi)
        .collect();
    let m = poles.len();
    let ncol = 2 * m + 4;
    if lines.len() < ncol {
        return Err(IdentError::Input(format!(
            "LSFD: {} lines in [{f_lo}, {f_hi}] Hz, need at least {ncol}",
            lines.len()
        )));
    }
    let wmax = 2.0 * PI * set.freq_hz[lines[lines.len() - 1]];
    // Complex basis per line; real unknowns [Re A_r, Im A_r].., Re U, Im U, Re L, Im L.
    let basis = |w: f64| -> Vec<Complex64> {
        let iw = Complex64::new(0.0, w);
        let mut b = Vec::with_capacity(ncol);
        for p in poles {
            let s = p.s();
            let (g1, g2) = (1.0 / (iw - s), 1.0 / (iw - s.conj()));
            b.push(g1 + g2);
            b.push(Complex64::i() * (g1 - g2));
        }
        b.push(Complex64::new(1.0, 0.0));
        b.push(Complex64::i());
        // lower residual scaled by wmax² for conditioning
        let lr = -(wmax * wmax) / (w * w);
        b.push(Complex64::new(lr, 0.0));
        b.push(Complex64::new(0.0, lr));
        b
    };
    let nl = lines.len();
    let mut a = DMatrix::<f64>::zeros(2 * nl, ncol);
    for (row, &k) in lines.iter().enumerate() {
        let b = basis(2.0 * PI * set.freq_hz[k]);
        for (j, v) in b.iter().enumerate() {
            a[(2 * row, j)] = v.re;
            a[(2 * row + 1, j)] = v.im;
        }
    }
    // Column scaling for conditioning.
    let scale: Vec<f64> = (0..ncol).map(|j| a.column(j).norm().max(1e-300)).collect();
    for (j, s) in scale.iter().enumerate() {
        a.column_mut(j).iter_mut().for_each(|v| *v /= s);
    }
    let nc = set.data.len();
    let mut y = DMatrix::<f64>::zeros(2 * nl, nc);
    for (c, row) in set.data.iter().enumerate() {
        let kpow = set.channels[c].quantity.power();
        for (r, &k) in lines.iter().enumerate() {
            let iw = Complex64::new(0.0, 2.0 * PI * set.freq_hz[k]);
            let v = row[k] / iw.powi(kpow);
            y[(2 * r, c)] = v.re;
            y[(2 * r + 1, c)] = v.im;
        }
    }
    let qr = a.clone().qr();
    let x = qr
        .r()
        .solve_upper_triangular(&(qr.q().transpose() * &y))
        .ok_or_else(|| IdentError::Singular("LSFD design matrix (coincident poles?)".into()))?;
    let mut res = Residues {
        poles: poles.to_vec(),
        a: Vec::with_capacity(nc),
        upper: Vec::with_capacity(nc),
        lower: Vec::with_capacity(nc),
        fit_error: Vec::with_capacity(nc),
    };
    let fitted = &a * &x;
    for c in 0..nc {
        let col: Vec<f64> = (0..ncol).map(|j| x[(j, c)] / scale[j]).collect();
        res.a.push(
            (0..m)
                .map(|r| Complex64::new(col[2 * r], col[2 * r + 1]))
                .collect(),
        );
        res.upper.push(Complex64::new(col[2 * m], col[2 * m + 1]));
        res.lower
            .push(Complex64::new(col[2 * m + 2], col[2 * m + 3]) * wmax * wmax);
        let yc = y.column(c);
        let err = (fitted.column(c) - yc).norm() / yc.norm().max(1e-300);
        res.fit_error.push(err);
    }
    Ok(res)
}

/// A mode shape over response points, for one pole and one reference combination.
#[derive(Debug, Clone, PartialEq)]
pub struct Shape {
    /// Index of the pole in [`Residues::poles`].
    pub pole: usize,
    /// 0 for the dominant shape, 1 for the second (double modes).
    pub index: usize,
    /// Singular value of this shape relative to the dominant one.
    pub relative_sv: f64,
    pub points: Vec<Point>,
    pub values: Vec<Complex64>,
}

/// Shapes per pole from the residue matrix over (response point × reference). A second shape
/// is returned when its singular value exceeds `second_sv_ratio` × the first (double mode).
pub fn shapes(set: &FrfSet, res: &Residues, second_sv_ratio: f64) -> Vec<Shape> {
    // Distinct responses and references.
    let mut resp: Vec<Point> = Vec::new();
    let mut refs: Vec<Point> = Vec::new();
    let same = |a: &Point, b: &Point| {
        a.ring == b.ring && a.direction == b.direction && (a.angle_deg - b.angle_deg).abs() < 1e-9
    };
    for ch in &set.channels {
        if !resp.iter().any(|p| same(p, &ch.response)) {
            resp.push(ch.response);
        }
        if !refs.iter().any(|p| same(p, &ch.reference)) {
            refs.push(ch.reference);
        }
    }
    let mut out = Vec::new();
    for r in 0..res.poles.len() {
        let mut mat = DMatrix::<Complex64>::zeros(resp.len(), refs.len());
        for (c, ch) in set.channels.iter().enumerate() {
            let i = resp.iter().position(|p| same(p, &ch.response)).unwrap_or(0);
            let j = refs
                .iter()
                .position(|p| same(p, &ch.reference))
                .unwrap_or(0);
            mat[(i, j)] = res.a[c][r];
        }
        if refs.len() == 1 {
            out.push(Shape {
                pole: r,
                index: 0,
                relative_sv: 1.0,
                points: resp.clone(),
                values: mat.column(0).iter().copied().collect(),
            });
            continue;
        }
        if mat.iter().any(|v| !v.re.is_finite() || !v.im.is_finite()) {
            continue;
        }
        let Some(svd) = mat.try_svd(true, false, f64::EPSILON, 200 * refs.len().max(1)) else {
            continue;
        };
        let (Some(u), sv) = (svd.u, svd.singular_values) else {
            continue;
        };
        let s0 = sv[0].max(1e-300);
        for k in 0..sv.len().min(2) {
            if k == 1 && sv[1] < second_sv_ratio * s0 {
                break;
            }
            out.push(Shape {
                pole: r,
                index: k,
                relative_sv: sv[k] / s0,
                points: resp.clone(),
                values: u.column(k).iter().map(|v| v * sv[k]).collect(),
            });
        }
    }
    out
}

/// Modal assurance criterion between two complex shapes (0..1).
pub fn mac(a: &[Complex64], b: &[Complex64]) -> f64 {
    let num: Complex64 = a.iter().zip(b).map(|(x, y)| x.conj() * y).sum();
    let na: f64 = a.iter().map(|x| x.norm_sqr()).sum();
    let nb: f64 = b.iter().map(|x| x.norm_sqr()).sum();
    if na == 0.0 || nb == 0.0 {
        0.0
    } else {
        num.norm_sqr() / (na * nb)
    }
}

/// Reconstructs channel c's FRF (its own quantity) at frequency f (Hz) from the residues.
pub fn reconstruct(res: &Residues, c: usize, quantity_power: i32, f: f64) -> Complex64 {
    let w = 2.0 * PI * f;
    let iw = Complex64::new(0.0, w);
    let mut h: Complex64 = res
        .poles
        .iter()
        .zip(&res.a[c])
        .map(|(p, a)| a / (iw - p.s()) + a.conj() / (iw - p.s().conj()))
        .sum();
    h += res.upper[c] - res.lower[c] / (w * w);
    h * iw.powi(quantity_power)
}

/// Solves a small dense real least-squares problem (used by labelling).
/// None for non-finite input or when the SVD does not converge within its iteration bound.
pub(crate) fn lstsq(a: &DMatrix<f64>, b: &DVector<f64>) -> Option<DVector<f64>> {
    if a.iter().chain(b.iter()).any(|v| !v.is_finite()) {
        return None;
    }
    let svd = a
        .clone()
        .try_svd(true, true, f64::EPSILON, 200 * a.ncols().max(1))?;
    svd.solve(b, 1e-12).ok()
}
