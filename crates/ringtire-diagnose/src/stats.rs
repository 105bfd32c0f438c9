//! Distribution tails for the significance tests: χ² (likelihood ratio with known noise) and
//! F (nested least squares with estimated noise). Regularised incomplete gamma and beta by the
//! standard series / Lentz continued fractions (Numerical Recipes §6.2, §6.4).

fn ln_gamma(x: f64) -> f64 {
    // Lanczos, g = 7, n = 9; |rel err| < 1e-14 for x > 0.
    const C: [f64; 9] = [
        0.999_999_999_999_809_9,
        676.520_368_121_885_1,
        -1_259.139_216_722_402_8,
        771.323_428_777_653_1,
        -176.615_029_162_140_6,
        12.507_343_278_686_905,
        -0.138_571_095_265_720_12,
        9.984_369_578_019_572e-6,
        1.505_632_735_149_311_6e-7,
    ];
    if x < 0.5 {
        let pi = std::f64::consts::PI;
        return (pi / (pi * x).sin()).ln() - ln_gamma(1.0 - x);
    }
    let x = x - 1.0;
    let mut a = C[0];
    let t = x + 7.5;
    for (i, c) in C.iter().enumerate().skip(1) {
        a += c / (x + i as f64);
    }
    0.5 * (2.0 * std::f64::consts::PI).ln() + (x + 0.5) * t.ln() - t + a.ln()
}

/// Upper regularised incomplete gamma Q(a, x).
fn gamma_q(a: f64, x: f64) -> f64 {
    if x <= 0.0 {
        return 1.0;
    }
    let gln = ln_gamma(a);
    if x < a + 1.0 {
        let (mut sum, mut del, mut ap) = (1.0 / a, 1.0 / a, a);
        for _ in 0..1000 {
            ap += 1.0;
            del *= x / ap;
            sum += del;
            if del.abs() < sum.abs() * 1e-15 {
                break;
            }
        }
        1.0 - sum * (-x + a * x.ln() - gln).exp()
    } else {
        let tiny = 1e-300;
        let mut b = x + 1.0 - a;
        let mut c = 1.0 / tiny;
        let mut d = 1.0 / b;
        let mut h = d;
        for i in 1..1000 {
            let an = -(i as f64) * (i as f64 - a);
            b += 2.0;
            d = an * d + b;
            if d.abs() < tiny {
                d = tiny;
            }
            c = b + an / c;
            if c.abs() < tiny {
                c = tiny;
            }
            d = 1.0 / d;
            let del = d * c;
            h *= del;
            if (del - 1.0).abs() < 1e-15 {
                break;
            }
        }
        (-x + a * x.ln() - gln).exp() * h
    }
}

/// P(χ²_k > x).
pub fn chi2_sf(x: f64, k: f64) -> f64 {
    gamma_q(0.5 * k, 0.5 * x).clamp(0.0, 1.0)
}

fn beta_cf(a: f64, b: f64, x: f64) -> f64 {
    let tiny = 1e-300;
    let (qab, qap, qam) = (a + b, a + 1.0, a - 1.0);
    let mut c = 1.0;
    let mut d = 1.0 - qab * x / qap;
    if d.abs() < tiny {
        d = tiny;
    }
    d = 1.0 / d;
    let mut h = d;
    for m in 1..1000 {
        let m = m as f64;
        let m2 = 2.0 * m;
        let aa = m * (b - m) * x / ((qam + m2) * (a + m2));
        d = 1.0 + aa * d;
        d = if d.abs() < tiny { tiny } else { d };
        c = 1.0 + aa / c;
        c = if c.abs() < tiny { tiny } else { c };
        d = 1.0 / d;
        h *= d * c;
        let aa = -(a + m) * (qab + m) * x / ((a + m2) * (qap + m2));
        d = 1.0 + aa * d;
        d = if d.abs() < tiny { tiny } else { d };
        c = 1.0 + aa / c;
        c = if c.abs() < tiny { tiny } else { c };
        d = 1.0 / d;
        let del = d * c;
        h *= del;
        if (del - 1.0).abs() < 1e-15 {
            break;
        }
    }
    h
}

/// Regularised incomplete beta I_x(a, b).
fn beta_i(a: f64, b: f64, x: f64) -> f64 {
    if x <= 0.0 {
        return 0.0;
    }
    if x >= 1.0 {
        return 1.0;
    }
    let bt = (ln_gamma(a + b) - ln_gamma(a) - ln_gamma(b) + a * x.ln() + b * (1.0 - x).ln()).exp();
    if x < (a + 1.0) / (a + b + 2.0) {
        bt * beta_cf(a, b, x) / a
    } else {
        1.0 - bt * beta_cf(b, a, 1.0 - x) / b
    }
}

/// P(F_{d1,d2} > f).
pub fn f_sf(f: f64, d1: f64, d2: f64) -> f64 {
    if f <= 0.0 {
        return 1.0;
    }
    beta_i(0.5 * d2, 0.5 * d1, d2 / (d2 + d1 * f)).clamp(0.0, 1.0)
}

#[cfg(test)]
mod tests {
    use super::*;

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
}

/// Noise level estimated from the roughness of residuals along n, robust to a smooth model
/// error: the second differences d = r[n−1] − 2r[n] + r[n+1] of the relative residuals within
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

/// Median and MAD-scale (1.4826·MAD, the σ of normal data) of `v`; None when empty.
pub fn median_mad(v: &[f64]) -> Option<(f64, f64)> {
    let mut s: Vec<f64> = v.iter().copied().filter(|x| x.is_finite()).collect();
    if s.is_empty() {
        return None;
    }
    s.sort_by(f64::total_cmp);
    let med = s[s.len() / 2];
    let mut dev: Vec<f64> = s.iter().map(|x| (x - med).abs()).collect();
    dev.sort_by(f64::total_cmp);
    Some((med, 1.4826 * dev[dev.len() / 2]))
}
