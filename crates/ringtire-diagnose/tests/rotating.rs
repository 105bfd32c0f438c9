//! Hidden effects in data that include a rotating run (issue 5: "at one or more pressures (and
//! speeds)"): one pressure is also measured at 8-25 m/s, where every structural mode n ≥ 1 is
//! split into its fixed-frame backward (`direction` −1) and forward (+1) waves. The diagnosis
//! must name the hidden cause, fit it close to the truth and reach the noise level, exactly as
//! for standing data. (No nonuniformity: a spinning irregularity makes the fixed-frame system
//! time-periodic, outside the modal model; see `SynthOptions::rotating`.)

mod common;

use rayon::prelude::*;
use ringtire_diagnose::diagnose;
use ringtire_diagnose::synth::{Hidden, SynthOptions, generate_with};
use ringtire_diagnose::table::Direction;

const SEEDS: std::ops::Range<u64> = 8000..8006;
/// As in the hidden-effect suite.
const AFTER_MAX_SIGMA: f64 = 2.25;

#[test]
fn hidden_effect_is_named_with_rotating_data() {
    let opts = SynthOptions {
        frf: Some(false),
        rotating: true,
        ..Default::default()
    };
    let bad: Vec<String> = SEEDS
        .into_par_iter()
        .filter_map(|seed| {
            let case = generate_with(seed, &Hidden::Random, &opts);
            let effect = case.effects[0].clone();
            let rows = &case.measured.rows;
            let rolling: Vec<_> = rows.iter().filter(|r| r.speed_mps > 0.0).collect();
            assert!(
                !rolling.is_empty()
                    && rolling.iter().any(|r| r.direction == Direction::Forward)
                    && rolling.iter().any(|r| r.direction == Direction::Backward)
                    && rolling
                        .iter()
                        .filter(|r| r.n >= 1)
                        .all(|r| r.direction != Direction::Standing),
                "seed {seed}: the rolling rows n >= 1 are not all forward/backward split"
            );
            let r = (|| {
                let rep = diagnose(&case.measured, &case.base, &common::options_for(&case))
                    .map_err(|e| format!("diagnose failed: {e}"))?;
                if rep.verdict != effect || rep.findings.len() != 1 {
                    return Err(format!(
                        "verdict '{}' (findings {:?})",
                        rep.verdict,
                        rep.findings.iter().map(|f| &f.effect).collect::<Vec<_>>()
                    ));
                }
                common::check_parameters(&case, &rep, &effect)?;
                let after = rep.findings[0].heldout_rms_rel_error_after / case.noise;
                if after > AFTER_MAX_SIGMA {
                    return Err(format!("held-out rms after = {after:.2} sigma"));
                }
                Ok(())
            })();
            r.err().map(|m| format!("seed {seed} ({effect}): {m}"))
        })
        .collect();
    println!(
        "rotating hidden-effect hit rate: {}/{}",
        SEEDS.count() - bad.len(),
        SEEDS.count()
    );
    assert!(bad.is_empty(), "{}", bad.join("\n"));
}
