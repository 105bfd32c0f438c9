//! `ringtire modes` and `ringtire params` on the shipped parameter files, checked against the
//! reference numbers of docs/MODEL.md §7 (independent numpy implementation, printed to 0.01 Hz).

mod common;
use common::*;

#[path = "../src/reference.rs"]
mod reference;
/// MODEL.md §7.1: Eq. 39 at 0.8 MPa, GL073A (f_n1, f_n2), n = 0..8.
use reference::EQ39_GL073A_0P8MPA as EQ39;

#[test]
fn modes_closed_form_reproduces_eq39_table() {
    let out = ok(&["modes", "--model", "closed-form", "--pressure", "0.8e6"]);
    let rows = parse_table(&out.stdout);
    assert_eq!(rows.len(), 18, "two families for n = 0..=8");
    for (n, (f1, f2)) in EQ39.iter().enumerate() {
        let n = n as u32;
        // The table is rounded to 0.01 Hz: 0.005 + float slack.
        let got1 = find(&rows, 0.8e6, n, 1, 0);
        let got2 = find(&rows, 0.8e6, n, 2, 0);
        assert_eq!((got1.len(), got2.len()), (1, 1), "n = {n}");
        assert_near(got1[0], *f1, 0.0051, &format!("n={n} f1"));
        assert_near(got2[0], *f2, 0.0051, &format!("n={n} f2"));
    }
}

#[test]
fn modes_full_model_converges_to_closed_form() {
    // EA = E_sA_s = 1e10 N in GL073A: MODEL.md §7.2 gives a largest relative error ~4.5e-5 vs Eq. 39.
    let out = ok(&[
        "modes",
        "--model",
        "full",
        "--pressure",
        "800000",
        "--harmonics",
        "8",
    ]);
    let rows = parse_table(&out.stdout);
    for (n, (f1, f2)) in EQ39.iter().enumerate().skip(1) {
        for (fam, f) in [(1u8, *f1), (2u8, *f2)] {
            let got = find(&rows, 0.8e6, n as u32, fam, 0);
            assert!(!got.is_empty(), "n={n} family {fam} missing");
            for g in got {
                // 1e-4 relative from the 1/EA error plus the 0.005 Hz rounding of the reference.
                assert!(
                    (g - f).abs() < 1e-4 * f + 0.0051,
                    "n={n} fam {fam}: {g} vs {f}"
                );
            }
        }
    }
}

#[test]
fn modes_rotating_split_matches_d73() {
    // 60 km/h: V = 16.6667 m/s, Ω = V/R = 25.641 rad/s (MODEL.md §7.3), fixed frame.
    // the closed form at 60 km/h in `frame`
    let at_60 = |frame: &str| {
        parse_table(
            &ok(&[
                "modes",
                "--model",
                "closed-form",
                "--speed",
                "16.666667",
                "--harmonics",
                "8",
                "--frame",
                frame,
            ])
            .stdout,
        )
    };
    let rows = at_60("fixed");
    let p = 0.8e6;
    let cases = [
        (2u32, 1u8, 59.27, 69.07),
        (3, 2, 175.34, 194.93),
        (8, 1, 122.75, 186.03),
    ];
    for (n, fam, bwd, fwd) in cases {
        let b = find(&rows, p, n, fam, -1);
        let f = find(&rows, p, n, fam, 1);
        assert_near(b[0], bwd, 0.011, &format!("n={n} backward"));
        assert_near(f[0], fwd, 0.011, &format!("n={n} forward"));
    }
    // n = 1: no fixed-frame split (2nΩ(n²−1)/(n²+1) = 0).
    let b = find(&rows, p, 1, 1, -1)[0];
    let f = find(&rows, p, 1, 1, 1)[0];
    assert!((b - f).abs() < 1e-9 && (b - 54.61).abs() < 0.0051);

    // Rotating frame: split 4nΩ/(2π(1+n²)) = 6.53 Hz at n = 2 (MODEL.md §7.3).
    let rows = at_60("rotating");
    let split = find(&rows, p, 2, 1, -1)[0] - find(&rows, p, 2, 1, 1)[0];
    assert!((split - 6.53).abs() < 0.011, "rotating split {split}");
}

#[test]
fn modes_fmax_filter_drops_extensional_modes() {
    let all = parse_table(&ok(&["modes", "--model", "full"]).stdout);
    assert!(
        all.iter().any(|r| r.family == 0 && r.f > 1000.0),
        "extensional ring modes in the kHz range"
    );
    let low = parse_table(&ok(&["modes", "--model", "full", "--fmax-hz", "300"]).stdout);
    assert!(!low.is_empty() && low.iter().all(|r| r.f <= 300.0));
    // Every family-1/2 mode of n = 0..8 (all below 230 Hz) survives the filter.
    for n in 0..=8 {
        assert!(
            !find(&low, 0.8e6, n, 1, 0).is_empty() && !find(&low, 0.8e6, n, 2, 0).is_empty(),
            "n={n}"
        );
    }
    fails(&["modes", "--fmax-hz", "-3"], 2, &["--fmax-hz"]);
}

#[test]
fn modes_pressure_list_follows_eq47() {
    // MODEL.md §7.4 (Table 3 as printed): f_11 = 61.48 Hz at 0.3 MPa, 54.61 Hz at 0.8 MPa; f_82 = 230.41 at 0.3 MPa.
    let out = ok(&[
        "modes",
        "--model",
        "closed-form",
        "--pressure",
        "0.3e6,0.8e6",
        "--harmonics",
        "8",
    ]);
    let rows = parse_table(&out.stdout);
    assert_eq!(rows.len(), 36);
    assert!((find(&rows, 0.3e6, 1, 1, 0)[0] - 61.48).abs() < 0.0051);
    assert!((find(&rows, 0.8e6, 1, 1, 0)[0] - 54.61).abs() < 0.0051);
    assert!((find(&rows, 0.3e6, 8, 2, 0)[0] - 230.41).abs() < 0.0051);
}

#[test]
fn modes_set_overrides_and_json() {
    // MODEL.md §8: keeping E_sI_s and taking R_s = 0.55 m gives f_81 = 155.99 Hz in Eq. 39.
    let v = ok_json(&[
        "modes",
        "--model",
        "closed-form",
        "--set",
        "R_s=0.55",
        "--json",
    ]);
    let rows = v.as_array().unwrap();
    let f81 = rows
        .iter()
        .find(|r| r["n"] == 8 && r["family"] == 1)
        .and_then(|r| r["freq_Hz"].as_f64())
        .unwrap();
    assert!((f81 - 155.99).abs() < 0.0051, "{f81}");
    // --params with the shipped truck file changes the tire: different n = 1 frequency.
    let truck = data("data/tires/example_truck_315.toml");
    let out = ok(&["modes", "--model", "closed-form", "--params", &truck]);
    let rows = parse_table(&out.stdout);
    assert_eq!(rows[0].p, 0.85e6, "default pressure is the file's p0");
    let f11 = find(&rows, 0.85e6, 1, 1, 0)[0];
    assert!(
        f11 > 40.0 && f11 < 90.0 && (f11 - 54.61).abs() > 1.0,
        "{f11}"
    );
}

#[test]
fn modes_beam_baseline_below_ring_family_order() {
    let out = ok(&["modes", "--model", "beam"]);
    let rows = parse_table(&out.stdout);
    assert_eq!(rows.len(), 16, "n = 1..=8, two families");
    for n in 1..=8 {
        let f1 = find(&rows, 0.8e6, n, 1, 0)[0];
        let f2 = find(&rows, 0.8e6, n, 2, 0)[0];
        assert!(f1 < f2, "in-phase below anti-phase at n={n}");
    }
    // Bending and pressure stiffen with n: family 1 increases monotonically.
    let f: Vec<f64> = (1..=8).map(|n| find(&rows, 0.8e6, n, 1, 0)[0]).collect();
    assert!(f.windows(2).all(|w| w[1] > w[0]), "{f:?}");
}

#[test]
fn modes_plot_writes_png_and_svg() {
    let dir = tempfile::tempdir().unwrap();
    let base = dir.path().join("modes");
    ok(&[
        "modes",
        "--model",
        "closed-form",
        "--plot",
        base.to_str().unwrap(),
    ]);
    let png = std::fs::read(base.with_extension("png")).unwrap();
    assert_eq!(&png[1..4], b"PNG");
    let svg = std::fs::read_to_string(base.with_extension("svg")).unwrap();
    assert!(svg.contains("natural frequency [Hz]"));
}

#[test]
fn modes_bad_inputs_give_documented_errors() {
    fails(&["modes", "--set", "FOO=1"], 2, &["FOO"]);
    fails(&["modes", "--set", "EI=-5"], 2, &["EI"]);
    fails(&["modes", "--pressure", "-1"], 2, &["--pressure"]);
    fails(&["modes", "--pressure", "abc"], 2, &["--pressure"]);
    fails(
        &["modes", "--model", "closed-form", "--wheel", "free"],
        2,
        &["closed-form"],
    );
    fails(&["modes", "--model", "beam", "--speed", "10"], 2, &["beam"]);
    fails(
        &["modes", "--params", "/nonexistent/x.toml"],
        1,
        &["/nonexistent/x.toml"],
    );
    fails(&["modes", "--set", "EI"], 2, &["SYMBOL=VALUE"]);
}

#[test]
fn params_check_prints_derived_quantities() {
    let gl = data("data/tires/gl073a.toml");
    let out = ok(&["params", "check", &gl]);
    assert!(out.stdout.contains("valid"));
    // E_sI_s/R_s⁴ = 38.479/0.65⁴ = 215.6 N/m² (MODEL.md §8); σ0A = 0.8e6·0.35·0.65 = 1.82e5 N.
    assert!(out.stdout.contains("215.56"), "{}", out.stdout);
    assert!(out.stdout.contains("1.820000e5"), "{}", out.stdout);
    let row1 = out
        .stdout
        .lines()
        .find(|l| l.trim_start().starts_with("1 "))
        .unwrap();
    assert!(row1.contains("54.61") && row1.contains("170.59"), "{row1}");

    let truck = data("data/tires/example_truck_315.toml");
    let v = ok_json(&["params", "check", &truck, "--json"]);
    assert_eq!(v["symbols"]["k_sr1"], 4.6e6);
    let esis = v["derived"]["EsIs_over_Rs4_N_per_m2"].as_f64().unwrap();
    assert!((esis - 20.0 / 0.5f64.powi(4)).abs() < 1e-9);
    assert_eq!(v["derived"]["eq39"].as_array().unwrap().len(), 9);
    assert!(
        v["warnings"].as_array().unwrap().is_empty(),
        "positive slopes keep k > 0"
    );
    // --set applies before the derived quantities.
    let v = ok_json(&["params", "check", &truck, "--set", "R_s=0.25", "--json"]);
    let esis = v["derived"]["EsIs_over_Rs4_N_per_m2"].as_f64().unwrap();
    assert!((esis - 20.0 / 0.25f64.powi(4)).abs() < 1e-9);
}

#[test]
fn params_check_rejects_bad_files_naming_the_problem() {
    let dir = tempfile::tempdir().unwrap();
    let good = ok(&["params", "default"]).stdout;
    // `params check` of the template with `from` replaced by `to`, which must fail naming `needles`.
    let refused = |name: &str, from: &str, to: &str, needles: &[&str]| {
        let f = dir.path().join(name);
        std::fs::write(&f, good.replace(from, to)).unwrap();
        fails(&["params", "check", f.to_str().unwrap()], 1, needles);
    };
    // An unknown key: the toml message names the key and the line.
    refused(
        "bad.toml",
        "[geometry]\n",
        "[geometry]\nradius_typo = 1.0\n",
        &["bad.toml", "radius_typo"],
    );
    // A negative value: the field is named.
    refused(
        "neg.toml",
        "belt_width_m = 0.35",
        "belt_width_m = -0.35",
        &["geometry.belt_width_m"],
    );
    // The default template round-trips through the checker.
    let tpl = dir.path().join("tpl.toml");
    std::fs::write(&tpl, &good).unwrap();
    let out = ok(&["params", "check", tpl.to_str().unwrap()]);
    assert!(out.stdout.contains("54.61"));
    fails(
        &["params", "check", "/nonexistent.toml"],
        1,
        &["/nonexistent.toml"],
    );
}

/// A pressure outside the range where Eq. 47 keeps every spring at >= 10 % of its p0 value is an
/// error naming the range: GL073A (Table 3 as printed) tops out at p0 + 0.9·k_sθ1/|CC| =
/// 1.4365 MPa; with --set the range moves with the parameters (CC = AA = 0: k_sr2 limits
/// instead, at p0 + 0.9·3.957e6/1.451 = 3.25 MPa). The truck file's rising springs bound it below
/// (k_sθ1: p0 − 0.9·0.72e6/1.0 = 0.202 MPa).
#[test]
fn modes_rejects_a_pressure_outside_the_law_range() {
    let e = fails(
        &["modes", "--pressure", "2e6"],
        2,
        &["--pressure", "2000000", "1.436500e6", "k_st1"],
    );
    assert_eq!(e.stderr.trim().lines().count(), 1, "{}", e.stderr);
    ok(&["modes", "--pressure", "1.4e6"]);
    ok(&[
        "modes",
        "--pressure",
        "2e6",
        "--set",
        "CC=0",
        "--set",
        "AA=0",
    ]);
    fails(
        &[
            "modes",
            "--model",
            "closed-form",
            "--pressure",
            "0.1e6",
            "--params",
            &data("data/tires/example_truck_315.toml"),
        ],
        2,
        &["--pressure", "2.020000e5"],
    );
}

/// Every table `modes` writes says its frame and its tire: `# frame:` as `--frame` asked; a
/// `--params` file as `# tire:` (relative to the `--out` folder, absolute on stdout), resolving
/// to that file; a set that is no file (the bundled one, or changed by `--set`) written beside
/// `--out` as STEM.tire.toml, holding the values used.
#[test]
fn modes_tables_say_their_frame_and_tire() {
    let dir = tempfile::tempdir().unwrap();
    let head = |text: &str| -> Vec<String> {
        text.lines()
            .take_while(|l| l.starts_with('#'))
            .map(String::from)
            .collect()
    };
    // stdout, the bundled tire
    let o = ok(&["modes", "--speed", "16.67", "--fmax-hz", "300"]);
    let h = head(&o.stdout);
    assert!(h.contains(&"# frame: fixed".to_string()), "{h:?}");
    assert!(h.iter().any(|l| l.contains("GL073A")), "{h:?}");
    assert!(!h.iter().any(|l| l.starts_with("# tire:")), "{h:?}");
    // stdout, a file: absolute path to it
    let truck = data("data/tires/example_truck_315.toml");
    let canon = std::fs::canonicalize(&truck).unwrap();
    let o = ok(&[
        "modes", "--params", &truck, "--frame", "rotating", "--speed", "10",
    ]);
    assert_eq!(
        head(&o.stdout),
        [
            format!("# tire: {}", canon.display()),
            "# frame: rotating".to_string()
        ]
    );
    // --out FILE: relative to its folder (a new folder), nothing on stdout
    let out = dir.path().join("sub/t.csv");
    let o = ok(&["modes", "--params", &truck, "--out", out.to_str().unwrap()]);
    assert!(o.stdout.is_empty(), "{}", o.stdout);
    let text = std::fs::read_to_string(&out).unwrap();
    let named = head(&text)[0]
        .strip_prefix("# tire: ")
        .expect("a tire line")
        .to_string();
    assert_eq!(
        std::fs::canonicalize(out.parent().unwrap().join(&named)).unwrap(),
        canon,
        "{named}"
    );
    // the same rows as on stdout
    let rows = |t: &str| without_markers(t);
    assert_eq!(
        rows(&text),
        rows(&ok(&["modes", "--params", &truck]).stdout)
    );
    // --set: the values used, beside the table
    let out = dir.path().join("s.csv");
    ok(&["modes", "--set", "EI=60", "--out", out.to_str().unwrap()]);
    let text = std::fs::read_to_string(&out).unwrap();
    assert_eq!(head(&text), ["# tire: s.tire.toml", "# frame: fixed"]);
    let side = dir.path().join("s.tire.toml");
    let c = ok_json(&["params", "check", side.to_str().unwrap(), "--json"]);
    assert_eq!(c["symbols"]["EI"].as_f64(), Some(60.0));
    // On stdout a --set table names no file, and says so.
    let o = ok(&["modes", "--set", "EI=60"]);
    assert!(
        o.stderr
            .contains("warning: the table on stdout names no tire file"),
        "{}",
        o.stderr
    );
    assert!(head(&o.stdout)[0].contains("--set EI=60"), "{}", o.stdout);
}
