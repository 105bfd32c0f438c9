//! The hidden-effect suite (issue 5): 50 seeded cases, each with one cause from the catalogue
//! hidden in generated modal data; `diagnose` must name it, fit its parameters close to the truth,
//! and bring the held-out error down to the noise level; with FRFs, the extended model's FRF must
//! match the measured one better than the baseline's. A failure prints the seed.

mod common;

use rayon::prelude::*;
use ringtire_diagnose::diagnose;
use ringtire_diagnose::synth::{Hidden, generate};

const SEEDS: u64 = 50;
/// Held-out rms after extension, per case, in units of σ. The expected value is ≈ σ·√(1 + p/N)
/// ≈ 1.05-1.15σ; the χ² spread of 60-200 held-out rows and occasional fold-fit imperfection give
/// single cases up to ~2σ, so each case must stay below 2.25σ and the median below 1.3σ.
const AFTER_MAX_SIGMA: f64 = 2.25;
const AFTER_MEDIAN_SIGMA: f64 = 1.3;
// No seed may miss: every seed must name its cause. (Seed 10 used to miss: its cavity coupling,
// at its positive-definiteness limit, reached only 0.78 σ of unabsorbable signature against
// 0.95 % noise, an expected χ² gain of N·t² ≈ 48 but a held-out gain of 0.13 < 0.15. The
// generator now lowers such a case's noise so that the drawn t ∈ [1, 2] holds, see `synth`.)

#[test]
fn hidden_effect_is_named_fitted_and_removed_for_50_seeds() {
    let results: Vec<(u64, String, Result<f64, String>)> = (0..SEEDS)
        .into_par_iter()
        .map(|seed| {
            let case = generate(seed, &Hidden::Random, None);
            let effect = case.effects[0].clone();
            let r = (|| {
                let rep = diagnose(&case.measured, &case.base, &common::options_for(&case))
                    .map_err(|e| format!("diagnose failed: {e}"))?;
                if rep.verdict != effect {
                    return Err(format!(
                        "verdict '{}' (findings {:?})",
                        rep.verdict,
                        rep.findings.iter().map(|f| &f.effect).collect::<Vec<_>>()
                    ));
                }
                common::check_parameters(&case, &rep, &effect)?;
                // Cases with FRFs (~30 %): the extended model's point FRF must match the
                // measured one better than the baseline's.
                if !case.measured.frfs.is_empty() {
                    let f = rep.frf.as_ref().ok_or("FRF input but no FRF comparison")?;
                    if f.extended_rms_log10_error >= f.baseline_rms_log10_error {
                        return Err(format!(
                            "extended FRF log10 error {:.4} not below baseline {:.4}",
                            f.extended_rms_log10_error, f.baseline_rms_log10_error
                        ));
                    }
                }
                let after = rep.findings[0].heldout_rms_rel_error_after / case.noise;
                if after > AFTER_MAX_SIGMA {
                    return Err(format!(
                        "held-out rms after = {after:.2} sigma > {AFTER_MAX_SIGMA}"
                    ));
                }
                Ok(after)
            })();
            (seed, effect, r)
        })
        .collect();
    let mut failures = Vec::new();
    let mut afters = Vec::new();
    for (seed, effect, r) in &results {
        match r {
            Ok(a) => afters.push(*a),
            Err(m) => failures.push(format!("seed {seed} ({effect}): {m}")),
        }
    }
    let hits = results.iter().filter(|r| r.2.is_ok()).count();
    afters.sort_by(f64::total_cmp);
    let median = afters.get(afters.len() / 2).copied().unwrap_or(f64::NAN);
    println!(
        "hidden-effect hit rate: {hits}/{SEEDS}; median held-out rms after = {median:.2} sigma"
    );
    for f in &failures {
        println!("miss: {f}");
    }
    assert!(
        failures.is_empty(),
        "{} of {SEEDS} seeds failed:\n{}",
        failures.len(),
        failures.join("\n")
    );
    assert!(
        median < AFTER_MEDIAN_SIGMA,
        "median held-out rms after = {median:.2} sigma"
    );
}
