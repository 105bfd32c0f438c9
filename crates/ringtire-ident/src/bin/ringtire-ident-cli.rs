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
//! Output: one JSON document on stdout; errors on stderr with exit code 2 (a bad flag or value:
//! clap's message, also exit code 2).

use clap::{Args, Parser, Subcommand, ValueEnum};
use ringtire::modal_table::ModalTable;
use ringtire::params::TireParams;
use ringtire_ident::ema::{EmaOptions, Estimator, identify_all, poles};
use ringtire_ident::fit::{FitSpec, Method, fit};
use ringtire_ident::frf::FrfSet;
use ringtire_ident::io::{read_frf_csv, read_uff};
use serde_json::{Value, json};
use std::path::{Path, PathBuf};

#[derive(Parser)]
#[command(
    name = "ringtire-ident-cli",
    about = "JSON front end of ringtire-ident: read FRFs, estimate poles, identify modes, fit, synthesise"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// The parsed FRF set (frequency lines, channels with their metadata, re/im).
    Read {
        /// FRF file: `.csv` (with its `.csv.toml` sidecar) or UFF58 (`.uff`, `.unv`, ...).
        file: PathBuf,
    },
    /// Poles per model order (the stabilisation input), with the estimator's time.
    Poles {
        file: PathBuf,
        #[command(flatten)]
        ema: EmaArgs,
    },
    /// Identified, labelled modes and their modal table.
    Ema {
        file: PathBuf,
        #[command(flatten)]
        ema: EmaArgs,
    },
    /// Fit the Table 1 parameters of GL073A to a modal table.
    Fit {
        /// Modal table CSV.
        table: PathBuf,
        #[arg(long, value_enum, default_value = "delm")]
        method: FitMethod,
        #[arg(long)]
        seed: Option<u64>,
    },
    /// Write GL073A model FRFs and the model's modal table under a file prefix.
    Synth(SynthArgs),
}

#[derive(Args)]
struct SynthArgs {
    /// Output prefix: writes `<prefix>.csv`, `<prefix>.csv.toml`, `<prefix>.uff`, `<prefix>_modes.csv`.
    prefix: String,
    /// Frequency lines, evenly spaced up to --fmax (the first at fmax/lines).
    #[arg(long, default_value_t = 4096)]
    lines: usize,
    /// Highest frequency line (Hz).
    #[arg(long, default_value_t = 400.0)]
    fmax: f64,
    /// Inflation pressure (Pa).
    #[arg(long, default_value_t = 8e5)]
    pressure: f64,
    /// Rolling speed (m/s).
    #[arg(long, default_value_t = 0.0)]
    speed: f64,
    /// Relative noise level added to every FRF value.
    #[arg(long)]
    noise: Option<f64>,
    /// Seed of the noise.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Belt-radial sensors, evenly spaced from 0°.
    #[arg(long, default_value_t = 16)]
    sensors: usize,
    /// Also as many sidewall-radial sensors.
    #[arg(long)]
    sidewall: bool,
}

/// Options of the pole estimation and the mode selection.
#[derive(Args)]
struct EmaArgs {
    /// Highest model order.
    #[arg(long)]
    max_order: Option<usize>,
    /// Lowest frequency of the band (Hz).
    #[arg(long)]
    f_lower: Option<f64>,
    /// Highest frequency of the band (Hz); default the last line.
    #[arg(long)]
    f_upper: Option<f64>,
    #[arg(long, value_enum, default_value = "lsce")]
    estimator: EstimatorArg,
    /// Lowest MAC of a pole chain across orders.
    #[arg(long)]
    mac_min: Option<f64>,
    /// Lowest contribution of a mode to the FRFs, as a fraction.
    #[arg(long)]
    min_significance: Option<f64>,
}

#[derive(Clone, Copy, ValueEnum)]
enum EstimatorArg {
    Lsce,
    Lscf,
    Plscf,
}

#[derive(Clone, Copy, ValueEnum)]
enum FitMethod {
    Ga,
    Delm,
}

fn load(p: &Path) -> Result<FrfSet, String> {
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

impl EmaArgs {
    fn options(&self) -> EmaOptions {
        let mut o = EmaOptions::default();
        if let Some(n) = self.max_order {
            o.poles.max_order = n;
        }
        if let Some(f) = self.f_lower {
            o.poles.f_lower = f;
        }
        o.poles.f_upper = self.f_upper;
        if let Some(m) = self.mac_min {
            o.stability.mac_min = m;
        }
        if let Some(m) = self.min_significance {
            o.min_significance = m;
        }
        o.estimator = match self.estimator {
            EstimatorArg::Lsce => Estimator::Lsce,
            EstimatorArg::Lscf => Estimator::Lscf,
            EstimatorArg::Plscf => Estimator::Plscf,
        };
        o
    }
}

fn read_json(file: &Path) -> Result<Value, String> {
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

fn poles_json(file: &Path, ema: &EmaArgs) -> Result<Value, String> {
    let s = load(file)?;
    let t = std::time::Instant::now();
    let ps = poles(&s, &ema.options()).map_err(|e| e.to_string())?;
    Ok(json!({ "seconds": t.elapsed().as_secs_f64(), "orders": ps }))
}

fn ema_json(file: &Path, ema: &EmaArgs) -> Result<Value, String> {
    let s = load(file)?;
    let t = std::time::Instant::now();
    let rs = identify_all(&s, &ema.options()).map_err(|e| e.to_string())?;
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

fn fit_json(file: &Path, method: FitMethod, seed: Option<u64>) -> Result<Value, String> {
    let table = ModalTable::from_csv_file(file).map_err(|e| e.to_string())?;
    let base = TireParams::gl073a();
    let mut spec = FitSpec::table1(&base).map_err(|e| e.to_string())?;
    spec.method = match method {
        FitMethod::Ga => Method::Ga,
        FitMethod::Delm => Method::DeLm,
    };
    if let Some(s) = seed {
        spec.seed = s;
    }
    let r = fit(&base, &table, &spec, None).map_err(|e| e.to_string())?;
    Ok(json!({
        "values": r.values, "unidentifiable": r.unidentifiable,
        "rms_rel_error": r.rms_rel_error, "max_rel_error": r.max_rel_error,
        "evaluations": r.evaluations, "objective": r.objective,
    }))
}

fn run(cli: &Cli) -> Result<Value, String> {
    match &cli.command {
        Command::Read { file } => read_json(file),
        Command::Poles { file, ema } => poles_json(file, ema),
        Command::Ema { file, ema } => ema_json(file, ema),
        Command::Fit {
            table,
            method,
            seed,
        } => fit_json(table, *method, *seed),
        Command::Synth(args) => synth(args),
    }
}

fn synth(args: &SynthArgs) -> Result<Value, String> {
    use ringtire::harmonic::{Frame, ModelOptions, WheelBc};
    use ringtire::modal::structural_frequencies;
    use ringtire::modal_table::ModalRow;
    use ringtire::params::OperatingPoint;
    use ringtire_ident::frf::{Direction, Point, Quantity, Ring};
    use ringtire_ident::synth::{add_noise, ring_points, synthesize};
    let SynthArgs {
        ref prefix,
        lines,
        fmax,
        pressure,
        speed,
        noise,
        seed,
        sensors: k,
        sidewall,
    } = *args;
    let op = OperatingPoint {
        pressure_pa: pressure,
        speed_mps: speed,
    };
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
    if sidewall {
        resp.extend(ring_points(Ring::Sidewall, Direction::Radial, k, 0.0));
    }
    // The hammer: a unit belt-radial force at 0°, measured as accelerance.
    let hammer = Point::belt_radial(0.0);
    let mut set = synthesize(
        &p,
        &op,
        &opts,
        &freq,
        &resp,
        std::slice::from_ref(&hammer),
        Quantity::Accelerance,
    )?;
    if let Some(n) = noise {
        add_noise(&mut set, n, seed);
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
    // Every row at the synthesised operating point, damped by the model's modal damping ratio.
    let at_op = ModalRow {
        pressure_pa: op.pressure_pa,
        speed_mps: op.speed_mps,
        n: None,
        family: None,
        direction: ringtire::Direction::Standing,
        freq_hz: f64::NAN,
        damping_ratio: p.get_symbol("zeta").ok(),
    };
    let rows = keys
        .iter()
        .filter(|m| m.n >= 1 && m.family.is_structural())
        .map(|m| ModalRow {
            n: Some(m.n as u32),
            family: Some(m.family),
            direction: m.direction,
            freq_hz: m.freq_hz,
            ..at_op.clone()
        })
        .collect();
    let table = ModalTable { rows };
    w(format!("{prefix}_modes.csv"), &table.to_csv_string())?;
    Ok(json!({ "channels": set.channels.len(), "lines": lines, "modes": table.rows.len() }))
}

fn main() {
    match run(&Cli::parse()) {
        Ok(v) => println!("{v}"),
        Err(e) => {
            eprintln!("error: {e}");
            std::process::exit(2);
        }
    }
}
