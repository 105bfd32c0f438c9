//! Helpers shared by the subcommands: parameter loading with `--set`, progress bars, files.

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Duration;

use anyhow::{Context, Result};
use indicatif::{ProgressBar, ProgressStyle};
use ringtire::Frame;
use ringtire::modal_table::TableFile;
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
        // a value the parameter set refuses is a bad command line, as any option value
        p.set_symbol(sym, *v)
            .map_err(|e| usage(format!("--set {sym}={v}: {e}")))?;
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

/// Refuses an output file path that exists as something other than a regular file (a device
/// such as /dev/full, a folder, a pipe): an output path names a file.
pub fn check_output_file(path: &Path) -> Result<()> {
    if std::fs::metadata(path).is_ok_and(|m| !m.is_file()) {
        anyhow::bail!(
            "cannot write {}: it exists and is not a regular file (a device, folder or pipe)",
            path.display()
        );
    }
    Ok(())
}

/// Refuses an output folder that exists as something other than a folder (a device such as
/// /dev/full, a file).
pub fn check_output_dir(dir: &Path) -> Result<()> {
    if std::fs::metadata(dir).is_ok_and(|m| !m.is_dir()) {
        anyhow::bail!(
            "cannot create output directory {}: it exists and is not a folder",
            dir.display()
        );
    }
    Ok(())
}

/// Writes `text` to the file `path`, creating its folder. An output path names a file: one that
/// exists as something else (a device such as /dev/full, a folder, a pipe) is refused.
pub fn write_file(path: &Path, text: &str) -> Result<()> {
    check_output_file(path)?;
    if let Some(d) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        ensure_dir(d)?;
    }
    std::fs::write(path, text).with_context(|| format!("cannot write {}", path.display()))
}

/// A command-line value the subcommand cannot use (out of range, contradicting another option):
/// `main` reports it as clap's own errors, exit 2 ("bad command line"), whichever subcommand.
#[derive(Debug)]
pub struct UsageError(pub String);

impl std::fmt::Display for UsageError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for UsageError {}

/// A [`UsageError`] as an `anyhow` error (exit 2).
pub fn usage(msg: impl Into<String>) -> anyhow::Error {
    anyhow::Error::new(UsageError(msg.into()))
}

/// Returns early with a [`UsageError`] (exit 2), formatted as `bail!`.
macro_rules! usage_bail {
    ($($t:tt)*) => {
        return Err($crate::common::usage(format!($($t)*)))
    };
}
pub(crate) use usage_bail;

/// Checks a user-given number is finite and within [lo, hi]; the message names the option. Out
/// of range is a usage error (exit 2).
pub fn check_range(option: &str, v: f64, lo: f64, hi: f64) -> Result<()> {
    if !v.is_finite() || v < lo || v > hi {
        usage_bail!("{option} = {v}: must be within [{lo}, {hi}]");
    }
    Ok(())
}

/// Whether descriptor 1 was closed (`>&-`) when the process started. Rust's runtime start-up
/// opens /dev/null on a closed standard descriptor, after which every write "succeeds" and a
/// subcommand would report success with nothing written; so the state is recorded before that,
/// by a constructor the loader runs ahead of the runtime (Linux; elsewhere it stays false).
static STDOUT_CLOSED_AT_START: AtomicBool = AtomicBool::new(false);

#[cfg(target_os = "linux")]
extern "C" fn record_stdout_state() {
    // SAFETY: fcntl(F_GETFD) only queries the descriptor table: any integer is a valid
    // argument, a closed descriptor gives -1 (EBADF), and nothing is read or written through it.
    let flags = unsafe { libc::fcntl(1, libc::F_GETFD) };
    STDOUT_CLOSED_AT_START.store(flags == -1, Ordering::Relaxed);
}

// SAFETY: glibc calls every `.init_array` entry once, single-threaded, before `main` (std's own
// argument capture works the same way) with (argc, argv, envp) under the C ABI, where a function
// that takes no arguments may be called with extra ones; the function cannot panic or unwind.
#[cfg(target_os = "linux")]
#[used]
#[unsafe(link_section = ".init_array")]
static RECORD_STDOUT_STATE: extern "C" fn() = record_stdout_state;

/// True when the standard output was a closed descriptor at start (see
/// [`STDOUT_CLOSED_AT_START`]).
pub fn stdout_is_closed() -> bool {
    STDOUT_CLOSED_AT_START.load(Ordering::Relaxed)
}

/// `target` as a path relative to the folder `base` (both made absolute first), with `..` steps
/// where needed; the absolute `target` when they share nothing below the root (a relative path
/// through `/` would break as soon as either moves); `None` when either cannot be resolved.
pub fn relative_path(target: &Path, base: &Path) -> Option<PathBuf> {
    let target = std::fs::canonicalize(target).ok()?;
    let base = std::fs::canonicalize(base).ok()?;
    let t: Vec<_> = target.components().collect();
    let b: Vec<_> = base.components().collect();
    let common = t.iter().zip(&b).take_while(|(x, y)| x == y).count();
    if common <= 1 {
        return Some(target);
    }
    let mut rel = PathBuf::new();
    for _ in common..b.len() {
        rel.push("..");
    }
    for c in &t[common..] {
        rel.push(c.as_os_str());
    }
    Some(rel)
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
