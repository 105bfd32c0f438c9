//! Rows at speed 0 labelled forward/backward (direction ±1): at rest the two travelling waves
//! are the two members of one standing doublet. The diagnosis must compare them with the
//! model's standing modes, exactly as the same doublet labelled standing (direction 0, two rows
//! of one key), and say so; no row may be left without a partner (which made every rms NaN).

use ringtire_diagnose::table::{Direction, Family};
use ringtire_diagnose::{DiagnoseOptions, Measured, ModalRow, TireModel, diagnose};

/// GL073A's structural modes n = 1..8 at 0.8 MPa, each as a doublet of two rows split by a
/// deterministic ±0.05 % and perturbed by a ±0.3 % pattern in n; directions `(first, second)`.
fn doublets(directions: (Direction, Direction)) -> Measured {
    let p = 8e5;
    let mut rows = Vec::new();
    for m in TireModel::gl073a().modes(p, 0.0) {
        if m.family == Family::Other || m.n == 0 {
            continue;
        }
        let pattern = 0.003 * (((m.n * 5 + m.family.code() as usize) % 3) as f64 - 1.0);
        for (d, split) in [(directions.0, -5e-4), (directions.1, 5e-4)] {
            rows.push(ModalRow {
                pressure_pa: p,
                speed_mps: 0.0,
                n: m.n,
                family: m.family,
                direction: d,
                freq_hz: m.freq_hz * (1.0 + pattern + split),
                damping_ratio: 0.02,
                source: None,
            });
        }
    }
    Measured::from_rows(rows)
}

#[test]
fn travelling_labels_at_rest_are_compared_as_the_standing_doublet() {
    let opts = DiagnoseOptions {
        noise: Some(0.003),
        ..Default::default()
    };
    let base = TireModel::gl073a();
    let standing = diagnose(
        &doublets((Direction::Standing, Direction::Standing)),
        &base,
        &opts,
    )
    .expect("standing labels");
    let travelling = diagnose(
        &doublets((Direction::Forward, Direction::Backward)),
        &base,
        &opts,
    )
    .expect("travelling labels");
    // Every row has a partner, so the rms values are numbers.
    assert!(
        travelling
            .baseline
            .modes
            .iter()
            .all(|m| m.rel_error.is_some()),
        "a row at rest labelled +1/-1 was left without a partner"
    );
    assert!(travelling.baseline.rms_rel_error.is_finite());
    assert!(travelling.baseline.heldout_rms_rel_error.is_finite());
    let md = travelling.to_markdown();
    assert!(!md.contains("NaN"), "{md}");
    // The same comparison as the standing doublet: the same rows in the same order reach the fit,
    // so the results agree to rounding (1e-12 relative is far below any physical meaning).
    assert_eq!(travelling.verdict, standing.verdict);
    let rel = |a: f64, b: f64| ((a - b) / b).abs();
    assert!(
        rel(
            travelling.baseline.rms_rel_error,
            standing.baseline.rms_rel_error
        ) < 1e-12
    );
    assert!(
        rel(
            travelling.baseline.heldout_rms_rel_error,
            standing.baseline.heldout_rms_rel_error
        ) < 1e-12
    );
    // And it says what it did.
    assert!(
        travelling
            .warnings
            .iter()
            .any(|w| w.contains("32 row(s) at speed 0") && w.contains("direction +1/-1")),
        "{:?}",
        travelling.warnings
    );
    assert!(
        !standing
            .warnings
            .iter()
            .any(|w| w.contains("direction +1/-1"))
    );
}
