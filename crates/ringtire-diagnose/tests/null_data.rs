//! Null data (no hidden effect, only noise): the verdict must be `none` for every seed.

mod common;

use rayon::prelude::*;
use ringtire_diagnose::diagnose;
use ringtire_diagnose::synth::{Hidden, SynthOptions, generate_with};

/// 64 standing cases and 6 with a rotating run (forward/backward split modes).
#[test]
fn null_data_yields_none_for_every_seed() {
    let seeds = 70u64;
    let bad: Vec<String> = (1000..1000 + seeds)
        .into_par_iter()
        .filter_map(|seed| {
            let opts = SynthOptions {
                frf: Some(false),
                rotating: seed >= 1064,
                ..Default::default()
            };
            let case = generate_with(seed, &Hidden::Null, &opts);
            match diagnose(&case.measured, &case.base, &common::options_for(&case)) {
                Ok(r) if r.verdict == "none" && r.findings.is_empty() => None,
                Ok(r) => Some(format!(
                    "seed {seed}: false cause '{}' ({})",
                    r.verdict, r.findings[0].evidence.text
                )),
                Err(e) => Some(format!("seed {seed}: error {e}")),
            }
        })
        .collect();
    println!("null false-positive rate: {}/{seeds}", bad.len());
    assert!(bad.is_empty(), "{}", bad.join("\n"));
}
