//! The diagnosis: baseline fit, per-cause extended fits, held-out comparison, significance test,
//! greedy forward selection, gain with bootstrap uncertainty, and whether the misfit is
//! explained at all.
//!
//! Residuals: relative frequency residuals r = (f_pred − f_meas)/f_meas of the labelled
//! structural rows, then of the extra measured modes (family 0 or not assigned), matched as in
//! `fitting`. A gross outlier of the first baseline fit (`screen_outliers`) is left out with a
//! warning.
//!
//! Noise σ (`choose_noise`), never the rms of the residuals of a model under test (that would
//! absorb a model error): `--noise`; else the scatter of replicated rows (a model error moves
//! every replicate alike); else the identification's per-mode uncertainty; else the
//! roughness of the baseline residuals along n ([`crate::stats::roughness_noise`]: a smooth model error
//! cancels in second differences); else an assumed hammer-test repeatability.
//! - σ known: likelihood ratio Λ = (RSS_before − RSS_after)/σ² ~ χ²_q under "no effect"
//!   (q = number of added parameters);
//! - σ estimated (with ν degrees of freedom): F = [(RSS_before − RSS_after)/q]/σ² ~ F(q, ν).
//!
//! Verdict: a cause only when the extended model explains the data (goodness of fit and residual
//! trends within the noise, every extra mode matched); `none` when the baseline does; else
//! `unexplained`, with the reasons in `warnings`.
//!
//! A cause is significant when p < α/(number of candidates) (Bonferroni) AND the held-out gain
//! 1 − rms_after/rms_before exceeds `min_gain` with its bootstrap 5 % quantile above 0.
//!
//! Held-out data: with ≥ 3 pressures, leave-one-interior-pressure-out and an interleaved split of
//! modes, pooled (every row held out once per scheme; the bootstrap resamples rows); otherwise the
//! split of modes alone.
//!
//! Selection: greedy forward rounds, every remaining cause refitted on top of the accepted ones.
//! When no single cause passes, the pairs of causes whose in-sample test alone passes are fitted
//! jointly (both orders of the DE search) and tested as one nested model, each member also on top
//! of the other. A two-cause model is re-tested backwards: the first cause must still pass the
//! in-sample test on top of the second, else it is dropped.
//!
//! Rooms, in the order [`diagnose`] runs them:
//! - `data`: structural rows and extras, the [`DataSummary`](crate::causes::DataSummary);
//! - `baseline`: the baseline's free parameters, its first fit and the outlier screening;
//! - `folds`: the held-out folds and held-out errors;
//! - `noise`: the noise level and its source;
//! - `selection`: the extended fits, forward selection, joint pairs, backward re-test;
//! - `significance`: the χ²/F test and the bootstrap of the held-out gain;
//! - `adequacy`: goodness of fit, residual trends, extra modes, the verdict;
//! - `sections`: the per-mode tables of the report;
//! - [`streams`]: the seed of every random stream.

mod adequacy;
mod baseline;
mod data;
mod folds;
mod noise;
mod sections;
mod selection;
mod significance;
pub mod streams;

use crate::causes::catalogue;
use crate::error::DiagnoseError;
use crate::fitting::Budget;
use crate::model::{ModelKind, TireModel};
use crate::report::{Extended, GoodnessOfFit, NoiseInfo, Report};
use crate::table::Measured;

pub use baseline::baseline_free;
pub(crate) use baseline::law_params;
pub use noise::{HAMMER_NOISE_MAX, NOISE_FLOOR, NOISE_IMPLAUSIBLE};

use adequacy::Adequacy;
use baseline::BaselineFit;
use noise::NoiseChoice;
use selection::{Search, Selection, State};
use significance::{Judge, paired};

/// Options of [`diagnose`].
#[derive(Clone, Debug)]
pub struct DiagnoseOptions {
    /// Relative 1-σ frequency noise (e.g. 0.005); None: estimated from the baseline residuals.
    pub noise: Option<f64>,
    /// Family-wise significance level of the χ²/F test (Bonferroni-split over candidates).
    pub alpha: f64,
    /// Minimum held-out gain 1 − after/before for a finding.
    pub min_gain: f64,
    /// Seed of DE and bootstrap.
    pub seed: u64,
    /// Bootstrap resamples of the held-out gain.
    pub bootstrap: usize,
    /// At most this many findings (greedy forward selection rounds).
    pub max_findings: usize,
    /// Optimiser budgets.
    pub budget: Budget,
    /// Folds of the mode split when there are fewer than 3 pressures.
    pub mode_folds: usize,
    /// Relative 1-σ noise assumed when it is neither given nor estimable (too few modes per
    /// family and operating point for the roughness estimate): the repeatability of
    /// hammer-test frequencies, 0.2-0.5 %.
    pub default_noise: f64,
    /// A baseline residual this many MAD-scales from the median (and more than 5 % off, and
    /// unlike the same mode at the other operating points) is an outlier, left out with a warning.
    pub outlier_z: f64,
}

impl Default for DiagnoseOptions {
    fn default() -> Self {
        Self {
            noise: None,
            alpha: 1e-3,
            min_gain: 0.15,
            seed: 1,
            bootstrap: 400,
            max_findings: 3,
            budget: Budget::default(),
            mode_folds: 4,
            default_noise: 0.003,
            outlier_z: ringtire_ident::outliers::OUTLIER_Z,
        }
    }
}

/// Runs the whole diagnosis. `base` supplies the fixed parameters and the start of the fit; its
/// `kind` selects the baseline (ring, or the beam of Eq. 1 for the paper's Fig. 14 case).
pub fn diagnose(
    measured: &Measured,
    base: &TireModel,
    opts: &DiagnoseOptions,
) -> Result<Report, DiagnoseError> {
    check_inputs(measured, opts)?;
    let mut warnings: Vec<String> = Vec::new();
    let at_rest = data::travelling_at_rest(measured);
    if at_rest > 0 {
        warnings.push(format!(
            "{at_rest} row(s) at speed 0 are labelled forward/backward (direction +1/-1): at rest the two travelling waves are the two members of one standing doublet, so they are compared with the model's standing (direction 0) modes"
        ));
    }
    let rows = data::Rows::split(measured);
    let base = rows.model_for(base);
    let bl = baseline::fit_baseline(measured, rows, &base, opts, &mut warnings)?;
    let folds = folds::make_folds(
        &bl.rows.structural,
        &bl.rows.extras,
        &bl.rows.data,
        opts.mode_folds,
    );
    folds.check_training_size(bl.free.len())?;
    let baseline_state = State::baseline(bl.free.clone(), bl.fit.clone(), &bl.full, &folds, opts);
    let ns = bl.rows.structural.len();
    let noise = noise::choose_noise(
        measured,
        &bl.rows.struct_index,
        &bl.rows.structural,
        &baseline_state.full.residuals[..ns],
        opts,
        &mut warnings,
    );

    let causes = catalogue();
    let applicable: Vec<usize> = (0..causes.len())
        .filter(|&i| causes[i].applies(&base, &bl.rows.data))
        .collect();
    let judge = Judge {
        noise: noise.sigma,
        known_noise: noise.known,
        noise_dof: noise.dof,
        n: bl.full.len(),
        opts,
    };
    let search = Search {
        causes: &causes,
        applicable: &applicable,
        base: &base,
        data: &bl.rows.data,
        full: &bl.full,
        folds: &folds,
        opts,
        judge: &judge,
        alpha_each: opts.alpha / applicable.len().max(1) as f64,
    };
    let sel = search.select(&baseline_state);

    let adequacy = adequacy::assess(
        &bl.rows.structural,
        &bl.full,
        &baseline_state,
        bl.free.len(),
        &sel.cur,
        &noise,
        &sel.findings,
        &bl.outliers,
        opts.alpha,
        &mut warnings,
    );
    let names: Vec<String> = sel
        .accepted
        .iter()
        .map(|&i| causes[i].name().to_string())
        .collect();
    Ok(assemble(
        measured,
        &base,
        bl,
        &baseline_state,
        &noise,
        &folds.scheme,
        sel,
        names,
        adequacy,
        warnings,
    ))
}

/// The option and table checks that come before any fit.
fn check_inputs(measured: &Measured, opts: &DiagnoseOptions) -> Result<(), DiagnoseError> {
    measured.validate()?;
    if let Some(s) = opts.noise
        && !(s.is_finite() && s > 0.0 && s < 0.5)
    {
        return Err(DiagnoseError::Option {
            option: "noise",
            reason: format!("{s} must be a relative 1-sigma in (0, 0.5)"),
        });
    }
    Ok(())
}

/// The report of a finished diagnosis. `effects`: names of the accepted causes, in order.
#[allow(clippy::too_many_arguments)]
fn assemble(
    measured: &Measured,
    base: &TireModel,
    bl: BaselineFit,
    baseline_state: &State,
    noise: &NoiseChoice,
    heldout_scheme: &str,
    sel: Selection,
    effects: Vec<String>,
    adequacy: Adequacy,
    warnings: Vec<String>,
) -> Report {
    let full = &bl.full;
    let baseline = sections::baseline_section(&baseline_state.full.model, baseline_state, full);
    let extended_rows = sections::mode_rows(&sel.cur.full.model, full);
    let fitted: Vec<(String, f64)> = baseline_state
        .free
        .iter()
        .map(|fp| {
            (
                fp.symbol.clone(),
                baseline_state
                    .full
                    .model
                    .get_symbol(&fp.symbol)
                    .unwrap_or(f64::NAN),
            )
        })
        .collect();
    let (hb, ha) = paired(&baseline_state.heldout, &sel.cur.heldout);
    let cur = sel.cur;
    Report {
        verdict: adequacy.verdict,
        warnings,
        model: match base.kind {
            ModelKind::Ring => "ring".into(),
            ModelKind::Beam => "beam".into(),
        },
        tire: base.name.clone(),
        noise: NoiseInfo {
            rel_sigma: noise.sigma,
            source: noise.source.clone(),
            rows: full.len(),
            baseline_parameters: bl.free.len(),
            known: noise.known,
            dof: noise.dof,
            roughness_rel_sigma: noise.roughness.map(|r| r.sigma),
        },
        heldout_scheme: heldout_scheme.to_string(),
        baseline: crate::report::Baseline {
            fitted_parameters: fitted.into_iter().collect(),
            ..baseline
        },
        goodness_of_fit: GoodnessOfFit {
            baseline: adequacy.gof_base,
            baseline_trend: adequacy.trend_base,
            extended: adequacy.gof_ext,
            extended_trend: adequacy.trend_ext,
        },
        extra_modes: adequacy.extra_modes,
        outliers: bl.outliers,
        findings: sel.findings,
        candidates: sel.candidates,
        extended: Extended {
            effects,
            heldout_rms_rel_error_before: rms(&hb),
            heldout_rms_rel_error_after: rms(&ha),
            in_sample_rms_rel_error: rms(&cur.full.residuals),
            modes: extended_rows,
        },
        frf: crate::frf::compare(
            &baseline_state.full.model,
            &cur.full.model,
            &measured.frfs,
            &measured.rows,
        ),
        extended_model: cur.full.model.clone(),
        baseline_model: baseline_state.full.model.clone(),
        measured: measured.clone(),
    }
}

/// Root mean square of `v`; NaN when empty.
fn rms(v: &[f64]) -> f64 {
    if v.is_empty() {
        f64::NAN
    } else {
        (v.iter().map(|x| x * x).sum::<f64>() / v.len() as f64).sqrt()
    }
}
