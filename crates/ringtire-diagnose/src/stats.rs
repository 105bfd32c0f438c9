//! Distribution tails for the significance tests: χ² (likelihood ratio with known noise) and
//! F (nested least squares with estimated noise), from `statrs`'s regularised incomplete gamma
//! and beta functions; the edge cases the diagnosis can meet are decided here, before them.

use statrs::function::{beta::checked_beta_reg, gamma::checked_gamma_ur};

/// A degree-of-freedom count a distribution is defined for: finite and > 0.
fn valid_dof(k: f64) -> bool {
    k > 0.0 && k.is_finite()
}

/// P(χ²_k > x). 1 for x ≤ 0, 0 for x = ∞, NaN when x or k is NaN or k is not a finite
/// positive number (no distribution to take a tail of).
pub fn chi2_sf(x: f64, k: f64) -> f64 {
    if x.is_nan() {
        return f64::NAN;
    }
    if 0.5 * x <= 0.0 {
        return 1.0;
    }
    if !valid_dof(k) {
        return f64::NAN;
    }
    if x == f64::INFINITY {
        return 0.0;
    }
    // Q(k/2, x/2); both arguments are finite and > 0 here, the only domain error it reports.
    checked_gamma_ur(0.5 * k, 0.5 * x).map_or(f64::NAN, |q| q.clamp(0.0, 1.0))
}

/// P(F_{d1,d2} > f) = I_{d2/(d2 + d1 f)}(d2/2, d1/2). 1 for f ≤ 0, 0 for f = ∞, NaN when an
/// argument is NaN or a dof is not a finite positive number.
pub fn f_sf(f: f64, d1: f64, d2: f64) -> f64 {
    if f.is_nan() {
        return f64::NAN;
    }
    if f <= 0.0 {
        return 1.0;
    }
    if !valid_dof(d1) || !valid_dof(d2) {
        return f64::NAN;
    }
    if f == f64::INFINITY {
        return 0.0;
    }
    let x = (d2 / (d2 + d1 * f)).clamp(0.0, 1.0);
    checked_beta_reg(0.5 * d2, 0.5 * d1, x).map_or(f64::NAN, |p| p.clamp(0.0, 1.0))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The x at which a decreasing tail `sf` equals `alpha`, by bisection on [0, hi].
    fn critical_value(sf: impl Fn(f64) -> f64, alpha: f64, hi: f64) -> f64 {
        let (mut lo, mut hi) = (0.0, hi);
        for _ in 0..200 {
            let mid = 0.5 * (lo + hi);
            if sf(mid) > alpha {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        0.5 * (lo + hi)
    }

    /// Reference values from standard tables (scipy.stats): χ²_1 at 3.841 → 0.05, χ²_4 at 13.277 → 0.01,
    /// F(2, 20) at 3.493 → 0.05, F(4, 60) at 3.649 → 0.01. Tolerance 2e-4 absolute (table rounding).
    #[test]
    fn tails_match_tables() {
        assert!((chi2_sf(3.841, 1.0) - 0.05).abs() < 2e-4);
        assert!((chi2_sf(13.277, 4.0) - 0.01).abs() < 2e-4);
        assert!((f_sf(3.493, 2.0, 20.0) - 0.05).abs() < 2e-4);
        assert!((f_sf(3.649, 4.0, 60.0) - 0.01).abs() < 2e-4);
        assert!((chi2_sf(0.0, 3.0) - 1.0).abs() < 1e-12);
    }

    /// Upper critical values of the printed χ² table (α = 0.05: k = 1, 5, 10 → 3.841, 11.070,
    /// 18.307; α = 0.01: k = 4 → 13.277). The table rounds to three decimals, so the exact
    /// quantile lies within half a unit of the last printed digit, 5e-4.
    #[test]
    fn chi2_critical_values_match_the_printed_table() {
        for (alpha, k, table) in [
            (0.05, 1.0, 3.841),
            (0.05, 5.0, 11.070),
            (0.05, 10.0, 18.307),
            (0.01, 4.0, 13.277),
        ] {
            let q = critical_value(|x| chi2_sf(x, k), alpha, 100.0);
            assert!(
                (q - table).abs() <= 5e-4,
                "chi2({alpha}; {k}) = {q}, table {table}"
            );
        }
    }

    /// Upper critical values of the printed F tables (α = 0.05: F(3, 20) = 3.10, F(2, 20) =
    /// 3.49; α = 0.01: F(4, 60) = 3.65), printed to two decimals: half a unit is 5e-3.
    #[test]
    fn f_critical_values_match_the_printed_table() {
        for (alpha, d1, d2, table) in [
            (0.05, 3.0, 20.0, 3.10),
            (0.05, 2.0, 20.0, 3.49),
            (0.01, 4.0, 60.0, 3.65),
        ] {
            let q = critical_value(|f| f_sf(f, d1, d2), alpha, 100.0);
            assert!(
                (q - table).abs() <= 5e-3,
                "F({alpha}; {d1}, {d2}) = {q}, table {table}"
            );
        }
    }

    /// Closed forms: χ²_2 has sf e^{−x/2}; F(2, 2) has sf 1/(1 + f). Both are evaluated by
    /// continued fractions, converged to ~1e-15 relative, so 1e-12 leaves room for rounding.
    #[test]
    fn tails_match_closed_forms() {
        for x in [0.01_f64, 0.5, 1.0, 3.0, 10.0, 40.0] {
            let exact = (-0.5 * x).exp();
            assert!(
                (chi2_sf(x, 2.0) - exact).abs() <= 1e-12 * exact,
                "chi2_2({x})"
            );
            let exact = 1.0 / (1.0 + x);
            assert!(
                (f_sf(x, 2.0, 2.0) - exact).abs() <= 1e-12 * exact,
                "F_22({x})"
            );
        }
    }

    /// What the diagnosis relies on at the edges: no evidence at a zero statistic, full evidence
    /// at an infinite one, NaN (never a number that looks like a verdict) for NaN or a dof that
    /// defines no distribution, and a finite tail for a tiny dof.
    #[test]
    fn edges() {
        assert_eq!(chi2_sf(0.0, 3.0), 1.0);
        assert_eq!(chi2_sf(-1.0, 3.0), 1.0);
        assert_eq!(chi2_sf(f64::INFINITY, 3.0), 0.0);
        assert!(chi2_sf(f64::NAN, 3.0).is_nan());
        assert!(chi2_sf(1.0, f64::NAN).is_nan());
        assert!(chi2_sf(1.0, 0.0).is_nan());
        assert!(chi2_sf(1.0, f64::INFINITY).is_nan());
        assert_eq!(f_sf(0.0, 2.0, 5.0), 1.0);
        assert_eq!(f_sf(-3.0, 2.0, 5.0), 1.0);
        assert_eq!(f_sf(f64::INFINITY, 2.0, 5.0), 0.0);
        assert!(f_sf(f64::NAN, 2.0, 5.0).is_nan());
        assert!(f_sf(1.0, 0.0, 5.0).is_nan());
        assert!(f_sf(1.0, 2.0, f64::NAN).is_nan());
        // χ² with k → 0 puts its mass at 0: the tail beyond a fixed x vanishes like k.
        let tiny = chi2_sf(3.841, 1e-12);
        assert!(tiny > 0.0 && tiny < 1e-12, "{tiny}");
        // Subnormal statistics stay in the domain (x/2 would underflow to 0).
        assert_eq!(chi2_sf(f64::MIN_POSITIVE * f64::EPSILON, 1.0), 1.0);
        let p = f_sf(1e-300, 1.0, 1.0);
        assert!(p > 0.999 && p <= 1.0, "{p}");
    }
}

/// Noise level estimated from the roughness of residuals along n, robust to a smooth model
/// error: the second differences d = r[n−1] − 2r\[n\] + r[n+1] of the relative residuals within
/// one operating point, family, direction and doublet member (ordered by n) have variance 6σ²
/// for white noise, while a trend in n (quadratic or slower) cancels in them. Differences beyond
/// 3.5 MAD-scales (a localised misfit, an outlier) are left out; the trimmed mean square is
/// divided by 6·0.989 (the trimming's bias for normal noise).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RoughnessNoise {
    /// Relative 1-σ frequency noise.
    pub sigma: f64,
    /// Effective χ² degrees of freedom of σ² (0.52 per kept difference: their overlap and the
    /// trimming, from simulation of normal noise), for the F tests.
    pub dof: f64,
    /// Second differences used.
    pub terms: usize,
    /// Second differences left out as localised misfit.
    pub trimmed: usize,
}

/// [`RoughnessNoise`] of the residuals `res` (one per row of `rows`); None with fewer than 12
/// second differences.
pub fn roughness_noise(rows: &[crate::table::ModalRow], res: &[f64]) -> Option<RoughnessNoise> {
    use crate::table::same;
    // Member index within (op, n, family, direction): 0 for single rows, 0/1 for doublets.
    let member: Vec<usize> = (0..rows.len())
        .map(|i| {
            let r = &rows[i];
            (0..rows.len())
                .filter(|&j| {
                    let q = &rows[j];
                    same(q.pressure_pa, r.pressure_pa)
                        && same(q.speed_mps, r.speed_mps)
                        && (q.n, q.family, q.direction) == (r.n, r.family, r.direction)
                        && (q.freq_hz, j) < (r.freq_hz, i)
                })
                .count()
        })
        .collect();
    let mut done = vec![false; rows.len()];
    let mut d2: Vec<f64> = Vec::new();
    for i in 0..rows.len() {
        if done[i] {
            continue;
        }
        let r = &rows[i];
        let mut seq: Vec<usize> = (0..rows.len())
            .filter(|&j| {
                let q = &rows[j];
                same(q.pressure_pa, r.pressure_pa)
                    && same(q.speed_mps, r.speed_mps)
                    && (q.family, q.direction, member[j]) == (r.family, r.direction, member[i])
            })
            .collect();
        for &j in &seq {
            done[j] = true;
        }
        seq.sort_by_key(|&j| rows[j].n);
        for w in seq.windows(3) {
            let d = res[w[0]] - 2.0 * res[w[1]] + res[w[2]];
            if d.is_finite() {
                d2.push(d);
            }
        }
    }
    if d2.len() < 12 {
        return None;
    }
    let mut abs: Vec<f64> = d2.iter().map(|d| d.abs()).collect();
    abs.sort_by(f64::total_cmp);
    let mad_scale = 1.4826 * abs[abs.len() / 2];
    let kept: Vec<f64> = d2
        .iter()
        .copied()
        .filter(|d| d.abs() <= 3.5 * mad_scale)
        .collect();
    if kept.is_empty() {
        return None;
    }
    let ms = kept.iter().map(|d| d * d).sum::<f64>() / kept.len() as f64;
    Some(RoughnessNoise {
        sigma: (ms / (6.0 * 0.989)).sqrt(),
        dof: 0.52 * kept.len() as f64,
        terms: kept.len(),
        trimmed: d2.len() - kept.len(),
    })
}

/// Median and MAD-scale of `v` (shared with the outlier screening of `ringtire fit`).
pub use ringtire_ident::outliers::median_mad;
