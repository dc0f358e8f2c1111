//! The one reader of track files that `predict`, `convert`, `eval` and `watch --scene` share:
//! a TrajAir scene file, a geodetic CSV, an SBS-1 log or an aircraft.json snapshot, told apart by
//! extension and content, every geodetic one projected onto a scene through the same
//! [`Collector`].

use std::collections::HashMap;
use std::path::Path;

use crate::config::Scene;
use crate::data::geodetic::{Collector, Converted, Sample, MAX_DISTANCE_KM, MAX_GAP_S};
use crate::data::geodetic_csv;
use crate::data::sbs::{self, Line};
use crate::data::scene_file::SceneFile;
use crate::data::Icao;
use crate::error::{Error, Result};
use crate::files::{read_limited, MAX_TRACK_FILE_BYTES};
use crate::geo::Projection;

/// The formats [`read_tracks`] takes.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
pub enum Format {
    /// `Frame ID x y z [Headwind Crosswind]`, km in the scene frame, 1 frame per second.
    SceneText,
    /// `time_s,id,lat,lon,alt_ft` with a header.
    GeodeticCsv,
    /// SBS-1 (BaseStation) lines, as dump1090 writes on port 30003.
    Sbs,
    /// One `aircraft.json` of dump1090 or readsb.
    AircraftJson,
}

/// The format of `path` from its extension, else from its first line.
pub fn sniff(path: &Path, head: &[u8]) -> Format {
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase);
    match ext.as_deref() {
        Some("csv") => return Format::GeodeticCsv,
        Some("sbs") | Some("basestation") => return Format::Sbs,
        Some("json") => return Format::AircraftJson,
        _ => {}
    }
    let text = String::from_utf8_lossy(&head[..head.len().min(4096)]);
    let first = text
        .lines()
        .find(|l| !l.trim().is_empty())
        .unwrap_or("")
        .trim();
    if first.starts_with('{') {
        Format::AircraftJson
    } else if ["MSG,", "SEL,", "ID,", "AIR,", "STA,", "CLK,"]
        .iter()
        .any(|p| first.starts_with(p))
    {
        Format::Sbs
    } else if geodetic_csv::is_csv(path, first) {
        Format::GeodeticCsv
    } else {
        Format::SceneText
    }
}

/// A track file read onto a scene, with what the reading had to do (for stderr: nothing is
/// dropped silently).
#[derive(Clone, Debug)]
pub struct Tracks {
    pub format: Format,
    pub scene: SceneFile,
    /// One line per thing worth saying: split tracks, malformed lines, samples left out.
    pub notes: Vec<String>,
    /// Aircraft of a geodetic input left without one 1 Hz row: a command that forecasts lists
    /// them among its skipped aircraft.
    pub unrowed: Vec<crate::data::history::Skipped>,
    /// Seconds (the input's own clock: Unix time for SBS-1, the CSV's `time_s`) of frame 0 of a
    /// geodetic input; `None` for a scene file, whose frames have no date.
    pub t0_s: Option<f64>,
}

/// Reads `path` in whichever format it is; geodetic formats onto `scene`, SBS-1 times in a zone
/// `sbs_offset_s` ahead of UTC.
pub fn read_tracks(path: &Path, scene: &Scene, sbs_offset_s: f64) -> Result<Tracks> {
    let bytes = read_limited(path, MAX_TRACK_FILE_BYTES, "track file")?;
    parse_tracks(&bytes, path, scene, sbs_offset_s)
}

/// [`read_tracks`] on bytes already read; `path` names them in errors and, by its extension,
/// helps tell the format.
pub fn parse_tracks(bytes: &[u8], path: &Path, scene: &Scene, sbs_offset_s: f64) -> Result<Tracks> {
    let format = sniff(path, bytes);
    let text = || crate::files::utf8(bytes, path);
    let (converted, mut notes) = match format {
        Format::SceneText => {
            return Ok(Tracks {
                format,
                scene: SceneFile::parse(bytes, path)?,
                notes: Vec::new(),
                unrowed: Vec::new(),
                t0_s: None,
            })
        }
        Format::GeodeticCsv => (geodetic_csv::convert(text()?, path, scene)?, Vec::new()),
        Format::Sbs => sbs_log(text()?, path, scene, sbs_offset_s)?,
        Format::AircraftJson => aircraft_json(bytes, path, scene)?,
    };
    notes.extend(conversion_notes(&converted, path));
    Ok(Tracks {
        format,
        unrowed: converted.unrowed(),
        t0_s: Some(converted.t0_s),
        scene: converted.scene,
        notes,
    })
}

/// What a geodetic conversion did, one line each.
pub fn conversion_notes(c: &Converted, path: &Path) -> Vec<String> {
    let p = path.display();
    let mut notes: Vec<String> = c
        .splits
        .iter()
        .map(|s| {
            format!(
                "{p}: aircraft {} split: no samples between t={} s and t={} s (gap > {MAX_GAP_S} s left empty)",
                s.id, s.from_s, s.to_s
            )
        })
        .collect();
    notes.extend(c.empty_pieces.iter().map(|id| {
        format!("{p}: aircraft {id}: a track piece covers no whole second, no rows written for it")
    }));
    if c.repeated > 0 {
        notes.push(format!(
            "{p}: {} repeated samples dropped (an aircraft at the same time and place as on an earlier line, as a restarted `watch --record` writes)",
            c.repeated
        ));
    }
    notes.push(format!(
        "{p}: {} samples -> {} rows at 1 Hz ({} split tracks), frame 0 = t {} s",
        c.samples,
        c.scene.rows.len(),
        c.splits.len(),
        c.t0_s
    ));
    notes
}

/// Counts of what an SBS-1 or aircraft.json read left out.
#[derive(Default)]
struct LeftOut {
    malformed: usize,
    first_malformed: Option<String>,
    ground: usize,
    no_altitude: usize,
    far: usize,
    repeated: usize,
}

/// What an SBS-1 log has said about one aircraft so far.
struct Heard {
    /// Last altitude: (time s, ft).
    alt: Option<(f64, f64)>,
    on_ground: bool,
    last_position_s: f64,
}

impl LeftOut {
    /// The sample of an airborne position with an altitude near enough, or `None`, counted.
    fn admit(
        &mut self,
        proj: &Projection,
        r: &crate::data::Report,
        on_ground: bool,
        alt_ft: Option<f64>,
        line: usize,
    ) -> Option<Sample> {
        let (Some(icao), Some((lat, lon))) = (r.icao, r.position) else {
            return None;
        };
        if on_ground {
            self.ground += 1;
            return None;
        }
        let Some(alt_ft) = alt_ft else {
            self.no_altitude += 1;
            return None;
        };
        if proj.distance_km(lat, lon) > MAX_DISTANCE_KM {
            self.far += 1;
            return None;
        }
        Some(Sample {
            t: r.time_s,
            id: icao.to_string(),
            lat,
            lon,
            alt_ft,
            line,
        })
    }

    fn notes(&self, path: &Path) -> Vec<String> {
        let p = path.display();
        let mut n = Vec::new();
        if self.malformed > 0 {
            n.push(format!(
                "{p}: {} malformed lines left out (first: {})",
                self.malformed,
                self.first_malformed.as_deref().unwrap_or("")
            ));
        }
        for (count, what) in [
            (self.ground, "positions on the ground"),
            (
                self.no_altitude,
                "positions without an altitude heard in the 10 s before",
            ),
            (self.far, "positions more than 500 km from the scene origin"),
            (
                self.repeated,
                "positions repeating an aircraft's previous time",
            ),
        ] {
            if count > 0 {
                n.push(format!("{p}: {count} {what} left out"));
            }
        }
        n
    }
}

/// Airborne positions of an SBS-1 log, the last altitude heard (≤ 10 s old) filling in where a
/// position message has none. Malformed lines are counted, not fatal (a receiver's log has some).
fn sbs_log(
    text: &str,
    path: &Path,
    scene: &Scene,
    offset_s: f64,
) -> Result<(Converted, Vec<String>)> {
    let proj = Projection::new(scene);
    let mut c = Collector::new(path, scene);
    let mut left = LeftOut::default();
    let mut state: HashMap<Icao, Heard> = HashMap::new();
    for (i, raw) in text.lines().enumerate() {
        let line = i + 1;
        let r = match sbs::parse_line(raw, offset_s) {
            Ok(Line::Report(r)) => r,
            Ok(Line::Ignored) => continue,
            Err(e) => {
                left.malformed += 1;
                left.first_malformed
                    .get_or_insert(format!("line {line}: {e}"));
                continue;
            }
        };
        let Some(icao) = r.icao else { continue };
        let st = state.entry(icao).or_insert(Heard {
            alt: None,
            on_ground: false,
            last_position_s: f64::NEG_INFINITY,
        });
        if let Some(a) = r.alt_ft {
            st.alt = Some((r.time_s, a));
        }
        if let Some(g) = r.on_ground {
            st.on_ground = g;
        }
        let alt = match (r.alt_ft, st.alt) {
            (None, Some((t, a))) if (r.time_s - t).abs() <= 10.0 => Some(a),
            (a, _) => a,
        };
        if r.position.is_some() && r.time_s == st.last_position_s {
            left.repeated += 1;
            continue;
        }
        if let Some(s) = left.admit(&proj, &r, st.on_ground, alt, line) {
            st.last_position_s = r.time_s;
            c.push(s)?;
        }
    }
    if c.is_empty() {
        let mut msg = "no airborne position with an altitude in the SBS-1 log".to_string();
        if left.malformed > 0 {
            msg += &format!(" ({} malformed lines)", left.malformed);
        }
        return Err(Error::parse(path, 1, msg));
    }
    Ok((c.finish()?, left.notes(path)))
}

/// The positions of one aircraft.json snapshot (one sample per aircraft: a single file makes no
/// history, but it converts and maps).
fn aircraft_json(bytes: &[u8], path: &Path, scene: &Scene) -> Result<(Converted, Vec<String>)> {
    let snap = crate::data::aircraft_json::parse(bytes).map_err(|e| Error::parse(path, 1, e))?;
    let proj = Projection::new(scene);
    let mut c = Collector::new(path, scene);
    let mut left = LeftOut {
        malformed: snap.malformed.len(),
        first_malformed: snap.malformed.first().cloned(),
        ..LeftOut::default()
    };
    for r in snap.reports {
        if let Some(s) = left.admit(&proj, &r, r.on_ground == Some(true), r.alt_ft, 1) {
            c.push(s)?;
        }
    }
    if c.is_empty() {
        return Err(Error::parse(
            path,
            1,
            "no airborne aircraft with a position and an altitude",
        ));
    }
    Ok((c.finish()?, left.notes(path)))
}
