//! Plots through `ringtire-plot` (PNG + SVG): measured vs predicted frequency against n for each
//! pressure, baseline/extended error against pressure, FRF overlays for FRF input.

use std::path::{Path, PathBuf};

use ringtire_plot::{Chart, Series, Style, save, save_grid};

use crate::error::DiagnoseError;
use crate::report::{ModeComparison, Report};
use crate::table::Family;

fn perr(e: ringtire_plot::PlotError) -> DiagnoseError {
    DiagnoseError::Io {
        path: PathBuf::from("plot"),
        reason: e.to_string(),
    }
}

fn pressures(modes: &[ModeComparison]) -> Vec<f64> {
    let mut ps: Vec<f64> = Vec::new();
    for m in modes {
        if !ps.iter().any(|&p| (p - m.pressure_pa).abs() < 1.0) {
            ps.push(m.pressure_pa);
        }
    }
    ps.sort_by(f64::total_cmp);
    ps
}

pub fn write_plots(r: &Report, dir: &Path) -> Result<Vec<PathBuf>, DiagnoseError> {
    let mut files = Vec::new();
    let ps = pressures(&r.baseline.modes);
    let mut charts = Vec::new();
    for &p in &ps {
        let mut c = Chart::new(
            format!("{} at {:.2} MPa", r.tire, p / 1e6),
            "circumferential order n [-]",
            "frequency [Hz]",
        );
        for fam in [Family::InPhase, Family::AntiPhase] {
            let pick = |ms: &[ModeComparison], pred: bool| -> Vec<(f64, f64)> {
                ms.iter()
                    .filter(|m| (m.pressure_pa - p).abs() < 1.0 && m.family == fam)
                    .filter_map(|m| {
                        let y = if pred {
                            m.freq_predicted_hz?
                        } else {
                            m.freq_measured_hz
                        };
                        Some((m.n as f64, y))
                    })
                    .collect()
            };
            c.series.push(Series::new(
                format!("measured f{fam}"),
                pick(&r.baseline.modes, false),
                Style::Points,
            ));
            c.series.push(Series::new(
                format!("baseline f{fam}"),
                pick(&r.baseline.modes, true),
                Style::Line,
            ));
            if !r.findings.is_empty() {
                c.series.push(Series::new(
                    format!("extended f{fam}"),
                    pick(&r.extended.modes, true),
                    Style::Line,
                ));
            }
        }
        charts.push(c);
    }
    if !charts.is_empty() {
        files
            .extend(save_grid(&charts, 2.min(charts.len()), &dir.join("freq_vs_n")).map_err(perr)?);
    }
    let mut c = Chart::new(
        "rms relative frequency error vs pressure",
        "pressure [MPa]",
        "rms relative error [%]",
    );
    for (label, ms) in [
        ("baseline", &r.baseline.modes),
        ("extended", &r.extended.modes),
    ] {
        let pts: Vec<(f64, f64)> = ps
            .iter()
            .map(|&p| {
                let e: Vec<f64> = ms
                    .iter()
                    .filter(|m| (m.pressure_pa - p).abs() < 1.0)
                    .filter_map(|m| m.rel_error)
                    .collect();
                (
                    p / 1e6,
                    100.0 * (e.iter().map(|x| x * x).sum::<f64>() / e.len().max(1) as f64).sqrt(),
                )
            })
            .collect();
        c.series.push(Series::new(label, pts, Style::LineAndPoints));
    }
    files.extend(save(&c, &dir.join("error_vs_pressure")).map_err(perr)?);
    if !r.measured.frfs.is_empty() {
        let mut charts = Vec::new();
        for f in &r.measured.frfs {
            let mut c = Chart::new(
                format!("point FRF at {:.2} MPa", f.pressure_pa / 1e6),
                "frequency [Hz]",
                "|H| [m/N]",
            );
            c.log_y = true;
            c.series.push(Series::new(
                "measured",
                f.freq_hz
                    .iter()
                    .copied()
                    .zip(f.magnitude.iter().copied())
                    .collect(),
                Style::Line,
            ));
            for (label, m) in [
                ("baseline", &r.baseline_model),
                ("extended", &r.extended_model),
            ] {
                let h =
                    crate::frf::point_receptance(m, f.pressure_pa, &f.freq_hz, &r.measured.rows);
                c.series.push(Series::new(
                    label,
                    f.freq_hz.iter().copied().zip(h).collect(),
                    Style::Line,
                ));
            }
            charts.push(c);
        }
        files.extend(save_grid(&charts, 1, &dir.join("frf_overlay")).map_err(perr)?);
    }
    Ok(files)
}
