//! `ascent predict`: forecasts for every aircraft of a scene file at one frame.

use std::path::PathBuf;

use ascent::data::select_histories_in;
use ascent::output;

/// Output format of `predict`.
#[derive(clap::ValueEnum, Clone, Copy, Debug)]
pub enum Format {
    Json,
    Csv,
    /// A GeoJSON FeatureCollection: each aircraft's track and forecast modes, and conflict alerts.
    Geojson,
}

#[derive(clap::Args, Debug)]
pub struct Args {
    #[command(flatten)]
    model: super::ModelArgs,
    /// Frame to predict from (default: the file's last frame).
    #[arg(long, allow_negative_numbers = true)]
    frame: Option<i64>,
    #[arg(long, value_enum, default_value = "json")]
    format: Format,
    /// Where the forward pass runs.
    #[arg(long, value_enum, default_value = "auto")]
    backend: super::Backend,
    /// CPU backend: worker threads (default: every core; at most 256).
    #[arg(long)]
    threads: Option<usize>,
    #[command(flatten)]
    envelope: super::envelope::EnvelopeArgs,
    #[command(flatten)]
    input_args: super::input::InputArgs,
    /// Write here instead of standard output (atomically: no partial file on error).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Track file: a TrajAir scene file (`Frame ID x y z [Headwind Crosswind]`, km, 1 frame per
    /// second), a geodetic CSV (`time_s,id,lat,lon,alt_ft`), an SBS-1 log or an aircraft.json.
    input: PathBuf,
}

pub fn run(a: Args) -> anyhow::Result<()> {
    let envelope = a.envelope.envelope()?;
    let weights = a.model.load()?;
    let frame = a
        .input_args
        .scene(&weights.config.scene, Some(&weights.fields))?;
    let tracks = a.input_args.read(&a.input, &frame)?;
    let mut selection = select_histories_in(&tracks.scene, &weights.config, a.frame, &envelope)?;
    // Aircraft the 1 Hz resampling left without a row are not in the scene: say why here too.
    selection.skipped.extend(tracks.unrowed);
    selection.skipped.sort_by(|a, b| a.id.cmp(&b.id));
    let histories: Vec<_> = selection.aircraft.iter().map(|(_, h)| h.clone()).collect();
    let opts = ascent::PredictorOptions {
        cpu: ascent::native::CpuOptions {
            threads: a.threads,
            ..Default::default()
        },
        // `auto` times its candidates on this command's own batch.
        auto: ascent::predictor::AutoOptions {
            batch: histories.len(),
            ..Default::default()
        },
        ..Default::default()
    };
    let mut runner = super::runner::open(&weights, a.backend, &opts)?;
    let predictions = super::runner::predict(&mut runner, a.backend, &weights, &opts, &histories)?;
    let (selection, predictions) = output::without_non_finite(selection, predictions);
    let ran = runner.describe();
    let text = match a.format {
        Format::Json => {
            let v = output::to_json(&weights.config, &selection, &predictions, &ran);
            output::to_pretty_json(&v) + "\n"
        }
        Format::Csv => output::to_csv(&selection, &predictions),
        Format::Geojson => {
            let now: Vec<[f32; 3]> = selection
                .aircraft
                .iter()
                .map(|(_, h)| h.points.last().copied().unwrap_or_default())
                .collect();
            let alerts = ascent::conflict::probe(&now, &predictions, &Default::default())?;
            let map: Vec<output::geojson::MapAircraft> = selection
                .aircraft
                .iter()
                .map(|(id, h)| output::geojson::MapAircraft {
                    id,
                    callsign: None,
                    velocity: None,
                    history: &h.points,
                    field: None,
                })
                .collect();
            let proj = ascent::geo::Projection::new(&frame);
            let v = output::feature_collection(&proj, &map, &predictions, &alerts, None);
            serde_json::to_string(&v)? + "\n"
        }
    };
    for s in &selection.skipped {
        match s.line {
            Some(line) => eprintln!(
                "skipped aircraft {} ({}:{line}): {}",
                s.id,
                a.input.display(),
                s.reason
            ),
            None => eprintln!("skipped aircraft {}: {}", s.id, s.reason),
        }
    }
    eprintln!(
        "predicted {} aircraft at frame {} on {ran} ({} skipped)",
        selection.aircraft.len(),
        selection.frame,
        selection.skipped.len()
    );
    match &a.out {
        Some(path) => ascent::files::write_atomically(path, text.as_bytes())?,
        None => print!("{text}"),
    }
    Ok(())
}
