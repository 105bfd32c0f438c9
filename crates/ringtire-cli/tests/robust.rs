//! Garbage in, an error out: plausibility of measured tables before `fit` / `diagnose`, bounded
//! work, stdout failures, and which tire and frame a table is (`# tire:` / `# frame:`).

mod common;
use common::*;

const HEADER: &str = "pressure_Pa,speed_mps,n,family,direction,freq_Hz,damping_ratio";

/// The table text with field `col` of data row `row` (0-based, after the header) replaced.
fn mutate(text: &str, row: usize, col: usize, value: &str) -> String {
    let mut lines: Vec<String> = text.lines().map(String::from).collect();
    let mut cols: Vec<String> = lines[row + 1].split(',').map(String::from).collect();
    cols[col] = value.to_string();
    lines[row + 1] = cols.join(",");
    lines.join("\n") + "\n"
}

#[test]
fn garbage_tables_are_refused_by_fit_and_diagnose_with_the_row() {
    let dir = tempfile::tempdir().unwrap();
    let (_, text) = model_table_text(dir.path(), "good.csv", &["--pressure", "0.4e6,0.6e6,0.8e6"]);
    let out = &path_in(dir.path(), "diag");
    // Swapping family labels 1 <-> 2 of every row.
    let swapped: String = text
        .lines()
        .map(|l| {
            let mut c: Vec<&str> = l.split(',').collect();
            if c.len() == 7 && (c[3] == "1" || c[3] == "2") {
                c[3] = if c[3] == "1" { "2" } else { "1" };
            }
            c.join(",") + "\n"
        })
        .collect();
    // Data row 0 is line 2 of the file.
    for (name, bad, needles) in [
        ("mpa.csv", mutate(&text, 0, 0, "0.4"), &[":2:", "MPa"][..]),
        ("bar.csv", mutate(&text, 0, 0, "4"), &[":2:", "bar"]),
        ("swap.csv", swapped, &[":2:", "swapped"]),
        (
            "fast.csv",
            mutate(&text, 4, 1, "1e6"),
            &[":6:", "speed_mps"],
        ),
        ("hz.csv", mutate(&text, 2, 5, "1e30"), &[":4:", "freq_Hz"]),
        (
            "sub.csv",
            mutate(&text, 2, 5, "1e-310"),
            &[":4:", "freq_Hz"],
        ),
        (
            "n.csv",
            mutate(&text, 3, 2, "999999999"),
            &[":5:", "n = 999999999"],
        ),
    ] {
        let p = dir.path().join(name);
        std::fs::write(&p, bad).unwrap();
        let p = p.to_str().unwrap();
        let mut needles_f = vec![name];
        needles_f.extend_from_slice(needles);
        fails(&["fit", p], 1, &needles_f);
        fails(&["diagnose", p, "--out", out], 1, &needles_f);
    }
    // The rating is an option.
    let fast = dir.path().join("fast.csv");
    fails(
        &["fit", fast.to_str().unwrap(), "--max-speed-mps", "0"],
        2,
        &["--max-speed-mps"],
    );
}

#[test]
fn too_few_rows_duplicate_symbols_and_harmonic_caps_are_errors() {
    let dir = tempfile::tempdir().unwrap();
    let good = model_table(dir.path(), "good.csv", &[]);
    let text = std::fs::read_to_string(&good).unwrap();
    let one = dir.path().join("one.csv");
    std::fs::write(&one, text.lines().take(2).collect::<Vec<_>>().join("\n")).unwrap();
    // Six default free parameters need seven rows; one free parameter needs two.
    fails(
        &["fit", one.to_str().unwrap()],
        1,
        &["1 usable row", "at least 7"],
    );
    fails(
        &["fit", one.to_str().unwrap(), "--free", "EsIs:5:200:log"],
        1,
        &["at least 2"],
    );
    fails(
        &["fit", &good, "--free", "EI:10:100", "--free", "EI:20:200"],
        2,
        &["--free EI", "twice"],
    );
    for cmd in ["fit", "frf"] {
        let mut a = vec![cmd];
        if cmd == "fit" {
            a.push(&good);
        }
        a.extend_from_slice(&["--harmonics", "100000"]);
        fails(&a, 2, &["--harmonics", "at most 64"]);
    }
    // n above the fit's N is named with the option that would hold it.
    let n9 = dir.path().join("n9.csv");
    std::fs::write(&n9, mutate(&text, 0, 2, "9")).unwrap();
    fails(
        &["fit", n9.to_str().unwrap()],
        1,
        &["n9.csv:2", "--harmonics"],
    );
}

/// A subcommand writing to `/dev/full` (disk full) and to a pipe whose reader is gone.
fn stdout_fails(args: &[&str]) {
    let full = std::fs::OpenOptions::new()
        .write(true)
        .open("/dev/full")
        .unwrap();
    let o = run_with_stdout(args, full);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{args:?} to /dev/full: {err}");
    let last = err.lines().last().unwrap_or("");
    assert!(
        last.starts_with("error: cannot write to stdout") && !err.contains("panicked"),
        "{args:?}: {err}"
    );
    // The reader is gone before the child starts, so every write fails (no race with a small
    // output that would fit the pipe's buffer).
    let (reader, writer) = std::io::pipe().unwrap();
    drop(reader);
    let o = run_with_stdout(args, writer);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{args:?} to a closed pipe: {err}");
    assert!(
        err.lines()
            .last()
            .unwrap_or("")
            .starts_with("error: cannot write to stdout")
            && !err.contains("panicked"),
        "{args:?}: {err}"
    );
}

#[test]
fn stdout_failures_are_errors_in_every_subcommand() {
    let dir = tempfile::tempdir().unwrap();
    for args in stdout_calls(dir.path().to_str().unwrap()) {
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        stdout_fails(&args);
    }
}

#[test]
fn the_tables_tire_is_fitted_and_a_missing_tire_is_a_warning() {
    let dir = tempfile::tempdir().unwrap();
    // "Measured": the truck tyre's own modes. Its EI differs from GL073A's.
    let truck = data("data/tires/example_truck_315.toml");
    std::fs::copy(&truck, dir.path().join("tire.toml")).unwrap();
    let c = ok_json(&["params", "check", &truck, "--json"]);
    let ei_truck = c["symbols"]["EI"].as_f64().unwrap();
    let plain = model_table(dir.path(), "plain.csv", &["--params", &truck]);
    let text = std::fs::read_to_string(&plain).unwrap();
    let marked = dir.path().join("marked.csv");
    // Relative to the table's folder (the test runs in the repository root).
    std::fs::write(
        &marked,
        format!("# tire: tire.toml\n# frame: fixed\n{text}"),
    )
    .unwrap();
    let free = format!("EI:{}:{}:log", ei_truck / 5.0, ei_truck * 5.0);
    let fitted = |p: &str| {
        let o = ok(&["fit", p, "--free", &free, "--json"]);
        let v: serde_json::Value = serde_json::from_str(&o.stdout).unwrap();
        (v["values"][0]["value"].as_f64().unwrap(), o.stderr)
    };
    let (ei, err) = fitted(marked.to_str().unwrap());
    // The data are the truck model itself: EI comes back to the optimiser's tolerance.
    assert!((ei / ei_truck - 1.0).abs() < 1e-6, "EI {ei} vs {ei_truck}");
    assert!(
        err.contains("tire.toml") && !err.contains("warning"),
        "{err}"
    );
    // Without the marker and without --params: the bundled GL073A, and a warning saying so.
    let (ei_gl, err) = fitted(&plain);
    assert!(err.contains("warning: no --params"), "{err}");
    assert!((ei_gl / ei_truck - 1.0).abs() > 0.05, "{ei_gl}");
    // --params wins and the warning goes.
    let o = ok(&["fit", &plain, "--params", &truck, "--free", &free]);
    assert!(!o.stderr.contains("warning"), "{}", o.stderr);
    // A marker naming a missing file is an error naming the marker's line.
    let gone = dir.path().join("gone.csv");
    std::fs::write(&gone, format!("# tire: nowhere.toml\n{text}")).unwrap();
    fails(
        &["fit", gone.to_str().unwrap()],
        1,
        &["gone.csv:1", "nowhere.toml"],
    );
}

#[test]
fn a_rolling_table_must_say_its_frame() {
    let dir = tempfile::tempdir().unwrap();
    let (t, text) = model_table_text(dir.path(), "roll.csv", &["--speed", "16.6667"]);
    let out = &path_in(dir.path(), "d");
    fails(
        &["fit", &t, "--free", "EsIs:5:200:log"],
        1,
        &["roll.csv:2", "--frame"],
    );
    fails(
        &["diagnose", &t, "--out", out],
        1,
        &["roll.csv:2", "--frame"],
    );
    let rms_in = |frame: &str| {
        let v = ok_json(&[
            "fit",
            &t,
            "--free",
            "EsIs:5:200:log",
            "--frame",
            frame,
            "--json",
        ]);
        v["rms_rel_error"].as_f64().unwrap()
    };
    // `modes` reports fixed-frame frequencies by default: fitted in that frame they are the
    // model itself.
    assert!(rms_in("fixed") < 1e-9);
    // Read as rotating-frame data the same numbers are another tire: a worse fit.
    assert!(rms_in("rotating") > 1e-4);
    let marked = dir.path().join("marked.csv");
    std::fs::write(&marked, format!("# frame: fixed\n{text}")).unwrap();
    let m = marked.to_str().unwrap();
    ok(&["fit", m, "--free", "EsIs:5:200:log"]);
    fails(
        &["fit", m, "--free", "EsIs:5:200:log", "--frame", "rotating"],
        1,
        &["marked.csv:1", "--frame rotating"],
    );
    // Said to be rotating-frame data, the same numbers are converted (and said so), not refused.
    let o = ok(&["diagnose", &t, "--frame", "rotating", "--out", out]);
    assert!(
        o.stderr.contains("converted to the fixed frame"),
        "{}",
        o.stderr
    );
}

/// A `# frame: rotating` table (the closed form in the rotating frame, MODEL.md §4) is diagnosed
/// after conversion to the fixed frame: f_fixed = f_rot ± n·Ω/2π must reproduce the fixed-frame
/// closed form the diagnosis predicts, so the baseline's held-out error is round-off (the two
/// frames' frequencies are computed by different formulas of `closed_form::rotating`; 1e-9
/// relative is far above their f64 round-off and far below the 0.1 % a wrong sign or a missing
/// n would give at 60 km/h: n·Ω/2π ≈ 4 Hz per n on 55-260 Hz).
#[test]
fn a_rotating_table_is_diagnosed_in_the_fixed_frame() {
    let dir = tempfile::tempdir().unwrap();
    let rot = ok(&[
        "modes",
        "--model",
        "closed-form",
        "--speed",
        "16.6667",
        "--frame",
        "rotating",
    ]);
    let tire = data("data/tires/gl073a.toml");
    let out = dir.path().join("d");
    // The rotating-frame rows under the marker `frame`, diagnosed against the tire itself.
    let diagnose = |name: &str, frame: &str| {
        let t = dir.path().join(name);
        // (the markers `modes` wrote replaced by the one under test)
        let rows = without_markers(&rot.stdout);
        std::fs::write(&t, format!("# frame: {frame}\n{rows}")).unwrap();
        let t = t.to_str().unwrap();
        let o = ok(&[
            "diagnose",
            t,
            "--params",
            &tire,
            "--noise",
            "0.005",
            "--out",
            out.to_str().unwrap(),
            "--json",
        ]);
        let v: serde_json::Value = serde_json::from_str(&o.stdout).unwrap();
        (o.stderr, v)
    };
    let (stderr, v) = diagnose("rot.csv", "rotating");
    assert!(
        stderr.contains("rot.csv: rotating-frame frequencies converted to the fixed frame"),
        "{stderr}"
    );
    assert_eq!(v["verdict"], "none", "{v}");
    let before = v["extended"]["heldout_rms_rel_error_before"]
        .as_f64()
        .unwrap();
    assert!(before < 1e-9, "held-out rms {before}");
    // Unconverted (read as fixed-frame data) the same rows are another tire.
    let (_, v) = diagnose("as_fixed.csv", "fixed");
    assert_ne!(v["verdict"], "none", "{v}");
}

#[test]
fn the_exported_uff_says_which_tire_and_frame() {
    let dir = tempfile::tempdir().unwrap();
    let tire = data("data/tires/gl073a.toml");
    let uff = hammer_uff(dir.path(), "h.uff", &["--params", &tire]);
    let text = std::fs::read_to_string(&uff).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    // Dataset 151: model file name and description records.
    assert_eq!(lines[1].trim(), "151");
    let canon = std::fs::canonicalize(&tire).unwrap();
    // The tire is named relative to the UFF's folder where the two share more than the root,
    // else absolute (which of the two depends on where the clone and the temp folder are): it
    // must lead to the tire file either way.
    let named = lines[2]
        .trim()
        .strip_prefix("tire: ")
        .expect("a tire record");
    let resolved = std::fs::canonicalize(dir.path().join(named)).unwrap();
    assert_eq!(resolved, canon, "the UFF names {named}");
    assert_eq!(lines[3].trim(), "frame: fixed");
    // The identification still reads the file, and its table carries the UFF's tire (on stdout
    // the table's folder is unknown: an absolute path) and frame.
    let o = ok(&["ema", uff.to_str().unwrap()]);
    let head: Vec<&str> = o.stdout.lines().take(3).collect();
    assert_eq!(
        head,
        [
            format!("# tire: {}", canon.display()).as_str(),
            "# frame: fixed",
            HEADER
        ]
    );
    // With --set the data are not that file's tire any more: no tire recorded.
    let uff = hammer_uff(dir.path(), "h.uff", &["--params", &tire, "--set", "EI=40"]);
    let text = std::fs::read_to_string(&uff).unwrap();
    assert!(!text.contains("tire:") && text.contains("frame: fixed"));
}

/// The files of `dir` and below (paths relative to it), sorted.
fn tree(dir: &std::path::Path) -> Vec<String> {
    let mut v = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                stack.push(p.clone());
            }
            v.push(p.strip_prefix(dir).unwrap().display().to_string());
        }
    }
    v.sort();
    v
}

/// A plot or output path names a file: a device (/dev/full would become /dev/full.png and
/// /dev/full.svg), a folder, or a place no file can be made (/proc, even for root) is an error
/// naming the path, exit 1, and nothing is written anywhere else.
#[test]
fn output_paths_that_cannot_be_files_are_errors_naming_them() {
    let dir = tempfile::tempdir().unwrap();
    let table = model_table(dir.path(), "t.csv", &["--pressure", "0.4e6,0.6e6,0.8e6"]);
    let folder = dir.path().join("figs");
    std::fs::create_dir(&folder).unwrap();
    let folder = folder.to_str().unwrap();
    let table = table.as_str();
    let before = tree(dir.path());
    for (args, path) in [
        (&["modes", "--plot", "/dev/full"][..], "/dev/full"),
        (
            &["modes", "--plot", "/proc/ringtire-modes"],
            "/proc/ringtire-modes",
        ),
        (&["modes", "--plot", folder], folder),
        (&["modes", "--out", "/dev/full"], "/dev/full"),
        (&["modes", "--out", folder], folder),
        (
            &["frf", "--export-uff", "/dev/full", "--df-hz", "10"],
            "/dev/full",
        ),
        (&["frf", "--out", "/dev/full", "--df-hz", "10"], "/dev/full"),
        (
            &[
                "simulate",
                "static",
                "--deflection-m",
                "0.01",
                "--out",
                "/dev/full",
            ],
            "/dev/full",
        ),
        (
            &[
                "fit",
                table,
                "--free",
                "EsIs:5:200:log",
                "--out",
                "/dev/full",
            ],
            "/dev/full",
        ),
        (
            &["fit", table, "--free", "EsIs:5:200:log", "--out", folder],
            folder,
        ),
        (&["diagnose", table, "--out", "/dev/full"], "/dev/full"),
        (&["pack", "--out", "/dev/full", "--no-build"], "/dev/full"),
    ] {
        let o = fails(args, 1, &[path]);
        assert!(o.stdout.is_empty(), "{args:?}: {}", o.stdout);
    }
    for f in ["/dev/full.png", "/dev/full.svg", "/proc/ringtire-modes.png"] {
        assert!(!std::path::Path::new(f).exists(), "{f} was written");
    }
    assert_eq!(tree(dir.path()), before, "nothing written beside the paths");
}
