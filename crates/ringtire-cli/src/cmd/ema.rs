//! `ringtire ema`: experimental modal analysis of measured FRFs with `ringtire_ident::ema`
//! (LSCE or LSCF poles → stabilisation → LSFD shapes → labels) into the modal-table CSV, one
//! identification per operating point of the file, one table over all of them.

use std::fmt::Write as _;
use std::path::Path;

use anyhow::{Context, Result};
use ringtire::Frame;
use ringtire::modal_table::{ModalTable, TableFile, TableMeta};
use ringtire_ident::ema::{EmaOptions, EmaResult, Estimator, identify_all};
use ringtire_ident::frf::FrfSet;
use ringtire_ident::io::{read_frf_csv, read_uff_with_notes};
use ringtire_ident::stabilization::Stability;
use ringtire_plot::{Chart, Series, Style};

use crate::args::{EmaArgs, EstimatorArg};
use crate::common;

/// Reads UFF58 (any extension but .csv) or the CSV FRF format; reader notes (datasets not used)
/// go to stderr as warnings.
pub fn load(path: &Path) -> Result<FrfSet> {
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .unwrap_or("")
        .to_ascii_lowercase();
    let set = if ext == "csv" {
        read_frf_csv(path)?
    } else {
        let (set, notes) = read_uff_with_notes(path)?;
        for n in notes {
            eprintln!("warning: {n}");
        }
        set
    };
    Ok(set)
}

/// Stabilisation diagram: model order vs frequency, one series per stability class.
pub fn stabilisation_chart(r: &EmaResult, title: &str) -> Chart {
    let mut c = Chart::new(title, "frequency [Hz]", "model order [-]");
    for (cls, label) in [
        (Stability::Unstable, "new/unstable pole"),
        (Stability::Frequency, "stable frequency"),
        (Stability::Stable, "stable frequency and damping"),
    ] {
        let pts: Vec<(f64, f64)> = r
            .diagram
            .iter()
            .filter(|d| d.stability == cls)
            .map(|d| (d.pole.freq_hz, d.order as f64))
            .collect();
        c.series.push(Series::new(label, pts, Style::Points));
    }
    for row in &r.table.rows {
        let lab = match (row.n, row.family) {
            (Some(n), Some(f)) => format!("n{n}f{f}"),
            _ => "?".into(),
        };
        c.vlines.push((row.freq_hz, lab));
    }
    c
}

/// One line per operating point: found, labelled, dropped with reasons.
pub fn summary_lines(rs: &[EmaResult]) -> String {
    let mut s = String::new();
    for r in rs {
        let m = &r.summary;
        let dropped = m.dropped_too_few_orders
            + m.dropped_not_in_top_orders
            + m.dropped_out_of_band
            + m.dropped_duplicate
            + m.dropped_insignificant;
        let _ = writeln!(
            s,
            "{} Pa, {} m/s: {} modes found, {} labelled ({} without family, {} without n); {} pole chains dropped ({} too few orders, {} absent from the top orders, {} out of band, {} duplicate, {} insignificant), {} chains shorter than {} orders{}",
            m.pressure_pa,
            m.speed_mps,
            m.found,
            m.labelled,
            m.unlabelled_family,
            m.unlabelled_wave_number,
            dropped,
            m.dropped_too_few_orders,
            m.dropped_not_in_top_orders,
            m.dropped_out_of_band,
            m.dropped_duplicate,
            m.dropped_insignificant,
            m.short_chains,
            ringtire_ident::stabilization::MIN_ORDERS,
            if m.failed_orders > 0 {
                format!(", {} model orders failed", m.failed_orders)
            } else {
                String::new()
            }
        );
    }
    s
}

fn opt_num(v: Option<impl std::fmt::Display>) -> String {
    v.map_or(String::new(), |x| x.to_string())
}

/// Every identified mode and every dropped pole chain with its status and reason
/// (`ema_modes.csv`).
pub fn modes_csv(rs: &[EmaResult]) -> String {
    let mut s = String::from(
        "pressure_Pa,speed_mps,n,family,direction,freq_Hz,damping_ratio,freq_std_Hz,damping_std,orders,significance,status,reason\n",
    );
    for r in rs {
        let (p, v) = (r.summary.pressure_pa, r.summary.speed_mps);
        for (i, (sp, row)) in r.selected.iter().zip(&r.table.rows).enumerate() {
            let (status, reason) = match r.unlabelled[i] {
                None => ("labelled", ""),
                Some(ringtire_ident::ema::UnlabelledReason::Family) => {
                    ("unlabelled", "family not determined")
                }
                Some(ringtire_ident::ema::UnlabelledReason::WaveNumber) => {
                    ("unlabelled", "no wave number fits the shape")
                }
            };
            let _ = writeln!(
                s,
                "{p},{v},{},{},{},{},{},{},{},{},{},{status},{reason}",
                opt_num(row.n),
                opt_num(row.family),
                row.direction,
                sp.pole.freq_hz,
                sp.pole.damping_ratio,
                sp.freq_std_hz,
                sp.damping_std,
                sp.orders,
                r.significance[i].1,
            );
        }
        for d in &r.dropped {
            let _ = writeln!(
                s,
                "{p},{v},,,,{},{},,,{},,dropped,{}",
                d.pole.freq_hz,
                d.pole.damping_ratio,
                d.orders,
                d.reason.describe()
            );
        }
    }
    s
}

/// The JSON document of `ema --json`.
pub fn ema_json(set: &FrfSet, rs: &[EmaResult]) -> serde_json::Value {
    let mut modes = Vec::new();
    let mut dropped = Vec::new();
    for r in rs {
        for (i, (sp, row)) in r.selected.iter().zip(&r.table.rows).enumerate() {
            modes.push(serde_json::json!({
                "pressure_Pa": row.pressure_pa, "speed_mps": row.speed_mps, "n": row.n,
                "family": row.family, "direction": row.direction, "freq_Hz": row.freq_hz,
                "damping_ratio": row.damping_ratio, "freq_std_hz": sp.freq_std_hz,
                "damping_std": sp.damping_std, "orders": sp.orders,
                "contribution": r.significance[i].0, "significance": r.significance[i].1, "multiplicity": r.multiplicity[i],
                "unlabelled": r.unlabelled[i],
            }));
        }
        for d in &r.dropped {
            dropped.push(serde_json::json!({
                "pressure_Pa": r.summary.pressure_pa, "speed_mps": r.summary.speed_mps,
                "freq_Hz": d.pole.freq_hz, "damping_ratio": d.pole.damping_ratio,
                "orders": d.orders, "first_order": d.first_order, "last_order": d.last_order,
                "reason": d.reason, "why": d.reason.describe(),
            }));
        }
    }
    serde_json::json!({
        "channels": set.channels.len(), "lines": set.freq_hz.len(),
        "operating_points": rs.iter().map(|r| &r.summary).collect::<Vec<_>>(),
        "modes": modes,
        "dropped": dropped,
    })
}

/// The `tire: FILE` and `frame: …` markers of a UFF dataset 151 (its model-name and description
/// fields, as `ringtire frf --export-uff` writes them) of the UFF file `file`, as the markers of
/// an empty table so that the tire resolves as a table's `# tire:` does (relative to the file's
/// folder). `None` when there is no such header.
pub fn uff_markers(file: &Path) -> Option<TableFile> {
    let text = std::fs::read_to_string(file).ok()?;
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

/// The markers of the identified table: the tire is `--params` when given, else the tire named
/// by the UFF's dataset 151, written relative to `table_dir` (the folder of `--out`) or, for a
/// table on stdout whose folder is unknown, as an absolute path; a tire file that does not exist
/// is left out with a warning in `notes`. The frame is the UFF's `frame:` marker, else `fixed`
/// (a sensor on the ground measures fixed-frame frequencies).
pub fn table_meta(
    params: Option<&Path>,
    data: &Path,
    table_dir: Option<&Path>,
    notes: &mut Vec<String>,
) -> Result<TableMeta> {
    let marker = uff_markers(data);
    let tire = match params {
        Some(p) => {
            if !p.is_file() {
                crate::common::usage_bail!("--params {}: no such file", p.display());
            }
            Some(p.to_path_buf())
        }
        None => marker.as_ref().and_then(TableFile::tire_path),
    };
    let tire = tire.and_then(|t| {
        let written = match table_dir {
            Some(d) => common::ensure_dir(d)
                .ok()
                .and_then(|_| common::relative_path(&t, d)),
            None => std::fs::canonicalize(&t).ok(),
        };
        if written.is_none() {
            notes.push(format!(
                "warning: the tire {} named by {} cannot be found: the table gets no `# tire:` line",
                t.display(),
                data.display()
            ));
        }
        written.map(|w| w.display().to_string())
    });
    Ok(TableMeta {
        tire,
        frame: Some(marker.and_then(|m| m.meta.frame).unwrap_or(Frame::Fixed)),
        ..TableMeta::default()
    })
}

/// The modal table over all operating points (the core CSV) with its `# tire:` / `# frame:`
/// markers.
pub fn table_csv(rs: &[EmaResult], meta: &TableMeta) -> String {
    let table = ModalTable {
        rows: rs
            .iter()
            .flat_map(|r| r.table.rows.iter().cloned())
            .collect(),
    };
    table.to_csv_string_with(meta)
}

pub fn run(a: &EmaArgs) -> Result<()> {
    let mut notes = Vec::new();
    let set = load(&a.data)?;
    let meta = table_meta(a.params.as_deref(), &a.data, a.out.as_deref(), &mut notes)?;
    common::check_range("--fmin-hz", a.fmin_hz, 0.0, 1e5)?;
    if let Some(f) = a.fmax_hz {
        common::check_range("--fmax-hz", f, a.fmin_hz, 1e5)?;
    }
    if a.max_order < 2 || a.max_order > 200 {
        common::usage_bail!("--max-order = {}: must be within 2..=200", a.max_order);
    }
    let mut o = EmaOptions {
        estimator: match a.estimator {
            EstimatorArg::Lsce => Estimator::Lsce,
            EstimatorArg::Lscf => Estimator::Lscf,
        },
        ..EmaOptions::default()
    };
    o.poles.max_order = a.max_order;
    o.poles.f_lower = a.fmin_hz;
    o.poles.f_upper = a.fmax_hz;
    let sp = common::spinner("identifying modes");
    let rs = identify_all(&set, &o);
    sp.finish_and_clear();
    let rs = rs.with_context(|| format!("modal identification of {}", a.data.display()))?;
    let summary = summary_lines(&rs);
    common::print_notes(&notes);
    if let Some(dir) = &a.out {
        common::ensure_dir(dir)?;
        common::write_file(&dir.join("modal_table.csv"), &table_csv(&rs, &meta))?;
        common::write_file(&dir.join("ema_modes.csv"), &modes_csv(&rs))?;
        let file = a
            .data
            .file_name()
            .map_or(String::new(), |f| f.to_string_lossy().into_owned());
        let mut charts = Vec::new();
        for r in &rs {
            let (stem, title) = if rs.len() == 1 {
                (
                    "stabilisation".to_string(),
                    format!("stabilisation diagram: {file}"),
                )
            } else {
                let (p, v) = (r.summary.pressure_pa, r.summary.speed_mps);
                (
                    format!("stabilisation_{}kPa_{}mps", p / 1e3, v),
                    format!("stabilisation diagram: {file}, {} kPa, {v} m/s", p / 1e3),
                )
            };
            ringtire_plot::save(&stabilisation_chart(r, &title), &dir.join(&stem))?;
            charts.push(stem);
        }
        eprintln!(
            "wrote {}/modal_table.csv, ema_modes.csv, {}",
            dir.display(),
            charts
                .iter()
                .map(|c| format!("{c}.png/svg"))
                .collect::<Vec<_>>()
                .join(", ")
        );
    }
    if a.json {
        eprint!("{summary}");
        common::print_json(&ema_json(&set, &rs))
    } else if a.out.is_none() {
        // stdout carries the table: the summary goes to stderr.
        eprint!("{summary}");
        print!("{}", table_csv(&rs, &meta));
        Ok(())
    } else {
        print!("{summary}");
        Ok(())
    }
}
