//! Shared checks of the hidden-effect tests.
#![allow(dead_code)]

use ringtire_diagnose::fitting::Problem;
use ringtire_diagnose::synth::SynthCase;
use ringtire_diagnose::{DiagnoseOptions, Report};

/// Noise given on even seeds, estimated from the residuals on odd ones (both paths are tested).
pub fn options_for(case: &SynthCase) -> DiagnoseOptions {
    DiagnoseOptions {
        noise: if case.seed.is_multiple_of(2) {
            Some(case.noise)
        } else {
            None
        },
        seed: case.seed,
        ..Default::default()
    }
}

/// rms over the measured rows of the relative difference between the fitted extended model and
/// the noise-free truth: how well the fitted extension reproduces the hidden physics.
pub fn prediction_error_vs_truth(case: &SynthCase, report: &Report) -> f64 {
    let rows: Vec<_> = case
        .measured
        .rows
        .iter()
        .filter(|r| r.family != ringtire_diagnose::table::Family::Other)
        .cloned()
        .collect();
    let prob = Problem::new(rows);
    let truth = prob.rel_errors(&case.truth);
    let fitted = prob.rel_errors(&report.extended_model);
    let d: Vec<f64> = truth
        .iter()
        .zip(&fitted)
        .filter_map(|(t, f)| {
            // rel_error = f_model/f_meas − 1, so the model-to-model difference is (1+f)/(1+t) − 1.
            Some((1.0 + (*f)?) / (1.0 + (*t)?) - 1.0)
        })
        .collect();
    (d.iter().map(|x| x * x).sum::<f64>() / d.len().max(1) as f64).sqrt()
}

/// Parameter check per cause, for the parameters that modal frequencies identify.
/// Returns a message on failure.
pub fn check_parameters(case: &SynthCase, report: &Report, effect: &str) -> Result<(), String> {
    let Some(f) = report.findings.iter().find(|f| f.effect == effect) else {
        return Err(format!("no finding '{effect}'"));
    };
    let truth = |s: &str| {
        case.truth_parameters
            .iter()
            .find(|(k, _)| k == s)
            .map(|p| p.1)
    };
    let rel =
        |s: &str| -> Option<f64> { Some((f.parameters.get(s)? - truth(s)?) / truth(s)?.abs()) };
    let fail = |m: String| {
        Err(format!(
            "{effect}: {m}; fitted {:?}, truth {:?}",
            f.parameters, case.truth_parameters
        ))
    };
    match effect {
        // η_s enters linearly: 30 % covers the correlation with E_sI_s at the weakest strengths.
        "sidewall_pretension" => match rel("eta_s") {
            Some(r) if r.abs() < 0.3 => Ok(()),
            r => fail(format!("eta_s relative error {r:?} >= 0.3")),
        },
        // The point mass sets the doublet split directly (first order): 30 %.
        "nonuniformity" => match rel("nu_m") {
            Some(r) if r.abs() < 0.3 => Ok(()),
            r => fail(format!("nu_m relative error {r:?} >= 0.3")),
        },
        // k_hub is seen through the n = 1 modes only, against 10 baseline parameters: a factor 4.
        "hub_compliance" => {
            let (Some(a), Some(b)) = (f.parameters.get("k_hub"), truth("k_hub")) else {
                return fail("k_hub missing".into());
            };
            if (a / b).log10().abs() < 0.6 {
                Ok(())
            } else {
                fail(format!("k_hub off by factor {:.2}", a / b))
            }
        }
        // Cavity (c, k) and the four quadratic coefficients are correlated combinations; what the
        // data identify is their effect on the modes: compare predictions with the truth instead.
        _ => {
            let e = prediction_error_vs_truth(case, report);
            if e < case.noise {
                Ok(())
            } else {
                fail(format!(
                    "extended model vs truth rms {e:.4} >= noise {:.4}",
                    case.noise
                ))
            }
        }
    }
}
