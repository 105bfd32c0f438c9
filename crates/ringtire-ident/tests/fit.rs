//! Parameter identification: twin experiment, GA vs DE+LM, ring vs beam, AA-DD, reproducibility.
mod common;

use common::*;
use ringtire::modal_table::ModalTable;
use ringtire::params::{OperatingPoint, TireParams};
use ringtire_ident::ema::{EmaOptions, identify};
use ringtire_ident::fit::{FitSpec, FreeParam, Method, ModelKind, TABLE1_UNKNOWNS, fit};
use ringtire_ident::lsce::LsceOptions;

/// Table 2 (ring column), the values the GL073A defaults carry.
const TABLE2: [(&str, f64); 6] = [
    ("k_sr1", 7.111e6),
    ("k_sr2", 3.957e6),
    ("k_st1", 1.087e6),
    ("k_st2", 9.003e6),
    ("EI", 48.670),
    ("EsIs", 38.479),
];

fn twin_table() -> ModalTable {
    let p = TireParams::gl073a();
    let set = gl073a_frfs(&p, &nominal(), &axis(400.0, 2048), &[0.0]);
    let o = EmaOptions {
        poles: LsceOptions {
            max_order: 40,
            f_lower: 20.0,
            ..Default::default()
        },
        ..Default::default()
    };
    identify(&set, &o).unwrap().table
}

#[test]
fn twin_experiment_recovers_table2_within_uncertainty() {
    let table = twin_table();
    assert_eq!(table.rows.len(), 16, "16 modes n = 1..8, families 1, 2");
    let base = TireParams::gl073a();
    let spec = FitSpec::table1(&base).unwrap();
    // Start from a perturbed base so the fit has work to do: the bounds are a decade around it.
    let mut start = base.clone();
    for (s, f) in TABLE1_UNKNOWNS.iter().zip([1.6, 0.7, 1.8, 0.6, 1.5, 0.65]) {
        start
            .set_symbol(s, base.get_symbol(s).unwrap() * f)
            .unwrap();
    }
    let spec = FitSpec {
        free: TABLE1_UNKNOWNS
            .iter()
            .map(|s| FreeParam::decade_around(&start, s).unwrap())
            .collect(),
        ..spec
    };
    let t = std::time::Instant::now();
    let r = fit(&start, &table, &spec, None).unwrap();
    eprintln!(
        "twin DE+LM: {:?}, {} evaluations, objective {:e}",
        t.elapsed(),
        r.evaluations,
        r.objective
    );
    for ((sym, v, sigma), (tsym, truth)) in r.values.iter().zip(TABLE2) {
        assert_eq!(sym, tsym);
        // Table 2's stated precision: 4 significant digits (half a unit of the last digit).
        let stated = 0.5 * 10f64.powi(truth.abs().log10().floor() as i32 - 3);
        eprintln!("{sym}: {v:.6e} ± {sigma:.2e} (Table 2 {truth:e} ± {stated:e})");
        assert!(
            (v - truth).abs() <= stated.max(3.0 * sigma),
            "{sym}: {v} vs {truth} (σ {sigma})"
        );
    }
    assert!(
        r.max_rel_error < 1e-4,
        "LSCE twin frequencies fit to {}",
        r.max_rel_error
    );
}

#[test]
fn paper_ga_same_region_de_lm_lower_objective_fewer_evaluations() {
    let base = TireParams::gl073a();
    let table = model_table(&base, &[nominal()]);
    let mut spec = FitSpec::table1(&base).unwrap();
    spec.method = Method::DeLm;
    let de = fit(&base, &table, &spec, None).unwrap();
    spec.method = Method::Ga;
    let ga = fit(&base, &table, &spec, None).unwrap();
    eprintln!(
        "GA: objective {:e}, {} evaluations, max err {:e}",
        ga.objective, ga.evaluations, ga.max_rel_error
    );
    eprintln!(
        "DE+LM: objective {:e}, {} evaluations, max err {:e}",
        de.objective, de.evaluations, de.max_rel_error
    );
    assert!(de.objective < ga.objective);
    assert!(de.evaluations < ga.evaluations);
    // Same optimum region: every GA value within 10 % of the truth (the paper's GA reached
    // the < 3 % frequency error level; the DE+LM value is within 1e-6).
    for ((s, v, _), (_, truth)) in ga.values.iter().zip(TABLE2) {
        assert!((v / truth - 1.0).abs() < 0.1, "GA {s}: {v} vs {truth}");
    }
    for ((s, v, _), (_, truth)) in de.values.iter().zip(TABLE2) {
        assert!((v / truth - 1.0).abs() < 1e-6, "DE+LM {s}: {v} vs {truth}");
    }
    assert!(ga.max_rel_error < 0.03, "paper's 3 % level");
}

#[test]
fn seeded_fits_are_bit_reproducible() {
    let base = TireParams::gl073a();
    let table = model_table(&base, &[nominal()]);
    for method in [Method::DeLm, Method::Ga] {
        let mut spec = FitSpec::table1(&base).unwrap();
        spec.method = method;
        spec.seed = 42;
        let a = fit(&base, &table, &spec, None).unwrap();
        let b = fit(&base, &table, &spec, None).unwrap();
        let bits = |r: &ringtire_ident::fit::FitResult| {
            r.values.iter().map(|v| v.1.to_bits()).collect::<Vec<_>>()
        };
        assert_eq!(bits(&a), bits(&b), "{method:?}");
        assert_eq!(a.objective.to_bits(), b.objective.to_bits());
        assert_eq!(a.evaluations, b.evaluations);
    }
}

#[test]
fn ring_beats_beam_on_multi_pressure_ring_data() {
    let base = TireParams::gl073a();
    let ops: Vec<OperatingPoint> = [0.8e6, 0.6e6, 0.4e6]
        .iter()
        .map(|p| OperatingPoint {
            pressure_pa: *p,
            speed_mps: 0.0,
        })
        .collect();
    let table = model_table(&base, &ops);
    let mut spec = FitSpec::table1(&base).unwrap();
    let ring = fit(&base, &table, &spec, None).unwrap();
    spec.model = ModelKind::Beam;
    spec.free
        .retain(|f| ["k_sr1", "k_sr2", "EI", "EsIs"].contains(&f.symbol.as_str()));
    let beam = fit(&base, &table, &spec, None).unwrap();
    eprintln!(
        "ring rms {:e} max {:e}; beam rms {:e} max {:e}",
        ring.rms_rel_error, ring.max_rel_error, beam.rms_rel_error, beam.max_rel_error
    );
    assert!(ring.rms_rel_error < 1e-6);
    assert!(beam.rms_rel_error > 100.0 * ring.rms_rel_error.max(1e-8));
}

#[test]
fn pressure_coefficients_recovered_from_multi_pressure_data() {
    let mut truth = TireParams::gl073a();
    // Known AA-DD (Table 3 with the sign flipped, the reading that makes every frequency fall
    // with pressure, MODEL.md §7.4), generated at six pressures.
    let coef = [("AA", 6.371), ("BB", 1.451), ("CC", 1.537), ("DD", 1.244)];
    for (s, v) in coef {
        truth.set_symbol(s, v).unwrap();
    }
    let ops: Vec<OperatingPoint> = [0.3e6, 0.4e6, 0.5e6, 0.6e6, 0.7e6, 0.8e6]
        .iter()
        .map(|p| OperatingPoint {
            pressure_pa: *p,
            speed_mps: 0.0,
        })
        .collect();
    let table = model_table(&truth, &ops);
    let base = TireParams::gl073a(); // starts from Table 3 as printed
    let spec = FitSpec::pressure_coefficients(20.0);
    let r = fit(&base, &table, &spec, None).unwrap();
    for ((s, v, sigma), (_, t)) in r.values.iter().zip(coef) {
        eprintln!("{s}: {v} ± {sigma} (truth {t})");
        assert!((v - t).abs() < 1e-4 * t.abs(), "{s}: {v} vs {t}");
    }
}

#[test]
fn parameter_without_influence_is_flagged_unidentifiable() {
    // With the wheel fixed (Eq. 34) the wheel mass cannot enter any frequency: its Jacobian
    // column is zero, the scaled J has a zero singular value along it.
    let base = TireParams::gl073a();
    let table = model_table(&base, &[nominal()]);
    let mut spec = FitSpec::table1(&base).unwrap();
    spec.free
        .push(FreeParam::decade_around(&base, "m_w").unwrap());
    let r = fit(&base, &table, &spec, None).unwrap();
    assert_eq!(r.unidentifiable, vec!["m_w".to_string()]);
    assert_eq!(r.correlation.nrows(), 7);
    for (s, v, _) in r.values.iter().take(6) {
        let truth = base.get_symbol(s).unwrap();
        assert!((v / truth - 1.0).abs() < 1e-6, "{s}");
    }
}

#[test]
fn damping_residuals_fit_modal_damping_ratio() {
    // Measured damping 0.035 on every mode; frequencies from the model. With the damping weight
    // on, the modal damping ratio ζ (symbol `zeta`) is identified from the damping residuals.
    use ringtire_ident::fit::{FitConfig, fit_with};
    let base = TireParams::gl073a();
    let mut table = model_table(&base, &[nominal()]);
    for r in &mut table.rows {
        r.damping_ratio = Some(0.035);
    }
    let spec = FitSpec {
        free: vec![FreeParam::linear("zeta", 0.001, 0.1)],
        model: ModelKind::Ring,
        method: Method::DeLm,
        seed: 3,
        harmonics: 8,
    };
    let cfg = FitConfig {
        damping_weight: 1.0,
        ..Default::default()
    };
    let r = fit_with(&base, &table, &spec, &cfg, None).unwrap();
    let (_, z, _) = &r.values[0];
    assert!((z / 0.035 - 1.0).abs() < 1e-3, "zeta = {z}");
}

/// EsIs alone, log-scale around the GL073A value.
fn esis_spec() -> FitSpec {
    FitSpec {
        free: vec![FreeParam::decade_around(&TireParams::gl073a(), "EsIs").unwrap()],
        model: ModelKind::Ring,
        method: Method::DeLm,
        seed: 1,
        harmonics: 8,
    }
}

#[test]
fn tables_the_fit_cannot_stand_behind_are_refused() {
    use ringtire_ident::fit::FitError;
    let base = TireParams::gl073a();
    let good = model_table(&base, &[nominal()]);
    // One row cannot carry six parameters and their uncertainties: the error says how many.
    let one = ModalTable {
        rows: good.rows[..1].to_vec(),
    };
    let e = fit(&base, &one, &FitSpec::table1(&base).unwrap(), None).unwrap_err();
    assert_eq!(
        e,
        FitError::TooFewRows {
            rows: 1,
            free: 6,
            needed: 7
        }
    );
    assert!(e.to_string().contains("at least 7"));
    // The same symbol twice.
    let mut spec = esis_spec();
    spec.free.push(spec.free[0].clone());
    assert_eq!(
        fit(&base, &good, &spec, None).unwrap_err(),
        FitError::DuplicateFree("EsIs".into())
    );
    // More harmonics than any tool handles.
    let spec = FitSpec {
        harmonics: 100_000,
        ..esis_spec()
    };
    assert!(matches!(
        fit(&base, &good, &spec, None),
        Err(FitError::Harmonics(100_000))
    ));
    // Rows the model cannot hold (n above its N) and subnormal frequencies: refused by the
    // table checks, naming the row.
    for (k, mutate) in [
        (
            3usize,
            (|r: &mut ringtire::modal_table::ModalRow| r.n = Some(9)) as fn(&mut _),
        ),
        (5, |r| r.freq_hz = 1e-310),
        (0, |r| r.pressure_pa = 0.8),
    ] {
        let mut t = good.clone();
        mutate(&mut t.rows[k]);
        let e = fit(&base, &t, &esis_spec(), None).unwrap_err();
        assert!(
            matches!(e, FitError::Table(_))
                && e.to_string().starts_with(&format!("row {}:", k + 1)),
            "{e}"
        );
    }
}

#[test]
fn subnormal_and_huge_frequencies_end_with_a_result_or_an_error() {
    // With the table checks opened wide, the optimisers and the SVD still see the raw numbers:
    // every stage is iteration-bounded, so each case ends (no hang), with an error or a result
    // whose numbers are what they are (no panic). Bounded by construction: DE generations, LM
    // iterations and the SVD's iteration cap.
    use ringtire::modal_table::Limits;
    use ringtire_ident::fit::{FitConfig, fit_with};
    let base = TireParams::gl073a();
    let cfg = FitConfig {
        limits: Limits {
            freq_hz: (0.0, f64::MAX),
            ..Limits::default()
        },
        ..FitConfig::default()
    };
    for f in [1e-310, 5e-324, 1e300, f64::MAX] {
        let mut t = model_table(&base, &[nominal()]);
        t.rows[2].freq_hz = f;
        match fit_with(&base, &t, &esis_spec(), &cfg, None) {
            Ok(r) => assert!(r.values.len() == 1, "{f}"),
            Err(e) => assert!(!e.to_string().is_empty(), "{f}"),
        }
    }
}
