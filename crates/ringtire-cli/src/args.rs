//! Command-line definitions (clap derive). Units are in the option names (`--speed-mps`) or, for
//! the short historical names required by the issue (`--pressure`, `--speed`), in the help text.

use std::path::PathBuf;

use clap::{Args, Parser, Subcommand, ValueEnum};

#[derive(Parser, Debug)]
#[command(
    name = "ringtire",
    version,
    about = "Flexible-ring-on-elastic-sidewall tire model: modes, simulation, FRF, EMA, fit, diagnosis, FMU",
    long_about = "ringtire models the planar vibration of a (heavy-load radial) tire as a flexible belt ring on an \
elastic continuous sidewall ring on a wheel (Appl. Sci. 2018, 8, 2064, with the corrections of the project's \
docs/MODEL.md). All quantities are SI: Pa, m/s, Hz, N, m, kg.\n\nExit codes: 0 ok, 1 the work failed \
(message `error: ...` on stderr), 2 bad command line.",
    after_help = "Examples:\n  ringtire demo\n  ringtire modes --pressure 0.8e6 --model closed-form\n  \
ringtire params check data/tires/gl073a.toml\n  ringtire simulate hammer --out out/hammer"
)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

#[derive(Subcommand, Debug)]
pub enum Command {
    /// Modal table (frequencies, damping) at given pressures and speeds, as CSV on stdout.
    #[command(
        after_help = "Examples:\n  ringtire modes --model closed-form --pressure 0.8e6\n  \
ringtire modes --params data/tires/gl073a.toml --pressure 0.3e6,0.8e6 --speed 16.67 --wheel free\n  \
ringtire modes --set R_s=0.55 --set EsIs=19.7 --harmonics 6 --json\n  \
ringtire modes --params data/tires/gl073a.toml --speed 16.67 --fmax-hz 300 --out out/modes.csv\n\n\
Every CSV table starts with `# tire: FILE` (when its parameters are a file) and `# frame: fixed|rotating`,\n  \
so that `ringtire fit` and `ringtire diagnose` read it as what it is.\n\n\
Output columns: pressure_Pa,speed_mps,n,family,direction,freq_Hz,damping_ratio\n  \
family 1 = belt and sidewall in phase, 2 = anti-phase, 0 = other (wheel, cavity)\n  \
direction 0 = standing (speed 0), +1 = forward (travels with the spin), -1 = backward"
    )]
    Modes(ModesArgs),
    /// Parameter files: validate and print the derived quantities.
    #[command(subcommand)]
    Params(ParamsCmd),
    /// Simulated FRF (receptance) at belt sensor angles, from the modal model.
    #[command(after_help = "Examples:\n  ringtire frf --out out/frf\n  \
ringtire frf --angles-deg 0,30,60,90 --drive-angle-deg 0 --fmax-hz 300 --df-hz 0.25 --json\n\n\
CSV columns: freq_Hz,angle_deg,re_m_per_N,im_m_per_N,mag_m_per_N,phase_deg")]
    Frf(FrfArgs),
    /// Time-domain scenarios with the co-simulation engine, at the tire's p0: hammer, static, rolling, cleat.
    #[command(
        after_help = "Examples:\n  ringtire simulate hammer --out out/hammer\n  \
ringtire simulate static --deflection-m 0.01,0.02,0.03 --out out/static\n  \
ringtire simulate cleat --speed-mps 5 --cleat-height-m 0.02 --out out/cleat"
    )]
    Simulate(SimulateArgs),
    /// Experimental modal analysis: LSCE on measured FRFs -> modal table CSV.
    #[command(
        after_help = "Examples:\n  ringtire ema data/examples/gl073a_0p8MPa.uff --fmin-hz 20 --fmax-hz 280 --out out/ema\n  \
ringtire frf --params data/tires/gl073a.toml --export-uff /tmp/hammer.uff --noise 0.01 && ringtire ema /tmp/hammer.uff > table.csv\n\n\
Input formats: see crates/ringtire-ident/FORMATS.md (UFF58 or CSV FRF)."
    )]
    Ema(EmaArgs),
    /// Identify parameters from a measured modal table (GA or DE + Levenberg-Marquardt).
    #[command(
        after_help = "Examples:\n  ringtire fit data/examples/gl073a_0p8MPa_modes.csv --free EsIs:5:200:log --free k_sr1:1e6:2e7:log\n  \
ringtire fit data/examples/gl073a_0p8MPa_60kmh_modes.csv --method ga --seed 7 --out out/fitted.toml --json"
    )]
    Fit(FitArgs),
    /// Diagnose model-vs-measurement discrepancies (cause catalogue, held-out comparison).
    #[command(
        after_help = "Examples:\n  ringtire diagnose data/examples/gl073a_0p8MPa_modes.csv --out out/diag\n  \
ringtire diagnose data/examples/gl073a_0p8MPa.uff --params data/tires/gl073a.toml --noise 0.005 --out out/diag --json"
    )]
    Diagnose(DiagnoseArgs),
    /// Build the FMI 2.0 Co-Simulation FMU (fmu/RingTire.fmu).
    #[command(
        after_help = "Examples:\n  ringtire pack\n  ringtire pack --out /tmp/RingTire.fmu --so target/release/libringtire_fmi.so"
    )]
    Pack(PackArgs),
    /// The tour: FMU, modal table vs the paper, hammer FRF, cleat run, report with plots.
    #[command(after_help = "Examples:\n  ringtire demo\n  ringtire demo --out /tmp/demo --quick")]
    Demo(DemoArgs),
}

/// Tire parameters: a TOML file and/or symbol overrides.
#[derive(Args, Debug, Clone, Default)]
pub struct ParamArgs {
    /// Tire parameter file (TOML, SI, units in key names; schema in README.md, "Parameter files"). Default: bundled GL073A.
    #[arg(long, value_name = "FILE")]
    pub params: Option<PathBuf>,
    /// Override a parameter by its paper symbol in SI units (repeatable), e.g. --set R_s=0.55 --set EI=60.
    #[arg(long = "set", value_name = "SYMBOL=VALUE", value_parser = parse_set)]
    pub set: Vec<(String, f64)>,
}

fn parse_set(s: &str) -> Result<(String, f64), String> {
    let (k, v) = s
        .split_once('=')
        .ok_or_else(|| format!("`{s}`: expected SYMBOL=VALUE, e.g. EI=60"))?;
    let k = k.trim();
    if k.is_empty() {
        return Err(format!("`{s}`: empty symbol"));
    }
    let v: f64 = v
        .trim()
        .parse()
        .map_err(|_| format!("`{s}`: `{}` is not a number", v.trim()))?;
    if !v.is_finite() {
        return Err(format!("`{s}`: value must be finite"));
    }
    Ok((k.to_string(), v))
}

/// `--harmonics N` of every subcommand: 0..=MAX_HARMONICS, so the per-harmonic work is bounded.
fn parse_harmonics(s: &str) -> Result<usize, String> {
    use ringtire::modal_table::MAX_HARMONICS;
    let n: usize = s
        .trim()
        .parse()
        .map_err(|_| format!("`{s}` is not a non-negative integer"))?;
    if n > MAX_HARMONICS {
        return Err(format!(
            "{n} harmonics: at most {MAX_HARMONICS} (structural tire modes below 10 kHz have n of a few tens)"
        ));
    }
    Ok(n)
}

/// `simulate --harmonics N`: as [`parse_harmonics`], and at least 1 (the engine steps n = 0..=N
/// and needs the n = 1 hub coupling).
fn parse_sim_harmonics(s: &str) -> Result<usize, String> {
    match parse_harmonics(s)? {
        0 => Err("0 harmonics: the simulation needs at least 1".to_string()),
        n => Ok(n),
    }
}

/// `--max-speed-mps`: a positive, finite speed.
fn parse_speed_rating(s: &str) -> Result<f64, String> {
    match s.trim().parse::<f64>() {
        Ok(v) if v.is_finite() && v > 0.0 => Ok(v),
        _ => Err(format!("`{s}`: expected a positive speed in m/s")),
    }
}

/// How `modes --model` computes the modes (values `full`, `closed-form`, `beam`): a method of
/// solution, not the fitted model kind of `fit` and `diagnose` (`ringtire_ident::fit::ModelKind`).
#[derive(ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum ModesMethod {
    /// Full extensible ring model, per-harmonic eigen-analysis (MODEL.md §5-6).
    Full,
    /// In-extensible closed form, Eq. 39 (with the MODEL.md §4 rotating form when speed > 0).
    ClosedForm,
    /// Earlier beam baseline, Eq. 1 (corrected per E21), n >= 1, speed 0. Without --params/--set it
    /// uses the paper's beam-identified Table 2 values of GL073A; otherwise the file's values.
    Beam,
}

#[derive(ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum WheelArg {
    Fixed,
    Free,
}

#[derive(ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum FrameArg {
    /// Ground observer (what a fixed sensor measures).
    Fixed,
    /// Co-rotating with the tire.
    Rotating,
}

#[derive(Args, Debug)]
pub struct ModesArgs {
    #[command(flatten)]
    pub p: ParamArgs,
    /// Inflation pressure(s) in Pa, comma separated (e.g. 0.3e6,0.8e6). Default: the file's p0.
    #[arg(
        long,
        value_name = "PA[,PA...]",
        allow_negative_numbers = true,
        value_delimiter = ','
    )]
    pub pressure: Vec<f64>,
    /// Rolling speed in m/s (Ω = speed / R). Several values comma separated.
    #[arg(
        long,
        value_name = "MPS[,MPS...]",
        allow_negative_numbers = true,
        value_delimiter = ',',
        default_value = "0"
    )]
    pub speed: Vec<f64>,
    #[arg(long, value_enum, default_value = "full")]
    pub model: ModesMethod,
    #[arg(long, value_enum, default_value = "fixed")]
    pub wheel: WheelArg,
    /// Highest circumferential harmonic n (modes for n = 0..=N, at most 64).
    #[arg(
        long,
        value_name = "N",
        allow_negative_numbers = true,
        default_value_t = 8,
        value_parser = parse_harmonics
    )]
    pub harmonics: usize,
    /// Frame in which frequencies are reported.
    #[arg(long, value_enum, default_value = "fixed")]
    pub frame: FrameArg,
    /// Keep only modes at or below this frequency, Hz (the full model also has extensional ring
    /// modes in the kHz range). Default: 10000, the band of a tire's structural modes that `fit`
    /// and `diagnose` read (modes above it are left out, said on stderr).
    #[arg(long, value_name = "HZ", allow_negative_numbers = true)]
    pub fmax_hz: Option<f64>,
    /// Print JSON (array of rows) instead of CSV.
    #[arg(long)]
    pub json: bool,
    /// Also write a plot "frequency vs n" per family and pressure to FILE(.png/.svg).
    #[arg(long, value_name = "FILE")]
    pub plot: Option<PathBuf>,
    /// Write the CSV table to FILE instead of stdout, its `# tire:` line relative to FILE's
    /// folder (a tire that is not one file as it stands, the bundled set or one changed by
    /// --set, is written next to it as STEM.tire.toml).
    #[arg(long, value_name = "FILE")]
    pub out: Option<PathBuf>,
}

#[derive(Subcommand, Debug)]
pub enum ParamsCmd {
    /// Validate a parameter file (with --set overrides) and print derived quantities.
    #[command(
        after_help = "Examples:\n  ringtire params check data/tires/gl073a.toml\n  \
ringtire params check data/tires/example_truck_315.toml --json\n  \
ringtire params check data/tires/gl073a.toml --set R_s=0.55"
    )]
    Check {
        /// TOML parameter file.
        file: PathBuf,
        #[arg(long = "set", value_name = "SYMBOL=VALUE", value_parser = parse_set)]
        set: Vec<(String, f64)>,
        #[arg(long)]
        json: bool,
    },
    /// Print the bundled GL073A parameters as TOML (a starting point for your own tire).
    Default,
}

#[derive(Args, Debug)]
pub struct FrfArgs {
    #[command(flatten)]
    pub p: ParamArgs,
    /// Inflation pressure in Pa. Default: the file's p0.
    #[arg(long, value_name = "PA", allow_negative_numbers = true)]
    pub pressure: Option<f64>,
    /// Rolling speed in m/s.
    #[arg(
        long,
        value_name = "MPS",
        allow_negative_numbers = true,
        default_value_t = 0.0
    )]
    pub speed: f64,
    /// Response (sensor) angles on the belt, degrees, fixed frame, CCW from forward (contact at -90).
    #[arg(
        long,
        value_name = "DEG[,DEG...]",
        allow_negative_numbers = true,
        value_delimiter = ',',
        default_value = "0,45,90,135,180"
    )]
    pub angles_deg: Vec<f64>,
    /// Angle of the radial unit drive force, degrees.
    #[arg(
        long,
        value_name = "DEG",
        allow_negative_numbers = true,
        default_value_t = 0.0
    )]
    pub drive_angle_deg: f64,
    #[arg(
        long,
        value_name = "HZ",
        allow_negative_numbers = true,
        default_value_t = 1.0
    )]
    pub fmin_hz: f64,
    #[arg(
        long,
        value_name = "HZ",
        allow_negative_numbers = true,
        default_value_t = 300.0
    )]
    pub fmax_hz: f64,
    #[arg(
        long,
        value_name = "HZ",
        allow_negative_numbers = true,
        default_value_t = 0.5
    )]
    pub df_hz: f64,
    /// Modal damping ratio (overrides the parameter file's damping; same as --set zeta=RATIO).
    #[arg(long, value_name = "RATIO", allow_negative_numbers = true)]
    pub zeta: Option<f64>,
    #[arg(long, value_enum, default_value = "fixed")]
    pub wheel: WheelArg,
    /// Highest circumferential harmonic n of the model (at most 64, as `modes`).
    #[arg(
        long,
        value_name = "N",
        allow_negative_numbers = true,
        default_value_t = 8,
        value_parser = parse_harmonics
    )]
    pub harmonics: usize,
    /// Output directory for frf.csv and plots; without it the CSV goes to stdout.
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Print a JSON summary (peaks per angle) instead of CSV.
    #[arg(long)]
    pub json: bool,
    /// Also write a synthetic hammer-test measurement as UFF58 (ASCII): accelerances of 16 belt-radial
    /// and 16 sidewall-radial sensors (every 22.5 deg) to the radial drive, 0-400 Hz, 2049 lines;
    /// the input format of `ringtire ema` (crates/ringtire-ident/FORMATS.md).
    #[arg(long, value_name = "FILE")]
    pub export_uff: Option<PathBuf>,
    /// Relative noise added to the --export-uff data (e.g. 0.01), seeded by --seed.
    #[arg(
        long,
        value_name = "REL",
        allow_negative_numbers = true,
        default_value_t = 0.0
    )]
    pub noise: f64,
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
}

#[derive(ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum Scenario {
    /// Radial impulse on the belt of a standing, unloaded tire; sensor responses and spectra.
    Hammer,
    /// Static vertical load on a flat road: deflection and contact length.
    Static,
    /// Steady rolling under load on a flat road.
    Rolling,
    /// Rolling over a rectangular cleat: hub forces vs time.
    Cleat,
    /// Vertical stiffness (settled static load-deflection on a flat road) and the free tire's
    /// first hub resonance (simulated vertical and longitudinal blows, and the modal model) vs
    /// inflation pressure (--pressure, default 0.2-1.4 MPa).
    PressureSweep,
}

#[derive(Args, Debug)]
pub struct SimulateArgs {
    #[arg(value_enum)]
    pub scenario: Scenario,
    #[command(flatten)]
    pub p: ParamArgs,
    /// Forward speed in m/s (rolling, cleat). Default 5.
    #[arg(long, value_name = "MPS", allow_negative_numbers = true)]
    pub speed_mps: Option<f64>,
    /// Inflation pressures in Pa for pressure-sweep (comma-separated), each inside the tire's
    /// valid range. Default 0.2e6,0.4e6,...,1.4e6.
    #[arg(
        long,
        value_name = "PA[,PA...]",
        value_delimiter = ',',
        allow_negative_numbers = true
    )]
    pub pressure: Vec<f64>,
    /// Hub deflection(s) towards the road in m (static: comma-separated list; pressure-sweep: the
    /// two deflections of the secant stiffness). Default 0.03 (static: 0.01,0.02,0.03,0.04;
    /// pressure-sweep: 0.01,0.02).
    #[arg(
        long,
        value_name = "M[,M...]",
        value_delimiter = ',',
        allow_negative_numbers = true
    )]
    pub deflection_m: Vec<f64>,
    /// Cleat height in m. Default 0.02.
    #[arg(long, value_name = "M", allow_negative_numbers = true)]
    pub cleat_height_m: Option<f64>,
    /// Cleat length along the road in m. Default 0.02.
    #[arg(long, value_name = "M", allow_negative_numbers = true)]
    pub cleat_length_m: Option<f64>,
    /// Hammer impulse in N*s (radial, at the belt load angle 0 = forward). Default 1.
    #[arg(long, value_name = "NS", allow_negative_numbers = true)]
    pub impulse_ns: Option<f64>,
    /// Simulated duration in s. Default 1 (cleat: the wheel centre passes the cleat at half the run).
    #[arg(long, value_name = "S", allow_negative_numbers = true)]
    pub duration_s: Option<f64>,
    /// Output (communication) interval in s. Default 2e-4 (hammer), 5e-4 (others).
    #[arg(long, value_name = "S", allow_negative_numbers = true)]
    pub dt_s: Option<f64>,
    /// Highest harmonic N kept in the simulation (1..=64). Default 16.
    #[arg(long, value_name = "N", allow_negative_numbers = true, value_parser = parse_sim_harmonics)]
    pub harmonics: Option<usize>,
    /// Output directory for the CSV and plots.
    #[arg(long, value_name = "DIR", default_value = "out/simulate")]
    pub out: PathBuf,
    /// Print a JSON summary (peaks, forces, deflection) on stdout.
    #[arg(long)]
    pub json: bool,
}

#[derive(Args, Debug)]
pub struct EmaArgs {
    /// Measured FRFs: UFF58 (.uff/.unv) or CSV (+ sidecar), see crates/ringtire-ident/FORMATS.md.
    pub data: PathBuf,
    /// The measured tire's parameter file (TOML), recorded as the table's `# tire:` line
    /// (relative to the --out folder; absolute on stdout). Default: the tire named by the UFF's
    /// dataset 151 (as `frf --export-uff` writes it), else no `# tire:` line.
    #[arg(long, value_name = "FILE")]
    pub params: Option<PathBuf>,
    /// Poles at or below this frequency are dropped, Hz.
    #[arg(
        long,
        value_name = "HZ",
        allow_negative_numbers = true,
        default_value_t = 20.0
    )]
    pub fmin_hz: f64,
    /// Poles at or above 0.99 x this frequency are dropped, Hz (default: the last line).
    #[arg(long, value_name = "HZ", allow_negative_numbers = true)]
    pub fmax_hz: Option<f64>,
    /// Highest model order of the stabilisation diagram.
    #[arg(long, value_name = "ORDER", default_value_t = 40)]
    pub max_order: usize,
    /// Pole estimator: lsce (the paper's) or lscf.
    #[arg(long, value_enum, default_value = "lsce")]
    pub estimator: EstimatorArg,
    /// Output directory (modal_table.csv, stabilisation.png/svg); without it the table goes to stdout.
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    #[arg(long)]
    pub json: bool,
}

#[derive(ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum EstimatorArg {
    Lsce,
    Lscf,
}

#[derive(ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum FitMethod {
    /// Genetic algorithm as in the paper (population 20, 1000 generations).
    Ga,
    /// Differential evolution followed by Levenberg-Marquardt polishing.
    DeLm,
}

#[derive(ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum FitModel {
    Ring,
    Beam,
}

#[derive(Args, Debug)]
pub struct FitArgs {
    /// Measured modal table CSV (pressure_Pa,speed_mps,n,family,direction,freq_Hz,damping_ratio).
    /// Without --params, the tire of its `# tire: FILE` line is fitted (path relative to the table).
    pub table: PathBuf,
    #[command(flatten)]
    pub p: ParamArgs,
    /// Free parameter SYMBOL:LOWER:UPPER[:log] (repeatable). Default: EI, EsIs, k_sr1, k_st1, k_sr2, k_st2.
    #[arg(long, value_name = "SYMBOL:LO:HI[:log]")]
    pub free: Vec<String>,
    #[arg(long, value_enum, default_value = "de-lm")]
    pub method: FitMethod,
    #[arg(long, value_enum, default_value = "ring")]
    pub model: FitModel,
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Highest circumferential harmonic n of the model (at most 64, as `modes`).
    #[arg(
        long,
        value_name = "N",
        allow_negative_numbers = true,
        default_value_t = 8,
        value_parser = parse_harmonics
    )]
    pub harmonics: usize,
    /// Write the fitted parameter set as TOML here.
    #[arg(long, value_name = "FILE")]
    pub out: Option<PathBuf>,
    /// Frame of the table's frequencies (a sensor on the ground measures `fixed`). Needed when a
    /// table at non-zero speed has no `# frame:` line; must agree with it otherwise.
    #[arg(long, value_enum, value_name = "FRAME")]
    pub frame: Option<FrameArg>,
    /// Speed rating in m/s: rows faster than this are refused as implausible. Default: the tire
    /// file's `limits.speed_rating_mps` (`v_rated`; GL073A 33.3 m/s = 120 km/h).
    #[arg(long, value_name = "MPS", value_parser = parse_speed_rating)]
    pub max_speed_mps: Option<f64>,
    #[arg(long)]
    pub json: bool,
}

#[derive(Args, Debug)]
pub struct DiagnoseArgs {
    /// Measured data: a modal table CSV, or FRFs (one UFF58 / FRF-CSV file, or a directory of them, one per operating point) identified into a modal table first.
    pub data: PathBuf,
    #[command(flatten)]
    pub p: ParamArgs,
    /// Relative measurement noise (1-sigma) of the frequencies, e.g. 0.005.
    #[arg(long, value_name = "REL", allow_negative_numbers = true)]
    pub noise: Option<f64>,
    /// Output directory for report.json, report.md and plots.
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Frame of the table's frequencies (a sensor on the ground measures `fixed`). Needed when a
    /// table at non-zero speed has no `# frame:` line; must agree with it otherwise.
    #[arg(long, value_enum, value_name = "FRAME")]
    pub frame: Option<FrameArg>,
    /// Speed rating in m/s: rows faster than this are refused as implausible. Default: the tire
    /// file's `limits.speed_rating_mps` (`v_rated`; GL073A 33.3 m/s = 120 km/h).
    #[arg(long, value_name = "MPS", value_parser = parse_speed_rating)]
    pub max_speed_mps: Option<f64>,
    #[arg(long)]
    pub json: bool,
}

#[derive(Args, Debug)]
pub struct PackArgs {
    /// Output .fmu path.
    #[arg(long, value_name = "FILE", default_value = "fmu/RingTire.fmu")]
    pub out: PathBuf,
    /// The FMU shared library; default target/release/libringtire_fmi.so (inside the repo,
    /// `cargo build --release -p ringtire-fmi` is run first unless --no-build).
    #[arg(long, value_name = "FILE")]
    pub so: Option<PathBuf>,
    /// Print the FMU variable table as Markdown (name, causality, unit, start, description) and exit.
    #[arg(long)]
    pub list_variables: bool,
    /// With --list-variables: only the interface rows (no sensors, no tire parameters) between
    /// the README marker comments `<!-- fmu-variables:begin -->` / `<!-- fmu-variables:end -->`.
    #[arg(long, requires = "list_variables")]
    pub markdown: bool,
    /// With --list-variables --markdown: replace the marked block of this file (README.md) in
    /// place instead of printing it.
    #[arg(long, value_name = "FILE", requires = "markdown")]
    pub readme: Option<PathBuf>,
    /// Never run cargo; fail if the library is missing.
    #[arg(long)]
    pub no_build: bool,
    #[arg(long)]
    pub json: bool,
}

#[derive(Args, Debug)]
pub struct DemoArgs {
    /// Output folder for report.md, CSV files and plots.
    #[arg(long, value_name = "DIR", default_value = "demo-output")]
    pub out: PathBuf,
    /// Where to write the FMU.
    #[arg(long, value_name = "FILE", default_value = "fmu/RingTire.fmu")]
    pub fmu: PathBuf,
    /// Skip building the FMU (e.g. when no cargo is available).
    #[arg(long)]
    pub no_fmu: bool,
    /// Shorter simulations (for tests).
    #[arg(long)]
    pub quick: bool,
}
