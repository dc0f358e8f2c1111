//! One field of a region, and where fields come from: a folder of scene files (`watch --fields
//! DIR`, one field each, read again when the folder changes) or ICAO codes looked up in the
//! runway database (`watch --icao A,B`).
//!
//! A field file is what `ascent scene` writes, with two optional keys of its own:
//! `"weights"` (a safetensors file, relative to the field file; default: the watch's model) and
//! `"radius_km"` (default: `--radius-km`).

use std::path::{Path, PathBuf};

use crate::config::Scene;
use crate::data::envelope::MAX_RADIUS_KM;
use crate::data::scene_json::{self, SceneDef};
use crate::error::{Error, Result};

/// The most fields one watch serves (docs/LIMITS.md).
pub const MAX_FIELDS: usize = 2000;
/// The most entries a `--fields` folder may hold, files or not (a folder of a million files is
/// refused before it is listed whole).
pub const MAX_DIR_ENTRIES: usize = 10_000;

/// One field: its frame, the disk it serves and the model that forecasts its aircraft.
#[derive(Clone, Debug, PartialEq)]
pub struct Field {
    /// The scene's name: what outputs call the field.
    pub name: String,
    pub scene: Scene,
    /// Aircraft farther than this from the origin are not this field's, km.
    pub radius_km: f64,
    /// Index of its model among the watch's models.
    pub model: usize,
    /// Where it came from (a file, a code), for messages.
    pub source: String,
}

impl Field {
    pub fn validate(&self) -> Result<()> {
        self.scene
            .validate()
            .map_err(|e| Error::Config(format!("{}: {e}", self.source)))?;
        if !(self.radius_km >= 0.1 && self.radius_km <= MAX_RADIUS_KM) {
            return Err(Error::Config(format!(
                "{}: radius {} km must be within 0.1 to {MAX_RADIUS_KM} km",
                self.source, self.radius_km
            )));
        }
        Ok(())
    }
}

/// A field as read, before its model is resolved.
#[derive(Clone, Debug, PartialEq)]
pub struct FieldSpec {
    pub scene: Scene,
    pub radius_km: Option<f64>,
    /// The weights file it names, resolved against the field file's folder.
    pub weights: Option<PathBuf>,
    pub source: String,
}

/// A field file: a scene definition and the two keys of the region.
#[derive(serde::Deserialize)]
struct FieldFile {
    #[serde(flatten)]
    def: SceneDef,
    #[serde(default)]
    weights: Option<String>,
    #[serde(default)]
    radius_km: Option<f64>,
}

/// Reads one field file.
pub fn read_file(path: &Path) -> Result<FieldSpec> {
    let bytes = crate::files::read_limited(path, scene_json::MAX_BYTES, "field file")?;
    let f: FieldFile = serde_json::from_slice(&bytes)
        .map_err(|e| Error::parse(path, e.line(), format!("not a field file: {e}")))?;
    scene_json::check_def(&f.def).map_err(|e| Error::Config(format!("{}: {e}", path.display())))?;
    let weights = match f.weights {
        Some(w) if w.is_empty() || w.len() > 4096 => {
            return Err(Error::Config(format!(
                "{}: \"weights\" must name a file (1 to 4,096 characters)",
                path.display()
            )))
        }
        Some(w) => Some(path.parent().unwrap_or(Path::new(".")).join(w)),
        None => None,
    };
    Ok(FieldSpec {
        scene: f.def.frame,
        radius_km: f.radius_km,
        weights,
        source: path.display().to_string(),
    })
}

/// The `*.json` files of `dir`, in name order (at most [`MAX_FIELDS`]; other files are
/// ignored, as an editor's temporary files are).
pub fn list_dir(dir: &Path) -> Result<Vec<PathBuf>> {
    let entries = std::fs::read_dir(dir).map_err(|e| Error::io(dir, e))?;
    let mut files = Vec::new();
    for (n, e) in entries.enumerate() {
        if n >= MAX_DIR_ENTRIES {
            return Err(Error::Config(format!(
                "{}: more than {MAX_DIR_ENTRIES} entries; a field folder holds at most {MAX_FIELDS} field files (docs/LIMITS.md)",
                dir.display()
            )));
        }
        let p = e.map_err(|e| Error::io(dir, e))?.path();
        let name = p.file_name().and_then(|n| n.to_str()).unwrap_or("");
        if name.ends_with(".json") && !name.starts_with('.') && p.is_file() {
            files.push(p);
        }
    }
    if files.len() > MAX_FIELDS {
        return Err(Error::Config(format!(
            "{}: {} field files; a watch serves at most {MAX_FIELDS} (docs/LIMITS.md)",
            dir.display(),
            files.len()
        )));
    }
    files.sort();
    Ok(files)
}

/// Every field file of `dir` ([`list_dir`]), read.
pub fn read_dir(dir: &Path) -> Result<Vec<FieldSpec>> {
    let files = list_dir(dir)?;
    if files.is_empty() {
        return Err(Error::Config(format!(
            "{}: no field files (*.json, as `ascent scene` writes them)",
            dir.display()
        )));
    }
    files.iter().map(|p| read_file(p)).collect()
}

/// The fields of comma-separated ICAO codes, each on its longest runway in the runway
/// database.
pub fn from_codes(codes: &str) -> Result<Vec<FieldSpec>> {
    let db =
        crate::data::runways::Database::embedded().map_err(|e| Error::Config(e.to_string()))?;
    let codes: Vec<&str> = codes.split(',').map(str::trim).collect();
    if codes.len() > MAX_FIELDS {
        return Err(Error::Config(format!(
            "--icao: {} codes; a watch serves at most {MAX_FIELDS} (docs/LIMITS.md)",
            codes.len()
        )));
    }
    codes
        .iter()
        .map(|code| {
            let field = db
                .field(code)
                .map_err(|e| Error::Config(format!("--icao: {e}")))?;
            let r = field.longest();
            let def = scene_json::from_runway(
                &field.code,
                r.thresholds[0],
                r.thresholds[1],
                field.elevation_ft,
            )
            .map_err(|e| Error::Config(format!("--icao {}: {e}", field.code)))?;
            Ok(FieldSpec {
                scene: def.frame,
                radius_km: None,
                weights: None,
                source: format!("--icao {} (runway {})", field.code, r.id()),
            })
        })
        .collect()
}
