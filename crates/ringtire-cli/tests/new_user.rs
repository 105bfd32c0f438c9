//! The CLI as a new user meets it: every example of `--help` and of the README's CLI table runs,
//! the shipped example tables say which tire and frame they are, an out-of-range option value is
//! exit 2 in every subcommand, a closed stdout is an error, `fit` warns where the data do not
//! determine the answer, and FRF input of `diagnose` gets the plausibility checks of a table.

mod common;
use common::*;
use std::path::Path;
use std::process::Command;

/// The subcommand names listed under `Commands:` of a help text (without `help`).
fn subcommands(help: &str) -> Vec<String> {
    help.lines()
        .skip_while(|l| !l.starts_with("Commands:"))
        .skip(1)
        .take_while(|l| !l.trim().is_empty())
        // a name is indented by two spaces, a wrapped description by more
        .filter(|l| l.starts_with("  ") && !l.starts_with("   "))
        .filter_map(|l| l.split_whitespace().next())
        .filter(|c| *c != "help")
        .map(String::from)
        .collect()
}

/// The `ringtire ...` lines of the `Examples:` section of a help text.
fn examples(help: &str) -> Vec<String> {
    help.lines()
        .skip_while(|l| l.trim() != "Examples:")
        .skip(1)
        .take_while(|l| !l.trim().is_empty())
        .map(|l| l.trim().to_string())
        .filter(|l| l.starts_with("ringtire "))
        .collect()
}

/// `ringtire ARGS --help` on a terminal wide enough that clap wraps no example line.
fn help(args: &[&str]) -> String {
    let o = Command::new(env!("CARGO_BIN_EXE_ringtire"))
        .args(args)
        .arg("--help")
        .env("COLUMNS", "400")
        .current_dir(repo())
        .output()
        .expect("run ringtire");
    assert!(o.status.success(), "{args:?} --help");
    String::from_utf8_lossy(&o.stdout).into_owned()
}

/// Runs one example line from the repository root: `A && B` in turn, `> FILE` to a file. Every
/// output path (after --out, --export-uff, --fmu, --plot, a `> FILE`, and every `/tmp/...`) goes
/// into `tmp`, so an earlier part's output is a later part's input as written. `pack` runs on the
/// library cargo already built (`--no-build --so`, never a nested cargo) and `demo` as `--quick
/// --no-fmu` (the same steps, shorter): the full runs call cargo to build the FMU library.
fn run_example(line: &str, tmp: &Path) {
    run_in_turn(line, tmp, &mut Vec::new());
}

/// As [`run_example`]; `written` holds the files earlier lines wrote (`> FILE`), which later
/// lines read from `tmp`, as they read every `out/...` path from there.
fn run_in_turn(line: &str, tmp: &Path, written: &mut Vec<String>) {
    let map = |a: &str| {
        tmp.join(a.trim_start_matches("/tmp/"))
            .display()
            .to_string()
    };
    for part in line.split(" && ") {
        let (cmd, redirect) = match part.split_once(" > ") {
            Some((c, f)) => (c, Some(map(f.trim()))),
            None => (part, None),
        };
        let words: Vec<&str> = cmd.split_whitespace().skip(1).collect();
        let mut args: Vec<String> = Vec::new();
        let mut i = 0;
        while i < words.len() {
            let w = words[i];
            if matches!(w, "--out" | "--export-uff" | "--fmu" | "--plot") && i + 1 < words.len() {
                args.push(w.to_string());
                args.push(map(words[i + 1]));
                i += 2;
                continue;
            }
            if w == "--so" && i + 1 < words.len() {
                i += 2;
                continue;
            }
            let earlier = written.iter().any(|f| f == w) || w.starts_with("out/");
            args.push(if w.starts_with("/tmp/") || earlier {
                map(w)
            } else {
                w.to_string()
            });
            i += 1;
        }
        let has_out = args.iter().any(|a| a == "--out");
        match words.first().copied() {
            Some("pack") => {
                let so = built_so().expect("libringtire_fmi.so next to the test binary");
                args.extend(["--no-build".into(), "--so".into(), so.display().to_string()]);
                if !has_out {
                    args.extend(["--out".into(), map("RingTire.fmu")]);
                }
            }
            // the default --out of simulate is a folder of the working directory
            Some("simulate") if !has_out => args.extend(["--out".into(), map("simulate")]),
            Some("demo") => {
                for flag in ["--quick", "--no-fmu"] {
                    if !args.iter().any(|a| a == flag) {
                        args.push(flag.into());
                    }
                }
                if !has_out {
                    args.extend(["--out".into(), map("demo-output")]);
                }
            }
            _ => {}
        }
        let refs: Vec<&str> = args.iter().map(String::as_str).collect();
        let o = ringtire(&refs);
        assert_eq!(
            o.code, 0,
            "example `{line}` (run as {refs:?}) failed: {}",
            o.stderr
        );
        if let Some(f) = redirect {
            std::fs::write(&f, &o.stdout).unwrap();
            if let Some((_, name)) = part.split_once(" > ") {
                written.push(name.trim().to_string());
            }
        }
    }
}

#[test]
fn every_help_example_and_readme_call_runs() {
    let top = help(&[]);
    let mut lines = examples(&top);
    let subs = subcommands(&top);
    assert!(subs.len() >= 9, "{subs:?}");
    for s in &subs {
        let text = help(&[s]);
        lines.extend(examples(&text));
        for sub in subcommands(&text) {
            lines.extend(examples(&help(&[s, &sub])));
        }
    }
    // every subcommand shows at least one example (params: in `params check`)
    for s in subs.iter().filter(|s| *s != "params") {
        assert!(
            lines
                .iter()
                .any(|l| l.starts_with(&format!("ringtire {s} ")) || *l == format!("ringtire {s}")),
            "no example of `{s}`"
        );
    }
    // The README's CLI table: its "typical call" column.
    let readme = std::fs::read_to_string(repo().join("README.md")).unwrap();
    let table: Vec<&str> = readme
        .lines()
        .skip_while(|l| *l != "## The CLI")
        .take_while(|l| !l.starts_with("Conventions"))
        .filter(|l| l.starts_with("| `"))
        .collect();
    assert!(table.len() >= 10, "{table:?}");
    for row in table {
        let call = row.trim_end_matches('|').rsplit('|').next().unwrap().trim();
        lines.push(call.trim_matches('`').to_string());
    }
    let dir = tempfile::tempdir().unwrap();
    // The tire engineers' guide: its calls in turn, each reading what the earlier ones wrote.
    let guide: String = readme
        .lines()
        .skip_while(|l| *l != "## Guide for tire engineers")
        .skip(1)
        .take_while(|l| !l.starts_with("## "))
        .collect::<Vec<_>>()
        .join(" ");
    let calls: Vec<&str> = guide
        .split('`')
        .skip(1)
        .step_by(2)
        .filter(|c| c.starts_with("ringtire "))
        .collect();
    assert!(calls.len() >= 6, "{calls:?}");
    let steps = dir.path().join("guide");
    std::fs::create_dir_all(&steps).unwrap();
    let mut written = Vec::new();
    for c in &calls {
        run_in_turn(c, &steps, &mut written);
    }
    // The guide's claim: the tire's own modes, diagnosed, give `none`.
    let report = std::fs::read_to_string(steps.join("out/diag-model/report.json")).unwrap();
    let report: serde_json::Value = serde_json::from_str(&report).unwrap();
    assert_eq!(report["verdict"], "none", "{report}");
    // Every other call the README shows in running text (after the guides' and the table's):
    // a call has an argument, or is a subcommand that needs none; placeholders (FILE, DIR,
    // <subcommand>) and the maintainers' README rewrite are not calls.
    let prose = readme.replace('\n', " ");
    for span in prose.split('`').skip(1).step_by(2) {
        let words: Vec<&str> = span.split_whitespace().collect();
        let is_call = words.first() == Some(&"ringtire")
            && (words.len() >= 3
                || words
                    .get(1)
                    .is_some_and(|w| ["demo", "pack", "modes", "--help"].contains(w)));
        let placeholder = span.contains('<')
            || span.contains("--readme")
            || words
                .iter()
                .any(|w| w.len() >= 3 && w.chars().all(|c| c.is_ascii_uppercase()));
        let seen = lines.iter().any(|l| l == span) || calls.contains(&span);
        if is_call && !placeholder && !seen {
            lines.push(span.to_string());
        }
    }
    for (k, l) in lines.iter().enumerate() {
        let tmp = dir.path().join(k.to_string());
        std::fs::create_dir_all(&tmp).unwrap();
        run_example(l, &tmp);
    }
}

/// The shipped `_modes.csv` examples are `ringtire ema` of the shipped UFF files with the
/// GL073A file: the marker lines name that tire (relative to data/examples) and the fixed frame,
/// every row is what `ema` identifies today (same numbers, printed shortest-round-trip, so string
/// equality is exact), and `diagnose` takes them as they stand, with the tire they name.
#[test]
fn the_shipped_example_tables_are_ema_output_with_their_tire_and_frame() {
    let rows = |t: &str| -> Vec<String> {
        t.lines()
            .filter(|l| !l.starts_with('#'))
            .map(String::from)
            .collect()
    };
    let dir = tempfile::tempdir().unwrap();
    for stem in ["gl073a_0p8MPa", "gl073a_0p8MPa_60kmh"] {
        let table = format!("data/examples/{stem}_modes.csv");
        let text = std::fs::read_to_string(repo().join(&table)).unwrap();
        let head: Vec<&str> = text.lines().take(2).collect();
        assert_eq!(
            head,
            ["# tire: ../tires/gl073a.toml", "# frame: fixed"],
            "{table}"
        );
        let ema = ok(&[
            "ema",
            &format!("data/examples/{stem}.uff"),
            "--params",
            "data/tires/gl073a.toml",
        ]);
        assert_eq!(
            rows(&ema.stdout),
            rows(&text),
            "{table} vs ema of {stem}.uff"
        );
        let out = dir.path().join(stem);
        let o = ok(&["diagnose", &table, "--out", out.to_str().unwrap()]);
        assert!(
            o.stderr
                .contains("using the tire data/examples/../tires/gl073a.toml"),
            "{}",
            o.stderr
        );
        assert!(!o.stderr.contains("warning: no --params"), "{}", o.stderr);
    }
}

/// `ema --params` with `--out` writes the tire relative to the output folder, and `fit` then
/// finds it from the table alone.
#[test]
fn the_ema_table_names_its_tire_relative_to_its_folder() {
    let dir = tempfile::tempdir().unwrap();
    let tires = dir.path().join("tires");
    std::fs::create_dir_all(&tires).unwrap();
    let tire = tires.join("mine.toml");
    std::fs::copy(repo().join("data/tires/gl073a.toml"), &tire).unwrap();
    let out = dir.path().join("ema");
    ok(&[
        "ema",
        "data/examples/gl073a_0p8MPa.uff",
        "--params",
        tire.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    let t = out.join("modal_table.csv");
    let text = std::fs::read_to_string(&t).unwrap();
    assert!(
        text.starts_with("# tire: ../tires/mine.toml\n# frame: fixed\n"),
        "{text}"
    );
    let o = ok(&["fit", t.to_str().unwrap(), "--free", "EsIs:5:200:log"]);
    assert!(o.stderr.contains("tires/mine.toml"), "{}", o.stderr);
    fails(
        &[
            "ema",
            "data/examples/gl073a_0p8MPa.uff",
            "--params",
            "/nonexistent.toml",
        ],
        2,
        &["--params", "/nonexistent.toml"],
    );
}

/// One rule for an out-of-range value: exit 2 with one line, and for the same option the same
/// line in every subcommand.
#[test]
fn out_of_range_option_values_are_usage_errors_in_every_subcommand() {
    let table = "data/examples/gl073a_0p8MPa_modes.csv";
    let mut lines = Vec::new();
    for args in [
        &["modes", "--harmonics", "65"][..],
        &["frf", "--harmonics", "65"],
        &["fit", table, "--harmonics", "65"],
        &["simulate", "hammer", "--harmonics", "65"],
    ] {
        let o = fails(args, 2, &["--harmonics", "at most 64"]);
        lines.push(o.stderr.trim().to_string());
    }
    assert!(lines.iter().all(|l| *l == lines[0]), "{lines:#?}");
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path().to_str().unwrap();
    for (args, needle) in [
        (&["modes", "--pressure", "5e6"][..], "--pressure"),
        (&["modes", "--set", "EI=-5"], "--set EI=-5"),
        (&["fit", table, "--set", "EI=-5"], "--set EI=-5"),
        (&["frf", "--zeta", "1.5"], "--zeta"),
        (&["fit", table, "--free", "NOPE:1:2"], "--free NOPE"),
        (&["frf", "--fmin-hz", "-1"], "--fmin-hz"),
        (
            &["ema", "data/examples/gl073a_0p8MPa.uff", "--fmin-hz", "-1"],
            "--fmin-hz",
        ),
        (
            &["simulate", "cleat", "--speed-mps", "500", "--out", d],
            "--speed-mps",
        ),
        (&["diagnose", table, "--noise", "2", "--out", d], "--noise"),
        (&["fit", table, "--free", "EsIs:9:1"], "--free"),
        (
            &["fit", table, "--free", "EI:10:100", "--free", "EI:20:200"],
            "twice",
        ),
        (
            &["diagnose", table, "--max-speed-mps=-3", "--out", d],
            "--max-speed-mps",
        ),
    ] {
        fails(args, 2, &[needle]);
    }
}

/// `ringtire ARGS` with descriptor 1 closed (`>&-`, through sh since std cannot close it).
fn closed_stdout(args: &[&str]) -> Out {
    let o = Command::new("sh")
        .arg("-c")
        .arg("exec \"$0\" \"$@\" >&-")
        .arg(env!("CARGO_BIN_EXE_ringtire"))
        .args(args)
        .current_dir(repo())
        .output()
        .expect("run sh");
    o.into()
}

#[test]
fn a_closed_stdout_is_an_error_in_every_subcommand() {
    let dir = tempfile::tempdir().unwrap();
    for args in stdout_calls(dir.path().to_str().unwrap()) {
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        let args = args.as_slice();
        let o = closed_stdout(args);
        assert_eq!(o.code, 1, "{args:?}: {}", o.stderr);
        assert_eq!(
            o.stderr.trim(),
            "error: cannot write to stdout: it is closed (bad file descriptor)",
            "{args:?}"
        );
    }
    // /dev/null is an open descriptor that takes everything: success.
    let o = Command::new(env!("CARGO_BIN_EXE_ringtire"))
        .arg("modes")
        .stdout(std::process::Stdio::null())
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(0));
}

/// The example table with the tire's absolute path, plus `extra` rows.
fn example_table(dir: &Path, name: &str, extra: &str) -> String {
    let text = std::fs::read_to_string(repo().join("data/examples/gl073a_0p8MPa_modes.csv"))
        .unwrap()
        .replace(
            "# tire: ../tires/gl073a.toml",
            &format!("# tire: {}", data("data/tires/gl073a.toml")),
        );
    let p = dir.join(name);
    std::fs::write(&p, text + extra).unwrap();
    p.display().to_string()
}

/// A row no mode of the model can pair (family 0 = wheel/cavity at n = 3: the ring model has
/// none) is named as unmatched; a bound below the true EsIs (≈ 38.5 for these data) holds the
/// fitted value at the bound, which is named. Both on stderr and in `--json` `warnings`.
#[test]
fn fit_warns_about_unmatched_rows_and_values_held_by_a_bound() {
    let dir = tempfile::tempdir().unwrap();
    let t = example_table(dir.path(), "extra.csv", "800000,0,3,0,0,300,0.02\n");
    let out = dir.path().join("new/sub/fitted.toml");
    let o = ok(&[
        "fit",
        &t,
        "--free",
        "EsIs:5:19:log",
        "--json",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(out.is_file(), "--out creates the missing folders");
    let v: serde_json::Value = serde_json::from_str(&o.stdout).unwrap();
    let w = strs(&v["warnings"]);
    assert_eq!(w.len(), 2, "{w:?}");
    assert!(
        w[0].contains("extra.csv:20") && w[0].contains("unmatched"),
        "{w:?}"
    );
    assert!(
        w[1].contains("EsIs") && w[1].contains("upper bound") && w[1].contains("not the data"),
        "{w:?}"
    );
    for x in &w {
        assert!(o.stderr.contains(&format!("warning: {x}")), "{}", o.stderr);
    }
    // Inside the bounds and with every row paired: no warning.
    let clean = example_table(dir.path(), "clean.csv", "");
    let o = ok(&["fit", &clean, "--free", "EsIs:5:200:log", "--json"]);
    let v: serde_json::Value = serde_json::from_str(&o.stdout).unwrap();
    assert_eq!(v["warnings"], serde_json::json!([]), "{}", o.stdout);
    assert!(!o.stderr.contains("warning"), "{}", o.stderr);
}

/// Without --max-speed-mps the speed rating is the tire file's `v_rated` (GL073A: 33.3 m/s):
/// a 40 m/s table is refused naming it; a tire rated 50 m/s, or the option, admits it.
#[test]
fn diagnose_and_fit_default_to_the_tires_speed_rating() {
    let dir = tempfile::tempdir().unwrap();
    let m = ok(&["modes", "--model", "closed-form", "--speed", "40"]);
    let t = dir.path().join("fast.csv");
    std::fs::write(
        &t,
        format!("# frame: fixed\n{}", without_markers(&m.stdout)),
    )
    .unwrap();
    let t = t.to_str().unwrap();
    let tire = data("data/tires/gl073a.toml");
    let out = dir.path().join("d");
    let out = out.to_str().unwrap();
    fails(
        &["diagnose", t, "--params", &tire, "--out", out],
        1,
        &["fast.csv:3", "speed_mps", "33.3 m/s"],
    );
    fails(
        &["fit", t, "--params", &tire, "--free", "EsIs:5:200:log"],
        1,
        &["fast.csv:3", "33.3 m/s"],
    );
    let o = ok(&[
        "diagnose",
        t,
        "--params",
        &tire,
        "--set",
        "v_rated=50",
        "--out",
        out,
    ]);
    assert!(o.stdout.starts_with("verdict: none"), "{}", o.stdout);
    ok(&[
        "diagnose",
        t,
        "--params",
        &tire,
        "--max-speed-mps",
        "45",
        "--out",
        out,
    ]);
}

/// FRFs whose ID line gives an impossible operating point are refused after the
/// identification, naming the identified row and the FRF file, as a table row would be.
#[test]
fn frf_input_of_diagnose_gets_the_plausibility_checks() {
    let dir = tempfile::tempdir().unwrap();
    let text = std::fs::read_to_string(repo().join("data/examples/gl073a_0p8MPa.uff")).unwrap();
    let id = "pressure_Pa=800000.0 speed_mps=0.0";
    assert!(text.contains(id));
    let out = dir.path().join("d");
    let out = out.to_str().unwrap();
    for (bad, field) in [
        ("pressure_Pa=1e30 speed_mps=0.0", "pressure_Pa = 1e30"),
        ("pressure_Pa=800000.0 speed_mps=90", "speed_mps = 90"),
    ] {
        let f = dir.path().join("bad.uff");
        // same width: the ID line is a fixed 80-character record
        let padded = format!("{bad:<w$}", w = id.len());
        std::fs::write(&f, text.replace(id, &padded)).unwrap();
        fails(
            &["diagnose", f.to_str().unwrap(), "--out", out],
            1,
            &["bad.uff", "identified from the FRFs", "row 1", field],
        );
    }
}

/// The shipped 60 km/h table is `ema` of the model's own FRF: its 7 rows without n or family
/// (direction 0: one ring of sensors does not resolve the travel direction of every wave) are
/// modes the baseline has, so every one is matched and the verdict is `none`. Moved to where the
/// model has no free mode within the 8 % matching window, one of them is a mode the baseline
/// lacks and is counted as unexplained.
#[test]
fn the_60kmh_example_is_explained_by_the_baseline_and_a_foreign_mode_is_not() {
    let dir = tempfile::tempdir().unwrap();
    let table = data("data/examples/gl073a_0p8MPa_60kmh_modes.csv");
    let out = dir.path().join("d");
    let j = ok_json(&["diagnose", &table, "--out", out.to_str().unwrap(), "--json"]);
    assert_eq!(j["verdict"], "none", "{j}");
    assert_eq!(j["extra_modes"]["given"], 7, "{}", j["extra_modes"]);
    assert_eq!(
        j["extra_modes"]["matched_by_baseline"], 7,
        "{}",
        j["extra_modes"]
    );

    // 122.76 Hz (family 1, n = 8 backward, unlabelled) moved to 300 Hz: above every mode the
    // model has at n <= 8 (the highest, family 2 n = 8 forward at 262.3 Hz, is 13 % off and
    // taken by its own row), so the refitted baseline cannot reach it within 8 %.
    let text = std::fs::read_to_string(&table).unwrap();
    let moved = text.replace(",,,0,122.76169821199765,", ",,,0,300,");
    assert_ne!(moved, text, "the row to move is in the shipped table");
    let t = dir.path().join("moved.csv");
    std::fs::write(&t, moved).unwrap();
    let tire = data("data/tires/gl073a.toml");
    let j = ok_json(&[
        "diagnose",
        t.to_str().unwrap(),
        "--params",
        &tire,
        "--out",
        out.to_str().unwrap(),
        "--json",
    ]);
    assert_eq!(j["extra_modes"]["given"], 7, "{}", j["extra_modes"]);
    assert_eq!(
        j["extra_modes"]["unexplained_by_baseline"], 1,
        "{}",
        j["extra_modes"]
    );
    assert_ne!(j["verdict"], "none", "{j}");
}
