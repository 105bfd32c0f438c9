//! `ringtire diagnose`: what the model gets wrong on measured modal data, which physical effect
//! of the catalogue explains it, and the held-out gain (`ringtire_diagnose::diagnose`). The data
//! are a modal-table CSV, or FRFs (one UFF58 / FRF-CSV file or a directory of them), which go
//! through the identification module into a modal table first; the report then also compares
//! the measured drive-point FRFs with the baseline and the extended model.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result};
use ringtire::modal_table::{Direction, Family, Limits, ModalTable, TableFile};
use ringtire::{Frame, TireParams};
use ringtire_diagnose::frf::measured_from_frfs;
use ringtire_diagnose::{DiagnoseOptions, Measured, TireModel, diagnose};
use ringtire_ident::ema::EmaOptions;

use crate::args::DiagnoseArgs;
use crate::common;

/// The diagnosis crate's model of the tyre `p` (`TireModel::from_params`): an error, not a
/// silently different tyre, when `p` uses a geometry the fitted model cannot represent.
pub fn model_from(p: &TireParams, name: &str) -> Result<TireModel> {
    TireModel::from_params(p, name).with_context(|| {
        format!(
            "the tyre parameters ({name}) cannot be diagnosed with the in-extensible ring model"
        )
    })
}

/// FRF files of a directory (UFF58 `.uff`/`.unv` or the FRF CSV), sorted by name.
fn frf_files(dir: &Path) -> Result<Vec<PathBuf>> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(dir)
        .with_context(|| format!("cannot read directory {}", dir.display()))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| {
            p.is_file()
                && p.extension().and_then(|e| e.to_str()).is_some_and(|e| {
                    matches!(e.to_ascii_lowercase().as_str(), "csv" | "uff" | "unv")
                })
        })
        .collect();
    v.sort();
    if v.is_empty() {
        anyhow::bail!(
            "{}: no FRF file (.csv, .uff, .unv) in the directory",
            dir.display()
        );
    }
    Ok(v)
}

/// FRF sets through the identification module (LSCE, poles above 20 Hz) into a modal table,
/// with the table's relative frequency noise (`FrfIdentification::table_noise`). What was
/// identified goes to `notes` (printed once every check has passed).
fn from_frfs(paths: &[PathBuf], notes: &mut Vec<String>) -> Result<(Measured, f64)> {
    let sets = paths
        .iter()
        .map(|p| crate::cmd::ema::load(p).with_context(|| format!("reading FRFs {}", p.display())))
        .collect::<Result<Vec<_>>>()?;
    let mut o = EmaOptions::default();
    o.poles.f_lower = 20.0;
    let sp = common::spinner("identifying modes from the FRFs (ringtire-ident)");
    let r = measured_from_frfs(&sets, &o);
    sp.finish_and_clear();
    let (m, info) = r.context("modal identification of the FRF input")?;
    notes.push(format!(
        "identified {} labelled modes ({} unlabelled modes and {} pole chains dropped) at {} operating point(s)",
        info.labelled, info.unlabelled, info.dropped_chains, info.operating_points
    ));
    Ok((m, info.table_noise(FRF_DEFAULT_NOISE)))
}

/// The `tire:` / `frame:` markers of the UFF dataset 151 of `data` (a UFF file, or the first
/// FRF file of a directory), see [`crate::cmd::ema::uff_markers`].
fn uff_tire_marker(data: &Path) -> Option<TableFile> {
    let file = if data.is_dir() {
        frf_files(data).ok()?.into_iter().next()?
    } else {
        data.to_path_buf()
    };
    crate::cmd::ema::uff_markers(&file)
}

/// Relative 1-σ frequency noise assumed for FRF input when `--noise` is not given.
const FRF_DEFAULT_NOISE: f64 = 0.002;

/// The measured data as read, before any check.
enum Input {
    /// A modal-table CSV: the parsed table with its markers and row lines.
    Table { file: TableFile },
    /// FRFs identified into a modal table, with the table's relative frequency noise.
    Frfs { measured: Measured, noise: f64 },
}

/// Reads a modal-table CSV, one FRF file, or a directory of FRF files.
fn read_input(path: &Path, notes: &mut Vec<String>) -> Result<Input> {
    if path.is_dir() {
        let (measured, noise) = from_frfs(&frf_files(path)?, notes)?;
        return Ok(Input::Frfs { measured, noise });
    }
    let text =
        std::fs::read_to_string(path).with_context(|| format!("cannot read {}", path.display()))?;
    let name = path.display().to_string();
    match TableFile::from_csv_str(&text, &name) {
        Ok(file) => Ok(Input::Table { file }),
        Err(table_err) => from_frfs(&[path.to_path_buf()], notes)
            .map(|(measured, noise)| Input::Frfs { measured, noise })
            .map_err(|frf_err| {
                anyhow::anyhow!(
                    "{} is neither a modal table ({table_err}) nor an FRF file ({frf_err:#})",
                    path.display()
                )
            }),
    }
}

/// The plausibility checks of a modal table (`ModalTable::check_plausible`) on the table
/// identified from FRFs: an error names the identified row and the FRF source.
fn check_identified(
    m: &Measured,
    data: &Path,
    limits: &Limits,
    notes: &mut Vec<String>,
) -> Result<()> {
    // Labelled rows, then the unassigned ones: the order the message describes.
    let table = m.to_table();
    let source = || {
        format!(
            "{}: the modal table identified from the FRFs (labelled rows sorted by pressure, speed, frequency, then the unlabelled)",
            data.display()
        )
    };
    let w = table.check_plausible(limits).with_context(source)?;
    notes.extend(w.iter().map(|w| format!("warning: {}: {w}", source())));
    Ok(())
}

/// Rotating-frame frequencies of `t` as a sensor on the ground sees them (MODEL.md §4): a wave
/// e^{i(ωt ∓ nθ)} of the rotating frame has ω ± nΩ in the fixed frame (forward +, backward −),
/// Ω = speed / R of `p`; a negative result is the same wave at |ω ± nΩ| travelling the other
/// way. A moving row without `n`, or standing (direction 0) with n > 0, has no defined
/// conversion and is refused, naming its line.
pub fn rotating_to_fixed(t: &TableFile, p: &TireParams) -> Result<ModalTable> {
    let mut rows = t.table.rows.clone();
    for (i, r) in rows.iter_mut().enumerate() {
        if r.speed_mps == 0.0 || r.n == Some(0) {
            continue;
        }
        let at = || format!("{}:{}", t.file, t.lines.get(i).copied().unwrap_or(0));
        let n = match (r.n, r.direction) {
            (Some(n), d) if d != Direction::Standing => n as f64,
            (None, _) => anyhow::bail!(
                "{}: a rotating-frame row at speed {} m/s without n cannot be converted to the fixed frame (the shift is n·Ω/2π)",
                at(),
                r.speed_mps
            ),
            (Some(n), _) => anyhow::bail!(
                "{}: a rotating-frame row at speed {} m/s with n = {n} but direction 0 cannot be converted to the fixed frame (forward and backward shift by ±n·Ω/2π)",
                at(),
                r.speed_mps
            ),
        };
        let op = ringtire::OperatingPoint {
            pressure_pa: r.pressure_pa,
            speed_mps: r.speed_mps,
        };
        let shift_hz = n * op.omega(p) / (2.0 * std::f64::consts::PI);
        let f = r.freq_hz + f64::from(r.direction.code()) * shift_hz;
        if f < 0.0 {
            r.direction = r.direction.reversed();
        }
        r.freq_hz = f.abs();
    }
    Ok(ModalTable { rows })
}

/// Lowest extensional ring mode of the tire `p` at `op`, Hz: the full model's family-0 modes
/// with the wheel fixed and no extension are the belt and sidewall stretching (MODEL.md §5),
/// which the in-extensible baseline of the diagnosis does not have. None when the modal
/// analysis fails.
fn first_extensional_hz(p: &TireParams, op: &ringtire::OperatingPoint) -> Option<f64> {
    let mut bare = p.clone();
    bare.extensions = Default::default();
    let opts = ringtire::ModelOptions {
        // the breathing (n = 0) and n = 1, 2 stretching modes: the lowest is among them
        harmonics: 2,
        frame: Frame::Fixed,
        wheel: ringtire::WheelBc::Fixed,
        inextensible: false,
    };
    let modes = ringtire::modal::try_modes(&bare, op, &opts).ok()?;
    modes
        .iter()
        .filter(|m| m.family == Family::Other)
        .map(|m| m.freq_hz)
        .reduce(f64::min)
}

/// `file` without its rows that no family labels as structural (family 0 or empty) at or above
/// half the tire's first extensional ring mode at the row's operating point, said in `notes`
/// with their lines. The in-extensible baseline has no mode there, and its error on the
/// structural modes grows as (f / f_ext)², a quarter at f_ext / 2: no cause of the catalogue
/// (cavity, wheel, doublet modes lie far below) can be judged on such rows. A table of the
/// full model itself (`ringtire modes`) holds the extensional modes.
fn without_extensional_rows(
    file: &TableFile,
    p: &TireParams,
    notes: &mut Vec<String>,
) -> TableFile {
    let mut limit_at: Vec<((f64, f64), Option<f64>)> = Vec::new();
    let mut limit = |pressure_pa: f64, speed_mps: f64| {
        if let Some((_, f)) = limit_at
            .iter()
            .find(|(k, _)| *k == (pressure_pa, speed_mps))
        {
            return *f;
        }
        let op = ringtire::OperatingPoint {
            pressure_pa,
            speed_mps,
        };
        let f = first_extensional_hz(p, &op);
        limit_at.push(((pressure_pa, speed_mps), f));
        f
    };
    let mut out = file.clone();
    out.table.rows.clear();
    out.lines.clear();
    let mut left: Vec<String> = Vec::new();
    let mut f_ext_seen = f64::INFINITY;
    for (i, r) in file.table.rows.iter().enumerate() {
        let line = file.lines.get(i).copied().unwrap_or(0);
        let structural = matches!(r.family, Some(Family::InPhase | Family::AntiPhase));
        let f_ext = limit(r.pressure_pa, r.speed_mps);
        if !structural && f_ext.is_some_and(|f| r.freq_hz >= 0.5 * f) {
            f_ext_seen = f_ext_seen.min(f_ext.unwrap_or(f64::INFINITY));
            left.push(line.to_string());
        } else {
            out.table.rows.push(r.clone());
            out.lines.push(line);
        }
    }
    if !left.is_empty() {
        notes.push(format!(
            "warning: {}: {} row(s) without a structural family at or above {:.0} Hz, half the tire's first extensional ring mode ({:.0} Hz), left out (lines {}): the in-extensible baseline has no mode there",
            file.file,
            left.len(),
            0.5 * f_ext_seen,
            f_ext_seen,
            left.join(", ")
        ));
    }
    out
}

/// A modal-table input checked for plausibility (warnings to `notes`) and, when its
/// frequencies are in the rotating frame at speed, converted to the fixed frame (said in
/// `notes`).
fn table_measured(
    file: &TableFile,
    frame: Frame,
    params: &TireParams,
    limits: &Limits,
    notes: &mut Vec<String>,
) -> Result<Measured> {
    let w = file.check_plausible(limits)?;
    notes.extend(w.iter().map(|w| format!("warning: {w}")));
    // The kept rows keep the lines of the file they were read from.
    let kept = without_extensional_rows(file, params, notes);
    let file = &kept;
    if frame == Frame::Rotating && file.table.rows.iter().any(|r| r.speed_mps != 0.0) {
        let fixed = rotating_to_fixed(file, params)?;
        notes.push(format!(
            "{}: rotating-frame frequencies converted to the fixed frame (f ± n·Ω/2π, Ω = speed / R) for the diagnosis",
            file.file
        ));
        // The converted rows keep the lines of the file they were read from.
        let fixed = TableFile {
            table: fixed,
            ..file.clone()
        };
        return Ok(Measured::from_table_file(&fixed)?);
    }
    Ok(Measured::from_table_file(file)?)
}

pub fn run(a: &DiagnoseArgs) -> Result<()> {
    // Every check before any output: errors are one line, notes follow once all passed.
    let mut notes = Vec::new();
    let input = read_input(&a.data, &mut notes)?;
    let table = match &input {
        Input::Table { file } => Some(file),
        Input::Frfs { .. } => None,
    };
    let frame = match table {
        Some(t) => t.resolve_frame(common::frame_of(a.frame), "--frame")?,
        None => common::frame_of(a.frame).unwrap_or(Frame::Fixed),
    };
    // FRF input names its tire in the UFF header that `frf --export-uff` writes
    let marker = match table {
        Some(t) => Some(t.clone()),
        None => uff_tire_marker(&a.data),
    };
    let (params, name) = common::params_for_table(&a.p, marker.as_ref(), &a.data, &mut notes)?;
    let limits = Limits {
        max_speed_mps: a.max_speed_mps.unwrap_or(params.limits.speed_rating_mps),
        ..Limits::default()
    };
    let (measured, from_frf) = match input {
        Input::Table { file } => (
            table_measured(&file, frame, &params, &limits, &mut notes)?,
            None,
        ),
        Input::Frfs { measured, noise } => {
            if frame == Frame::Rotating && measured.rows.iter().any(|r| r.speed_mps != 0.0) {
                common::usage_bail!(
                    "--frame rotating: FRFs measured at speed by sensors on the ground are fixed-frame data"
                );
            }
            check_identified(&measured, &a.data, &limits, &mut notes)?;
            (measured, Some(noise))
        }
    };
    if let Some(s) = a.noise {
        // below 1e-5 no frequency measurement repeats, and the χ² statistics overflow
        if !(1e-5..0.5).contains(&s) {
            common::usage_bail!("--noise = {s}: must be a relative 1-sigma in [1e-5, 0.5)");
        }
    }
    // Frequencies identified from one FRF set scatter far less than the same tyre between tests
    // (temperature, mounting); estimating the noise from such residuals would let any cause
    // absorb identification bias (e.g. damped vs undamped frequency, ζ²/2 ≈ 2e-4). Without
    // --noise, FRF input is judged against FRF_DEFAULT_NOISE, a test-to-test repeatability.
    let noise = match (a.noise, from_frf) {
        (Some(s), _) => Some(s),
        (None, Some(s)) => {
            // after the identification line, before the tire's note, as it always was printed
            let at = usize::from(!notes.is_empty() && notes[0].starts_with("identified "));
            notes.insert(at, format!(
                "FRF input without --noise: judging against {s:.4} relative frequency noise ({FRF_DEFAULT_NOISE} repeatability and the identification scatter in quadrature)"
            ));
            Some(s)
        }
        (None, None) => None,
    };
    let opts = DiagnoseOptions {
        noise,
        seed: a.seed,
        ..DiagnoseOptions::default()
    };
    let base = model_from(&params, &name)?;
    common::print_notes(&notes);
    let sp = common::spinner("diagnosing (baseline fit, cause catalogue, held-out test)");
    let r = diagnose(&measured, &base, &opts);
    sp.finish_and_clear();
    let r = r.with_context(|| format!("diagnosing {}", a.data.display()))?;
    let files = r.write(&a.out)?;
    if a.json {
        println!("{}", r.to_json());
    } else {
        println!("verdict: {}", r.verdict);
        println!(
            "baseline held-out rms error {:.3} %; after the extension {:.3} %",
            100.0 * r.extended.heldout_rms_rel_error_before,
            100.0 * r.extended.heldout_rms_rel_error_after
        );
        for f in &r.findings {
            println!(
                "  {} (gain {:.1} %): {}",
                f.effect,
                100.0 * f.gain,
                f.description
            );
        }
        for w in &r.warnings {
            println!("  warning: {w}");
        }
        for f in files {
            eprintln!("wrote {}", f.display());
        }
    }
    Ok(())
}
