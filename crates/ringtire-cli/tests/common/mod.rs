//! Helpers for the CLI integration tests: run the built `ringtire` binary and parse its output.
#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

pub struct Out {
    pub code: i32,
    pub stdout: String,
    pub stderr: String,
}

impl From<std::process::Output> for Out {
    fn from(o: std::process::Output) -> Self {
        Out {
            code: o.status.code().unwrap_or(-1),
            stdout: String::from_utf8_lossy(&o.stdout).into_owned(),
            stderr: String::from_utf8_lossy(&o.stderr).into_owned(),
        }
    }
}

pub fn ringtire(args: &[&str]) -> Out {
    Command::new(env!("CARGO_BIN_EXE_ringtire"))
        .args(args)
        .current_dir(repo())
        .output()
        .expect("run ringtire")
        .into()
}

/// The FMU library cargo built next to the test binary (cdylib of the ringtire-fmi dependency).
pub fn built_so() -> Option<PathBuf> {
    let exe = PathBuf::from(env!("CARGO_BIN_EXE_ringtire"));
    let dir = exe.parent()?;
    [
        dir.join("libringtire_fmi.so"),
        dir.join("deps/libringtire_fmi.so"),
    ]
    .into_iter()
    .find(|p| p.is_file())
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

/// `ringtire ARGS` that must succeed, its stdout parsed as JSON.
pub fn ok_json(args: &[&str]) -> serde_json::Value {
    let o = ok(args);
    serde_json::from_str(&o.stdout)
        .unwrap_or_else(|e| panic!("ringtire {args:?}: stdout is not JSON ({e}): {}", o.stdout))
}

/// The strings of a JSON array (e.g. the `warnings` of `fit --json`).
pub fn strs(v: &serde_json::Value) -> Vec<&str> {
    v.as_array()
        .unwrap_or_else(|| panic!("not an array: {v}"))
        .iter()
        .map(|x| x.as_str().unwrap())
        .collect()
}

/// The numbers of a JSON array.
pub fn f64s(v: &serde_json::Value) -> Vec<f64> {
    v.as_array()
        .unwrap_or_else(|| panic!("not an array: {v}"))
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect()
}

/// The stdout of the successful `ringtire ARGS` written to `dir/name`; returns the path.
pub fn stdout_to_file(dir: &Path, name: &str, args: &[&str]) -> String {
    let p = dir.join(name);
    std::fs::write(&p, ok(args).stdout).unwrap();
    p.display().to_string()
}

/// A modal table without its `#` lines (the `# tire:` / `# frame:` markers, comments): a table
/// as a tool that writes no markers gives it.
pub fn without_markers(csv: &str) -> String {
    csv.lines()
        .filter(|l| !l.trim_start().starts_with('#'))
        .map(|l| format!("{l}\n"))
        .collect()
}

/// Closed-form modes of `args` written to `dir/name` without the markers `modes` writes (a
/// model table as another tool gives it: every row is a possible measurement and the true
/// answer is known; which tire and frame it is must come from the command line or a marker
/// the test adds).
pub fn model_table(dir: &Path, name: &str, args: &[&str]) -> String {
    let mut a = vec!["modes", "--model", "closed-form"];
    a.extend_from_slice(args);
    let p = dir.join(name);
    std::fs::write(&p, without_markers(&ok(&a).stdout)).unwrap();
    p.display().to_string()
}

/// [`model_table`] and its text.
pub fn model_table_text(dir: &Path, name: &str, args: &[&str]) -> (String, String) {
    let p = model_table(dir, name, args);
    let text = std::fs::read_to_string(&p).unwrap();
    (p, text)
}

/// `dir/name` as a string, e.g. an output folder.
pub fn path_in(dir: &Path, name: &str) -> String {
    dir.join(name).display().to_string()
}

/// One call of every subcommand that writes to stdout (with and without `--json`), on the
/// shipped examples, its output folders in `out`: for the tests of a stdout that fails.
pub fn stdout_calls(out: &str) -> Vec<Vec<String>> {
    let table = "data/examples/gl073a_0p8MPa_modes.csv";
    let uff = "data/examples/gl073a_0p8MPa.uff";
    let static_out = format!("{out}/static");
    let diag_out = format!("{out}/diag");
    let calls: [&[&str]; 13] = [
        &["modes"],
        &["modes", "--json"],
        &["params", "default"],
        &["params", "check", "data/tires/gl073a.toml"],
        &["frf", "--df-hz", "5"],
        &["frf", "--df-hz", "5", "--json"],
        &["ema", uff],
        &["fit", table, "--free", "EsIs:5:200:log"],
        &["fit", table, "--free", "EsIs:5:200:log", "--json"],
        &["diagnose", table, "--out", &diag_out],
        &["pack", "--list-variables"],
        &[
            "simulate",
            "static",
            "--deflection-m",
            "0.01",
            "--json",
            "--out",
            &static_out,
        ],
        &["--help"],
    ];
    calls
        .iter()
        .map(|c| c.iter().map(|w| w.to_string()).collect())
        .collect()
}

/// A synthetic hammer test (`frf --export-uff`, one FRF angle on a 10 Hz grid: the UFF is the
/// fixed 32-sensor export) at `dir/name`, of the bundled tire or of what `extra` (further `frf`
/// arguments, e.g. `--params FILE`) says.
pub fn hammer_uff(dir: &Path, name: &str, extra: &[&str]) -> PathBuf {
    let uff = dir.join(name);
    let mut args = vec![
        "frf",
        "--export-uff",
        uff.to_str().unwrap(),
        "--angles-deg",
        "0",
        "--df-hz",
        "10",
    ];
    args.extend_from_slice(extra);
    ok(&args);
    uff
}

/// The built `ringtire ARGS` run from the repository root with stdout on `stdout` (stderr
/// captured).
pub fn run_with_stdout(args: &[&str], stdout: impl Into<Stdio>) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_ringtire"))
        .args(args)
        .current_dir(repo())
        .stdout(stdout)
        .stderr(Stdio::piped())
        .output()
        .expect("run ringtire")
}

/// Asserts `got` is within `tol` (absolute, in the unit of `want`) of `want`.
pub fn assert_near(got: f64, want: f64, tol: f64, what: &str) {
    assert!(
        (got - want).abs() < tol,
        "{what}: {got} vs {want} (tol {tol})"
    );
}
