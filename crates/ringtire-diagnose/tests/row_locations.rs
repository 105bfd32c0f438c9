//! Every diagnostic that names a measured row read from a CSV names it `file:line`, the line of
//! the file (comments and blank lines counted), not its index among the rows. The expected
//! lines are counted here from how the text is built, not taken from the reader.

use ringtire_diagnose::synth::{Hidden, SynthOptions, generate_with};
use ringtire_diagnose::{DiagnoseError, DiagnoseOptions, Measured, diagnose};

const HEADER: &str = "pressure_Pa,speed_mps,n,family,direction,freq_Hz,damping_ratio";

/// `rows` (CSV data lines) under two comment lines and the header, with a blank line and a
/// comment before every third row; returns the text and the 1-based file line of each row.
fn scattered_csv(rows: &[String]) -> (String, Vec<usize>) {
    let mut text = format!("# a modal test\n#   of a truck tyre\n{HEADER}\n");
    let mut line = 3;
    let mut lines = Vec::new();
    for (k, r) in rows.iter().enumerate() {
        if k % 3 == 0 {
            text.push_str("\n# next group\n");
            line += 2;
        }
        text.push_str(r);
        text.push('\n');
        line += 1;
        lines.push(line);
    }
    (text, lines)
}

/// A row with an impossible value (damping 1.5: validated in [0, 1)) is named by its file line,
/// for a labelled row and for an unassigned one (empty n and family).
#[test]
fn a_bad_value_names_file_and_line() {
    let good = |f: f64| format!("800000,0,2,1,0,{f},0.02");
    for (bad, what) in [
        ("800000,0,3,1,0,70,1.5", "labelled"),
        ("800000,0,,,0,70,1.5", "unassigned"),
    ] {
        let mut rows: Vec<String> = (0..10).map(|k| good(60.0 + k as f64)).collect();
        rows[7] = bad.to_string();
        let (text, lines) = scattered_csv(&rows);
        let measured = Measured::from_csv_str(&text, "bad.csv").expect("the reader accepts it");
        let e = measured.validate().unwrap_err();
        let want = format!("bad.csv:{}:", lines[7]);
        assert!(
            matches!(
                e,
                DiagnoseError::BadValue {
                    field: "damping_ratio",
                    ..
                }
            ) && e.to_string().starts_with(&want),
            "{what}: {e} (want {want})"
        );
    }
}

/// A gross outlier (one frequency typed 40 % too high) left out by the baseline screening is
/// named `file:line` in the warning, in the report's outlier list and in report.md.
#[test]
fn an_outlier_names_file_and_line() {
    let case = generate_with(
        2003,
        &Hidden::Null,
        &SynthOptions {
            frf: Some(false),
            ..Default::default()
        },
    );
    // The synthetic table as CSV lines in the core's writer format.
    let csv = case.measured.to_csv_string();
    let mut rows: Vec<String> = csv.lines().skip(1).map(str::to_string).collect();
    let k = rows.len() / 3;
    let f: Vec<&str> = rows[k].split(',').collect();
    let freq: f64 = f[5].parse().unwrap();
    let mut g: Vec<String> = f.iter().map(|s| s.to_string()).collect();
    g[5] = (1.4 * freq).to_string();
    rows[k] = g.join(",");
    let (text, lines) = scattered_csv(&rows);
    let measured = Measured::from_csv_str(&text, "table.csv").unwrap();
    assert_eq!(measured.rows.len(), rows.len(), "every row labelled");
    let opts = DiagnoseOptions {
        seed: 2003,
        ..Default::default()
    };
    let r = diagnose(&measured, &case.base, &opts).expect("a diagnosis");
    let at = format!("table.csv:{}", lines[k]);
    assert_eq!(r.outliers.len(), 1, "{:?}", r.warnings);
    assert_eq!(r.outliers[0].measured_row, k);
    assert!(
        r.warnings
            .iter()
            .any(|w| w.starts_with(&format!("{at} ")) && w.contains("outlier")),
        "no warning names {at}: {:?}",
        r.warnings
    );
    assert!(
        !r.warnings.iter().any(|w| w.contains(&format!("row {k} "))),
        "a warning names the row by its index: {:?}",
        r.warnings
    );
    assert!(r.to_markdown().contains(&format!("{at} (")), "report.md");
}
