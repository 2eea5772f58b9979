//! `wormgear`: simulate the worm-gear pair, sweep bifurcation diagrams, run the seed's
//! damping study, draw regime maps, continue periodic orbits. Every command writes into `--out DIR` and prints what
//! it wrote.
//!
//! Modules, each using only those above it: [`error`] (what can go wrong), [`args`] (the
//! command line, declared once), [`params_cli`] (`--set`, `--params`, ranges),
//! [`common`] (parameters, progress, SIGINT, the run's record and end), [`sweeps`] (what
//! the sweep commands share), [`cmd`] (one module per command). This file only dispatches.

#![forbid(unsafe_code)]

mod args;
mod cmd;
mod common;
mod error;
mod params_cli;
mod sweeps;

use args::{Cli, Command};
use clap::{CommandFactory, Parser};
use common::{Common, RunEnd};
use error::{CliError, io, usage};
use std::path::Path;
use std::process::ExitCode;

fn run(cli: Cli) -> Result<RunEnd, CliError> {
    match cli.command {
        Command::Params { params, toml } => {
            // With --set/--params the effective values are shown next to the defaults.
            let p = Common::new(&params, None).load_params()?;
            if toml {
                print!("{}", p.to_toml());
            } else {
                params_cli::print_params(&p);
            }
            Ok(RunEnd::Done)
        }
        Command::Simulate(a) => cmd::simulate::run(&a),
        Command::Bifurcation(a) => {
            if let Some(dir) = &a.resume {
                return cmd::resume::run(dir);
            }
            if let Some(spec) = &a.sweep {
                return cmd::param_sweep::run(&a, spec);
            }
            let Some((unit, range)) = a.speed.given() else {
                return Err(usage(
                    "give the sweep: --omega, --worm-rpm or --mesh-hz MIN:MAX:POINTS, or --sweep NAME=MIN:MAX:POINTS",
                ));
            };
            cmd::bifurcation::run(&a, unit, &range)
        }
        Command::DampingStudy(a) => match &a.resume {
            Some(dir) => cmd::resume::run(dir),
            None => cmd::damping::run(&a),
        },
        Command::Map(a) => cmd::map::run(&a),
        Command::Continue(a) if a.curves => cmd::curves::run_cmd(&a),
        Command::Continue(a) => cmd::continuation::run_cmd(&a),
        Command::Margins(a) => cmd::margins::run_cmd(&a),
        Command::Calibrate(a) => cmd::calibrate::run_cmd(&a),
        Command::Completions { shell } => {
            clap_complete::generate(shell, &mut Cli::command(), "wormgear", &mut std::io::stdout());
            Ok(RunEnd::Done)
        }
        Command::Man => {
            clap_mangen::Man::new(Cli::command())
                .render(&mut std::io::stdout())
                .map_err(io("write the man page to", Path::new("stdout")))?;
            Ok(RunEnd::Done)
        }
    }
}

fn main() -> ExitCode {
    common::install_interrupt_handler();
    match run(Cli::parse()) {
        Ok(RunEnd::Done) => ExitCode::SUCCESS,
        Ok(RunEnd::PointsFailed(n)) => {
            eprintln!("wormgear: {n} points failed (status `failed` in summary.csv); every other point is complete");
            ExitCode::from(3)
        }
        Ok(RunEnd::CellsFailed(n)) => {
            eprintln!("wormgear: {n} map cells failed (status `failed: ...` in map.csv); every other cell is complete");
            ExitCode::from(3)
        }
        Err(e @ CliError::Interrupted { .. }) => {
            eprintln!("wormgear: {e}");
            ExitCode::from(130)
        }
        Err(e) => {
            eprintln!("wormgear: error: {e}");
            ExitCode::FAILURE
        }
    }
}
