//! The JSON front end's argument handling: `--help` works, a bad flag or value is clap's
//! usage error (exit 2), and a real file reads to the same FRF set as the library reader.

use std::process::Command;

fn cli() -> Command {
    Command::new(env!("CARGO_BIN_EXE_ringtire-ident-cli"))
}

fn example(name: &str) -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../data/examples")
        .join(name)
}

#[test]
fn help_and_bad_flags() {
    let out = cli().arg("--help").output().unwrap();
    assert!(out.status.success());
    let help = String::from_utf8_lossy(&out.stdout);
    for sub in ["read", "poles", "ema", "fit", "synth"] {
        assert!(help.contains(sub), "{help}");
    }
    let out = cli()
        .args(["ema", "x.uff", "--max-ordr", "4"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("--max-ordr"));
    let out = cli()
        .args(["ema", "x.uff", "--estimator", "esprit"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("esprit"));
}

#[test]
fn read_matches_the_library_reader() {
    let path = example("gl073a_0p8MPa.uff");
    let out = cli().arg("read").arg(&path).output().unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let set = ringtire_ident::io::read_uff(&path).unwrap();
    assert_eq!(v["channels"].as_array().unwrap().len(), set.channels.len());
    let freq: Vec<f64> = v["freq_hz"]
        .as_array()
        .unwrap()
        .iter()
        .map(|f| f.as_f64().unwrap())
        .collect();
    // JSON numbers print the shortest round-trip form: the axis comes back bit for bit.
    assert_eq!(freq, set.freq_hz);
    // A missing file is the front end's own error: one `error:` line, exit 2.
    let out = cli().args(["read", "no-such-file.uff"]).output().unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).starts_with("error: "));
}
