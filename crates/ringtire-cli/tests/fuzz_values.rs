//! Value-level fuzzing of what `fit`, `diagnose` and `ema` read: one number of a valid modal
//! table or UFF file is replaced by an extreme (0, -0, subnormal, 1e308, NaN, inf, a huge n, a
//! negative pressure), the file's structure kept. Every case must end with a result (exit 0)
//! or one `error: ...` line (exit 1): never a panic, a signal or another exit code. The cases
//! are a fixed, finite list and every command's work is bounded (harmonic caps, iteration
//! caps, fixed optimiser budgets), so each case ends by construction.

mod common;
use common::*;
use std::path::Path;

const EXTREMES: [&str; 12] = [
    "0",
    "-0",
    "1e-310",
    "1e308",
    "-1e308",
    "NaN",
    "inf",
    "-inf",
    "4294967296",
    "999999999",
    "-800000",
    "1e30",
];

/// Exit 0 with the output `check` accepts, or exit 1 with exactly one `error:` line (warnings
/// may precede it) and no panic message.
fn result_or_error(args: &[&str], what: &str, check: &dyn Fn(&str) -> bool) {
    let o = ringtire(args);
    assert!(
        !o.stderr.contains("panicked"),
        "{what}: panic: {}",
        o.stderr
    );
    match o.code {
        0 => assert!(check(&o.stdout), "{what}: exit 0 but output {}", o.stdout),
        1 => {
            let errors: Vec<&str> = o
                .stderr
                .lines()
                .filter(|l| l.starts_with("error: "))
                .collect();
            assert_eq!(errors.len(), 1, "{what}: {}", o.stderr);
            assert!(
                o.stderr.trim_end().lines().last() == Some(errors[0]),
                "{what}: {}",
                o.stderr
            );
        }
        c => panic!("{what}: exit code {c}, stderr {}", o.stderr),
    }
}

/// `text` with field `col` of data row `row` (0-based after the header) set to `value`.
fn mutate_table(text: &str, row: usize, col: usize, value: &str) -> String {
    let mut lines: Vec<String> = text.lines().map(String::from).collect();
    let mut cols: Vec<String> = lines[row + 1].split(',').map(String::from).collect();
    cols[col] = value.to_string();
    lines[row + 1] = cols.join(",");
    lines.join("\n") + "\n"
}

fn is_json(s: &str) -> bool {
    serde_json::from_str::<serde_json::Value>(s).is_ok()
}

fn table(dir: &Path) -> String {
    let p = model_table(dir, "good.csv", &["--pressure", "0.4e6,0.6e6,0.8e6"]);
    std::fs::read_to_string(p).unwrap()
}

#[test]
fn fit_on_value_mutated_tables_gives_a_result_or_an_error() {
    let dir = tempfile::tempdir().unwrap();
    let good = table(dir.path());
    let p = dir.path().join("m.csv");
    let p = p.to_str().unwrap();
    // First row and one in the middle (another pressure), every column, every extreme.
    for row in [0, 20] {
        for col in 0..7 {
            for v in EXTREMES {
                std::fs::write(p, mutate_table(&good, row, col, v)).unwrap();
                let what = format!("fit, row {row} col {col} = {v}");
                result_or_error(
                    &["fit", p, "--free", "EsIs:5:200:log", "--json"],
                    &what,
                    &|s| {
                        serde_json::from_str::<serde_json::Value>(s).is_ok_and(|j| {
                            j["values"][0]["value"]
                                .as_f64()
                                .is_some_and(|x| (5.0..=200.0).contains(&x))
                        })
                    },
                );
            }
        }
    }
}

#[test]
fn diagnose_on_value_mutated_tables_gives_a_result_or_an_error() {
    let dir = tempfile::tempdir().unwrap();
    let good = table(dir.path());
    let p = dir.path().join("m.csv");
    let p = p.to_str().unwrap();
    let out = dir.path().join("d");
    let out = out.to_str().unwrap();
    for col in 0..7 {
        for v in EXTREMES {
            std::fs::write(p, mutate_table(&good, 5, col, v)).unwrap();
            let what = format!("diagnose, col {col} = {v}");
            result_or_error(
                &["diagnose", p, "--noise", "0.002", "--out", out, "--json"],
                &what,
                &is_json,
            );
        }
    }
}

/// Byte ranges of the whitespace-separated tokens of `line`.
fn token_spans(line: &str) -> Vec<(usize, usize)> {
    let mut spans = Vec::new();
    let mut start = None;
    for (i, c) in line.char_indices() {
        match (c.is_whitespace(), start) {
            (false, None) => start = Some(i),
            (true, Some(a)) => {
                spans.push((a, i));
                start = None;
            }
            _ => {}
        }
    }
    if let Some(a) = start {
        spans.push((a, line.len()));
    }
    spans
}

/// The line indices of the records of the first dataset 58: ID line 4 (pressure, speed), record
/// 7 (abscissa start and step), the first data line.
fn uff_targets(lines: &[&str]) -> Vec<usize> {
    let start = lines.iter().position(|l| l.trim() == "58").unwrap();
    vec![start + 4, start + 7, start + 12]
}

#[test]
fn ema_on_value_mutated_uff_gives_a_result_or_an_error() {
    let dir = tempfile::tempdir().unwrap();
    let uff = hammer_uff(dir.path(), "h.uff", &[]);
    let text = std::fs::read_to_string(&uff).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    let m = dir.path().join("m.uff");
    let m = m.to_str().unwrap();
    for li in uff_targets(&lines) {
        // Every number of that line in turn (ID line 4: the values after `=`), replaced in its
        // own columns (right-aligned in the old width when it fits: the records are fixed-width).
        let line = lines[li];
        let spans = token_spans(line);
        for &(a, b) in &spans {
            let tok = &line[a..b];
            for v in ["0", "-0", "1e-310", "1e308", "NaN", "inf", "-800000"] {
                let new_tok = match tok.split_once('=') {
                    Some((k, _)) => format!("{k}={v}"),
                    None => format!("{v:>w$}", w = b - a),
                };
                let mut all: Vec<String> = lines.iter().map(|s| s.to_string()).collect();
                all[li] = format!("{}{}{}", &line[..a], new_tok, &line[b..]);
                std::fs::write(m, all.join("\n") + "\n").unwrap();
                let what = format!("ema, line {} `{tok}` = {v}", li + 1);
                // the table after its `# tire:` / `# frame:` marker lines
                result_or_error(&["ema", m], &what, &|s| {
                    s.lines().find(|l| !l.starts_with('#'))
                        == Some("pressure_Pa,speed_mps,n,family,direction,freq_Hz,damping_ratio")
                });
            }
        }
    }
}
