//! Helpers for the CLI integration tests: run the built `ringtire` binary and parse its output.
#![allow(dead_code)]

use std::path::PathBuf;
use std::process::Command;

pub struct Out {
    pub code: i32,
    pub stdout: String,
    pub stderr: String,
}

pub fn ringtire(args: &[&str]) -> Out {
    let o = Command::new(env!("CARGO_BIN_EXE_ringtire"))
        .args(args)
        .current_dir(repo())
        .output()
        .expect("run ringtire");
    Out {
        code: o.status.code().unwrap_or(-1),
        stdout: String::from_utf8_lossy(&o.stdout).into_owned(),
        stderr: String::from_utf8_lossy(&o.stderr).into_owned(),
    }
}

pub fn ok(args: &[&str]) -> Out {
    let o = ringtire(args);
    assert_eq!(o.code, 0, "ringtire {args:?} failed: {}", o.stderr);
    o
}

/// Asserts the documented failure contract: exit code `code`, one `error: ...` line on stderr
/// that contains every `needles` entry.
pub fn fails(args: &[&str], code: i32, needles: &[&str]) -> Out {
    let o = ringtire(args);
    assert_eq!(
        o.code, code,
        "ringtire {args:?}: stdout {} stderr {}",
        o.stdout, o.stderr
    );
    let lines: Vec<&str> = o.stderr.lines().filter(|l| !l.trim().is_empty()).collect();
    assert_eq!(lines.len(), 1, "one-line error expected, got {:?}", lines);
    assert!(lines[0].starts_with("error: "), "{}", lines[0]);
    for n in needles {
        assert!(lines[0].contains(n), "error line lacks `{n}`: {}", lines[0]);
    }
    o
}

pub fn repo() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..")
}

pub fn data(rel: &str) -> String {
    repo().join(rel).display().to_string()
}

/// A modal-table row parsed from the CSV output.
#[derive(Debug, Clone, Copy)]
pub struct Row {
    pub p: f64,
    pub v: f64,
    pub n: u32,
    pub family: u8,
    pub direction: i8,
    pub f: f64,
}

/// Rows of a modal-table CSV; `#` lines (the `# tire:` / `# frame:` markers, comments) and blank
/// lines are skipped, as the format allows.
pub fn parse_table(csv: &str) -> Vec<Row> {
    let mut lines = csv
        .lines()
        .filter(|l| !l.trim().is_empty() && !l.trim_start().starts_with('#'));
    assert_eq!(
        lines.next(),
        Some("pressure_Pa,speed_mps,n,family,direction,freq_Hz,damping_ratio")
    );
    lines
        .map(|l| {
            let c: Vec<&str> = l.split(',').collect();
            assert_eq!(c.len(), 7, "{l}");
            Row {
                p: c[0].parse().unwrap(),
                v: c[1].parse().unwrap(),
                n: c[2].parse().unwrap(),
                family: c[3].parse().unwrap(),
                direction: c[4].parse().unwrap(),
                f: c[5].parse().unwrap(),
            }
        })
        .collect()
}

pub fn find(rows: &[Row], p: f64, n: u32, family: u8, direction: i8) -> Vec<f64> {
    rows.iter()
        .filter(|r| r.p == p && r.n == n && r.family == family && r.direction == direction)
        .map(|r| r.f)
        .collect()
}
