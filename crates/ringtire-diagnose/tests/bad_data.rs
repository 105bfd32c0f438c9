//! Bad or too little data gives a clear error naming the problem, never a guess.

use ringtire_diagnose::table::{Direction, Family};
use ringtire_diagnose::{DiagnoseError, DiagnoseOptions, Measured, ModalRow, TireModel, diagnose};

fn row(p: f64, n: usize, family: Family, f: f64) -> ModalRow {
    ModalRow {
        pressure_pa: p,
        speed_mps: 0.0,
        n,
        family,
        direction: Direction::Standing,
        freq_hz: f,
        damping_ratio: 0.02,
        source: None,
    }
}

fn table_at(p: f64) -> Vec<ModalRow> {
    let t = TireModel::gl073a();
    t.modes(p, 0.0)
        .iter()
        .filter(|m| m.family != Family::Other && m.n >= 1)
        .map(|m| row(p, m.n, m.family, m.freq_hz))
        .collect()
}

#[test]
fn one_mode_is_too_little() {
    let e = diagnose(
        &Measured::from_rows(vec![row(8e5, 2, Family::InPhase, 64.0)]),
        &TireModel::gl073a(),
        &DiagnoseOptions::default(),
    )
    .unwrap_err();
    assert!(matches!(e, DiagnoseError::TooLittleData(_)), "{e}");
    assert!(e.to_string().contains("1 structural mode"), "{e}");
}

#[test]
fn one_pressure_with_few_modes_is_too_little() {
    let rows: Vec<ModalRow> = table_at(8e5).into_iter().take(7).collect();
    let e = diagnose(
        &Measured::from_rows(rows),
        &TireModel::gl073a(),
        &DiagnoseOptions::default(),
    )
    .unwrap_err();
    let s = e.to_string();
    assert!(
        matches!(e, DiagnoseError::TooLittleData(_))
            && s.contains("7 structural modes at 1 pressure"),
        "{s}"
    );
}

#[test]
fn nan_frequency_names_row_and_field() {
    let mut rows = table_at(8e5);
    rows[3].freq_hz = f64::NAN;
    let e = diagnose(
        &Measured::from_rows(rows),
        &TireModel::gl073a(),
        &DiagnoseOptions::default(),
    )
    .unwrap_err();
    assert!(
        matches!(
            e,
            DiagnoseError::BadValue {
                row: 3,
                field: "freq_Hz",
                ..
            }
        ),
        "{e}"
    );
    assert!(e.to_string().contains("row 3") && e.to_string().contains("freq_Hz"));
}

#[test]
fn negative_pressure_and_bad_noise_are_rejected() {
    let mut rows = table_at(8e5);
    rows[0].pressure_pa = -1.0;
    let e = diagnose(
        &Measured::from_rows(rows),
        &TireModel::gl073a(),
        &DiagnoseOptions::default(),
    )
    .unwrap_err();
    assert!(e.to_string().contains("pressure_Pa"), "{e}");
    let opts = DiagnoseOptions {
        noise: Some(-0.01),
        ..Default::default()
    };
    let e = diagnose(
        &Measured::from_rows(table_at(8e5)),
        &TireModel::gl073a(),
        &opts,
    )
    .unwrap_err();
    assert!(
        matches!(
            e,
            DiagnoseError::Option {
                option: "noise",
                ..
            }
        ),
        "{e}"
    );
}

#[test]
fn csv_errors_name_file_and_line() {
    let e = Measured::from_csv_str("p,s\n", "m.csv").unwrap_err();
    assert!(e.to_string().starts_with("m.csv, line 1"), "{e}");
    let text =
        "pressure_Pa,speed_mps,n,family,direction,freq_Hz,damping_ratio\n8e5,0,2,1,0,abc,0.02\n";
    let e = Measured::from_csv_str(text, "m.csv").unwrap_err();
    assert!(
        e.to_string().contains("line 2") && e.to_string().contains("freq_Hz"),
        "{e}"
    );
    let e = Measured::from_csv_str("", "empty.csv").unwrap_err();
    assert!(e.to_string().contains("empty"), "{e}");
}

#[test]
fn csv_round_trip() {
    let m = Measured::from_rows(table_at(6e5));
    let back = Measured::from_csv_str(&m.to_csv_string(), "rt.csv").unwrap();
    assert_eq!(back.rows.len(), m.rows.len());
    for (a, b) in back.rows.iter().zip(&m.rows) {
        // Written with 6 decimals: |Δf| ≤ 5e-7 Hz.
        assert!((a.freq_hz - b.freq_hz).abs() <= 5e-7 && a.n == b.n && a.family == b.family);
    }
}
