//! The input flags that `predict`, `convert` and `eval` share, over the one track reader of the
//! data layer (`ascent::data::input`).

use std::path::{Path, PathBuf};

use anyhow::Context;
use ascent::data::input::{read_tracks, Tracks};
use ascent::data::scene_json;
use ascent::data::time::parse_offset;
use ascent::Scene;

#[derive(clap::Args, Debug, Clone)]
pub struct InputArgs {
    /// Scene definition (JSON) to project geodetic input onto; default: the weights' scene.
    #[arg(long)]
    scene: Option<PathBuf>,
    /// Time zone of SBS-1 date and time fields: UTC, or a fixed offset like +02:00.
    #[arg(long, default_value = "UTC", allow_hyphen_values = true)]
    sbs_timezone: String,
}

impl InputArgs {
    /// The scene to read onto: `--scene`, else `model`'s. With `fields` (the real fields a
    /// model was trained at; `None` for a baseline, which was trained nowhere), a warning when
    /// `--scene` is neither `model` nor one of them.
    pub fn scene(&self, model: &Scene, fields: Option<&[Scene]>) -> anyhow::Result<Scene> {
        let Some(p) = &self.scene else {
            return Ok(model.clone());
        };
        let s = scene_json::read(p)?;
        if let Some(w) = fields.and_then(|f| ascent::weights::fields::mismatch(&s, model, f)) {
            eprintln!("warning: {w}");
        }
        Ok(s)
    }

    /// The `--scene` file, if one is named.
    pub fn scene_path(&self) -> Option<&Path> {
        self.scene.as_deref()
    }

    /// How far `--sbs-timezone` is ahead of UTC, s.
    pub fn sbs_offset_s(&self) -> anyhow::Result<f64> {
        parse_offset(&self.sbs_timezone).with_context(|| {
            format!(
                "--sbs-timezone `{}`: use UTC or an offset like +02:00",
                self.sbs_timezone
            )
        })
    }

    /// Reads `path` (any track format) onto `scene`, saying on stderr what the reading did.
    pub fn read(&self, path: &Path, scene: &Scene) -> anyhow::Result<Tracks> {
        let t = read_tracks(path, scene, self.sbs_offset_s()?)?;
        for n in &t.notes {
            eprintln!("{n}");
        }
        Ok(t)
    }
}
