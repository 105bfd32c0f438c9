//! Is the misfit explained? Goodness of fit and residual trends of the baseline and of the
//! final model against the noise, the extra measured modes left without a partner, and the
//! verdict with its reasons.

use super::NOISE_IMPLAUSIBLE;
use super::data::distinct_pressures;
use super::noise::NoiseChoice;
use super::sections::extra_section;
use super::selection::State;
use crate::fitting::{FitOut, Problem};
use crate::report::{ExtraModes, Finding, Gof, OutlierRow};
use crate::stats;
use crate::table::{Family, ModalRow};

/// Goodness of fit, trends and extra modes of the baseline and of the final model.
pub(super) struct Adequacy {
    pub gof_base: Gof,
    pub trend_base: Gof,
    pub gof_ext: Gof,
    pub trend_ext: Gof,
    pub extra_modes: ExtraModes,
    /// A cause's name, `none` or `unexplained`.
    pub verdict: String,
}

/// The adequacy of `baseline` (with `params` free parameters) and of the final model `cur`
/// against the noise, the verdict, and its reasons appended to `warnings`.
#[allow(clippy::too_many_arguments)]
pub(super) fn assess(
    structural: &[ModalRow],
    full: &Problem,
    baseline: &State,
    params: usize,
    cur: &State,
    noise: &NoiseChoice,
    findings: &[Finding],
    outliers: &[OutlierRow],
    alpha: f64,
    warnings: &mut Vec<String>,
) -> Adequacy {
    let ns = structural.len();
    // Two tests (level and trend) per model share the level.
    let alpha_gof = alpha / 2.0;
    let gof_base = goodness(&baseline.full, params, ns, noise, alpha_gof);
    let trend_base = trend_test(structural, &baseline.full.residuals[..ns], noise, alpha_gof);
    let gof_ext = goodness(&cur.full, cur.free.len(), ns, noise, alpha_gof);
    let trend_ext = trend_test(structural, &cur.full.residuals[..ns], noise, alpha_gof);
    let extra_modes = extra_section(full, &baseline.full.model, &cur.full.model);
    // Scatter far beyond a hammer test's is a misfit of its own, not noise to judge against.
    let noise_implausible = !noise.known && noise.sigma > NOISE_IMPLAUSIBLE;
    if noise_implausible {
        warnings.push(format!(
            "the estimated noise {:.3} % is more than {:.1} %, beyond any hammer-test repeatability: the scatter is not explained (pass --noise if the data really are that noisy)",
            100.0 * noise.sigma,
            100.0 * NOISE_IMPLAUSIBLE
        ));
    }
    // A row left out as an outlier is a measured mode the model does not explain either.
    let base_misses = noise_implausible
        || gof_base.misfit
        || trend_base.misfit
        || extra_modes.unexplained_by_baseline > 0
        || extra_modes.labelled_without_partner_baseline > 0
        || !outliers.is_empty();
    // (a cause that explains the data may still be the verdict: its signature, not the
    // scatter, raised the estimate; `none` needs a baseline within a plausible noise)
    let ext_misses = gof_ext.misfit
        || trend_ext.misfit
        || extra_modes.unexplained > 0
        || extra_modes.labelled_without_partner > 0;
    let explained = !findings.is_empty() && !ext_misses;
    let verdict = if explained {
        findings[0].effect.clone()
    } else if base_misses || !findings.is_empty() {
        "unexplained".to_string()
    } else {
        "none".to_string()
    };
    let adequacy = Adequacy {
        gof_base,
        trend_base,
        gof_ext,
        trend_ext,
        extra_modes,
        verdict,
    };
    if adequacy.verdict == "unexplained" {
        warnings.extend(adequacy.unexplained_reasons(findings, outliers));
    }
    adequacy
}

impl Adequacy {
    /// Why the data are `unexplained`: the misses of the baseline (no finding) or of the
    /// extended model.
    fn unexplained_reasons(&self, findings: &[Finding], outliers: &[OutlierRow]) -> Vec<String> {
        let why = |g: &Gof, t: &Gof, unmatched: usize, labelled: usize, who: &str| {
            let mut v = Vec::new();
            if labelled > 0 {
                v.push(format!(
                    "{who} has no mode for {labelled} labelled row(s) (n, family, direction as given; null predictions in the mode table)"
                ));
            }
            if g.misfit {
                v.push(format!(
                    "{who} misses the data beyond the noise: {}",
                    g.text
                ));
            }
            if t.misfit {
                v.push(format!("{who} leaves a trend in the residuals: {}", t.text));
            }
            if unmatched > 0 {
                v.push(format!(
                    "{who} has no mode for {unmatched} of the {} extra measured modes (family 0 or not assigned)",
                    self.extra_modes.given
                ));
            }
            v
        };
        let mut out = Vec::new();
        if findings.is_empty() {
            if !outliers.is_empty() {
                out.push(format!(
                    "{} measured row(s) left out as outliers (above): the rest is within the noise, but no model explains those rows",
                    outliers.len()
                ));
            }
            out.extend(why(
                &self.gof_base,
                &self.trend_base,
                self.extra_modes.unexplained_by_baseline,
                self.extra_modes.labelled_without_partner_baseline,
                "the baseline",
            ));
            out.push("no cause of the catalogue explains it (none passes the significance and held-out tests)".into());
        } else {
            let names: Vec<&str> = findings.iter().map(|f| f.effect.as_str()).collect();
            out.extend(why(
                &self.gof_ext,
                &self.trend_ext,
                self.extra_modes.unexplained,
                self.extra_modes.labelled_without_partner,
                &format!("the model extended by {}", names.join(" + ")),
            ));
            out.push(format!(
                "{} improve(s) the fit significantly but do(es) not explain the data: the misfit is not (only) a cause of the catalogue",
                names.join(" + ")
            ));
        }
        out
    }
}

/// Goodness of fit of `fit` (with `params` free parameters) against the noise: χ² of RSS/σ²
/// on N − p dof (known noise) or F = [RSS/(N − p)]/σ² on (N − p, dof of σ²) (estimated).
/// A misfit is p < `alpha` AND an rms per dof above 1.2 σ (a 44 % excess variance: smaller
/// excesses are within what a noise level is known to).
fn goodness(
    fit: &FitOut,
    params: usize,
    structural: usize,
    noise: &NoiseChoice,
    alpha: f64,
) -> Gof {
    let n_res = fit.residuals.len();
    let dof1 = n_res.saturating_sub(params).max(1) as f64;
    let s2 = noise.sigma * noise.sigma;
    let (test, statistic, dof2, p_value) = if noise.known {
        let x = fit.rss / s2;
        ("chi2 of RSS/sigma^2", x, f64::NAN, stats::chi2_sf(x, dof1))
    } else {
        let f = fit.rss / dof1 / s2;
        (
            "F of (RSS/dof)/sigma^2",
            f,
            noise.dof,
            stats::f_sf(f, dof1, noise.dof),
        )
    };
    let ratio = (fit.rss / dof1).sqrt() / noise.sigma;
    let misfit = p_value < alpha && ratio > 1.2;
    Gof {
        test: test.into(),
        statistic,
        dof1,
        dof2,
        p_value,
        rms_over_noise: ratio,
        misfit,
        text: format!(
            "rms residual {:.3} % per dof over {structural} structural and {} extra modes = {ratio:.2} x the noise {:.3} %; {test} = {statistic:.1}, p = {p_value:.1e} (threshold {alpha:.1e})",
            100.0 * (fit.rss / dof1).sqrt(),
            n_res - structural,
            100.0 * noise.sigma
        ),
    }
}

/// Structure left in the structural residuals: their least-squares fit by, per family, a
/// constant, a linear and a quadratic term in n and a linear term in pressure (the trends a
/// missing effect leaves; white noise has none). Explained sum of squares / σ² ~ χ²_k (known
/// noise) or its mean over k in F(k, dof of σ²). A misfit is p < `alpha` AND the trend's rms
/// over the rows above 0.3 σ.
fn trend_test(rows: &[ModalRow], res: &[f64], noise: &NoiseChoice, alpha: f64) -> Gof {
    let mean_sd = |v: &[f64]| {
        let m = v.iter().sum::<f64>() / v.len().max(1) as f64;
        let sd = (v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / v.len().max(1) as f64).sqrt();
        (m, if sd > 0.0 { sd } else { 1.0 })
    };
    let ns: Vec<f64> = rows.iter().map(|r| r.n as f64).collect();
    let ps: Vec<f64> = rows.iter().map(|r| r.pressure_pa).collect();
    let (nm, nsd) = mean_sd(&ns);
    let (pm, psd) = mean_sd(&ps);
    let several_p = distinct_pressures(rows).len() >= 2;
    let mut cols: Vec<Vec<f64>> = Vec::new();
    for fam in [Family::InPhase, Family::AntiPhase] {
        let idx: Vec<usize> = (0..rows.len()).filter(|&i| rows[i].family == fam).collect();
        if idx.len() < 6 {
            continue;
        }
        let ind = |f: &dyn Fn(usize) -> f64| -> Vec<f64> {
            (0..rows.len())
                .map(|i| if rows[i].family == fam { f(i) } else { 0.0 })
                .collect()
        };
        cols.push(ind(&|_| 1.0));
        cols.push(ind(&|i| (ns[i] - nm) / nsd));
        cols.push(ind(&|i| ((ns[i] - nm) / nsd).powi(2)));
        if several_p {
            cols.push(ind(&|i| (ps[i] - pm) / psd));
        }
    }
    let k = cols.len();
    let s2 = noise.sigma * noise.sigma;
    let mut explained = 0.0;
    if k > 0 && rows.len() > k {
        let x = nalgebra::DMatrix::from_fn(rows.len(), k, |i, j| cols[j][i]);
        let y = nalgebra::DVector::from_column_slice(res);
        if let Ok(beta) = x.clone().svd(true, true).solve(&y, 1e-12) {
            explained = (&x * beta).norm_squared();
        }
    }
    let kf = k.max(1) as f64;
    let (test, statistic, dof2, p_value) = if k == 0 {
        ("trend (too few rows)", 0.0, f64::NAN, 1.0)
    } else if noise.known {
        let x = explained / s2;
        (
            "chi2 of the trend's sum of squares / sigma^2",
            x,
            f64::NAN,
            stats::chi2_sf(x, kf),
        )
    } else {
        let f = explained / kf / s2;
        (
            "F of the trend's mean square / sigma^2",
            f,
            noise.dof,
            stats::f_sf(f, kf, noise.dof),
        )
    };
    let trend_rms = (explained / rows.len().max(1) as f64).sqrt();
    let ratio = trend_rms / noise.sigma;
    let misfit = p_value < alpha && ratio > 0.3;
    Gof {
        test: test.into(),
        statistic,
        dof1: kf,
        dof2,
        p_value,
        rms_over_noise: ratio,
        misfit,
        text: format!(
            "trend in n and pressure ({k} terms) of rms {:.3} % = {ratio:.2} x the noise; {test} = {statistic:.1}, p = {p_value:.1e} (threshold {alpha:.1e})",
            100.0 * trend_rms
        ),
    }
}
