//! Helpers shared by the subcommands: parameter loading with `--set`, progress bars, files.

use std::path::{Path, PathBuf};
use std::time::Duration;

use anyhow::{Context, Result, bail};
use indicatif::{ProgressBar, ProgressStyle};
use ringtire::Frame;
use ringtire::modal_table::{Limits, TableFile, Warning};
use ringtire::params::TireParams;

use crate::args::{FrameArg, ParamArgs};

/// Loads `--params FILE` (default: the bundled GL073A set) and applies every `--set SYMBOL=VALUE`
/// in order. Errors name the file (with the TOML line) or the symbol.
pub fn load_params(a: &ParamArgs) -> Result<TireParams> {
    load_with(a.params.as_deref(), &a.set)
}

pub fn load_with(file: Option<&Path>, set: &[(String, f64)]) -> Result<TireParams> {
    let mut p = match file {
        Some(f) => TireParams::from_toml_file(f)?,
        None => TireParams::gl073a(),
    };
    for (sym, v) in set {
        p.set_symbol(sym, *v)
            .with_context(|| format!("--set {sym}={v}"))?;
    }
    Ok(p)
}

/// The tire of a measured table and a name for it: `--params` when given, else the table's
/// `# tire: FILE` (relative to the table's folder), else the bundled GL073A with a warning (the
/// data do not say which tire they are). `--set` applies on top in every case. Which tire was
/// taken goes to `notes` (stderr lines, printed once every check has passed).
pub fn params_for_table(
    a: &ParamArgs,
    table: Option<&TableFile>,
    data: &Path,
    notes: &mut Vec<String>,
) -> Result<(TireParams, String)> {
    let stem = |f: &Path| {
        f.file_stem()
            .map_or("tire".to_string(), |s| s.to_string_lossy().into_owned())
    };
    if let Some(f) = a.params.as_deref() {
        return Ok((load_params(a)?, stem(f)));
    }
    if let Some((t, tire)) = table.and_then(|t| t.tire_path().map(|p| (t, p))) {
        let p = load_with(Some(&tire), &a.set).with_context(|| {
            format!(
                "{}:{}: the tire named by `# tire:`",
                t.file, t.meta.tire_line
            )
        })?;
        notes.push(format!(
            "using the tire {} named by {}:{}",
            tire.display(),
            t.file,
            t.meta.tire_line
        ));
        return Ok((p, stem(&tire)));
    }
    let why = if table.is_some() {
        "no `# tire: FILE` line"
    } else {
        "FRF input names no tire"
    };
    notes.push(format!(
        "warning: no --params given and {} does not say which tire it is ({why}): \
using the bundled GL073A parameters",
        data.display()
    ));
    Ok((load_params(a)?, "GL073A".to_string()))
}

/// Reads a measured modal table and refuses it (`file:line`) when a row cannot be a tire
/// measurement; the warnings about unusual rows are appended to `notes`.
pub fn read_plausible_table(
    path: &Path,
    limits: &Limits,
    notes: &mut Vec<String>,
) -> Result<TableFile> {
    let t = TableFile::from_csv_file(path)?;
    let w: Vec<Warning> = t.check_plausible(limits)?;
    notes.extend(w.iter().map(|w| format!("warning: {w}")));
    Ok(t)
}

/// Core frame of a `--frame` option.
pub fn frame_of(f: Option<FrameArg>) -> Option<Frame> {
    f.map(|f| match f {
        FrameArg::Fixed => Frame::Fixed,
        FrameArg::Rotating => Frame::Rotating,
    })
}

/// Prints the collected notes (`warning: ...` and others) on stderr.
pub fn print_notes(notes: &[String]) {
    for n in notes {
        eprintln!("{n}");
    }
}

/// A bar on stderr; indicatif hides it when stderr is not a terminal (tests, CI logs).
pub fn progress(len: u64, what: &str) -> ProgressBar {
    let pb = ProgressBar::new(len);
    let style =
        ProgressStyle::with_template("{prefix:>12} [{bar:30}] {pos}/{len} {msg} ({elapsed})")
            .unwrap_or_else(|_| ProgressStyle::default_bar())
            .progress_chars("=> ");
    pb.set_style(style);
    pb.set_prefix(what.to_string());
    pb
}

/// A spinner for work of unknown length.
pub fn spinner(what: &str) -> ProgressBar {
    let pb = ProgressBar::new_spinner();
    pb.set_message(what.to_string());
    pb.enable_steady_tick(Duration::from_millis(120));
    pb
}

pub fn ensure_dir(dir: &Path) -> Result<()> {
    std::fs::create_dir_all(dir)
        .with_context(|| format!("cannot create output directory {}", dir.display()))
}

pub fn write_file(path: &Path, text: &str) -> Result<()> {
    if let Some(d) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        ensure_dir(d)?;
    }
    std::fs::write(path, text).with_context(|| format!("cannot write {}", path.display()))
}

/// Checks a user-given number is finite and within [lo, hi]; the message names the option.
pub fn check_range(option: &str, v: f64, lo: f64, hi: f64) -> Result<()> {
    if !v.is_finite() || v < lo || v > hi {
        bail!("{option} = {v}: must be within [{lo}, {hi}]");
    }
    Ok(())
}

/// The repository root when the binary runs inside a ringtire checkout (cwd or any parent holds
/// the workspace Cargo.toml with crates/ringtire-fmi).
pub fn repo_root() -> Option<PathBuf> {
    let mut d = std::env::current_dir().ok()?;
    loop {
        if d.join("crates/ringtire-fmi/Cargo.toml").is_file() && d.join("Cargo.toml").is_file() {
            return Some(d);
        }
        if !d.pop() {
            return None;
        }
    }
}

/// Pretty JSON to stdout.
pub fn print_json(v: &serde_json::Value) -> Result<()> {
    println!("{}", serde_json::to_string_pretty(v)?);
    Ok(())
}
