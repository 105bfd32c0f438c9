//! `ringtire modes`: the modal table at pressures × speeds, in the exchange CSV format of
//! `ringtire::modal_table` (`pressure_Pa,speed_mps,n,family,direction,freq_Hz,damping_ratio`).

use std::path::Path;

use anyhow::{Context, Result};
use ringtire::modal_table::{Direction, Family, Limits, ModalRow, ModalTable, TableMeta};
use ringtire::{Frame, ModelOptions, OperatingPoint, TireParams, WheelBc};
use ringtire_plot::{Chart, Series, Style};

use crate::args::{FrameArg, ModesArgs, ModesMethod, WheelArg};
use crate::common;

/// What the three model choices compute, shared with `demo`.
pub struct ModesRequest {
    pub model: ModesMethod,
    pub wheel: WheelBc,
    pub frame: Frame,
    pub harmonics: usize,
    /// Beam model: use the paper's Table 2 beam-identified values (GL073A) instead of mapping `params`.
    pub beam_table2: bool,
}

pub fn run(a: &ModesArgs) -> Result<()> {
    let params = common::load_params(&a.p)?;
    let pressures = if a.pressure.is_empty() {
        vec![params.pressure_law.reference_pressure_pa]
    } else {
        a.pressure.clone()
    };
    for &p in &pressures {
        common::check_range("--pressure (Pa)", p, 0.0, 1.0e8)?;
        check_pressure_in_law_range("--pressure", &params, p)?;
    }
    for &v in &a.speed {
        common::check_range("--speed (m/s)", v, -200.0, 200.0)?;
    }
    let req = ModesRequest {
        model: a.model,
        wheel: match a.wheel {
            WheelArg::Fixed => WheelBc::Fixed,
            WheelArg::Free => WheelBc::Free,
        },
        frame: match a.frame {
            FrameArg::Fixed => Frame::Fixed,
            FrameArg::Rotating => Frame::Rotating,
        },
        harmonics: a.harmonics,
        // The paper's beam column applies to the bundled GL073A only.
        beam_table2: a.p.params.is_none() && a.p.set.is_empty(),
    };
    let ops: Vec<OperatingPoint> = pressures
        .iter()
        .flat_map(|&p| {
            a.speed.iter().map(move |&v| OperatingPoint {
                pressure_pa: p,
                speed_mps: v,
            })
        })
        .collect();
    let pb = common::progress(ops.len() as u64, "modes");
    let mut table = ModalTable { rows: Vec::new() };
    for op in &ops {
        table.rows.extend(compute(&params, op, &req)?);
        pb.inc(1);
    }
    pb.finish_and_clear();
    let mut notes = Vec::new();
    match a.fmax_hz {
        Some(fmax) => {
            common::check_range("--fmax-hz", fmax, 0.0, 1e6)?;
            table.rows.retain(|r| r.freq_hz <= fmax);
        }
        None => {
            if let Some(note) = keep_readable_band(&mut table) {
                notes.push(format!("{note}; --fmax-hz HZ sets the cut"));
            }
        }
    }

    if let Some(path) = &a.plot {
        let chart =
            frequency_vs_n_chart(&table, &format!("modal frequencies ({:?} model)", a.model));
        let files = ringtire_plot::save(&chart, path).context("--plot: writing the figure")?;
        for f in files {
            eprintln!("wrote {}", f.display());
        }
    }
    let csv = marked_csv(&table, a, &params, &req, &mut notes)?;
    common::print_notes(&notes);
    if let Some(out) = &a.out {
        common::write_file(out, &csv)?;
        eprintln!("wrote {}", out.display());
    }
    if a.json {
        common::print_json(&rows_json(&table.rows))
    } else if a.out.is_none() {
        print!("{csv}");
        Ok(())
    } else {
        Ok(())
    }
}

/// Leaves out the rows above the band of a tire's structural modes (the extensional ring modes
/// of a stiff belt), which `fit` and `diagnose` refuse, so that the table stays readable by
/// them; a note saying how many, or None when there were none.
pub fn keep_readable_band(table: &mut ModalTable) -> Option<String> {
    let band_hz = Limits::default().freq_hz.1;
    let before = table.rows.len();
    table.rows.retain(|r| r.freq_hz <= band_hz);
    let cut = before - table.rows.len();
    (cut > 0).then(|| {
        format!(
            "{cut} mode(s) above {band_hz} Hz left out (extensional ring modes, beyond the band of a tire's structural modes that fit and diagnose read)"
        )
    })
}

/// The CSV table with what it is: `# frame:` always; `# tire: FILE` when the parameters are a
/// file, relative to the folder of `--out` (absolute on stdout, whose folder is unknown). A
/// parameter set that is no file as it stands (the bundled GL073A, or changed by `--set`) is
/// written as `STEM.tire.toml` beside `--out`; on stdout a `# parameters:` comment says what
/// it is (a reader without `# tire:` takes the bundled GL073A, and warns).
fn marked_csv(
    table: &ModalTable,
    a: &ModesArgs,
    params: &TireParams,
    req: &ModesRequest,
    notes: &mut Vec<String>,
) -> Result<String> {
    let table_dir = a.out.as_deref().map(|o| {
        o.parent()
            .filter(|d| !d.as_os_str().is_empty())
            .unwrap_or(Path::new("."))
            .to_path_buf()
    });
    let mut comment = None;
    let tire = if req.beam_table2 && req.model == ModesMethod::Beam {
        comment = Some(
            "the paper's Table 2 beam-identified values of GL073A (Eq. 1), not a parameter file"
                .to_string(),
        );
        None
    } else if let (Some(file), true) = (a.p.params.as_deref(), a.p.set.is_empty()) {
        let written = match &table_dir {
            Some(d) => {
                common::ensure_dir(d)?;
                common::relative_path(file, d)
            }
            None => std::fs::canonicalize(file).ok(),
        };
        let written = written
            .with_context(|| format!("--params {}: cannot resolve the path", file.display()))?;
        Some(written.display().to_string())
    } else {
        let what = match a.p.params.as_deref() {
            Some(f) => format!("{} changed by", f.display()),
            None => "the bundled GL073A set".to_string(),
        };
        let sets: Vec<String> =
            a.p.set
                .iter()
                .map(|(k, v)| format!("--set {k}={v}"))
                .collect();
        let what = if sets.is_empty() {
            what
        } else if a.p.params.is_some() {
            format!("{what} {}", sets.join(" "))
        } else {
            format!("{what} changed by {}", sets.join(" "))
        };
        match &a.out {
            Some(out) => {
                let name = format!(
                    "{}.tire.toml",
                    out.file_stem()
                        .map_or("modes".into(), |s| s.to_string_lossy())
                );
                let path = table_dir.as_deref().unwrap_or(Path::new(".")).join(&name);
                common::write_file(&path, &params.to_toml_string())?;
                notes.push(format!("wrote {} (the parameters: {what})", path.display()));
                Some(name)
            }
            None => {
                if !sets.is_empty() {
                    notes.push(format!(
                        "warning: the table on stdout names no tire file (its parameters are {what}): give --out FILE to write them beside the table, or pass the same --params/--set to fit and diagnose"
                    ));
                }
                comment = Some(format!("{what} (no parameter file)"));
                None
            }
        }
    };
    let meta = TableMeta {
        tire,
        frame: Some(req.frame),
        ..TableMeta::default()
    };
    let mut s = String::new();
    if let Some(c) = comment {
        s.push_str(&format!("# parameters: {c}\n"));
    }
    s.push_str(&table.to_csv_string_with(&meta));
    Ok(s)
}

/// Error naming `option` and the valid range when `pressure_pa` lies outside the range in which
/// the parameters' pressure law keeps every sidewall spring usable
/// (`TireParams::valid_pressure_range`).
pub fn check_pressure_in_law_range(
    option: &str,
    params: &TireParams,
    pressure_pa: f64,
) -> Result<()> {
    if params.check_pressure(pressure_pa).is_err() {
        common::usage_bail!(
            "{option} = {pressure_pa} Pa: outside the valid pressure range of these tire parameters, {}",
            params.valid_pressure_range()
        );
    }
    Ok(())
}

/// Rows of one operating point for the requested model.
pub fn compute(
    params: &TireParams,
    op: &OperatingPoint,
    req: &ModesRequest,
) -> Result<Vec<ModalRow>> {
    match req.model {
        ModesMethod::Full => {
            let opts = ModelOptions {
                harmonics: req.harmonics,
                frame: req.frame,
                wheel: req.wheel,
                inextensible: false,
            };
            let modes = ringtire::modal::try_modes(params, op, &opts).with_context(|| {
                format!(
                    "modal analysis at p = {} Pa, v = {} m/s",
                    op.pressure_pa, op.speed_mps
                )
            })?;
            Ok(ModalTable::from_modes(op, &modes).rows)
        }
        ModesMethod::ClosedForm => crate::cmd::closed::closed_form_rows(params, op, req),
        ModesMethod::Beam => crate::cmd::closed::beam_rows(params, op, req),
    }
}

pub fn rows_json(rows: &[ModalRow]) -> serde_json::Value {
    serde_json::Value::Array(
        rows.iter()
            .map(|r| {
                serde_json::json!({
                    "pressure_Pa": r.pressure_pa, "speed_mps": r.speed_mps, "n": r.n, "family": r.family,
                    "direction": r.direction, "freq_Hz": r.freq_hz, "damping_ratio": r.damping_ratio,
                })
            })
            .collect(),
    )
}

/// Frequency vs n, one series per (pressure, speed, family, direction).
pub fn frequency_vs_n_chart(table: &ModalTable, title: &str) -> Chart {
    let mut keys: Vec<(u64, u64, Family, Direction)> = Vec::new();
    for r in &table.rows {
        if let (Some(_), Some(f)) = (r.n, r.family) {
            if f == Family::Other {
                continue;
            }
            let k = (
                r.pressure_pa.to_bits(),
                r.speed_mps.to_bits(),
                f,
                r.direction,
            );
            if !keys.contains(&k) {
                keys.push(k);
            }
        }
    }
    let mut chart = Chart::new(
        title,
        "circumferential order n [-]",
        "natural frequency [Hz]",
    );
    for (pb, vb, fam, dir) in keys {
        let (p, v) = (f64::from_bits(pb), f64::from_bits(vb));
        let pts: Vec<(f64, f64)> = table
            .rows
            .iter()
            .filter(|r| {
                r.pressure_pa == p
                    && r.speed_mps == v
                    && r.family == Some(fam)
                    && r.direction == dir
            })
            .filter_map(|r| r.n.map(|n| (n as f64, r.freq_hz)))
            .collect();
        let d = match dir {
            Direction::Forward => " fwd",
            Direction::Backward => " bwd",
            Direction::Standing => "",
        };
        let label = format!("family {fam}{d}, {:.2} MPa, {} m/s", p / 1e6, v);
        chart
            .series
            .push(Series::new(label, pts, Style::LineAndPoints));
    }
    chart
}
