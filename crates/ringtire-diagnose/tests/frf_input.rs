//! FRF input (issue 5): FRF sets synthesised from a tyre with a hidden sidewall pre-tension go
//! through the identification module (`ringtire-ident` LSCE: poles, stabilisation, LSFD shapes,
//! labels) into a modal table; the diagnosis names the cause, and the extended model's point FRF
//! is closer to the measured one than the baseline's (report.json `frf`).

mod frf_sets;

use frf_sets::synthetic_frf_sets;
use ringtire::params::DampingModel;
use ringtire_diagnose::frf::measured_from_frfs;
use ringtire_diagnose::synth::{Hidden, generate};
use ringtire_diagnose::{DiagnoseOptions, diagnose};
use ringtire_ident::ema::{EmaOptions, Estimator};
use ringtire_ident::lsce::LsceOptions;

/// Modal damping of the synthetic FRFs (a hammer-test value).
const ZETA: f64 = 0.02;
/// Relative complex noise on the FRFs (× channel rms).
const FRF_NOISE: f64 = 0.005;

#[test]
fn frf_input_is_identified_diagnosed_and_the_extended_frf_fits_better() {
    let case = generate(
        21,
        &Hidden::Given(vec!["sidewall_pretension".into()]),
        Some(false),
    );
    let mut params = case.truth.to_params().unwrap();
    params.damping.model = DampingModel::Modal;
    params.damping.zeta = ZETA;
    let mut pressures: Vec<f64> = case.measured.rows.iter().map(|r| r.pressure_pa).collect();
    pressures.sort_by(f64::total_cmp);
    pressures.dedup();
    let sets = synthetic_frf_sets(&params, &pressures, FRF_NOISE, 100);
    let ema = EmaOptions {
        estimator: Estimator::Lsce,
        poles: LsceOptions {
            max_order: 40,
            f_lower: 20.0,
            ..Default::default()
        },
        ..Default::default()
    };
    let (measured, info) = measured_from_frfs(&sets, &ema).unwrap();
    println!("{info:?}; {} rows", measured.rows.len());
    assert_eq!(info.operating_points, pressures.len());
    assert_eq!(measured.frfs.len(), pressures.len());
    let structural = measured
        .rows
        .iter()
        .filter(|r| r.family != ringtire_diagnose::table::Family::Other)
        .count();
    assert!(
        structural >= 12 * pressures.len(),
        "only {structural} labelled structural modes identified"
    );
    let rep = diagnose(&measured, &case.base, &DiagnoseOptions::default()).unwrap();
    println!(
        "verdict {} findings {:?}",
        rep.verdict,
        rep.findings.iter().map(|f| &f.effect).collect::<Vec<_>>()
    );
    assert_eq!(rep.verdict, "sidewall_pretension");
    let f = rep.frf.as_ref().expect("FRF comparison for FRF input");
    println!("{f:?}");
    assert!(
        f.extended_rms_log10_error < f.baseline_rms_log10_error,
        "extended FRF error {} not below baseline {}",
        f.extended_rms_log10_error,
        f.baseline_rms_log10_error
    );
    // The overlay plot (measured, baseline and extended FRF per pressure) is written.
    let dir = std::env::temp_dir().join(format!("ringtire-diagnose-frf-{}", std::process::id()));
    let files = rep.write(&dir).unwrap();
    for name in ["frf_overlay.svg", "frf_overlay.png"] {
        assert!(files.iter().any(|f| f.ends_with(name)), "missing {name}");
    }
    let svg = std::fs::read_to_string(dir.join("frf_overlay.svg")).unwrap();
    assert!(svg.contains("measured") && svg.contains("baseline") && svg.contains("extended"));
    let md = std::fs::read_to_string(dir.join("report.md")).unwrap();
    assert!(md.contains("## FRF"));
    let _ = std::fs::remove_dir_all(&dir);
    let json: serde_json::Value = serde_json::from_str(&rep.to_json()).unwrap();
    assert!(
        json["frf"]["extended_rms_log10_error"].as_f64().unwrap()
            < json["frf"]["baseline_rms_log10_error"].as_f64().unwrap()
    );
}
