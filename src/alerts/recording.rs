//! A recording read twice: as the feed `watch` would replay (an SBS-1 log as `--sbs-file`
//! replays it; a geodetic CSV or a scene file as its 1 Hz positions, each aircraft under an
//! address of its own) and as the truth its alerts are scored against.

use std::collections::HashMap;
use std::path::Path;

use crate::config::Scene;
use crate::data::input::{parse_tracks, Format};
use crate::data::{Icao, Report};
use crate::error::{Error, Result};
use crate::geo::Projection;
use crate::live::feed::{Feed, FeedStats, SbsFile, Speed, State, MAX_REPLAY_JUMP_S};
use crate::live::tracker::{TWO_PLACES_HOLD_S, TWO_PLACES_JUMPS, TWO_PLACES_WINDOW_S};

use super::truth::Truth;

/// Feed time of frame 0 of a scene file, which has no date: 2026-06-01 12:00 UTC, where
/// `ascent simulate --sbs` starts its logs.
pub const SCENE_EPOCH_S: f64 = 1_780_315_200.0;

/// The most aircraft a recording may hold (docs/LIMITS.md): each needs an address of its own.
pub const MAX_AIRCRAFT: usize = 1 << 20;

/// A recording as a feed and as the truth.
pub struct Recording {
    pub format: Format,
    pub feed: Box<dyn Feed>,
    pub truth: Truth,
    /// The recording's own name of every address the session will see.
    pub names: HashMap<Icao, String>,
    /// What reading it did, one line each (for stderr).
    pub notes: Vec<String>,
}

impl Recording {
    /// Reads `path` (an SBS-1 log, a geodetic CSV or a scene file) onto `scene`. An SBS-1 log
    /// is replayed as `watch --sbs-file` replays it; the other formats as their 1 Hz positions,
    /// each aircraft under an address of its own. The truth is every format's 1 Hz positions
    /// (the reader's: airborne only, resampled, gaps of over 10 s left empty), within
    /// `radius_km` of the scene's origin (what the tracker takes), without the times an
    /// address reports two places at once.
    pub fn open(
        path: &Path,
        scene: &Scene,
        sbs_offset_s: f64,
        radius_km: f64,
        horizontal_km: f64,
        vertical_km: f64,
    ) -> Result<Recording> {
        let bytes =
            crate::files::read_limited(path, crate::files::MAX_TRACK_FILE_BYTES, "track file")?;
        let tracks = parse_tracks(&bytes, path, scene, sbs_offset_s)?;
        if tracks.format == Format::AircraftJson {
            return Err(Error::parse(
                path,
                1,
                "one aircraft.json is one moment: alerts are scored on a recording (an SBS-1 log, a geodetic CSV or a scene file)",
            ));
        }
        let t0 = tracks.t0_s.unwrap_or(SCENE_EPOCH_S);
        let mut ids: Vec<&str> = tracks.scene.rows.iter().map(|r| r.id.as_str()).collect();
        ids.sort_unstable();
        ids.dedup();
        if ids.len() > MAX_AIRCRAFT {
            return Err(Error::parse(
                path,
                1,
                format!(
                    "{} aircraft: at most {MAX_AIRCRAFT} (docs/LIMITS.md)",
                    ids.len()
                ),
            ));
        }
        // An SBS-1 log's ids are its addresses; other files' ids are names, each given an
        // address in sorted order.
        let sbs = tracks.format == Format::Sbs;
        let address: HashMap<&str, Icao> = ids
            .iter()
            .enumerate()
            .map(|(n, &id)| {
                let a = match sbs {
                    true => Icao::parse(id).expect("an SBS-1 log's ids are addresses"),
                    false => Icao(n as u32 + 1),
                };
                (id, a)
            })
            .collect();
        let names: HashMap<Icao, String> = address
            .iter()
            .map(|(&id, &a)| (a, id.to_string()))
            .collect();
        let mut notes = tracks.notes.clone();
        let two = two_places(
            tracks.format,
            &bytes,
            &tracks.scene,
            scene,
            sbs_offset_s,
            t0,
        );
        let mut ids_two: Vec<&String> = two.keys().collect();
        ids_two.sort_unstable();
        for id in ids_two {
            let hidden: f64 = two[id].masks.iter().map(|m| m.1 - m.0).sum();
            notes.push(format!(
                "{}: aircraft {id} reports two places at once (3 positions too far to be flown within 60 s): {hidden:.0} s of it left out of the truth, as the tracker hides it",
                path.display()
            ));
        }
        let t0_whole = t0.round() as i64;
        let mut beyond = 0usize;
        let samples: Vec<(Icao, i64, [f64; 3])> = tracks
            .scene
            .rows
            .iter()
            .filter(|r| {
                let t = t0_whole + r.frame;
                !two.get(&r.id).is_some_and(|j| j.hidden(t as f64))
            })
            .filter(|r| {
                // What the tracker never takes is not in the truth either.
                let inside = r.pos[0].hypot(r.pos[1]) <= radius_km;
                beyond += usize::from(!inside);
                inside
            })
            .map(|r| (address[r.id.as_str()], t0_whole + r.frame, r.pos))
            .collect();
        if beyond > 0 {
            notes.push(format!(
                "{}: {beyond} positions beyond the tracker's {radius_km} km left out of the truth",
                path.display()
            ));
        }
        let truth = Truth::new(&samples, horizontal_km, vertical_km)?;
        let feed: Box<dyn Feed> = if sbs {
            Box::new(SbsFile::from_reader(
                path.to_path_buf(),
                Box::new(std::io::Cursor::new(bytes)),
                sbs_offset_s,
                Speed::Max,
            ))
        } else {
            let proj = Projection::new(scene);
            let mut reports: Vec<Report> = tracks
                .scene
                .rows
                .iter()
                .map(|r| {
                    let (lat, lon, alt_ft) = proj.to_geodetic(r.pos);
                    Report {
                        icao: Some(address[r.id.as_str()]),
                        time_s: t0 + r.frame as f64,
                        position: Some((lat, lon)),
                        alt_ft: Some(alt_ft),
                        ..Report::default()
                    }
                })
                .collect();
            reports.sort_by(|a, b| a.time_s.total_cmp(&b.time_s).then(a.icao.cmp(&b.icao)));
            Box::new(Reports::new(reports))
        };
        Ok(Recording {
            format: tracks.format,
            feed,
            truth,
            names,
            notes,
        })
    }
}

/// Reports in time order, replayed as fast as they are read; a gap of over
/// [`MAX_REPLAY_JUMP_S`] re-anchors the replay as `watch --sbs-file` does (the session starts
/// afresh after it instead of stepping through the gap a second at a time).
pub struct Reports {
    reports: std::vec::IntoIter<Report>,
    pending: Option<Report>,
    last_s: Option<f64>,
    stats: FeedStats,
}

impl Reports {
    pub fn new(reports: Vec<Report>) -> Reports {
        Reports {
            reports: reports.into_iter(),
            pending: None,
            last_s: None,
            stats: FeedStats::default(),
        }
    }
}

impl Feed for Reports {
    fn start_s(&mut self) -> Result<f64> {
        self.pending = self.reports.next();
        self.last_s = self.pending.as_ref().map(|r| r.time_s);
        self.pending
            .as_ref()
            .map(|r| r.time_s)
            .ok_or_else(|| Error::Config("a recording without a position".into()))
    }

    fn read_until(&mut self, until_s: f64, sink: &mut dyn FnMut(Report)) -> Result<State> {
        while let Some(r) = self.pending.take().or_else(|| self.reports.next()) {
            if let Some(from_s) = self.last_s.filter(|&l| r.time_s - l > MAX_REPLAY_JUMP_S) {
                let to_s = r.time_s;
                self.last_s = Some(to_s);
                self.pending = Some(r);
                self.stats.jumps += 1;
                self.stats.last_jump = Some(format!(
                    "the recording has no position for {:.0} s; the replay re-anchors at {to_s} s",
                    to_s - from_s
                ));
                return Ok(State::Jumped {
                    from_s,
                    to_s,
                    line: self.stats.messages,
                });
            }
            if r.time_s > until_s {
                self.pending = Some(r);
                return Ok(State::Open);
            }
            self.last_s = Some(r.time_s);
            self.stats.messages += 1;
            sink(r);
        }
        Ok(State::Ended)
    }

    fn stats(&self) -> &FeedStats {
        &self.stats
    }

    fn is_live(&self) -> bool {
        false
    }
}

/// Follows one aircraft's positions as the tracker does, to find where it reports two places
/// at once: a position too far from the last one kept is set aside (a glitch costs one jump,
/// not two), two such that agree restart the track, a repeated or older time is not a step,
/// and from the [`TWO_PLACES_JUMPS`]th jump within [`TWO_PLACES_WINDOW_S`] the aircraft is
/// hidden for [`TWO_PLACES_HOLD_S`] after each jump, as the tracker hides it.
#[derive(Default)]
struct Jumps {
    last: Option<(f64, [f64; 3])>,
    pending: Option<(f64, [f64; 3])>,
    at: std::collections::VecDeque<f64>,
    /// The times it is hidden, [from, to] s, in order and merged.
    masks: Vec<(f64, f64)>,
}

impl Jumps {
    fn push(&mut self, t: f64, p: [f64; 3]) {
        if self.last.is_some_and(|(lt, _)| t <= lt) {
            return;
        }
        // The tracker's own test, after its own order checks.
        let plausible =
            |(lt, lp): (f64, [f64; 3])| t > lt && crate::live::tracker::plausible(lp, lt, p, t);
        match self.last {
            Some(last) if !plausible(last) => {
                self.at.push_back(t);
                while self.at.len() > TWO_PLACES_JUMPS {
                    self.at.pop_front();
                }
                let first = self.at.front().copied().unwrap_or(t);
                if self.at.len() == TWO_PLACES_JUMPS && t - first <= TWO_PLACES_WINDOW_S {
                    let until = t + TWO_PLACES_HOLD_S;
                    match self.masks.last_mut() {
                        Some(m) if m.1 >= t => m.1 = until,
                        _ => self.masks.push((t, until)),
                    }
                }
                match self.pending.take() {
                    Some(pend) if plausible(pend) => self.last = Some((t, p)),
                    _ => self.pending = Some((t, p)),
                }
            }
            _ => {
                self.last = Some((t, p));
                self.pending = None;
            }
        }
    }

    /// Whether the aircraft is hidden at `t`.
    fn hidden(&self, t: f64) -> bool {
        let i = self.masks.partition_point(|m| m.1 < t);
        self.masks.get(i).is_some_and(|m| m.0 <= t)
    }
}

/// Per aircraft of an SBS-1 log (every position line, as the tracker reads them) or of a scene
/// (its rows, at `t0_s` + frame), when it reports two places at once; only those that ever do.
fn two_places(
    format: Format,
    bytes: &[u8],
    scene_file: &crate::data::scene_file::SceneFile,
    scene: &Scene,
    offset_s: f64,
    t0_s: f64,
) -> HashMap<String, Jumps> {
    let mut by: HashMap<String, Jumps> = HashMap::new();
    if format == Format::Sbs {
        let proj = Projection::new(scene);
        let text = String::from_utf8_lossy(bytes);
        for line in text.lines() {
            let Ok(crate::data::sbs::Line::Report(r)) =
                crate::data::sbs::parse_line(line, offset_s)
            else {
                continue;
            };
            if let (Some(icao), Some((lat, lon))) = (r.icao, r.position) {
                let p = proj.to_scene(lat, lon, r.alt_ft.unwrap_or(0.0));
                by.entry(icao.to_string()).or_default().push(r.time_s, p);
            }
        }
    } else {
        for (id, track) in scene_file.tracks() {
            let j = by.entry(id.to_string()).or_default();
            for (&f, &p) in &track {
                j.push(t0_s + f as f64, p);
            }
        }
    }
    by.retain(|_, j| !j.masks.is_empty());
    by
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn two_aircraft_on_one_address_are_told_from_one_and_a_glitch() {
        // Alternating 9 km apart twice a second: a jump at every report after the first.
        let mut two = Jumps::default();
        for k in 0..6 {
            let x = if k % 2 == 0 { 0.0 } else { 9.0 };
            two.push(0.5 * f64::from(k), [x, 0.0, 1.0]);
        }
        // Hidden from the third jump (2.5 s) for 60 s after the last.
        assert!(two.hidden(3.0) && two.hidden(62.0) && !two.hidden(2.0) && !two.hidden(63.0));
        // One bad decode a minute on a steady track: never three within 60 s.
        let mut one = Jumps::default();
        for k in 0..300 {
            let t = f64::from(k);
            let y = if k % 45 == 20 { 5.0 } else { 0.0 };
            one.push(t, [0.06 * t, y, 1.0]);
        }
        assert!(one.masks.is_empty());
        // Repeated times are not steps.
        let mut rep = Jumps::default();
        for k in 0..10 {
            rep.push(f64::from(k / 2), [0.06 * f64::from(k / 2), 0.0, 1.0]);
            rep.push(f64::from(k / 2), [5.0, 0.0, 1.0]);
        }
        assert!(rep.masks.is_empty());
    }
}
