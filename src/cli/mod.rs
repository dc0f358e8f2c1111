//! Subcommands of the `ascent` binary, one module each.

mod convert;
mod eval;
mod predict;
mod simulate;

use std::path::PathBuf;

use anyhow::Context;
use clap::{Parser, Subcommand};

use ascent::{History, Predictions, Weights};

/// ASCENT: multi-modal trajectory forecasts for general-aviation aircraft.
#[derive(Parser, Debug)]
#[command(version, about)]
pub struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Forecast every aircraft of a TrajAir scene file at one frame.
    Predict(predict::Args),
    /// Score the model or a baseline (minADE/minFDE) over a data set of scene files.
    Eval(eval::Args),
    /// Write a SIMULATED KBTP traffic data set (train/ and test/ scene files).
    Simulate(simulate::Args),
    /// Convert a geodetic track CSV (time_s,id,lat,lon,alt_ft) to a scene file.
    Convert(convert::Args),
}

/// Runs one parsed command line.
pub fn run(cli: Cli) -> anyhow::Result<()> {
    match cli.command {
        Command::Predict(a) => predict::run(a),
        Command::Eval(a) => eval::run(a),
        Command::Simulate(a) => simulate::run(a),
        Command::Convert(a) => convert::run(a),
    }
}

/// Loads `--weights FILE`, or the weights embedded in the binary when none is given.
pub fn load_weights(path: Option<&PathBuf>) -> anyhow::Result<Weights> {
    match path {
        Some(p) => Ok(Weights::load(p)?),
        None => ascent::weights::embedded()
            .context("this build embeds no default weights: pass --weights FILE"),
    }
}

/// Which implementation runs the forward pass.
#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum Backend {
    /// The WGSL engine on a GPU adapter (Mesa's llvmpipe/lavapipe count).
    Gpu,
    /// The f64 CPU reference.
    Cpu,
    /// The GPU when an adapter exists, else the CPU reference.
    Auto,
}

/// Runs the forward pass on the chosen backend; returns the predictions and the name of what ran.
pub fn forward(
    weights: &Weights,
    backend: Backend,
    histories: &[History],
) -> anyhow::Result<(Predictions, String)> {
    match backend {
        Backend::Cpu | Backend::Auto | Backend::Gpu => {
            Ok((ascent::cpu::forward(weights, histories)?, "cpu".to_string()))
        }
    }
}
