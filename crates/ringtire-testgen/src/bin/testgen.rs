//! Writes one generated case to a directory: `case.csv` (modal table, marked `# tire:
//! nominal.toml` and `# frame: fixed`), `nominal.toml` (the core parameter file the diagnosis
//! is given), `truth.txt` (the hidden truth) and, with
//! `--frf`, `hammer.uff` (UFF58 receptances, 16 belt + 16 sidewall radial sensors, 0-400 Hz).
//!
//! Usage: `testgen --cause <none|cavity|hub_compliance|nonuniformity|pressure_nonlinearity|
//! sidewall_pretension> --seed <u64> --out <dir> [--frf]`, or `testgen --tires <dir>` to write
//! the generator's tyres as core parameter files (`<dir>/<file stem>.toml`).

use clap::Parser;
use ringtire_testgen::frf::{hammer_test, to_uff58};
use ringtire_testgen::{CaseOptions, Cause, generate};
use std::path::{Path, PathBuf};

#[derive(Parser)]
#[command(
    name = "testgen",
    about = "Writes one generated case (modal table, nominal parameters, hidden truth, optional FRFs), or the generator's tyres"
)]
struct Cli {
    /// The hidden effect: none, cavity, hub_compliance, nonuniformity, pressure_nonlinearity,
    /// sidewall_pretension.
    #[arg(long, value_parser = parse_cause, required_unless_present = "tires")]
    cause: Option<Cause>,
    /// Seed of the case's tyre, effect sizes and noise.
    #[arg(long, required_unless_present = "tires")]
    seed: Option<u64>,
    /// Directory the case is written to.
    #[arg(long, required_unless_present = "tires")]
    out: Option<PathBuf>,
    /// Also write `hammer.uff`.
    #[arg(long)]
    frf: bool,
    /// Write the generator's tyres as core parameter files into this directory instead.
    #[arg(long)]
    tires: Option<PathBuf>,
}

fn parse_cause(name: &str) -> Result<Cause, String> {
    std::iter::once(Cause::Null)
        .chain(Cause::EFFECTS)
        .find(|c| c.name() == name)
        .ok_or(format!("unknown cause '{name}'"))
}

fn main() {
    if let Err(e) = run(&Cli::parse()) {
        eprintln!("error: {e}");
        std::process::exit(1);
    }
}

fn write_tires(dir: &Path) -> Result<(), String> {
    std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    for t in ringtire_testgen::TireSpec::all() {
        let p = dir.join(format!("{}.toml", t.file_stem()));
        std::fs::write(&p, t.to_core_toml()).map_err(|e| format!("{}: {e}", p.display()))?;
    }
    Ok(())
}

fn run(cli: &Cli) -> Result<(), String> {
    if let Some(dir) = &cli.tires {
        return write_tires(dir);
    }
    let (Some(cause), Some(seed), Some(out)) = (cli.cause, cli.seed, &cli.out) else {
        return Err("--cause, --seed and --out are required without --tires".into());
    };
    let frf = cli.frf;
    let case = generate(seed, cause, &CaseOptions::default());
    std::fs::create_dir_all(out).map_err(|e| format!("{}: {e}", out.display()))?;
    let write = |name: &str, text: &str| {
        let p = out.join(name);
        std::fs::write(&p, text).map_err(|e| format!("{}: {e}", p.display()))
    };
    // The table says what it is, as every table of the ringtire tools does: the tire it is
    // given as (the nominal file beside it) and the frame (speed 0: either frame, fixed).
    write(
        "case.csv",
        &format!("# tire: nominal.toml\n# frame: fixed\n{}", case.csv),
    )?;
    write("nominal.toml", &case.nominal_toml)?;
    write(
        "truth.txt",
        &format!(
            "cause = {}\ntire = {}\nnoise = {}\ndetectability = {}\nhabits = {:?}\neffects = {:?}\ntruth = {:?}\n",
            cause.name(),
            case.nominal.name,
            case.noise,
            case.detectability,
            case.habits,
            case.effects,
            case.truth
        ),
    )?;
    if frf {
        write(
            "hammer.uff",
            &to_uff58(&hammer_test(&case, 16, 400.0, 0.2, 0.005)),
        )?;
    }
    Ok(())
}
