//! Extra modes with an empty `family` (and some with an empty `n`: cavity, wheel/hub, a split
//! doublet's other member) are read and used as evidence; misfit is never explained away: garbage gets `unexplained` (or a refusal), never
//! `none` or a cause; a harmonic number beyond the model's harmonics is refused by row.

use rayon::prelude::*;
use ringtire_diagnose::stats::roughness_noise;
use ringtire_diagnose::synth::{Hidden, SynthOptions, generate_with};
use ringtire_diagnose::table::{Direction, Family, UnassignedRow};
use ringtire_diagnose::{DiagnoseError, DiagnoseOptions, Measured, ModalRow, diagnose};

const CATALOGUE: &[&str] = &[
    "cavity",
    "pressure_nonlinearity",
    "sidewall_pretension",
    "nonuniformity",
    "hub_compliance",
    "ring_coupling",
];

/// Cavity and hub-compliance cases of the generator with the truth's non-structural modes
/// (cavity modes; wheel translation and torsion) written as rows with an empty family, every
/// second one also with an empty n. The table goes through the CSV writer and reader (the
/// format's empty fields), the noise is not given on odd seeds. The cause must be named, and
/// the extended model must give every extra mode a partner within the window while the
/// fixed-wheel, cavity-free baseline gives none (it has no family-0 mode at all).
#[test]
fn empty_family_extras_are_read_and_name_cavity_and_hub() {
    let jobs: Vec<(&str, u64)> = ["cavity", "hub_compliance"]
        .iter()
        .flat_map(|&c| (0..3u64).map(move |s| (c, 40 + s)))
        .collect();
    let bad: Vec<String> = jobs
        .par_iter()
        .filter_map(|&(cause, seed)| {
            let case = generate_with(
                seed,
                &Hidden::Given(vec![cause.into()]),
                &SynthOptions {
                    frf: Some(false),
                    extras: true,
                    ..Default::default()
                },
            );
            let text = case.measured.to_csv_string();
            assert!(
                text.lines().any(|l| l.contains(",,,0,")),
                "seed {seed}: no row with empty n and family in the CSV"
            );
            let measured = Measured::from_csv_str(&text, "extras.csv").expect("valid table");
            assert_eq!(measured.unassigned.len(), case.measured.unassigned.len());
            assert!(!measured.unassigned.is_empty(), "{cause} seed {seed}: no extras");
            let opts = DiagnoseOptions {
                noise: seed.is_multiple_of(2).then_some(case.noise),
                seed,
                ..Default::default()
            };
            let r = match diagnose(&measured, &case.base, &opts) {
                Ok(r) => r,
                Err(e) => return Some(format!("{cause} seed {seed}: error {e}")),
            };
            let x = &r.extra_modes;
            let ok = r.verdict == cause
                && x.given == measured.unassigned.len()
                && x.matched_by_extended == x.given
                && x.matched_by_baseline == 0;
            (!ok).then(|| {
                format!(
                    "{cause} seed {seed}: verdict {} findings {:?}, extras {} matched {} (baseline {}), warnings {:?}",
                    r.verdict,
                    r.findings.iter().map(|f| &f.effect).collect::<Vec<_>>(),
                    x.given,
                    x.matched_by_extended,
                    x.matched_by_baseline,
                    r.warnings
                )
            })
        })
        .collect();
    assert!(bad.is_empty(), "{}", bad.join("\n"));
}

/// A nonuniformity case whose upper doublet members are written with an empty family (every
/// second one also with an empty n): the only labelled rows are then single per key, and the
/// split is seen only through the unassigned rows. The nonuniformity must still be named and
/// every unassigned row matched by the extended model (the doublet's other member).
#[test]
fn doublet_members_without_family_name_the_nonuniformity() {
    let bad: Vec<String> = [300u64, 301]
        .par_iter()
        .filter_map(|&seed| {
            let case = generate_with(
                seed,
                &Hidden::Given(vec!["nonuniformity".into()]),
                &SynthOptions {
                    frf: Some(false),
                    ..Default::default()
                },
            );
            let rows = &case.measured.rows;
            let mut m = Measured::default();
            for (i, r) in rows.iter().enumerate() {
                let upper = rows.iter().enumerate().any(|(j, q)| {
                    j != i
                        && q.pressure_pa == r.pressure_pa
                        && (q.n, q.family, q.direction) == (r.n, r.family, r.direction)
                        && q.freq_hz < r.freq_hz
                });
                if upper {
                    let k = m.unassigned.len();
                    let mut x = UnassignedRow::from(r);
                    x.n = k.is_multiple_of(2).then_some(r.n as u32);
                    x.family = None;
                    m.unassigned.push(x);
                } else {
                    m.rows.push(r.clone());
                }
            }
            assert!(m.unassigned.len() >= 8, "seed {seed}: too few doublets");
            let opts = DiagnoseOptions {
                noise: seed.is_multiple_of(2).then_some(case.noise),
                seed,
                ..Default::default()
            };
            let r = diagnose(&m, &case.base, &opts).expect("diagnosis");
            let x = &r.extra_modes;
            (r.verdict != "nonuniformity" || x.matched_by_extended != x.given).then(|| {
                format!(
                    "seed {seed}: verdict {} findings {:?}, {} of {} unassigned matched; {:?}",
                    r.verdict,
                    r.findings.iter().map(|f| &f.effect).collect::<Vec<_>>(),
                    x.matched_by_extended,
                    x.given,
                    r.warnings
                )
            })
        })
        .collect();
    assert!(bad.is_empty(), "{}", bad.join("\n"));
}

/// A noise-only case of the generator (no hidden cause), by seed.
fn null_case(seed: u64) -> ringtire_diagnose::synth::SynthCase {
    generate_with(
        seed,
        &Hidden::Null,
        &SynthOptions {
            frf: Some(false),
            ..Default::default()
        },
    )
}

/// Garbage, with the noise not given (the path where a residual-based noise estimate would
/// absorb the misfit): family labels 1 <-> 2 swapped; the n order reversed within every family
/// and pressure (frequencies falling with n at n >= 2, a trend no ring has); one row at 1e30 Hz.
/// None may be `none` or a cause; the 1e30 Hz row must be flagged, by its index.
#[test]
fn garbage_is_unexplained_never_none_or_a_cause() {
    let cases: Vec<(&str, u64)> = vec![("swapped", 2001), ("reversed_n", 2002), ("1e30", 2003)];
    let bad: Vec<String> = cases
        .par_iter()
        .filter_map(|&(kind, seed)| {
            let case = null_case(seed);
            let mut rows = case.measured.rows.clone();
            let mut flagged_row = None;
            match kind {
                "swapped" => {
                    for r in rows.iter_mut() {
                        r.family = match r.family {
                            Family::InPhase => Family::AntiPhase,
                            Family::AntiPhase => Family::InPhase,
                            Family::Other => Family::Other,
                        };
                    }
                }
                "reversed_n" => {
                    let orig = rows.clone();
                    let (lo, hi) = (
                        orig.iter().map(|r| r.n).min().unwrap(),
                        orig.iter().map(|r| r.n).max().unwrap(),
                    );
                    for r in rows.iter_mut() {
                        let m = lo + hi - r.n;
                        r.freq_hz = orig
                            .iter()
                            .find(|q| {
                                q.pressure_pa == r.pressure_pa && q.family == r.family && q.n == m
                            })
                            .map(|q| q.freq_hz)
                            .unwrap();
                    }
                }
                _ => {
                    let k = rows.len() / 3;
                    rows[k].freq_hz = 1e30;
                    flagged_row = Some(k);
                }
            }
            let opts = DiagnoseOptions {
                seed,
                ..Default::default()
            };
            let r = match diagnose(&Measured::from_rows(rows), &case.base, &opts) {
                Ok(r) => r,
                // A refusal is an acceptable answer to garbage.
                Err(_) => return None,
            };
            let mut why = Vec::new();
            if r.verdict == "none" || CATALOGUE.contains(&r.verdict.as_str()) {
                why.push(format!("verdict {}", r.verdict));
            }
            if r.verdict == "unexplained" && r.warnings.is_empty() {
                why.push("unexplained without a reason".into());
            }
            if let Some(k) = flagged_row
                && !(r.outliers.len() == 1
                    && r.outliers[0].measured_row == k
                    && r.warnings.iter().any(|w| w.contains(&format!("row {k} "))))
            {
                why.push(format!("row {k} at 1e30 Hz not flagged: {:?}", r.outliers));
            }
            (!why.is_empty())
                .then(|| format!("{kind} (seed {seed}): {}; {:?}", why.join("; "), r.warnings))
        })
        .collect();
    assert!(bad.is_empty(), "{}", bad.join("\n"));
}

/// Scatter of 5 % (ten times a hammer test's repeatability) added to a noise-only case, the noise
/// not given: the roughness estimate is then far above any plausible measurement noise, so the
/// verdict is `unexplained` with that reason, never `none` judged against the scatter itself.
#[test]
fn implausible_scatter_is_unexplained_not_noise() {
    use rand::SeedableRng;
    let case = null_case(2004);
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(2004);
    let mut rows = case.measured.rows.clone();
    for r in rows.iter_mut() {
        r.freq_hz *= 1.0 + 0.05 * standard_normal(&mut rng);
    }
    let opts = DiagnoseOptions {
        seed: 2004,
        ..Default::default()
    };
    let r = diagnose(&Measured::from_rows(rows), &case.base, &opts).expect("a result");
    assert_eq!(r.verdict, "unexplained", "{:?}", r.warnings);
    assert!(
        r.warnings
            .iter()
            .any(|w| w.contains("beyond any hammer-test")),
        "{:?}",
        r.warnings
    );
}

/// The library refuses a harmonic number beyond the model's harmonics by row and field before
/// anything is sized by it (n = 999999999 would otherwise size the harmonic blocks).
#[test]
fn huge_harmonic_number_is_refused_by_row() {
    let case = null_case(2004);
    let mut rows: Vec<ModalRow> = case.measured.rows.clone();
    rows[5].n = 999_999_999;
    let e = diagnose(
        &Measured::from_rows(rows),
        &case.base,
        &DiagnoseOptions::default(),
    )
    .unwrap_err();
    assert!(
        matches!(
            e,
            DiagnoseError::BadValue {
                row: 5,
                field: "n",
                ..
            }
        ),
        "{e}"
    );
    let text = "pressure_Pa,speed_mps,n,family,direction,freq_Hz,damping_ratio\n8e5,0,2,1,0,64,\n8e5,0,999999999,1,0,70,\n";
    let e = Measured::from_csv_str(text, "m.csv").unwrap_err();
    assert!(e.to_string().starts_with("m.csv, line 3"), "{e}");
}

/// The roughness noise estimate does not absorb a smooth model error: white noise σ = 0.3 %
/// on 6 pressures × 2 families × n = 1..8 plus a trend 0.02·((n − 4.5)/3.5)² + 0.01·p/p_max
/// (rms ≈ 5σ) gives σ̂ within 25 % of σ (its dof ≈ 0.52 × 72 ≈ 37: 2.5 standard errors of
/// σ̂ ≈ 1/√(2·37) ≈ 12 %), while the rms of the residuals is several times σ.
#[test]
fn roughness_noise_ignores_a_smooth_trend() {
    use rand::SeedableRng;
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
    let sigma = 0.003;
    let mut rows = Vec::new();
    let mut res = Vec::new();
    for p in [3e5, 4e5, 5e5, 6e5, 7e5, 8e5] {
        for family in [Family::InPhase, Family::AntiPhase] {
            for n in 1..=8usize {
                rows.push(ModalRow {
                    pressure_pa: p,
                    speed_mps: 0.0,
                    n,
                    family,
                    direction: Direction::Standing,
                    freq_hz: 100.0,
                    damping_ratio: f64::NAN,
                    source: None,
                });
                let x = (n as f64 - 4.5) / 3.5;
                res.push(0.02 * x * x + 0.01 * p / 8e5 + sigma * standard_normal(&mut rng));
            }
        }
    }
    let est = roughness_noise(&rows, &res).expect("enough differences");
    let rms = (res.iter().map(|r| r * r).sum::<f64>() / res.len() as f64).sqrt();
    assert!(
        (est.sigma / sigma - 1.0).abs() < 0.25,
        "sigma estimate {} vs {sigma}",
        est.sigma
    );
    assert!(rms > 4.0 * sigma, "trend too weak for the test: rms {rms}");
}

/// Standard normal by Box-Muller (no distribution crate needed).
fn standard_normal(rng: &mut rand_chacha::ChaCha8Rng) -> f64 {
    use rand::Rng;
    let u1: f64 = rng.r#gen::<f64>().max(1e-300);
    let u2: f64 = rng.r#gen();
    (-2.0 * u1.ln()).sqrt() * (2.0 * std::f64::consts::PI * u2).cos()
}
