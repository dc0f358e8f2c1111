//! A recording replayed through the live session of `watch`, and every system's alerts scored
//! against what the recording shows next: the model's (tracker, model, probe, tiers exactly as
//! `watch` runs them) and, from the same tracker's histories at the same updates, the straight
//! line's and the constant turn's.

use std::collections::HashMap;
use std::io::Write;
use std::path::Path;

use crate::config::{Config, Scene};
use crate::conflict::tier::{Tier, Tiers};
use crate::conflict::{self, ProbeLimits};
use crate::data::input::{parse_tracks, Format};
use crate::data::{Icao, Report};
use crate::error::{Error, Result};
use crate::geo::Projection;
use crate::live::feed::{Feed, FeedStats, SbsFile, Speed, State};
use crate::live::session::{Session, SessionOptions};
use crate::live::tracker::{TWO_PLACES_JUMPS, TWO_PLACES_WINDOW_S};
use crate::live::update::Forward;
use crate::predictor::Predictor;

use super::kinematic::{self, Kinematic};
use super::score::{score, Alerted, Score};
use super::truth::{pair, Onset, Pair, Truth};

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
    /// (the reader's: airborne only, resampled, gaps of over 10 s left empty).
    pub fn open(
        path: &Path,
        scene: &Scene,
        sbs_offset_s: f64,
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
        let two = two_places(tracks.format, &bytes, &tracks.scene, scene, sbs_offset_s);
        for id in &two {
            notes.push(format!(
                "{}: aircraft {id} reports two places at once (3 steps too far to be flown within 60 s): left out of the truth",
                path.display()
            ));
        }
        let samples: Vec<(Icao, i64, [f64; 3])> = tracks
            .scene
            .rows
            .iter()
            .filter(|r| !two.contains(&r.id))
            .map(|r| (address[r.id.as_str()], t0.round() as i64 + r.frame, r.pos))
            .collect();
        let truth = Truth::new(&samples, horizontal_km, vertical_km);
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

/// Reports in time order, replayed as fast as they are read.
pub struct Reports {
    reports: std::vec::IntoIter<Report>,
    pending: Option<Report>,
    stats: FeedStats,
}

impl Reports {
    pub fn new(reports: Vec<Report>) -> Reports {
        Reports {
            reports: reports.into_iter(),
            pending: None,
            stats: FeedStats::default(),
        }
    }
}

impl Feed for Reports {
    fn start_s(&mut self) -> Result<f64> {
        self.pending = self.reports.next();
        self.pending
            .as_ref()
            .map(|r| r.time_s)
            .ok_or_else(|| Error::Config("a recording without a position".into()))
    }

    fn read_until(&mut self, until_s: f64, sink: &mut dyn FnMut(Report)) -> Result<State> {
        while let Some(r) = self.pending.take().or_else(|| self.reports.next()) {
            if r.time_s > until_s {
                self.pending = Some(r);
                return Ok(State::Open);
            }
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

/// One alert system: the model as `watch` runs it, or a kinematic forecast looking
/// `horizon_s` ahead.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
#[serde(tag = "kind", rename_all = "kebab-case")]
pub enum System {
    Model,
    Kinematic { forecast: Kinematic, horizon_s: f64 },
}

impl System {
    pub fn name(&self) -> String {
        match self {
            System::Model => "model".into(),
            System::Kinematic {
                forecast,
                horizon_s,
            } => {
                format!("{} {horizon_s:.0} s", forecast.name())
            }
        }
    }
}

/// The kinematic systems scored beside the model: the straight line and the constant turn,
/// each over the model's horizon and over 60 s (a caution's look-ahead).
pub fn kinematic_systems(model_horizon_s: f64) -> Vec<System> {
    let mut v = Vec::new();
    for forecast in [Kinematic::StraightLine, Kinematic::ConstantTurn] {
        for horizon_s in [model_horizon_s, 60.0] {
            v.push(System::Kinematic {
                forecast,
                horizon_s,
            });
        }
    }
    v
}

/// Which alerts of a system count: every one listed, or those whose tier (with hysteresis) is
/// at least advisory, caution or warning.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Level {
    Any,
    Advisory,
    Caution,
    Warning,
}

impl Level {
    pub const ALL: [Level; 4] = [Level::Any, Level::Advisory, Level::Caution, Level::Warning];

    fn admits(self, tier: Tier) -> bool {
        match self {
            Level::Any => true,
            Level::Advisory => tier >= Tier::Advisory,
            Level::Caution => tier >= Tier::Caution,
            Level::Warning => tier >= Tier::Warning,
        }
    }

    pub fn name(self) -> &'static str {
        match self {
            Level::Any => "any",
            Level::Advisory => "advisory",
            Level::Caution => "caution",
            Level::Warning => "warning",
        }
    }
}

/// One system's scores, level by level.
#[derive(Clone, Debug, serde::Serialize)]
pub struct SystemScore {
    pub name: String,
    pub system: System,
    pub horizon_s: f64,
    pub levels: Vec<(Level, Score)>,
}

/// What an evaluation found.
#[derive(Clone, Debug, serde::Serialize)]
pub struct Evaluation {
    pub updates: usize,
    /// Hours the updates covered (updates × the update interval).
    pub hours: f64,
    pub aircraft: usize,
    /// Aircraft forecast at one update at least.
    pub aircraft_forecast: usize,
    pub losses: usize,
    pub inside_at_first_sight: usize,
    /// Each loss: the two aircraft (the recording's names) and its onset, s on its clock.
    pub onsets: Vec<OnsetName>,
    pub systems: Vec<SystemScore>,
    /// Updates at which the probe's bounds left pairs or alerts out (denser than real traffic).
    pub bounded_updates: usize,
}

#[derive(Clone, Debug, serde::Serialize)]
pub struct OnsetName {
    pub ids: [String; 2],
    pub time_s: i64,
}

/// One alerted pair at one update, for the alert log.
#[derive(serde::Serialize)]
struct LogLine<'a> {
    time_s: f64,
    system: &'a str,
    ids: [&'a str; 2],
    probability: f64,
    first_loss_s: f64,
    tier: Tier,
    /// Seconds from the update to the pair's first second inside the volume within the
    /// system's horizon; `null` when there is none.
    loss_in_s: Option<f64>,
    /// False when the recording ends within the horizon without a loss.
    judged: bool,
}

/// Replays `rec` through a session with `opts`, forecasting with `predictor`, and scores the
/// model's alerts and each of `kinematic` systems'. With `log`, every alerted pair-update of
/// every system is written to it as one JSON line.
pub fn evaluate(
    rec: Recording,
    scene: &Scene,
    config: &Config,
    opts: SessionOptions,
    predictor: &mut Predictor,
    kinematic: &[System],
    mut log: Option<&mut dyn Write>,
) -> Result<Evaluation> {
    let Recording {
        feed, truth, names, ..
    } = rec;
    let conflict_opts = opts.conflict;
    let tier_policy = opts.tiers;
    let every_s = opts.every_s;
    let mut session = Session::start(feed, scene, config, opts)?;
    let model_horizon = config.fut_len as f64 * config.fut_dt_s;
    let mut systems: Vec<System> = vec![System::Model];
    systems.extend_from_slice(kinematic);
    let horizon = |s: &System| match s {
        System::Model => model_horizon,
        System::Kinematic { horizon_s, .. } => *horizon_s,
    };
    let names_of: Vec<String> = systems.iter().map(System::name).collect();
    let mut alerted: Vec<Vec<Alerted>> = systems
        .iter()
        .map(|_| Level::ALL.iter().map(|_| Alerted::default()).collect())
        .collect();
    let mut kin_tiers: Vec<Tiers> = kinematic
        .iter()
        .map(|_| Tiers::new(tier_policy))
        .collect::<Result<_>>()?;
    let mut times: Vec<f64> = Vec::new();
    let mut forecast_seen: std::collections::HashSet<Icao> = Default::default();
    let mut bounded_updates = 0;
    let name = |i: Icao| names.get(&i).cloned().unwrap_or_else(|| i.to_string());
    loop {
        let step = session.step(Forward {
            predictor: &mut *predictor,
            fallback: None,
        })?;
        let u = &step.update;
        let n = times.len() as u32;
        let t = u.time_s;
        times.push(t);
        forecast_seen.extend(u.aircraft.iter().map(|a| a.icao));
        if u.probe.pairs_not_probed > 0 || u.probe.alerts_not_listed > 0 {
            bounded_updates += 1;
        }
        // (system, pair, probability, first loss, tier) of this update.
        let mut found: Vec<(usize, Pair, f64, f64, Tier)> = Vec::new();
        for (al, &tier) in u.alerts.iter().zip(&step.tiers) {
            let p = pair(u.aircraft[al.a].icao, u.aircraft[al.b].icao);
            found.push((0, p, al.probability, al.likely.first_loss_s, tier));
        }
        let histories: Vec<crate::History> = u.aircraft.iter().map(|a| a.history.clone()).collect();
        let now: Vec<[f32; 3]> = histories
            .iter()
            .map(|h| h.points.last().copied().unwrap_or_default())
            .collect();
        for (k, sys) in kinematic.iter().enumerate() {
            let System::Kinematic {
                forecast,
                horizon_s,
            } = *sys
            else {
                return Err(Error::Config("a kinematic system is not the model".into()));
            };
            let dt = KINEMATIC_STEP_S;
            let steps = ((horizon_s / dt).round() as usize).max(1);
            let p = kinematic::forecast(forecast, &histories, config.hist_dt_s, dt, steps);
            let probe = conflict::probe_bounded(&now, &p, &conflict_opts, ProbeLimits::default())?;
            let graded = crate::live::update::graded(&u.aircraft, &probe.alerts);
            let tiers = kin_tiers[k].update(t, &graded);
            for (al, tier) in probe.alerts.iter().zip(tiers) {
                let p = pair(u.aircraft[al.a].icao, u.aircraft[al.b].icao);
                found.push((k + 1, p, al.probability, al.likely.first_loss_s, tier));
            }
        }
        for &(s, p, prob, first, tier) in &found {
            for (l, level) in Level::ALL.iter().enumerate() {
                if level.admits(tier) {
                    alerted[s][l].push(n, p);
                }
            }
            if let Some(w) = log.as_deref_mut() {
                let h = horizon(&systems[s]);
                let loss = truth.loss_within(p, t, t + h);
                let (a, b) = (name(p.0), name(p.1));
                let line = LogLine {
                    time_s: t,
                    system: &names_of[s],
                    ids: [&a, &b],
                    probability: prob,
                    first_loss_s: first,
                    tier,
                    loss_in_s: loss.map(|l| l as f64 - t),
                    judged: loss.is_some() || truth.covers(t + h),
                };
                serde_json::to_writer(&mut *w, &line).map_err(|e| Error::Config(e.to_string()))?;
                w.write_all(b"\n")
                    .map_err(|e| Error::Config(format!("the alert log: {e}")))?;
            }
        }
        if step.state == State::Ended {
            break;
        }
    }
    let hours = times.len() as f64 * every_s / 3600.0;
    let systems_scored = systems
        .iter()
        .zip(&alerted)
        .map(|(s, levels)| SystemScore {
            name: s.name(),
            system: *s,
            horizon_s: horizon(s),
            levels: Level::ALL
                .iter()
                .zip(levels)
                .map(|(&l, a)| (l, score(a, &times, &truth, horizon(s), hours)))
                .collect(),
        })
        .collect();
    let onsets = truth
        .onsets
        .iter()
        .map(|&Onset { pair, time_s }| OnsetName {
            ids: [name(pair.0), name(pair.1)],
            time_s,
        })
        .collect();
    Ok(Evaluation {
        updates: times.len(),
        hours,
        aircraft: truth.aircraft,
        aircraft_forecast: forecast_seen.len(),
        losses: truth.onsets.len(),
        inside_at_first_sight: truth.inside_at_first_sight,
        onsets,
        systems: systems_scored,
        bounded_updates,
    })
}

/// The step of the kinematic forecasts, s: the probe is exact between steps for straight
/// paths, and 5 s steps keep a turning one within metres of its arc.
pub const KINEMATIC_STEP_S: f64 = 5.0;

/// Counts one aircraft's implausible steps (longer than the tracker's plausible jump), as
/// the tracker does: [`TWO_PLACES_JUMPS`] within [`TWO_PLACES_WINDOW_S`] say two aircraft
/// report on one address, and its truth is neither's.
#[derive(Default)]
struct Jumps {
    last: Option<(f64, [f64; 3])>,
    pending: Option<(f64, [f64; 3])>,
    at: std::collections::VecDeque<f64>,
    two: bool,
}

impl Jumps {
    /// Takes the next position: as the tracker, a position too far from the last one kept is
    /// set aside (a glitch costs one jump, not two), and two such that agree restart the track.
    fn push(&mut self, t: f64, p: [f64; 3]) {
        use crate::live::tracker::{JUMP_SLACK_KM, MAX_JUMP_KT};
        let plausible = |(lt, lp): (f64, [f64; 3])| {
            let d = (p[0] - lp[0]).hypot(p[1] - lp[1]);
            t > lt && d <= MAX_JUMP_KT * crate::data::envelope::KT_KM_S * (t - lt) + JUMP_SLACK_KM
        };
        match self.last {
            Some(last) if !plausible(last) => {
                self.at.push_back(t);
                while self
                    .at
                    .front()
                    .is_some_and(|&j| t - j > TWO_PLACES_WINDOW_S)
                {
                    self.at.pop_front();
                }
                self.two |= self.at.len() >= TWO_PLACES_JUMPS;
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
}

/// The addresses of an SBS-1 log, or the aircraft of a scene, that report two places at once.
fn two_places(
    format: Format,
    bytes: &[u8],
    scene_file: &crate::data::scene_file::SceneFile,
    scene: &Scene,
    offset_s: f64,
) -> Vec<String> {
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
                j.push(f as f64, p);
            }
        }
    }
    let mut out: Vec<String> = by
        .into_iter()
        .filter(|(_, j)| j.two)
        .map(|(id, _)| id)
        .collect();
    out.sort_unstable();
    out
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
        assert!(two.two);
        // One bad decode a minute on a steady track: never three within 60 s.
        let mut one = Jumps::default();
        for k in 0..300 {
            let t = f64::from(k);
            let y = if k % 45 == 20 { 5.0 } else { 0.0 };
            one.push(t, [0.06 * t, y, 1.0]);
        }
        assert!(!one.two);
    }
}
