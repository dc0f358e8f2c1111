//! `ascent convert`: any geodetic track file (CSV `time_s,id,lat,lon,alt_ft`, an SBS-1 log, an
//! aircraft.json) to a TrajAir scene file in the scene frame of the model config or `--scene`.

use std::path::PathBuf;

use ascent::data::scene_writer::push_row;
use ascent::Scene;

#[derive(clap::Args, Debug)]
pub struct Args {
    /// Weights file whose config names the scene frame; default: the embedded weights, or KBTP.
    #[arg(long)]
    weights: Option<PathBuf>,
    #[command(flatten)]
    input_args: super::input::InputArgs,
    /// Write here instead of standard output.
    #[arg(long)]
    out: Option<PathBuf>,
    /// CSV with header (columns time_s, id, lat, lon, alt_ft in any order, others ignored), an
    /// SBS-1 log or an aircraft.json.
    input: PathBuf,
}

/// The scene frame for conversions and the real fields of the model: the weights', else the
/// embedded default's, else KBTP's.
fn scene_of(weights: Option<&PathBuf>) -> anyhow::Result<(Scene, Vec<Scene>)> {
    let w = match weights {
        Some(_) => Some(super::load_weights(weights)?),
        None => ascent::weights::embedded(),
    };
    Ok(w.map_or_else(
        || (Scene::kbtp(), Vec::new()),
        |w| (w.config.scene, w.fields),
    ))
}

pub fn run(a: Args) -> anyhow::Result<()> {
    let (model, fields) = scene_of(a.weights.as_ref())?;
    let scene = a.input_args.scene(&model, Some(&fields))?;
    let t = a.input_args.read(&a.input, &scene)?;
    anyhow::ensure!(
        t.format != ascent::data::input::Format::SceneText,
        "{} is already a scene file (convert takes a geodetic CSV, an SBS-1 log or an aircraft.json)",
        a.input.display()
    );
    let mut text = String::new();
    for r in &t.scene.rows {
        push_row(
            &mut text,
            r.frame,
            &r.id,
            r.pos,
            r.wind.unwrap_or([0.0, 0.0]),
        );
    }
    match &a.out {
        Some(p) => ascent::files::write_atomically(p, text.as_bytes())?,
        None => print!("{text}"),
    }
    Ok(())
}
