//! `ringtire ema`, `fit` and `diagnose` on data the CLI itself generates from the bundled GL073A
//! tire (a synthetic hammer test with `frf --export-uff`, modal tables with `modes`), so the true
//! answer is known exactly.

mod common;
use common::*;

#[test]
fn ema_identifies_the_modes_of_a_synthetic_hammer_test() {
    let dir = tempfile::tempdir().unwrap();
    let uff = hammer_uff(dir.path(), "hammer.uff");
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
