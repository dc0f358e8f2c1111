//! `evaluate`: what `ascent eval --json` reports (minADE_K / minFDE_K, km, with the window
//! protocol of docs/DATA.md), over a data directory, one track file, or DataFrame rows.
//!
//! The scoring loop is the command's (`ascent::scoring`): windows stream from each file into
//! batches of `batch` aircraft, aircraft-windows with a point outside the envelope are left out
//! and counted, and each batch is one forward pass.

use std::path::PathBuf;

use serde_json::Value;

use ascent::data::dataset::scene_files;
use ascent::data::input::read_tracks;
use ascent::data::scene_file::SceneFile;
use ascent::data::windows::for_each_window;
use ascent::data::Envelope;
use ascent::metrics::Protocol;
use ascent::scoring::{constant_velocity_for, window_of, Scorer};
use ascent::{Config, History, Predictions, Scene, Weights};

use crate::errors::{Failure, Result};
use crate::predictor::Engine;

/// The most aircraft one forward pass of `evaluate` takes (as `ascent eval --batch`).
pub use ascent::scoring::MAX_BATCH;

/// Where the tracks come from.
pub enum Data {
    /// A data set folder (every `*.txt` below it) or one track file of any format.
    Path(PathBuf),
    /// Rows already converted.
    Rows(SceneFile),
}

/// The options of `evaluate`, as `ascent eval` takes them.
pub struct Options {
    pub protocol: Protocol,
    pub calibration: bool,
    pub stride: usize,
    pub batch: usize,
    pub envelope: Envelope,
    /// Score only this many of the most probable modes (`ascent eval --top-k`).
    pub top_k: Option<usize>,
}

/// Scores the model (`model`: its engine and weights, with `label` naming it) or, without one,
/// the constant-velocity baseline, on `data` projected onto `scene`. The JSON of
/// `ascent eval --json`.
pub fn evaluate(
    model: Option<(&mut Engine, &Weights, &str)>,
    data: &Data,
    scene: &Scene,
    o: &Options,
) -> Result<Value> {
    let config = model
        .as_ref()
        .map_or_else(Config::default, |(_, w, _)| w.config.clone());
    let spec = window_of(&config, o.stride)?;
    if !(1..=MAX_BATCH).contains(&o.batch) {
        return Err(Failure::Value(format!(
            "batch={}: it must be between 1 and {MAX_BATCH} (docs/LIMITS.md)",
            o.batch
        )));
    }
    let k = model.as_ref().map_or(1, |(_, w, _)| w.config.modes);
    let (label, backend) = match &model {
        Some((e, _, label)) => (label.to_string(), e.predictor.describe()),
        None => ("constant velocity".to_string(), "none".to_string()),
    };
    if model.is_none() && o.top_k.is_some() {
        return Err(Failure::Value(
            "top_k: the constant-velocity baseline has one mode; top_k needs a model".into(),
        ));
    }
    let mut scorer = Scorer::new(spec, o.protocol, k, o.envelope, o.batch, o.calibration)?;
    if let Some(n) = o.top_k {
        scorer = scorer.top_modes(n)?;
    }
    let mut model = model.map(|(e, w, _)| (e, w));
    let mut cv = constant_velocity_for::<Failure>(spec);
    let mut forward = |h: &[History]| -> Result<Predictions> {
        match &mut model {
            Some((engine, weights)) => engine.predict(weights, h),
            None => cv(h),
        }
    };
    let (files, name) = match data {
        Data::Path(dir) => {
            let files = scene_files(dir)?;
            for path in &files {
                let rows = read_tracks(path, scene, 0.0)?.scene;
                for_each_window(&rows, &spec, |w| scorer.push(w, &mut forward))?;
            }
            (files.len(), dir.display().to_string())
        }
        Data::Rows(rows) => {
            for_each_window(rows, &spec, |w| scorer.push(w, &mut forward))?;
            (1, crate::tracks::SOURCE.to_string())
        }
    };
    scorer.flush(&mut forward)?;
    let s = scorer.metrics.summary();
    if s.windows == 0 {
        return Err(Failure::Value(format!(
            "no window of {} frames with a complete aircraft in {files} file(s) of {name}",
            spec.span()
        )));
    }
    Ok(scorer.json(&label, &backend, files))
}

/// `protocol="agent"|"scene"`.
pub fn protocol(s: &str) -> Result<Protocol> {
    match s {
        "agent" => Ok(Protocol::Agent),
        "scene" => Ok(Protocol::Scene),
        _ => Err(Failure::Value(format!(
            "protocol `{s}`: use agent or scene"
        ))),
    }
}
