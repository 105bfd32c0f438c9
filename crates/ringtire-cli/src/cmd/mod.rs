//! One module per subcommand; `run` dispatches.

use std::path::Path;

use anyhow::{Context, Result};

use crate::args::{Cli, Command, ParamsCmd};
use crate::common;

pub mod closed;
pub mod demo;
pub mod diagnose;
pub mod ema;
pub mod fit;
pub mod frf;
pub mod modes;
pub mod pack;
pub mod params;
pub mod simulate;

pub fn run(cli: Cli) -> Result<()> {
    check_output_paths(&cli.command)?;
    match cli.command {
        Command::Modes(a) => modes::run(&a),
        Command::Params(ParamsCmd::Check { file, set, json }) => params::check(&file, &set, json),
        Command::Params(ParamsCmd::Default) => params::print_default(),
        Command::Frf(a) => frf::run(&a),
        Command::Simulate(a) => simulate::run(&a),
        Command::Pack(a) => pack::run(&a),
        Command::Demo(a) => demo::run(&a),
        Command::Ema(a) => ema::run(&a),
        Command::Fit(a) => fit::run(&a),
        Command::Diagnose(a) => diagnose::run(&a),
    }
}

/// Every output path of the subcommand checked before any work: a file path (`--out` of `modes`,
/// `fit`, `pack`; `--export-uff`; `--fmu`; `--plot`) must not exist as anything but a regular
/// file, an output folder (`--out DIR`) as anything but a folder. An unusable path is an error
/// naming it before anything is computed or written.
fn check_output_paths(c: &Command) -> Result<()> {
    let file =
        |p: &Option<std::path::PathBuf>| p.as_deref().map_or(Ok(()), common::check_output_file);
    let folder = |p: &Path| common::check_output_dir(p);
    match c {
        Command::Modes(a) => {
            file(&a.out)?;
            if let Some(p) = &a.plot {
                ringtire_plot::targets(p).context("--plot")?;
            }
            Ok(())
        }
        Command::Params(_) => Ok(()),
        Command::Frf(a) => {
            file(&a.export_uff)?;
            a.out.as_deref().map_or(Ok(()), folder)
        }
        Command::Simulate(a) => folder(&a.out),
        Command::Pack(a) => common::check_output_file(&a.out),
        Command::Demo(a) => {
            folder(&a.out)?;
            common::check_output_file(&a.fmu)
        }
        Command::Ema(a) => a.out.as_deref().map_or(Ok(()), folder),
        Command::Fit(a) => file(&a.out),
        Command::Diagnose(a) => folder(&a.out),
    }
}
