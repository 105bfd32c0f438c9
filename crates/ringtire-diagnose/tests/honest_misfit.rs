//! The report does not explain misfit away: extras are matched only to modes they can be, the
//! counts of unexplained modes agree with the verdict, and replicated rows give a noise level a
//! model error cannot raise.

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use ringtire::modal_table::ModalRow as CoreRow;
use ringtire::{Direction, Family};
use ringtire_diagnose::fitting::Problem;
use ringtire_diagnose::synth::{Hidden, SynthCase, SynthOptions, generate_with};
use ringtire_diagnose::table::UnassignedRow;
use ringtire_diagnose::{DiagnoseOptions, Measured, ModalRow, Report, diagnose};

fn null_case(seed: u64, rotating: bool) -> SynthCase {
    generate_with(
        seed,
        &Hidden::Null,
        &SynthOptions {
            frf: Some(false),
            rotating,
            ..Default::default()
        },
    )
}

fn run(measured: &Measured, case: &SynthCase) -> Report {
    let opts = DiagnoseOptions {
        seed: case.seed,
        ..Default::default()
    };
    diagnose(measured, &case.base, &opts).expect("a report")
}

/// The verdict and the counts tell one story: a cause or `none` leaves no measured mode without
/// a partner; `unexplained` has a reason in the counts or the goodness-of-fit flags.
fn counts_agree(r: &Report) -> Result<(), String> {
    let x = &r.extra_modes;
    let g = &r.goodness_of_fit;
    let ext_left = x.unexplained + x.labelled_without_partner;
    let base_left = x.unexplained_by_baseline + x.labelled_without_partner_baseline;
    let ok = match r.verdict.as_str() {
        "none" => base_left == 0 && r.findings.is_empty(),
        "unexplained" => {
            !r.warnings.is_empty()
                && (ext_left > 0
                    || g.extended.misfit
                    || g.extended_trend.misfit
                    || (r.findings.is_empty() && (base_left > 0 || !r.outliers.is_empty()))
                    || g.baseline.misfit
                    || g.baseline_trend.misfit
                    || r.warnings
                        .iter()
                        .any(|w| w.contains("beyond any hammer-test")))
        }
        _ => ext_left == 0 && !g.extended.misfit && !g.extended_trend.misfit,
    };
    if ok {
        Ok(())
    } else {
        Err(format!(
            "verdict {} with extra_modes {{given {}, unexplained_by_baseline {}, unexplained {}, labelled_without_partner_baseline {}, labelled_without_partner {}}}; warnings {:?}",
            r.verdict,
            x.given,
            x.unexplained_by_baseline,
            x.unexplained,
            x.labelled_without_partner_baseline,
            x.labelled_without_partner,
            r.warnings
        ))
    }
}

/// An unassigned peak at 30 Hz in a table that labels no n = 0 mode: the baseline must not
/// refit its n = 0 mode onto it (nothing else constrains that mode). An unassigned extra may
/// only be a family-0 mode (wheel, cavity) or the other member of a pair the table labels at
/// that operating point; the baseline has neither at 30 Hz, so the peak is unexplained.
#[test]
fn an_unassigned_peak_is_not_absorbed_by_an_unobserved_ring_mode() {
    let case = null_case(2101, false);
    let rows: Vec<ModalRow> = case
        .measured
        .rows
        .iter()
        .filter(|r| r.n != 0)
        .cloned()
        .collect();
    let p = rows[0].pressure_pa;
    let mut measured = Measured::from_rows(rows);
    measured.unassigned.push(UnassignedRow {
        row: CoreRow {
            pressure_pa: p,
            speed_mps: 0.0,
            n: None,
            family: None,
            direction: Direction::Standing,
            freq_hz: 30.0,
            damping_ratio: None,
        },
        source: None,
    });
    let r = run(&measured, &case);
    assert_ne!(r.verdict, "none", "{:?}", r.warnings);
    assert_eq!(r.extra_modes.given, 1);
    assert_eq!(
        r.extra_modes.unexplained_by_baseline, 1,
        "{:?}",
        r.extra_modes
    );
    assert!(
        r.extra_modes.modes[0].freq_baseline_hz.is_none(),
        "{:?}",
        r.extra_modes.modes[0]
    );
    counts_agree(&r).unwrap();
}

/// A labelled row the model has no mode for (an n = 0 row marked forward-travelling at speed:
/// n = 0 does not travel) is not screened as an outlier (its penalty is no measured error): it
/// is counted in `extra_modes.labelled_without_partner*`, named in the warnings, and makes the
/// verdict `unexplained`.
#[test]
fn a_row_without_partner_is_counted_and_named() {
    let case = null_case(2102, true);
    let mut rows = case.measured.rows.clone();
    let rolling = rows
        .iter()
        .find(|r| r.speed_mps > 0.0 && r.n == 0 && r.family == Family::InPhase)
        .expect("an n = 0 row at speed")
        .clone();
    rows.push(ModalRow {
        direction: Direction::Forward,
        ..rolling
    });
    let r = run(&Measured::from_rows(rows), &case);
    assert_eq!(r.verdict, "unexplained", "{:?}", r.warnings);
    assert!(r.outliers.is_empty(), "{:?}", r.outliers);
    assert_eq!(r.extra_modes.labelled_without_partner_baseline, 1);
    assert_eq!(r.extra_modes.labelled_without_partner, 1);
    assert!(
        r.warnings
            .iter()
            .any(|w| w.contains("no mode for 1 labelled row")),
        "{:?}",
        r.warnings
    );
    counts_agree(&r).unwrap();
}

fn standard_normal(rng: &mut ChaCha8Rng) -> f64 {
    use rand::Rng;
    let u1: f64 = rng.r#gen::<f64>().max(1e-300);
    let u2: f64 = rng.r#gen();
    (-2.0 * u1.ln()).sqrt() * (2.0 * std::f64::consts::PI * u2).cos()
}

/// Replicate scatter set to 0.2 %: every row of a single-mode key (n = 0, or travelling at
/// speed) measured three times, the rest once, each frequency the truth times
/// exp(0.002·N(0,1)). The noise is the replicates' (source `replicates`, dof = 2 per
/// replicated key) and lies within the 99.9 % χ² range of σ̂/σ for its dof (≥ 40: 0.67-1.35).
/// A model error of +3 % on every family-1 n = 3 row (15 σ) leaves the estimate exactly as it
/// was (it moves every replicate of a group alike) and is not `none`; without it the verdict is
/// `none`.
#[test]
fn replicate_scatter_is_the_noise_and_a_model_error_does_not_raise_it() {
    const SIGMA: f64 = 0.002;
    let case = null_case(2103, true);
    let rows = case.measured.rows.clone();
    let prob = Problem::new(rows.clone());
    let rel = prob.rel_errors(&case.truth);
    let mut rng = ChaCha8Rng::seed_from_u64(2103);
    let mut table = Vec::new();
    let mut replicated_keys = 0;
    for (r, e) in rows.iter().zip(&rel) {
        let Some(e) = e else { continue };
        let truth = r.freq_hz * (1.0 + e);
        let copies = if r.n == 0 || r.direction != Direction::Standing {
            3
        } else {
            1
        };
        replicated_keys += usize::from(copies > 1);
        for _ in 0..copies {
            table.push(ModalRow {
                freq_hz: truth * (SIGMA * standard_normal(&mut rng)).exp(),
                ..r.clone()
            });
        }
    }
    let dof = 2 * replicated_keys;
    assert!(dof >= 40, "only {dof} replicate dof");
    let clean = run(&Measured::from_rows(table.clone()), &case);
    let mut wrong = table;
    for r in wrong
        .iter_mut()
        .filter(|r| r.n == 3 && r.family == Family::InPhase)
    {
        r.freq_hz *= 1.03;
    }
    let bad = run(&Measured::from_rows(wrong), &case);
    for r in [&clean, &bad] {
        assert!(
            r.noise.source.starts_with("replicates"),
            "{}",
            r.noise.source
        );
        assert!(!r.noise.known);
        assert_eq!(r.noise.dof, dof as f64);
        let ratio = r.noise.rel_sigma / SIGMA;
        assert!((0.67..1.35).contains(&ratio), "sigma ratio {ratio}");
        counts_agree(r).unwrap();
    }
    assert!(
        (clean.noise.rel_sigma - bad.noise.rel_sigma).abs() < 1e-12,
        "{} vs {}",
        clean.noise.rel_sigma,
        bad.noise.rel_sigma
    );
    assert_eq!(clean.verdict, "none", "{:?}", clean.warnings);
    assert_ne!(bad.verdict, "none", "{:?}", bad.warnings);
    assert!(bad.goodness_of_fit.baseline.misfit || bad.goodness_of_fit.baseline_trend.misfit);
}
