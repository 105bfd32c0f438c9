//! `ringtire frf`: simulated receptance H = u_r(φ_out)/F_r(φ_in) [m/N] of the belt from the
//! damped per-harmonic modal model (`ringtire::frf`), fixed frame.

use std::fmt::Write as _;
use std::path::Path;

use anyhow::{Context, Result};
use num_complex::Complex;
use ringtire::frf::{Excitation, FrfKind, FrfModel, ResponsePoint};
use ringtire::{DofKind, Family, Frame, ModelOptions, OperatingPoint, TireParams, WheelBc};
use ringtire_plot::{Chart, Series, Style};

use crate::args::{FrfArgs, WheelArg};
use crate::common;

/// A computed FRF set: `h[channel][line]` at `freqs_hz`, one channel per angle.
pub struct FrfResult {
    pub freqs_hz: Vec<f64>,
    pub angles_deg: Vec<f64>,
    pub h: Vec<Vec<Complex<f64>>>,
    /// Undamped-family modal frequencies in the band (n, family, f) for the markers.
    pub modes: Vec<(usize, Family, f64)>,
}

pub struct FrfRequest {
    pub pressure_pa: f64,
    pub speed_mps: f64,
    pub angles_deg: Vec<f64>,
    pub drive_angle_deg: f64,
    pub fmin_hz: f64,
    pub fmax_hz: f64,
    pub df_hz: f64,
    pub wheel: WheelBc,
    pub harmonics: usize,
}

impl FrfRequest {
    /// The operating point and the full model (fixed frame: the sensors are on the ground).
    fn model(&self) -> (OperatingPoint, ModelOptions) {
        let op = OperatingPoint {
            pressure_pa: self.pressure_pa,
            speed_mps: self.speed_mps,
        };
        let opts = ModelOptions {
            harmonics: self.harmonics,
            frame: Frame::Fixed,
            wheel: self.wheel,
            inextensible: false,
        };
        (op, opts)
    }
}

pub fn compute(params: &TireParams, r: &FrfRequest) -> Result<FrfResult> {
    common::check_range("--fmin-hz", r.fmin_hz, 0.0, 1e5)?;
    common::check_range("--fmax-hz", r.fmax_hz, 0.0, 1e5)?;
    if r.fmax_hz <= r.fmin_hz {
        common::usage_bail!(
            "--fmax-hz ({}) must exceed --fmin-hz ({})",
            r.fmax_hz,
            r.fmin_hz
        );
    }
    if r.df_hz.is_nan() || r.df_hz <= 0.0 || (r.fmax_hz - r.fmin_hz) / r.df_hz > 2.0e5 {
        common::usage_bail!(
            "--df-hz = {}: must be > 0 and give at most 200000 lines",
            r.df_hz
        );
    }
    if r.angles_deg.is_empty() || r.angles_deg.len() > 64 {
        common::usage_bail!("--angles-deg: give 1 to 64 angles");
    }
    for &a in r
        .angles_deg
        .iter()
        .chain(std::iter::once(&r.drive_angle_deg))
    {
        common::check_range("--angles-deg/--drive-angle-deg (deg)", a, -720.0, 720.0)?;
    }
    let (op, opts) = r.model();
    let load = Excitation {
        radial: 1.0,
        tangential: 0.0,
        angle_rad: r.drive_angle_deg.to_radians(),
        half_width_rad: 0.0,
    };
    let outputs: Vec<ResponsePoint> = r
        .angles_deg
        .iter()
        .map(|a| ResponsePoint {
            kind: DofKind::BeltR,
            angle_rad: a.to_radians(),
        })
        .collect();
    let model =
        FrfModel::new(params, &op, &opts, &load, &outputs).context("building the FRF model")?;
    let nl = ((r.fmax_hz - r.fmin_hz) / r.df_hz).floor() as usize + 1;
    let freqs: Vec<f64> = (0..nl).map(|i| r.fmin_hz + i as f64 * r.df_hz).collect();
    let h = model.eval(&freqs, FrfKind::Receptance);
    let modes = ringtire::modal::try_modes(params, &op, &opts)?
        .into_iter()
        .filter(|m| m.family.is_structural() && m.freq_hz >= r.fmin_hz && m.freq_hz <= r.fmax_hz)
        .map(|m| (m.n, m.family, m.freq_hz))
        .collect();
    Ok(FrfResult {
        freqs_hz: freqs,
        angles_deg: r.angles_deg.clone(),
        h,
        modes,
    })
}

pub fn to_csv(res: &FrfResult) -> String {
    let mut s = String::from("freq_Hz,angle_deg,re_m_per_N,im_m_per_N,mag_m_per_N,phase_deg\n");
    for (c, a) in res.angles_deg.iter().enumerate() {
        for (l, f) in res.freqs_hz.iter().enumerate() {
            let h = res.h[c][l];
            let _ = writeln!(
                s,
                "{f},{a},{:e},{:e},{:e},{}",
                h.re,
                h.im,
                h.norm(),
                h.arg().to_degrees()
            );
        }
    }
    s
}

/// Local maxima of |H| that stand above both neighbours (interior lines only), ascending.
pub fn peaks(freqs: &[f64], h: &[Complex<f64>]) -> Vec<f64> {
    (1..h.len().saturating_sub(1))
        .filter(|&i| h[i].norm() > h[i - 1].norm() && h[i].norm() >= h[i + 1].norm())
        .map(|i| freqs[i])
        .collect()
}

/// Magnitude (log) above phase, modes marked.
pub fn charts(res: &FrfResult, title: &str) -> Vec<Chart> {
    let mut mag = Chart::new(title, "frequency [Hz]", "|H| receptance [m/N]");
    mag.log_y = true;
    let mut ph = Chart::new("", "frequency [Hz]", "phase [deg]");
    for (c, a) in res.angles_deg.iter().enumerate() {
        let label = format!("response at {a} deg");
        mag.series.push(Series::new(
            label.clone(),
            res.freqs_hz
                .iter()
                .zip(&res.h[c])
                .map(|(f, h)| (*f, h.norm()))
                .collect(),
            Style::Line,
        ));
        ph.series.push(Series::new(
            label,
            res.freqs_hz
                .iter()
                .zip(&res.h[c])
                .map(|(f, h)| (*f, h.arg().to_degrees()))
                .collect(),
            Style::Line,
        ));
    }
    // Mark family-1/2 modes once per (n, family).
    let mut seen: Vec<(usize, Family)> = Vec::new();
    for &(n, fam, f) in &res.modes {
        if !seen.contains(&(n, fam)) {
            seen.push((n, fam));
            mag.vlines.push((f, format!("n{n}f{fam}")));
            ph.vlines.push((f, String::new()));
        }
    }
    vec![mag, ph]
}

pub fn run(a: &FrfArgs) -> Result<()> {
    let mut params = common::load_params(&a.p)?;
    if let Some(z) = a.zeta {
        params
            .set_symbol("zeta", z)
            .map_err(|e| common::usage(format!("--zeta: {e}")))?;
    }
    let req = FrfRequest {
        pressure_pa: a
            .pressure
            .unwrap_or(params.pressure_law.reference_pressure_pa),
        speed_mps: a.speed,
        angles_deg: a.angles_deg.clone(),
        drive_angle_deg: a.drive_angle_deg,
        fmin_hz: a.fmin_hz,
        fmax_hz: a.fmax_hz,
        df_hz: a.df_hz,
        wheel: match a.wheel {
            WheelArg::Fixed => WheelBc::Fixed,
            WheelArg::Free => WheelBc::Free,
        },
        harmonics: a.harmonics,
    };
    common::check_range("--pressure (Pa)", req.pressure_pa, 0.0, 1e8)?;
    common::check_range("--speed (m/s)", req.speed_mps, -200.0, 200.0)?;
    let sp = common::spinner("computing FRF");
    let res = compute(&params, &req);
    sp.finish_and_clear();
    let res = res?;
    let csv = to_csv(&res);
    if let Some(path) = &a.export_uff {
        // The tire is named only when it is exactly the file (no --set/--zeta on top of it).
        let tire =
            a.p.params
                .as_deref()
                .filter(|_| a.p.set.is_empty() && a.zeta.is_none());
        let header = uff_header(tire, path)?;
        export_uff(&params, &req, a.noise, a.seed, path, &header)?;
        eprintln!("wrote {}", path.display());
    }
    if let Some(dir) = &a.out {
        write_outputs(
            &res,
            dir,
            &format!("belt receptance, drive at {} deg", a.drive_angle_deg),
        )?;
    }
    if a.json {
        let chans: Vec<serde_json::Value> = res
            .angles_deg
            .iter()
            .enumerate()
            .map(|(c, ang)| {
                let h0 = res.h[c][0];
                serde_json::json!({
                    "angle_deg": ang,
                    "peaks_Hz": peaks(&res.freqs_hz, &res.h[c]),
                    "max_mag_m_per_N": res.h[c].iter().map(|h| h.norm()).fold(0.0, f64::max),
                    "first_line": { "freq_Hz": res.freqs_hz[0], "re_m_per_N": h0.re, "im_m_per_N": h0.im },
                })
            })
            .collect();
        let modes: Vec<serde_json::Value> = res
            .modes
            .iter()
            .map(|(n, f, hz)| serde_json::json!({"n": n, "family": f, "freq_Hz": hz}))
            .collect();
        common::print_json(
            &serde_json::json!({ "channels": chans, "modes": modes, "lines": res.freqs_hz.len() }),
        )
    } else if a.out.is_none() {
        print!("{csv}");
        Ok(())
    } else {
        Ok(())
    }
}

pub fn write_outputs(res: &FrfResult, dir: &Path, title: &str) -> Result<()> {
    common::ensure_dir(dir)?;
    common::write_file(&dir.join("frf.csv"), &to_csv(res))?;
    ringtire_plot::save_grid(&charts(res, title), 1, &dir.join("frf"))
        .context("writing the FRF plot")?;
    eprintln!("wrote {}/frf.csv, frf.png, frf.svg", dir.display());
    Ok(())
}

/// Synthetic measurement in the identification crate's UFF58 format (see `--export-uff`).
pub fn export_uff(
    params: &TireParams,
    r: &FrfRequest,
    noise: f64,
    seed: u64,
    path: &Path,
    header: &str,
) -> Result<()> {
    use ringtire_ident::frf::{Direction, Point, Quantity, Ring};
    use ringtire_ident::synth::{add_noise, ring_points, synthesize};
    common::check_range("--noise", noise, 0.0, 1.0)?;
    let (op, opts) = r.model();
    let mut resp = ring_points(Ring::Belt, Direction::Radial, 16, 0.0);
    resp.extend(ring_points(Ring::Sidewall, Direction::Radial, 16, 0.0));
    let freq: Vec<f64> = (0..=2048).map(|k| k as f64 * 400.0 / 2048.0).collect();
    let mut set = synthesize(
        params,
        &op,
        &opts,
        &freq,
        &resp,
        &[Point::belt_radial(r.drive_angle_deg)],
        Quantity::Accelerance,
    )
    .map_err(|e| anyhow::anyhow!("synthesising the measurement: {e}"))?;
    if noise > 0.0 {
        add_noise(&mut set, noise, seed);
    }
    let mut text = header.to_string();
    text.push_str(&ringtire_ident::io::write_uff_ascii(&set));
    common::write_file(path, &text)
}

/// UFF dataset 151 (header) that says what the data are, in the markers of the modal-table
/// format: model file name `tire: FILE` (relative to the UFF's folder;
/// left out when there is no file or it does not fit the 80-character field) and description
/// `frame: fixed` (the synthetic sensors are on the ground). Readers that do not know dataset
/// 151 skip it.
pub fn uff_header(tire: Option<&Path>, uff: &Path) -> Result<String> {
    let tire_line = match tire {
        None => String::new(),
        Some(t) => {
            let abs =
                std::fs::canonicalize(t).with_context(|| format!("--params {}", t.display()))?;
            let dir = uff
                .parent()
                .filter(|d| !d.as_os_str().is_empty())
                .unwrap_or(Path::new("."));
            let rel = std::fs::create_dir_all(dir)
                .ok()
                .and_then(|_| common::relative_path(&abs, dir))
                .unwrap_or(abs);
            let line = format!("tire: {}", rel.display());
            if line.len() > 80 {
                eprintln!(
                    "warning: the tire path {} is too long for the UFF header (80 characters): not recorded",
                    rel.display()
                );
                String::new()
            } else {
                line
            }
        }
    };
    let mut s = String::from("    -1\n   151\n");
    for field in [
        tire_line.as_str(),
        "frame: fixed",
        "ringtire frf --export-uff",
    ] {
        let _ = writeln!(s, "{field:<80}");
    }
    let _ = writeln!(s, "{:<10}{:<10}{:>10}{:>10}{:>10}", "", "", 0, 0, 0);
    let _ = writeln!(s, "{:<20}", "");
    let _ = writeln!(s, "{:<80}", "ringtire");
    let _ = writeln!(s, "{:<20}", "");
    s.push_str("    -1\n");
    Ok(s)
}
