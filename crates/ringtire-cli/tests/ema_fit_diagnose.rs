//! `ringtire ema`, `fit` and `diagnose` on data the CLI itself generates from the bundled GL073A
//! tire (a synthetic hammer test with `frf --export-uff`, modal tables with `modes`), so the true
//! answer is known exactly.

mod common;
use common::*;

#[test]
fn ema_identifies_the_modes_of_a_synthetic_hammer_test() {
    let dir = tempfile::tempdir().unwrap();
    let uff = hammer_uff(dir.path(), "hammer.uff", &[]);
    let out_dir = dir.path().join("ema");
    ok(&[
        "ema",
        uff.to_str().unwrap(),
        "--out",
        out_dir.to_str().unwrap(),
    ]);
    let rows = parse_table(&std::fs::read_to_string(out_dir.join("modal_table.csv")).unwrap());
    // Exact model FRFs: family 1 (well separated) to 1e-3 relative of the closed form (the full
    // model is within 1e-4 of it, MODEL.md §7.2); labels n and family recovered from the 32 sensors.
    let f1 = [54.61, 63.98, 77.82, 94.06, 110.60, 126.10, 139.67, 151.11];
    for (i, f) in f1.iter().enumerate() {
        let got = find(&rows, 0.8e6, i as u32 + 1, 1, 0);
        assert!(
            !got.is_empty(),
            "n={} family 1 not identified: {rows:?}",
            i + 1
        );
        assert!(
            got.iter().any(|g| (g / f - 1.0).abs() < 1e-3),
            "n={}: {got:?} vs {f}",
            i + 1
        );
    }
    assert!(
        out_dir.join("stabilisation.png").is_file() && out_dir.join("stabilisation.svg").is_file()
    );
    // Bad inputs.
    fails(&["ema", "/nonexistent.uff"], 1, &["/nonexistent.uff"]);
    let junk = dir.path().join("junk.uff");
    std::fs::write(&junk, "this is not a universal file\n").unwrap();
    fails(&["ema", junk.to_str().unwrap()], 1, &["junk.uff"]);
    fails(
        &["ema", uff.to_str().unwrap(), "--max-order", "1"],
        2,
        &["--max-order"],
    );
}

#[test]
fn fit_recovers_a_changed_parameter() {
    let dir = tempfile::tempdir().unwrap();
    // "Measured" = Eq. 39 with E_sI_s = 30 N m^2 instead of 38.479.
    let table =
        std::path::PathBuf::from(model_table(dir.path(), "table.csv", &["--set", "EsIs=30"]));
    let fitted = dir.path().join("fitted.toml");
    let v = ok_json(&[
        "fit",
        table.to_str().unwrap(),
        "--free",
        "EsIs:5:200:log",
        "--out",
        fitted.to_str().unwrap(),
        "--json",
    ]);
    let val = v["values"][0]["value"].as_f64().unwrap();
    assert!((val - 30.0).abs() < 1e-6 * 30.0, "EsIs = {val}");
    assert!(v["rms_rel_error"].as_f64().unwrap() < 1e-9);
    // The fitted file is a valid parameter file carrying the new value.
    let c = ok_json(&["params", "check", fitted.to_str().unwrap(), "--json"]);
    assert!((c["symbols"]["EsIs"].as_f64().unwrap() - 30.0).abs() < 1e-6);
    fails(
        &["fit", table.to_str().unwrap(), "--free", "EsIs:9:1"],
        2,
        &["--free"],
    );
    fails(
        &["fit", table.to_str().unwrap(), "--free", "NOPE:1:2"],
        2,
        &["NOPE"],
    );
    let bad = dir.path().join("bad.csv");
    std::fs::write(&bad, "a,b,c\n1,2,3\n").unwrap();
    fails(&["fit", bad.to_str().unwrap()], 1, &["bad.csv"]);
}

#[test]
fn diagnose_finds_nothing_on_model_data_and_writes_the_report() {
    let dir = tempfile::tempdir().unwrap();
    let table = std::path::PathBuf::from(model_table(
        dir.path(),
        "table.csv",
        &["--pressure", "0.4e6,0.6e6,0.8e6"],
    ));
    let d = dir.path().join("diag");
    let v = ok_json(&[
        "diagnose",
        table.to_str().unwrap(),
        "--noise",
        "0.002",
        "--out",
        d.to_str().unwrap(),
        "--json",
    ]);
    // The data are the model itself: the baseline reproduces them and no cause is significant.
    assert_eq!(v["verdict"], "none", "{}", v["verdict"]);
    assert!(v["findings"].as_array().unwrap().is_empty());
    assert!(v["baseline"]["rms_rel_error"].as_f64().unwrap() < 1e-3);
    for f in [
        "report.json",
        "report.md",
        "extended_params.toml",
        "freq_vs_n.png",
    ] {
        assert!(d.join(f).is_file(), "{f}");
    }
    fails(
        &["diagnose", "/nonexistent.csv", "--out", d.to_str().unwrap()],
        1,
        &["/nonexistent.csv"],
    );
    fails(
        &[
            "diagnose",
            table.to_str().unwrap(),
            "--noise",
            "2",
            "--out",
            d.to_str().unwrap(),
        ],
        2,
        &["noise"],
    );
    // A tyre the in-extensible ring model cannot represent (R_s ≠ R) is refused by name, not
    // diagnosed as a different tyre.
    fails(
        &[
            "diagnose",
            table.to_str().unwrap(),
            "--set",
            "R_s=0.55",
            "--out",
            d.to_str().unwrap(),
        ],
        1,
        &["R_s"],
    );
}

/// A table with one typing error (a frequency 25 % high): `fit` screens it as `diagnose` screens
/// its baseline (the same robust-residual rule, `ringtire_ident::outliers`), names it as
/// `file:line`, leaves it out and refits. The other rows are the model itself (Eq. 39 at three
/// pressures), so the refit is exact to the optimiser's tolerance (rms < 1e-6), while the row
/// kept would leave at least 0.25 / sqrt(54) = 3 % rms.
#[test]
fn fit_leaves_out_an_outlying_row_as_diagnose_does() {
    let dir = tempfile::tempdir().unwrap();
    let t = dir.path().join("t.csv");
    ok(&[
        "modes",
        "--model",
        "closed-form",
        "--pressure",
        "0.4e6,0.6e6,0.8e6",
        "--out",
        t.to_str().unwrap(),
    ]);
    // line 20 of the file (two markers and the header come first): 400 kPa, n = 8, family 1
    let text = std::fs::read_to_string(&t).unwrap();
    let mut lines: Vec<String> = text.lines().map(String::from).collect();
    let mut c: Vec<String> = lines[19].split(',').map(String::from).collect();
    let f: f64 = c[5].parse().unwrap();
    c[5] = (1.25 * f).to_string();
    lines[19] = c.join(",");
    let bad = dir.path().join("typo.csv");
    std::fs::write(&bad, lines.join("\n") + "\n").unwrap();
    let bad = bad.to_str().unwrap();
    let v = ok_json(&["fit", bad, "--json"]);
    let w = strs(&v["warnings"]);
    assert_eq!(w.len(), 1, "{w:?}");
    assert!(
        w[0].contains("typo.csv:20") && w[0].contains("outlier"),
        "{w:?}"
    );
    let rms = v["rms_rel_error"].as_f64().unwrap();
    assert!(rms < 1e-6, "rms {rms}: the outlier was not left out");
    // The diagnosis leaves out the same row.
    let out = dir.path().join("d");
    let d = ok_json(&["diagnose", bad, "--out", out.to_str().unwrap(), "--json"]);
    let o = d["outliers"].as_array().unwrap();
    assert_eq!(o.len(), 1, "{d}");
    let f_out = o[0]["row"]["freq_hz"].as_f64().unwrap();
    assert!((f_out / (1.25 * f) - 1.0).abs() < 1e-12, "{f_out}");
}

/// A tyre's own `modes` output is the model itself, a closed form of "no effect": fed straight
/// to `diagnose` (the `--out` file with its markers, or stdout with `--params` of the same tire)
/// it is read as what it says it is (fixed or rotating frame at speed, its tire), and the
/// verdict is `none`. The full model differs from the diagnosis's in-extensible baseline by
/// terms of order 1/EA (MODEL.md §5.4: 1e-4 relative here), so the held-out error stays below
/// 1e-3, far under the 0.3 % of the smallest catalogue effect.
#[test]
fn diagnosing_a_tires_own_modes_output_gives_none() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("d");
    let out = out.to_str().unwrap();
    let verdict = |args: &[&str]| {
        let mut a = vec!["diagnose"];
        a.extend_from_slice(args);
        a.extend_from_slice(&["--out", out, "--json"]);
        let v = ok_json(&a);
        let before = v["extended"]["heldout_rms_rel_error_before"]
            .as_f64()
            .unwrap();
        assert!(before < 1e-3, "{args:?}: held-out rms {before}");
        v["verdict"].as_str().unwrap().to_string()
    };
    // the bundled tire rolling, through --out (the tire written beside the table)
    let own = dir.path().join("own.csv");
    let own = own.to_str().unwrap();
    let ops = ["--pressure", "0.4e6,0.6e6,0.8e6", "--speed", "0,16.67"];
    let mut a = vec!["modes", "--out", own];
    a.extend_from_slice(&ops);
    ok(&a);
    assert_eq!(verdict(&[own]), "none");
    // another tire on stdout, diagnosed against the same --params
    let truck = data("data/tires/example_truck_315.toml");
    let mut a = vec!["modes", "--params", &truck];
    a.extend_from_slice(&ops);
    let t = stdout_to_file(dir.path(), "truck.csv", &a);
    assert_eq!(verdict(&[&t, "--params", &truck]), "none");
    // rotating-frame frequencies, converted by the diagnosis as the marker says
    let rot = dir.path().join("rot.csv");
    let rot = rot.to_str().unwrap();
    let mut a = vec!["modes", "--frame", "rotating", "--out", rot];
    a.extend_from_slice(&ops);
    ok(&a);
    assert_eq!(verdict(&[rot]), "none");
}
