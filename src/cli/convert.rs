//! `ascent convert`: geodetic track CSV (`time_s,id,lat,lon,alt_ft`) to a TrajAir scene file in
//! the scene frame of the model config.

use std::path::{Path, PathBuf};

use ascent::data::geodetic_csv::{self, Converted};
use ascent::data::scene_writer::push_row;
use ascent::data::SceneFile;
use ascent::Scene;

#[derive(clap::Args, Debug)]
pub struct Args {
    /// Weights file whose config names the scene frame; default: the embedded weights, or KBTP.
    #[arg(long)]
    weights: Option<PathBuf>,
    /// Write here instead of standard output.
    #[arg(long)]
    out: Option<PathBuf>,
    /// CSV with header; columns time_s, id, lat, lon, alt_ft in any order, others ignored.
    input: PathBuf,
}

/// The scene frame for conversions: the weights' config, else KBTP.
fn scene_of(weights: Option<&PathBuf>) -> anyhow::Result<Scene> {
    match weights {
        Some(_) => Ok(super::load_weights(weights)?.config.scene),
        None => Ok(ascent::weights::embedded().map_or_else(Scene::kbtp, |w| w.config.scene)),
    }
}

/// Reports what a conversion did on stderr: nothing is dropped silently.
fn report(c: &Converted, path: &Path) {
    for s in &c.splits {
        eprintln!(
            "{}: aircraft {} split: no samples between t={} s and t={} s (gap > {} s left empty)",
            path.display(),
            s.id,
            s.from_s,
            s.to_s,
            geodetic_csv::MAX_GAP_S
        );
    }
    for id in &c.empty_pieces {
        eprintln!(
            "{}: aircraft {id}: a track piece covers no whole second, no rows written for it",
            path.display()
        );
    }
    eprintln!(
        "{}: {} samples -> {} rows at 1 Hz ({} split tracks), frame 0 = t {} s",
        path.display(),
        c.samples,
        c.scene.rows.len(),
        c.splits.len(),
        c.t0_s
    );
}

/// Reads `path` as a scene file, or converts it first when it is a geodetic CSV.
pub fn read_track_file(path: &Path, scene: &Scene) -> anyhow::Result<SceneFile> {
    let head =
        ascent::files::read_limited(path, ascent::files::MAX_TRACK_FILE_BYTES, "track file")?;
    let first = String::from_utf8_lossy(&head[..head.len().min(512)])
        .lines()
        .next()
        .unwrap_or("")
        .to_string();
    if geodetic_csv::is_csv(path, &first) {
        let text = std::str::from_utf8(&head).map_err(|_| ascent::Error::Parse {
            path: path.into(),
            line: 1,
            msg: "not UTF-8 text".into(),
        })?;
        let c = geodetic_csv::convert(text, path, scene)?;
        report(&c, path);
        Ok(c.scene)
    } else {
        Ok(SceneFile::parse(&head, path)?)
    }
}

pub fn run(a: Args) -> anyhow::Result<()> {
    let scene = scene_of(a.weights.as_ref())?;
    let c = geodetic_csv::read(&a.input, &scene)?;
    report(&c, &a.input);
    let mut text = String::new();
    for r in &c.scene.rows {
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
