//! Geodetic samples (time, id, latitude, longitude, altitude) onto a scene file: what every
//! geodetic input (the track CSV, an SBS-1 log, aircraft.json snapshots) shares.
//!
//! Each sample is checked against the limits of docs/LIMITS.md as it arrives ([`Collector::push`]),
//! projected onto the scene frame ([`crate::geo`]), and each aircraft's samples are resampled to
//! whole seconds by linear interpolation between neighbouring samples at most [`MAX_GAP_S`] apart
//! ([`Collector::finish`]). A longer gap splits the track: the aircraft keeps its id, the frames of
//! the gap stay empty, and the split is reported. Frame 0 is the first whole second at or after
//! the earliest sample.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use crate::config::Scene;
use crate::data::scene_file::{Row, SceneFile};
use crate::error::{Error, Result};
use crate::geo::Projection;

/// Longest gap between two samples that is interpolated across, seconds.
pub const MAX_GAP_S: f64 = 10.0;

/// A gap longer than [`MAX_GAP_S`] in one aircraft's track.
#[derive(Clone, Debug, PartialEq)]
pub struct Split {
    pub id: String,
    /// Times of the samples on either side of the gap, seconds (as in the CSV).
    pub from_s: f64,
    pub to_s: f64,
}

/// The converted file and what the conversion had to do.
#[derive(Clone, Debug)]
pub struct Converted {
    pub scene: SceneFile,
    /// Seconds (CSV time) of frame 0.
    pub t0_s: f64,
    pub splits: Vec<Split>,
    /// Track pieces that cover no whole second (a lone sample between two long gaps), by id.
    pub empty_pieces: Vec<String>,
    /// Samples read.
    pub samples: usize,
    /// Aircraft with samples but not one row at 1 Hz (every piece covers no whole second), with
    /// the line of their last sample: nothing can be forecast for them, and they must not vanish.
    pub no_rows: Vec<(String, usize)>,
    /// Samples dropped as repeats: the same aircraft, time and position as an earlier line (a
    /// restarted `watch --record`, a log replayed twice into one recording).
    pub repeated: usize,
}

impl Converted {
    /// The aircraft of [`Converted::no_rows`] as skipped ones, with the reason.
    pub fn unrowed(&self) -> Vec<crate::data::history::Skipped> {
        self.no_rows
            .iter()
            .map(|(id, line)| crate::data::history::Skipped {
                id: id.clone(),
                reason: format!(
                    "its samples cover no whole second (a lone sample, or samples all within the same second, between gaps of over {MAX_GAP_S} s): no 1 Hz track to forecast from"
                ),
                line: Some(*line),
            })
            .collect()
    }
}

/// The largest |time| a geodetic sample may have: 1e10 s from its epoch (Unix times until the
/// year 2286 fit; far below 2^53 s, where the resampler's one-second step would stop moving).
pub const MAX_TIME_S: f64 = 1e10;

/// The longest aircraft id, bytes.
pub const MAX_ID_BYTES: usize = 64;
/// The largest |alt_ft|: 100,000 ft (above any aircraft this model is for, and far from where
/// the scene frame's z would lose precision).
pub const MAX_ALT_FT: f64 = 100_000.0;
/// The farthest a sample may be from the scene origin, km (straight-line distance).
pub const MAX_DISTANCE_KM: f64 = 500.0;
/// The most 1 Hz rows one conversion writes (about what a scene file at its size limit holds):
/// resampling makes up to ten rows per sample, so the sample count alone does not bound this.
pub const MAX_ROWS: usize = 30_000_000;

/// One geodetic sample of one aircraft.
#[derive(Clone, Debug, PartialEq)]
pub struct Sample {
    /// Seconds (the input's clock).
    pub t: f64,
    pub id: String,
    pub lat: f64,
    pub lon: f64,
    pub alt_ft: f64,
    /// The line of the input it came from.
    pub line: usize,
}

/// Checks, projects and gathers samples, then resamples them to 1 Hz.
pub struct Collector {
    path: PathBuf,
    scene: Scene,
    proj: Projection,
    tracks: BTreeMap<String, Vec<(f64, [f64; 3], usize)>>,
    samples: usize,
}

impl Collector {
    /// A collector for input `path` (named in errors) onto `scene`'s frame.
    pub fn new(path: &Path, scene: &Scene) -> Collector {
        Collector {
            path: path.to_path_buf(),
            scene: scene.clone(),
            proj: Projection::new(scene),
            tracks: BTreeMap::new(),
            samples: 0,
        }
    }

    /// Samples taken so far.
    pub fn len(&self) -> usize {
        self.samples
    }

    pub fn is_empty(&self) -> bool {
        self.samples == 0
    }

    /// Checks one sample against the limits and keeps it; an error names the line.
    pub fn push(&mut self, s: Sample) -> Result<()> {
        let (path, line) = (&self.path, s.line);
        let bad = |msg: String| Err(Error::parse(path, line, msg));
        if !(s.t.is_finite() && s.t.abs() <= MAX_TIME_S) {
            // Resampling steps one second at a time; past 2^53 a step no longer moves the clock.
            return bad(format!(
                "time {} is outside ±{MAX_TIME_S:e} s (docs/LIMITS.md)",
                s.t
            ));
        }
        if s.id.is_empty() || s.id.contains(char::is_whitespace) || s.id.len() > MAX_ID_BYTES {
            return bad(format!(
                "id `{}` must be 1 to {MAX_ID_BYTES} bytes without spaces (scene files separate fields by spaces)",
                s.id.chars().take(80).collect::<String>()
            ));
        }
        if !(s.lat.abs() <= 90.0 && s.lon.abs() <= 180.0) {
            return bad(format!("lat {}, lon {} out of range", s.lat, s.lon));
        }
        if s.alt_ft.is_nan() || s.alt_ft.abs() > MAX_ALT_FT {
            return bad(format!(
                "alt_ft {} is outside ±{MAX_ALT_FT} ft (docs/LIMITS.md)",
                s.alt_ft
            ));
        }
        let far = self.proj.distance_km(s.lat, s.lon);
        if far > MAX_DISTANCE_KM {
            // The flat scene frame would put such a point somewhere it is not (the other side
            // of the Earth lands a few tens of km from the origin).
            return bad(format!(
                "lat {}, lon {} is {far:.0} km from the scene origin ({}, {}); points more than {MAX_DISTANCE_KM} km away are refused (docs/LIMITS.md): use a scene near the data",
                s.lat, s.lon, self.scene.origin_lat_deg, self.scene.origin_lon_deg
            ));
        }
        let p = self.proj.to_scene(s.lat, s.lon, s.alt_ft);
        self.tracks.entry(s.id).or_default().push((s.t, p, s.line));
        self.samples += 1;
        Ok(())
    }

    /// Resamples every aircraft to whole seconds.
    pub fn finish(self) -> Result<Converted> {
        let (path, tracks, samples) = (self.path.as_path(), self.tracks, self.samples);
        if samples == 0 {
            return Err(Error::parse(path, 1, "no samples: nothing to convert"));
        }
        let t0 = tracks
            .values()
            .flatten()
            .map(|s| s.0)
            .fold(f64::INFINITY, f64::min)
            .ceil();
        let mut rows = Vec::new();
        let mut splits = Vec::new();
        let mut empty_pieces = Vec::new();
        let mut repeated = 0;
        let mut no_rows = Vec::new();
        for (id, mut track) in tracks {
            track.sort_by(|a, b| a.0.total_cmp(&b.0));
            let n = track.len();
            track.dedup_by(|b, a| a.0 == b.0 && a.1 == b.1);
            repeated += n - track.len();
            if let Some(w) = track.windows(2).find(|w| w[0].0 == w[1].0) {
                return Err(Error::parse(
                    path,
                    w[1].2,
                    format!(
                        "aircraft {id} has two samples at time {} (also line {})",
                        w[1].0, w[0].2
                    ),
                ));
            }
            let mut pieces: Vec<&[(f64, [f64; 3], usize)]> = Vec::new();
            let mut start = 0;
            for i in 1..=track.len() {
                if i == track.len() || track[i].0 - track[i - 1].0 > MAX_GAP_S {
                    pieces.push(&track[start..i]);
                    if i < track.len() {
                        splits.push(Split {
                            id: id.clone(),
                            from_s: track[i - 1].0,
                            to_s: track[i].0,
                        });
                    }
                    start = i;
                }
            }
            let rows_before = rows.len();
            let last_line = track.last().map_or(0, |s| s.2);
            for piece in pieces {
                let before = rows.len();
                resample(piece, t0, &id, &mut rows, path)?;
                if rows.len() == before {
                    empty_pieces.push(id.clone());
                }
            }
            if rows.len() == rows_before {
                no_rows.push((id.clone(), last_line));
            }
        }
        rows.sort_by(|a, b| a.frame.cmp(&b.frame).then_with(|| a.id.cmp(&b.id)));
        Ok(Converted {
            scene: SceneFile {
                path: path.to_path_buf(),
                rows,
            },
            t0_s: t0,
            splits,
            empty_pieces,
            samples,
            repeated,
            no_rows,
        })
    }
}

/// Linear interpolation of one gap-free piece at every whole second it covers.
fn resample(
    piece: &[(f64, [f64; 3], usize)],
    t0: f64,
    id: &str,
    rows: &mut Vec<Row>,
    path: &Path,
) -> Result<()> {
    let (Some(first), Some(last)) = (piece.first(), piece.last()) else {
        return Ok(());
    };
    let mut k = 0;
    let mut t = first.0.ceil();
    while t <= last.0 {
        while k + 1 < piece.len() && piece[k + 1].0 < t {
            k += 1;
        }
        let (a, b) = (&piece[k], &piece[(k + 1).min(piece.len() - 1)]);
        let w = if b.0 > a.0 {
            ((t - a.0) / (b.0 - a.0)).clamp(0.0, 1.0)
        } else {
            0.0
        };
        let pos = [0, 1, 2].map(|c| a.1[c] + w * (b.1[c] - a.1[c]));
        if rows.len() == MAX_ROWS {
            return Err(Error::parse(
                path,
                a.2,
                format!("the conversion would write more than {MAX_ROWS} rows at 1 Hz (docs/LIMITS.md): split the file"),
            ));
        }
        rows.push(Row {
            frame: (t - t0) as i64,
            id: id.to_string(),
            pos,
            wind: Some([0.0, 0.0]),
            line: a.2,
        });
        t += 1.0;
    }
    Ok(())
}
