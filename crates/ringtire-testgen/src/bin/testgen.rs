//! Writes one generated case to a directory: `case.csv` (modal table), `nominal.toml` (the
//! core parameter file the diagnosis is given), `truth.txt` (the hidden truth) and, with
//! `--frf`, `hammer.uff` (UFF58 receptances, 16 belt + 16 sidewall radial sensors, 0-400 Hz).
//!
//! Usage: `testgen --cause <none|cavity|hub_compliance|nonuniformity|pressure_nonlinearity|
//! sidewall_pretension> --seed <u64> --out <dir> [--frf]`, or `testgen --tires <dir>` to write
//! the generator's tyres as core parameter files (`<dir>/<file stem>.toml`).

use ringtire_testgen::frf::{hammer_test, to_uff58};
use ringtire_testgen::{CaseOptions, Cause, generate};

fn main() {
    if let Err(e) = run() {
        eprintln!("error: {e}");
        std::process::exit(1);
    }
}

fn run() -> Result<(), String> {
    let mut cause = None;
    let mut seed = None;
    let mut out = None;
    let mut frf = false;
    let mut tires = None;
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        let mut value = |name: &str| args.next().ok_or(format!("{name} needs a value"));
        match a.as_str() {
            "--cause" => {
                let v = value("--cause")?;
                cause = Some(
                    std::iter::once(Cause::Null)
                        .chain(Cause::EFFECTS)
                        .find(|c| c.name() == v)
                        .ok_or(format!("--cause: unknown cause '{v}'"))?,
                );
            }
            "--seed" => {
                let v = value("--seed")?;
                seed = Some(
                    v.parse::<u64>()
                        .map_err(|_| format!("--seed: '{v}' is not an integer"))?,
                );
            }
            "--out" => out = Some(std::path::PathBuf::from(value("--out")?)),
            "--frf" => frf = true,
            "--tires" => tires = Some(std::path::PathBuf::from(value("--tires")?)),
            other => return Err(format!("unknown option '{other}'")),
        }
    }
    if let Some(dir) = tires {
        std::fs::create_dir_all(&dir).map_err(|e| format!("{}: {e}", dir.display()))?;
        for t in ringtire_testgen::TireSpec::all() {
            let p = dir.join(format!("{}.toml", t.file_stem()));
            std::fs::write(&p, t.to_core_toml()).map_err(|e| format!("{}: {e}", p.display()))?;
        }
        return Ok(());
    }
    let (cause, seed, out) = (
        cause.ok_or("--cause is required")?,
        seed.ok_or("--seed is required")?,
        out.ok_or("--out is required")?,
    );
    let case = generate(seed, cause, &CaseOptions::default());
    std::fs::create_dir_all(&out).map_err(|e| format!("{}: {e}", out.display()))?;
    let write = |name: &str, text: &str| {
        let p = out.join(name);
        std::fs::write(&p, text).map_err(|e| format!("{}: {e}", p.display()))
    };
    write("case.csv", &case.csv)?;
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
