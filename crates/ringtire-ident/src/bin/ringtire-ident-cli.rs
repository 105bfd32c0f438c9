//! Small JSON front end of ringtire-ident, used by the pytest comparisons (python/tests).
//!
//! ```text
//! ringtire-ident-cli read  <file.uff|file.unv|file.csv>
//! ringtire-ident-cli poles <file> [--max-order N] [--f-lower HZ] [--estimator lsce|lscf|plscf]
//! ringtire-ident-cli ema   <file> [--max-order N] [--f-lower HZ] [--f-upper HZ] [--estimator lsce|lscf|plscf]
//!                          [--mac-min MAC] [--min-significance FRACTION]
//! ringtire-ident-cli fit   <modal_table.csv> [--method ga|delm] [--seed S]
//! ringtire-ident-cli synth <out-prefix> [--lines N] [--fmax HZ] [--pressure PA] [--speed MPS]
//!                          [--noise REL] [--seed S] [--sensors K] [--sidewall]
//! ```
//! `synth` writes GL073A model FRFs (accelerance, belt-radial excitation at 0°, K belt-radial
//! sensors, plus K sidewall-radial ones with `--sidewall`) as `<prefix>.csv` +
//! `<prefix>.csv.toml` and `<prefix>.uff`, and the model's modal table `<prefix>_modes.csv`.
//! Output: one JSON document on stdout; errors on stderr with exit code 2.

use ringtire::modal_table::ModalTable;
use ringtire::params::TireParams;
use ringtire_ident::ema::{EmaOptions, Estimator, identify_all, poles};
use ringtire_ident::fit::{FitSpec, Method, fit};
use ringtire_ident::frf::FrfSet;
use ringtire_ident::io::{read_frf_csv, read_uff};
use serde_json::{Value, json};
use std::path::Path;

fn load(path: &str) -> Result<FrfSet, String> {
    let p = Path::new(path);
    let ext = p
        .extension()
        .and_then(|e| e.to_str())
        .unwrap_or("")
        .to_ascii_lowercase();
    match ext.as_str() {
        "csv" => read_frf_csv(p).map_err(|e| e.to_string()),
        _ => read_uff(p).map_err(|e| e.to_string()),
    }
}

fn opt<'a>(args: &'a [String], key: &str) -> Option<&'a str> {
    args.iter()
        .position(|a| a == key)
        .and_then(|i| args.get(i + 1))
        .map(|s| s.as_str())
}

fn num_opt(args: &[String], key: &str) -> Result<Option<f64>, String> {
    opt(args, key)
        .map(|s| {
            s.parse::<f64>()
                .map_err(|_| format!("{key}: `{s}` is not a number"))
        })
        .transpose()
}

fn ema_options(args: &[String]) -> Result<EmaOptions, String> {
    let mut o = EmaOptions::default();
    if let Some(n) = num_opt(args, "--max-order")? {
        o.poles.max_order = n as usize;
    }
    if let Some(f) = num_opt(args, "--f-lower")? {
        o.poles.f_lower = f;
    }
    o.poles.f_upper = num_opt(args, "--f-upper")?;
    if let Some(m) = num_opt(args, "--mac-min")? {
        o.stability.mac_min = m;
    }
    if let Some(m) = num_opt(args, "--min-significance")? {
        o.min_significance = m;
    }
    o.estimator = match opt(args, "--estimator").unwrap_or("lsce") {
        "lsce" => Estimator::Lsce,
        "lscf" => Estimator::Lscf,
        "plscf" => Estimator::Plscf,
        e => return Err(format!("--estimator: unknown `{e}` (lsce|lscf|plscf)")),
    };
    Ok(o)
}

fn run(args: &[String]) -> Result<Value, String> {
    let cmd = args.first().map(|s| s.as_str()).unwrap_or("");
    let file = args
        .get(1)
        .ok_or("usage: ringtire-ident-cli read|poles|ema|fit <file> [options]")?;
    match cmd {
        "read" => {
            let s = load(file)?;
            Ok(json!({
                "freq_hz": s.freq_hz,
                "channels": s.channels.iter().zip(&s.data).map(|(c, d)| json!({
                    "meta": c,
                    "re": d.iter().map(|v| v.re).collect::<Vec<_>>(),
                    "im": d.iter().map(|v| v.im).collect::<Vec<_>>(),
                })).collect::<Vec<_>>(),
            }))
        }
        "poles" => {
            let s = load(file)?;
            let o = ema_options(args)?;
            let t = std::time::Instant::now();
            let ps = poles(&s, &o).map_err(|e| e.to_string())?;
            Ok(json!({ "seconds": t.elapsed().as_secs_f64(), "orders": ps }))
        }
        "ema" => {
            let s = load(file)?;
            let o = ema_options(args)?;
            let t = std::time::Instant::now();
            let rs = identify_all(&s, &o).map_err(|e| e.to_string())?;
            let secs = t.elapsed().as_secs_f64();
            let mut modes = Vec::new();
            let mut table = ModalTable { rows: vec![] };
            for r in &rs {
                for (i, (p, l)) in r.selected.iter().zip(&r.labels).enumerate() {
                    let row = &r.table.rows[i];
                    modes.push(json!({
                        "pressure_Pa": row.pressure_pa, "speed_mps": row.speed_mps,
                        "freq_hz": p.pole.freq_hz, "damping_ratio": p.pole.damping_ratio,
                        "freq_std_hz": p.freq_std_hz, "damping_std": p.damping_std,
                        "orders": p.orders, "contribution": r.significance[i].0, "significance": r.significance[i].1,
                        "n": row.n, "family": row.family, "direction": row.direction,
                        "label": l,
                    }));
                }
                table.rows.extend(r.table.rows.iter().cloned());
            }
            Ok(json!({
                "seconds": secs,
                "modes": modes,
                "dropped": rs.iter().flat_map(|r| r.dropped.iter()).collect::<Vec<_>>(),
                "summary": rs.iter().map(|r| &r.summary).collect::<Vec<_>>(),
                "table_csv": table.to_csv_string(),
            }))
        }
        "fit" => {
            let table = ModalTable::from_csv_file(Path::new(file)).map_err(|e| e.to_string())?;
            let base = TireParams::gl073a();
            let mut spec = FitSpec::table1(&base).map_err(|e| e.to_string())?;
            spec.method = match opt(args, "--method").unwrap_or("delm") {
                "ga" => Method::Ga,
                "delm" => Method::DeLm,
                m => return Err(format!("--method: unknown `{m}` (ga|delm)")),
            };
            if let Some(s) = num_opt(args, "--seed")? {
                spec.seed = s as u64;
            }
            let r = fit(&base, &table, &spec, None).map_err(|e| e.to_string())?;
            Ok(json!({
                "values": r.values, "unidentifiable": r.unidentifiable,
                "rms_rel_error": r.rms_rel_error, "max_rel_error": r.max_rel_error,
                "evaluations": r.evaluations, "objective": r.objective,
            }))
        }
        "synth" => synth(file, args),
        other => Err(format!(
            "unknown command `{other}` (read|poles|ema|fit|synth)"
        )),
    }
}

fn synth(prefix: &str, args: &[String]) -> Result<Value, String> {
    use ringtire::harmonic::{Frame, ModelOptions, WheelBc};
    use ringtire::modal::structural_frequencies;
    use ringtire::modal_table::ModalRow;
    use ringtire::params::OperatingPoint;
    use ringtire_ident::frf::{Direction, Point, Quantity, Ring};
    use ringtire_ident::synth::{add_noise, ring_points, synthesize};
    let lines = num_opt(args, "--lines")?.unwrap_or(4096.0) as usize;
    let fmax = num_opt(args, "--fmax")?.unwrap_or(400.0);
    let op = OperatingPoint {
        pressure_pa: num_opt(args, "--pressure")?.unwrap_or(8e5),
        speed_mps: num_opt(args, "--speed")?.unwrap_or(0.0),
    };
    let k = num_opt(args, "--sensors")?.unwrap_or(16.0) as usize;
    let p = TireParams::gl073a();
    let opts = ModelOptions {
        harmonics: 8,
        frame: Frame::Fixed,
        wheel: WheelBc::Fixed,
        inextensible: true,
    };
    let freq: Vec<f64> = (0..lines)
        .map(|i| (i + 1) as f64 * fmax / lines as f64)
        .collect();
    let mut resp = ring_points(Ring::Belt, Direction::Radial, k, 0.0);
    if args.iter().any(|a| a == "--sidewall") {
        resp.extend(ring_points(Ring::Sidewall, Direction::Radial, k, 0.0));
    }
    let mut set = synthesize(
        &p,
        &op,
        &opts,
        &freq,
        &resp,
        &[Point::belt_radial(0.0)],
        Quantity::Accelerance,
    )?;
    if let Some(n) = num_opt(args, "--noise")? {
        add_noise(&mut set, n, num_opt(args, "--seed")?.unwrap_or(1.0) as u64);
    }
    let (csv, sc) = ringtire_ident::io::write_frf_csv(&set);
    let w =
        |path: String, text: &str| std::fs::write(&path, text).map_err(|e| format!("{path}: {e}"));
    w(format!("{prefix}.csv"), &csv)?;
    w(format!("{prefix}.csv.toml"), &sc)?;
    w(
        format!("{prefix}.uff"),
        &ringtire_ident::io::write_uff_ascii(&set),
    )?;
    let mut keys = Vec::new();
    structural_frequencies(&p, &op, &opts, &mut keys);
    let rows = keys
        .iter()
        .filter(|m| m.n >= 1 && m.family >= 1)
        .map(|m| ModalRow {
            pressure_pa: op.pressure_pa,
            speed_mps: op.speed_mps,
            n: Some(m.n as u32),
            family: ringtire::Family::from_code(m.family),
            direction: ringtire::Direction::from_sign(m.direction),
            freq_hz: m.freq_hz,
            damping_ratio: p.get_symbol("zeta").ok(),
        })
        .collect();
    let table = ModalTable { rows };
    w(format!("{prefix}_modes.csv"), &table.to_csv_string())?;
    Ok(json!({ "channels": set.channels.len(), "lines": lines, "modes": table.rows.len() }))
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    match run(&args) {
        Ok(v) => println!("{v}"),
        Err(e) => {
            eprintln!("error: {e}");
            std::process::exit(2);
        }
    }
}
