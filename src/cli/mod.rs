//! Subcommands of the `ascent` binary, one module each.

mod alert_args;
mod bench;
mod cockpit;
mod convert;
mod envelope;
mod eval;
mod explain;
mod gdl90_discover;
mod info;
mod input;
mod live_map;
mod model;
mod package_docs;
mod predict;
mod runner;
mod scene;
mod simulate;
mod watch;
mod watch_fields;
mod watch_model;
mod watch_status;

use std::path::PathBuf;

use anyhow::Context;
use clap::{Parser, Subcommand};

use ascent::Weights;
pub use runner::Backend;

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
    /// Write a scene definition for an airport: by its code (--icao) from the runway database
    /// that ships with ascent, or from the two thresholds of a runway (--runway).
    Scene(scene::Args),
    /// Convert a geodetic track CSV (time_s,id,lat,lon,alt_ft) to a scene file.
    Convert(convert::Args),
    /// List the GPU adapters wgpu finds, with the limits the engine plans for.
    Info(info::Args),
    /// Describe a model: its shape, the real fields it trained at, its training provenance.
    Model(model::Args),
    /// Forecasts and conflict alerts every second from a live ADS-B feed (SBS-1, aircraft.json).
    Watch(Box<watch::Args>),
    /// Time `predict` (upload, forward, readback) per batch size on the GPU engine or the CPU.
    Bench(bench::Args),
    /// Write the man pages and shell completions (for the Debian package).
    #[command(hide = true)]
    PackageDocs(package_docs::Args),
}

/// Runs one parsed command line.
pub fn run(cli: Cli) -> anyhow::Result<()> {
    match cli.command {
        Command::Predict(a) => predict::run(a),
        Command::Eval(a) => eval::run(a),
        Command::Simulate(a) => simulate::run(a),
        Command::Convert(a) => convert::run(a),
        Command::Scene(a) => scene::run(a),
        Command::Info(a) => info::run(a),
        Command::Model(a) => model::run(a),
        Command::Bench(a) => bench::run(a),
        Command::Watch(a) => watch::run(*a),
        Command::PackageDocs(a) => package_docs::run(a),
    }
}

/// Which weights a command runs: a file, or one of the models embedded in the binary.
#[derive(clap::Args, Debug, Clone)]
pub struct ModelArgs {
    /// Weights file (safetensors); default: the embedded model of --model.
    #[arg(long, conflicts_with = "model")]
    pub weights: Option<PathBuf>,
    /// Embedded model: h11-k5 (default; 11 s at 1 Hz, K = 5), h16-k5 (16 s at 0.2 Hz, 24 × 5 s
    /// ahead) and h40-k20 (40 s at 1 Hz, K = 20), the generalists, trained on SIMULATED traffic
    /// at many fields and on real recordings at 19 airports; kbtp-h11-k5, kbtp-h16-k5 and
    /// kbtp-h40-k20 (the same settings), trained on SIMULATED KBTP traffic only.
    #[arg(long, value_name = "NAME")]
    pub model: Option<ascent::weights::Embedded>,
}

impl ModelArgs {
    /// The weights of `--weights FILE` or `--model NAME` (default h11-k5).
    pub fn load(&self) -> anyhow::Result<Weights> {
        match (&self.weights, self.model) {
            (Some(p), _) => Ok(Weights::load(p)?),
            (None, m) => {
                let m = m.unwrap_or(ascent::weights::Embedded::H11K5);
                m.load().with_context(|| {
                    format!(
                        "this build embeds no model `{}` ({}): pass --weights FILE",
                        m.name(),
                        m.file()
                    )
                })
            }
        }
    }

    /// Whether neither flag was given.
    pub fn is_default(&self) -> bool {
        self.weights.is_none() && self.model.is_none()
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
