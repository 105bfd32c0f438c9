//! `ringtire diagnose`: what the model gets wrong on measured modal data, which physical effect
//! of the catalogue explains it, and the held-out gain (`ringtire_diagnose::diagnose`). The data
//! are a modal-table CSV, or FRFs (one UFF58 / FRF-CSV file or a directory of them), which go
//! through the identification module into a modal table first; the report then also compares
//! the measured drive-point FRFs with the baseline and the extended model.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result};
use ringtire::modal_table::{DEFAULT_MAX_SPEED_MPS, Limits, ModalTable, TableFile, TableMeta};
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
/// with the table's relative frequency noise (`FrfIdentification::table_noise`).
fn from_frfs(paths: &[PathBuf]) -> Result<(Measured, f64)> {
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
    eprintln!(
        "identified {} labelled modes ({} unlabelled modes and {} pole chains dropped) at {} operating point(s)",
        info.labelled, info.unlabelled, info.dropped_chains, info.operating_points
    );
    Ok((m, info.table_noise(FRF_DEFAULT_NOISE)))
}

/// The `tire: FILE` and `frame: …` markers of a UFF dataset 151 (its model-name and description
/// fields, as `ringtire frf --export-uff` writes them) of `data` (a UFF file, or the first FRF
/// file of a directory), as the markers of an empty table so that the tire resolves as a table's
/// `# tire:` does (relative to the file's folder). `None` when there is no such header.
fn uff_tire_marker(data: &Path) -> Option<TableFile> {
    let file = if data.is_dir() {
        frf_files(data).ok()?.into_iter().next()?
    } else {
        data.to_path_buf()
    };
    let text = std::fs::read_to_string(&file).ok()?;
    let lines: Vec<&str> = text.lines().collect();
    let at = lines
        .windows(2)
        .position(|w| w[0].trim() == "-1" && w[1].trim() == "151")?;
    let tire = lines.get(at + 2)?.trim().strip_prefix("tire:")?.trim();
    if tire.is_empty() {
        return None;
    }
    let frame = match lines.get(at + 3).map(|l| l.trim()) {
        Some("frame: fixed") => Some(Frame::Fixed),
        Some("frame: rotating") => Some(Frame::Rotating),
        _ => None,
    };
    Some(TableFile {
        file: file.display().to_string(),
        table: ModalTable::default(),
        meta: TableMeta {
            tire: Some(tire.to_string()),
            frame,
            tire_line: at + 3,
            frame_line: if frame.is_some() { at + 4 } else { 0 },
        },
        lines: Vec::new(),
    })
}

/// Relative 1-σ frequency noise assumed for FRF input when `--noise` is not given.
const FRF_DEFAULT_NOISE: f64 = 0.002;

/// The measured data: a modal-table CSV, one FRF file, or a directory of FRF files; with the
/// FRF-derived table's relative frequency noise when the data came from FRFs. A table is refused when a row cannot be a tire measurement (its
/// warnings go to `notes`) and comes back with its `# tire:` / `# frame:` markers.
fn load_measured(
    path: &Path,
    limits: &Limits,
    notes: &mut Vec<String>,
) -> Result<(Measured, Option<f64>, Option<TableFile>)> {
    if path.is_dir() {
        let (m, noise) = from_frfs(&frf_files(path)?)?;
        return Ok((m, Some(noise), None));
    }
    let text =
        std::fs::read_to_string(path).with_context(|| format!("cannot read {}", path.display()))?;
    let file = path.display().to_string();
    if let Ok(t) = TableFile::from_csv_str(&text, &file) {
        let w = t.check_plausible(limits)?;
        notes.extend(w.iter().map(|w| format!("warning: {w}")));
        let m = Measured::from_csv_str(&text, &file)?;
        return Ok((m, None, Some(t)));
    }
    match Measured::from_csv_str(&text, &file) {
        Ok(m) => Ok((m, None, None)),
        Err(table_err) => from_frfs(&[path.to_path_buf()])
            .map(|(m, noise)| (m, Some(noise), None))
            .map_err(|frf_err| {
                anyhow::anyhow!(
                    "{} is neither a modal table ({table_err}) nor an FRF file ({frf_err:#})",
                    path.display()
                )
            }),
    }
}

pub fn run(a: &DiagnoseArgs) -> Result<()> {
    let mut notes = Vec::new();
    let limits = Limits {
        max_speed_mps: a.max_speed_mps.unwrap_or(DEFAULT_MAX_SPEED_MPS),
        ..Limits::default()
    };
    let (measured, from_frf, table) = load_measured(&a.data, &limits, &mut notes)?;
    // The diagnosis model predicts fixed-frame frequencies at speed (what a ground sensor sees).
    let frame = match &table {
        Some(t) => t.resolve_frame(common::frame_of(a.frame), "--frame")?,
        None => common::frame_of(a.frame).unwrap_or(Frame::Fixed),
    };
    if frame == Frame::Rotating && measured.rows.iter().any(|r| r.speed_mps != 0.0) {
        anyhow::bail!(
            "{}: rotating-frame frequencies at non-zero speed: the diagnosis compares fixed-frame \
frequencies (what a sensor on the ground measures)",
            a.data.display()
        );
    }
    // FRF input names its tire in the UFF header that `frf --export-uff` writes
    let table = table.or_else(|| uff_tire_marker(&a.data));
    let (params, name) = common::params_for_table(&a.p, table.as_ref(), &a.data, &mut notes)?;
    if let Some(s) = a.noise {
        // The diagnosis's own range, checked before the notes so the error stays one line.
        // below 1e-5 no frequency measurement repeats, and the χ² statistics overflow
        if !(1e-5..0.5).contains(&s) {
            anyhow::bail!("--noise = {s}: must be a relative 1-sigma in [1e-5, 0.5)");
        }
    }
    // Frequencies identified from one FRF set scatter far less than the same tyre between tests
    // (temperature, mounting); estimating the noise from such residuals would let any cause
    // absorb identification bias (e.g. damped vs undamped frequency, ζ²/2 ≈ 2e-4). Without
    // --noise, FRF input is judged against FRF_DEFAULT_NOISE, a test-to-test repeatability.
    let noise = match (a.noise, from_frf) {
        (Some(s), _) => Some(s),
        (None, Some(s)) => {
            eprintln!(
                "FRF input without --noise: judging against {s:.4} relative frequency noise ({FRF_DEFAULT_NOISE} repeatability and the identification scatter in quadrature)"
            );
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
