//! Two simultaneous hidden causes (issue 5): 12 seeded cases, each a random pair of distinct
//! causes from the catalogue at detectable magnitudes (the generator's t ∈ [1, 2], measured
//! against what the baseline plus the other cause can absorb). Both must be reported, ranked
//! (greedy forward selection with a joint-pair search and a backward re-test), each with a
//! positive held-out gain, and the final model must reach the noise level. A failure prints the
//! seed.

mod common;

use rayon::prelude::*;
use ringtire_diagnose::diagnose;
use ringtire_diagnose::synth::{Hidden, generate};

const SEEDS: std::ops::Range<u64> = 7000..7012;
/// Final held-out rms in σ: ≈ σ·√(1 + p/N) ≈ 1.1σ expected with up to 18 parameters.
const AFTER_MAX_SIGMA: f64 = 2.0;

#[test]
fn two_simultaneous_causes_are_both_found() {
    let bad: Vec<String> = SEEDS
        .into_par_iter()
        .filter_map(|seed| {
            let case = generate(seed, &Hidden::RandomPair, Some(false));
            let pair = &case.effects;
            assert_eq!(pair.len(), 2, "seed {seed}: generator gave {pair:?}");
            let rep = match diagnose(&case.measured, &case.base, &common::options_for(&case)) {
                Ok(r) => r,
                Err(e) => return Some(format!("seed {seed}: {e}")),
            };
            let found: Vec<&str> = rep.findings.iter().map(|f| f.effect.as_str()).collect();
            let after = rep.extended.heldout_rms_rel_error_after / case.noise;
            let mut why = Vec::new();
            if !(found.len() == 2 && pair.iter().all(|p| found.contains(&p.as_str()))) {
                why.push("wrong set of causes".to_string());
            }
            if !rep.findings.iter().all(|f| f.gain > 0.0) {
                why.push("a finding without held-out gain".into());
            }
            if after >= AFTER_MAX_SIGMA {
                why.push(format!("final held-out {after:.2} sigma"));
            }
            // With two causes their parameters trade off (e.g. a point mass against a cavity
            // coupling, both on shape B's radial motion); what the data identify is their joint
            // effect, so the fitted two-cause model is compared with the truth's modes instead
            // of parameter by parameter.
            let e = common::prediction_error_vs_truth(&case, &rep);
            if e >= case.noise {
                why.push(format!(
                    "extended model vs truth rms {e:.4} >= noise {:.4}",
                    case.noise
                ));
            }
            (!why.is_empty()).then(|| {
                format!(
                    "seed {seed} {pair:?} (t {:?}): found {found:?}: {}",
                    case.strength,
                    why.join("; ")
                )
            })
        })
        .collect();
    println!(
        "two-cause hit rate: {}/{}",
        SEEDS.count() - bad.len(),
        SEEDS.count()
    );
    assert!(bad.is_empty(), "{}", bad.join("\n"));
}
