//! Mode labelling: circumferential wave number n, family and travelling direction.
//!
//! * **n**: least-squares fit of the complex shape ψ(φ_i) at the measured angles with
//!   c₊ e^{−inφ} + c₋ e^{+inφ} (n = 0: a constant) for n = 0..=n_max; the label is the n with
//!   the largest explained fraction q_n = |Pψ|²/|ψ|² (the quality figure). n_max is at most
//!   half the number of distinct angles (beyond that n aliases with N−n).
//! * **direction**: with a time factor e^{iωt} (the Im s > 0 pole), c₊ e^{i(ωt−nφ)} travels
//!   towards +φ, the spin direction (docs/ARCHITECTURE.md: forward ∝ e^{i(ωt − nθ)}). The
//!   forward fraction |c₊|²/(|c₊|²+|c₋|²) > 1 − `direction_threshold` gives +1, below
//!   `direction_threshold` gives −1, otherwise 0 (standing). A tire at rest (speed 0) is
//!   always 0, and so is n = 0.
//! * **family**: where both rings are measured in the same direction, the belt and sidewall
//!   coefficients (c₊, c₋) of the same n are compared: Re⟨c_belt, c_side⟩ > 0 is in phase
//!   (family 1), < 0 anti-phase (family 2) — the sign of V/V_s in MODEL.md §7.1. Quality:
//!   |Re⟨·,·⟩|/|⟨·,·⟩|.

use crate::frf::{Direction, Ring};
use crate::lsfd::Shape;
use nalgebra::{DMatrix, DVector};
use num_complex::Complex64;
use ringtire::mode_class::{self, Family};
use serde::{Deserialize, Serialize};

/// Result of the wave-number fit of one shape on one ring and direction.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct WaveFit {
    pub n: usize,
    /// Explained fraction of |ψ|² by the wave number n (0..1).
    pub quality: f64,
    /// Coefficient of e^{−inφ} (forward travelling).
    pub forward: (f64, f64),
    /// Coefficient of e^{+inφ} (backward travelling).
    pub backward: (f64, f64),
}

impl WaveFit {
    fn c(&self) -> (Complex64, Complex64) {
        (
            Complex64::new(self.forward.0, self.forward.1),
            Complex64::new(self.backward.0, self.backward.1),
        )
    }
    /// |c₊|²/(|c₊|²+|c₋|²).
    pub fn forward_fraction(&self) -> f64 {
        let (a, b) = self.c();
        let t = a.norm_sqr() + b.norm_sqr();
        if t > 0.0 { a.norm_sqr() / t } else { 0.5 }
    }
}

fn fit_n(angles_rad: &[f64], psi: &[Complex64], n: usize) -> (f64, Complex64, Complex64) {
    let total: f64 = psi.iter().map(|v| v.norm_sqr()).sum();
    if total == 0.0 {
        return (0.0, Complex64::default(), Complex64::default());
    }
    let ncol = if n == 0 { 1 } else { 2 };
    // Real-valued LS of the complex problem: [Re; Im] blocks.
    let m = psi.len();
    let mut a = DMatrix::<f64>::zeros(2 * m, 2 * ncol);
    let mut b = DVector::<f64>::zeros(2 * m);
    for (i, (&phi, v)) in angles_rad.iter().zip(psi).enumerate() {
        let cols: Vec<Complex64> = if n == 0 {
            vec![Complex64::new(1.0, 0.0)]
        } else {
            vec![
                Complex64::from_polar(1.0, -(n as f64) * phi),
                Complex64::from_polar(1.0, n as f64 * phi),
            ]
        };
        for (j, e) in cols.iter().enumerate() {
            // (x + iy) e = (x e_re − y e_im) + i (x e_im + y e_re)
            a[(2 * i, 2 * j)] = e.re;
            a[(2 * i, 2 * j + 1)] = -e.im;
            a[(2 * i + 1, 2 * j)] = e.im;
            a[(2 * i + 1, 2 * j + 1)] = e.re;
        }
        b[2 * i] = v.re;
        b[2 * i + 1] = v.im;
    }
    let Some(x) = crate::lsfd::lstsq(&a, &b) else {
        return (0.0, Complex64::default(), Complex64::default());
    };
    let fit = &a * &x;
    let q = fit.norm_squared() / total;
    let cp = Complex64::new(x[0], x[1]);
    let cm = if n == 0 {
        Complex64::default()
    } else {
        Complex64::new(x[2], x[3])
    };
    (q.min(1.0), cp, cm)
}

/// Fits the wave number of a shape sampled at `angles_deg` (see the module docs).
/// `n_max` is capped at half the number of distinct angles. None for fewer than 2 points.
pub fn fit_wave_number(angles_deg: &[f64], psi: &[Complex64], n_max: usize) -> Option<WaveFit> {
    if angles_deg.len() != psi.len() || psi.len() < 2 {
        return None;
    }
    let mut distinct: Vec<f64> = angles_deg.iter().map(|a| a.rem_euclid(360.0)).collect();
    distinct.sort_by(|a, b| a.total_cmp(b));
    distinct.dedup_by(|a, b| (*a - *b).abs() < 1e-6);
    let cap = (distinct.len() / 2).min(n_max);
    let rad: Vec<f64> = angles_deg.iter().map(|a| a.to_radians()).collect();
    let mut best: Option<WaveFit> = None;
    for n in 0..=cap {
        let (q, cp, cm) = fit_n(&rad, psi, n);
        // A higher n must explain clearly more (1e-6) to win: ties go to the lower n.
        if best.is_none_or(|b| q > b.quality + 1e-6) {
            best = Some(WaveFit {
                n,
                quality: q,
                forward: (cp.re, cp.im),
                backward: (cm.re, cm.im),
            });
        }
    }
    best
}

/// Labelling thresholds.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LabelOptions {
    /// Highest wave number tried.
    pub n_max: usize,
    /// Minimum explained fraction for n to be assigned (else n is left empty).
    pub min_quality: f64,
    /// Forward fraction below which a wave is backward (above 1 − this: forward).
    pub direction_threshold: f64,
    /// Second singular value ratio for a double mode (see [`crate::lsfd::shapes`]).
    pub double_mode_ratio: f64,
}

impl Default for LabelOptions {
    fn default() -> Self {
        Self {
            n_max: 12,
            min_quality: 0.6,
            direction_threshold: 0.25,
            double_mode_ratio: 0.1,
        }
    }
}

/// Label of one identified mode.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ModeLabel {
    pub n: Option<usize>,
    /// In phase or anti-phase; None when only one ring is measured or n is unknown.
    pub family: Option<Family>,
    /// Travelling direction (standing at rest or when not resolved).
    pub direction: mode_class::Direction,
    /// Explained fraction of the wave-number fit (belt if measured, else sidewall).
    pub n_quality: f64,
    /// |Re⟨c_belt,c_side⟩|/|⟨c_belt,c_side⟩|, 0 when not assessed.
    pub family_quality: f64,
    /// Forward fraction of the travelling-wave fit.
    pub forward_fraction: f64,
}

/// Labels one shape. `speed_mps` = 0 forces direction 0 (standing waves at rest).
pub fn label_shape(shape: &Shape, speed_mps: f64, opts: &LabelOptions) -> ModeLabel {
    let pick = |ring: Ring, dir: Direction| -> (Vec<f64>, Vec<Complex64>) {
        shape
            .points
            .iter()
            .zip(&shape.values)
            .filter(|(p, _)| p.ring == ring && p.direction == dir)
            .map(|(p, v)| (p.angle_deg, *v))
            .unzip()
    };
    // Preferred direction: radial if measured on the belt, else tangential.
    let mut best_dir = Direction::Radial;
    let (mut ba, mut bv) = pick(Ring::Belt, Direction::Radial);
    if ba.len() < 2 {
        let t = pick(Ring::Belt, Direction::Tangential);
        if t.0.len() >= 2 {
            (ba, bv) = t;
            best_dir = Direction::Tangential;
        }
    }
    let (sa, sv) = pick(Ring::Sidewall, best_dir);
    let belt_fit = fit_wave_number(&ba, &bv, opts.n_max);
    let side_fit = fit_wave_number(&sa, &sv, opts.n_max);
    let main = belt_fit.or(side_fit);
    let Some(main) = main else {
        return ModeLabel {
            n: None,
            family: None,
            direction: mode_class::Direction::Standing,
            n_quality: 0.0,
            family_quality: 0.0,
            forward_fraction: 0.5,
        };
    };
    let n = (main.quality >= opts.min_quality).then_some(main.n);
    let ff = main.forward_fraction();
    let direction = direction_of(ff, speed_mps == 0.0 || main.n == 0 || n.is_none(), opts);
    let (mut family, mut fq) = (None, 0.0);
    if let (Some(bf), Some(n), true) = (belt_fit, n, sa.len() >= 2) {
        let rad: Vec<f64> = sa.iter().map(|a| a.to_radians()).collect();
        let (_, sp, sm) = fit_n(&rad, &sv, n);
        (family, fq) = family_of(bf.c(), (sp, sm));
    }
    ModeLabel {
        n,
        family,
        direction,
        n_quality: main.quality,
        family_quality: fq,
        forward_fraction: ff,
    }
}

/// Travel direction from the forward fraction `ff` of the main ring's shape; `standing` forces
/// a standing label (at rest, n = 0, or no n).
fn direction_of(ff: f64, standing: bool, opts: &LabelOptions) -> mode_class::Direction {
    if standing {
        mode_class::Direction::Standing
    } else if ff > 1.0 - opts.direction_threshold {
        mode_class::Direction::Forward
    } else if ff < opts.direction_threshold {
        mode_class::Direction::Backward
    } else {
        mode_class::Direction::Standing
    }
}

/// Family from the travelling-wave coefficients (c₊, c₋) of the belt and the sidewall: the
/// sign of the real part of their inner product (in phase > 0), and |Re|/|·| as its quality.
/// None when either shape is zero.
fn family_of(
    (bp, bm): (Complex64, Complex64),
    (sp, sm): (Complex64, Complex64),
) -> (Option<Family>, f64) {
    let ip = bp.conj() * sp + bm.conj() * sm;
    if ip.norm() > 0.0 {
        let family = if ip.re > 0.0 {
            Family::InPhase
        } else {
            Family::AntiPhase
        };
        (Some(family), ip.re.abs() / ip.norm())
    } else {
        (None, 0.0)
    }
}

/// Labels a mode of known wave number `n` from its travelling-wave coefficients (c₊ of
/// e^{−inφ}, c₋ of e^{+inφ}) on the main ring (belt if measured, else sidewall) and, when
/// both rings are measured, on the sidewall (`side`): direction and family by the same rules as
/// [`label_shape`] (module docs). `n_quality` (0..1) is how well the mode explains its data;
/// below `min_quality` the mode gets no n.
pub fn label_harmonic(
    n: usize,
    main: (Complex64, Complex64),
    side: Option<(Complex64, Complex64)>,
    n_quality: f64,
    speed_mps: f64,
    opts: &LabelOptions,
) -> ModeLabel {
    let (bp, bm) = main;
    let t = bp.norm_sqr() + bm.norm_sqr();
    let ff = if t > 0.0 { bp.norm_sqr() / t } else { 0.5 };
    let labelled = n_quality >= opts.min_quality;
    let direction = direction_of(ff, speed_mps == 0.0 || n == 0 || !labelled, opts);
    let (family, fq) = match (side, labelled) {
        (Some(side), true) => family_of(main, side),
        _ => (None, 0.0),
    };
    ModeLabel {
        n: labelled.then_some(n),
        family,
        direction,
        n_quality,
        family_quality: fq,
        forward_fraction: ff,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wave_number_and_direction_of_synthetic_shapes() {
        let angles: Vec<f64> = (0..16).map(|i| i as f64 * 22.5).collect();
        for n in 0..=8usize {
            // Standing wave cos n(φ − 10°)
            let psi: Vec<Complex64> = angles
                .iter()
                .map(|a| {
                    Complex64::new((n as f64 * (a - 10.0).to_radians()).cos(), 0.0)
                        * Complex64::new(0.3, -1.0)
                })
                .collect();
            let w = fit_wave_number(&angles, &psi, 12).unwrap();
            assert_eq!(w.n, n);
            assert!(w.quality > 1.0 - 1e-12);
            if (1..8).contains(&n) {
                assert!((w.forward_fraction() - 0.5).abs() < 1e-9);
                // Forward travelling e^{−inφ}
                let fw: Vec<Complex64> = angles
                    .iter()
                    .map(|a| Complex64::from_polar(1.0, -(n as f64) * a.to_radians()))
                    .collect();
                assert!(
                    fit_wave_number(&angles, &fw, 12)
                        .unwrap()
                        .forward_fraction()
                        > 1.0 - 1e-9
                );
            }
        }
    }
}
