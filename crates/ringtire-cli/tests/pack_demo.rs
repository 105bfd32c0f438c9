//! `ringtire pack` (on the already built FMU library) and `ringtire demo --no-fmu --quick`.

mod common;
use common::*;
use std::io::Read;

#[test]
fn pack_writes_a_valid_fmu_archive() {
    let Some(so) = built_so() else {
        panic!(
            "libringtire_fmi.so not found next to {}",
            env!("CARGO_BIN_EXE_ringtire")
        );
    };
    let dir = tempfile::tempdir().unwrap();
    let fmu = dir.path().join("RingTire.fmu");
    let v = ok_json(&[
        "pack",
        "--no-build",
        "--so",
        so.to_str().unwrap(),
        "--out",
        fmu.to_str().unwrap(),
        "--json",
    ]);
    assert_eq!(
        v["bytes"].as_u64().unwrap(),
        std::fs::metadata(&fmu).unwrap().len()
    );
    let mut z = zip::ZipArchive::new(std::fs::File::open(&fmu).unwrap()).unwrap();
    let mut md = String::new();
    z.by_name("modelDescription.xml")
        .unwrap()
        .read_to_string(&mut md)
        .unwrap();
    assert!(md.contains("fmiVersion=\"2.0\"") && md.contains("modelIdentifier=\"RingTire\""));
    assert!(
        md.contains(v["guid"].as_str().unwrap()),
        "GUID in the XML matches the packer's"
    );
    let mut bin = Vec::new();
    z.by_name("binaries/linux64/RingTire.so")
        .unwrap()
        .read_to_end(&mut bin)
        .unwrap();
    assert_eq!(
        bin,
        std::fs::read(&so).unwrap(),
        "the packed binary is the built library"
    );
}

#[test]
fn pack_lists_variables_and_rejects_missing_library() {
    let out = ok(&["pack", "--list-variables"]);
    let fz = out
        .stdout
        .lines()
        .find(|l| l.starts_with("| `Fz_hub`"))
        .expect("Fz_hub row");
    assert!(fz.contains("| output | N |"), "{fz}");
    assert!(
        out.stdout
            .lines()
            .any(|l| l.starts_with("| `hub_z`") && l.contains("| input | m |"))
    );
    fails(
        &["pack", "--no-build", "--so", "/nonexistent/lib.so"],
        1,
        &["/nonexistent/lib.so"],
    );
}

#[test]
fn demo_writes_report_with_paper_comparison() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path().join("demo");
    let out = ok(&["demo", "--no-fmu", "--quick", "--out", d.to_str().unwrap()]);
    // The folder is named at the end.
    let last = out
        .stdout
        .lines()
        .rev()
        .find(|l| !l.trim().is_empty())
        .unwrap();
    assert!(
        last.starts_with("demo output: ") && last.contains("demo"),
        "{last}"
    );
    // Printed comparison: n = 1 row holds Eq. 39 54.61 and the reference 54.61 and 170.59.
    let row1 = out
        .stdout
        .lines()
        .find(|l| l.trim_start().starts_with("1 |"))
        .unwrap();
    assert!(
        row1.matches("54.61").count() >= 2 && row1.contains("170.59"),
        "{row1}"
    );
    let report = std::fs::read_to_string(d.join("report.md")).unwrap();
    for needle in [
        "## 2. Modal table",
        "| 8 | 151.11 |",
        "![modes](modes.png)",
        "## 5. Cleat run",
    ] {
        assert!(report.contains(needle), "report lacks {needle}");
    }
    assert!(!report.contains("Failed steps"), "{report}");
    for f in [
        "modes.png",
        "modes.svg",
        "modes_pressure.png",
        "frf/frf.png",
        "hammer/hammer.png",
        "cleat/cleat.png",
        "modes.csv",
    ] {
        assert!(d.join(f).is_file(), "{f} missing");
    }
    // modes.csv is a valid modal table of the full model.
    let rows = parse_table(&std::fs::read_to_string(d.join("modes.csv")).unwrap());
    let f11 = find(&rows, 0.8e6, 1, 1, 0);
    assert!(f11.iter().all(|f| (f - 54.61).abs() < 0.02), "{f11:?}");
    // It says what it is, and diagnosed as it stands, the model's own modes give `none`.
    let text = std::fs::read_to_string(d.join("modes.csv")).unwrap();
    assert!(
        text.starts_with("# tire: tire.toml\n# frame: fixed\n"),
        "{text}"
    );
    let diag = dir.path().join("diag");
    let o = ok(&[
        "diagnose",
        d.join("modes.csv").to_str().unwrap(),
        "--out",
        diag.to_str().unwrap(),
        "--json",
    ]);
    let v: serde_json::Value = serde_json::from_str(&o.stdout).unwrap();
    assert_eq!(v["verdict"], "none", "{v}");
}
