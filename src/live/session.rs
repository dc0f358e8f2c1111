//! The update loop of `ascent watch` without its outputs: a feed, the clock policy, the tracker
//! and one update every `every_s` of feed time. The CLI writes what each [`Step`] returns; the
//! tests and the fuzz harness drive the same loop directly.

use std::collections::VecDeque;

use web_time::Instant;

use crate::config::{Config, Scene};
use crate::conflict::tier::{Tier, TierPolicy, Tiers};
use crate::conflict::ConflictOptions;
use crate::data::{Envelope, Report};
use crate::error::{Error, Result};
use crate::region::Region;

use super::clock::Clock;
use super::feed::{Feed, FeedStats, State};
use super::tracker::{Tracker, TrackerOptions};
use super::update::{self, Forward, Update};

/// `every_s` bounds, s (docs/LIMITS.md).
pub const MIN_EVERY_S: f64 = 0.1;
pub const MAX_EVERY_S: f64 = 60.0;

/// How a session tracks, predicts and probes.
#[derive(Clone, Debug)]
pub struct SessionOptions {
    /// Feed time between updates, s ([`MIN_EVERY_S`] to [`MAX_EVERY_S`]).
    pub every_s: f64,
    pub tracker: TrackerOptions,
    pub conflict: ConflictOptions,
    /// Histories outside it are not predicted.
    pub envelope: Envelope,
    /// Hand each step the positions that went onto tracks ([`Step::positions`]), for
    /// `watch --record`.
    pub record_positions: bool,
    /// How alerts are graded and held ([`Step::tiers`]).
    pub tiers: TierPolicy,
}

pub use crate::data::report::Position;

/// A live report dated at most this far after the update being read is tracked at once (the
/// update's own rounding); a later one waits until the feed reaches its time.
pub const HOLD_SLACK_S: f64 = 1.0;
/// The most reports waiting for their time (docs/LIMITS.md); beyond, they are counted and
/// dropped. A receiver's clock at most [`super::clock::MAX_AHEAD_S`] fast holds that many
/// seconds of its reports.
pub const MAX_HELD: usize = 100_000;

/// One update and what the loop knows about it.
pub struct Step {
    pub update: Update,
    /// The feed after this update: [`State::Ended`] at the end of a replay.
    pub state: State,
    /// Time spent waiting for, reading and parsing the feed, ms (tracking excluded): the
    /// `ingest` stage of `watch`'s status.
    pub ingest_ms: f64,
    /// Time spent on the clock policy, the tracker and expiry, ms.
    pub track_ms: f64,
    /// A replayed log's clock jumped: the message, and the next step starts afresh there.
    pub jumped: Option<String>,
    /// With [`SessionOptions::record_positions`], the positions tracked since the last step,
    /// the first of each aircraft in each whole second (so at most tracked aircraft times
    /// seconds, whatever the feed sends).
    pub positions: Vec<Position>,
    /// The tier of each of `update.alerts`, with hysteresis over the updates.
    pub tiers: Vec<Tier>,
    /// How late this update started against the feed's clock, wall-clock ms (0 on time; see
    /// [`Feed::late_s`]).
    pub late_ms: f64,
}

/// A feed and everything the loop keeps between updates.
pub struct Session {
    feed: Box<dyn Feed>,
    scene: Scene,
    config: Config,
    opts: SessionOptions,
    tracker: Tracker,
    clock: Clock,
    /// Live reports dated after the update being read, oldest first, held until the feed
    /// reaches their time ([`MAX_HELD`]).
    held: VecDeque<Report>,
    /// Feed time of the next update.
    t: f64,
    /// The whole second of each aircraft's latest recorded position.
    recorded: std::collections::HashMap<super::Icao, i64>,
    tiers: Tiers,
    /// The fields of a region's watch (`None`: the one scene).
    region: Option<Region>,
    /// Updates not run because the one before ran past their time (the session skipped ahead
    /// to the feed's clock instead of queueing them).
    updates_skipped: u64,
}

impl Session {
    /// Checks the options, then waits for the feed's first report (a replay) or the wall clock
    /// (a live feed): the first update is at the next multiple of `every_s` after it.
    pub fn start(
        mut feed: Box<dyn Feed>,
        scene: &Scene,
        config: &Config,
        opts: SessionOptions,
    ) -> Result<Session> {
        if !(MIN_EVERY_S..=MAX_EVERY_S).contains(&opts.every_s) {
            return Err(Error::Config(format!(
                "update interval {} s: it must be between {MIN_EVERY_S} and {MAX_EVERY_S} s (docs/LIMITS.md)",
                opts.every_s
            )));
        }
        opts.conflict.validate()?;
        // Probabilities are read at the forecast's steps: a look-ahead shorter than one step
        // would read none and silently never alert.
        for (what, s) in [
            ("--alert-within-s", opts.conflict.within_s),
            ("--caution-within-s", opts.tiers.caution_s),
            ("--warning-within-s", opts.tiers.warning_s),
        ] {
            if s < config.fut_dt_s {
                return Err(Error::Config(format!(
                    "{what} {s}: shorter than the model's forecast step of {} s",
                    config.fut_dt_s
                )));
            }
        }
        let tiers = Tiers::new(opts.tiers)?;
        let tracker = Tracker::new(scene, config, opts.tracker)?;
        let t = on_step(feed.start_s()?, opts.every_s);
        Ok(Session {
            feed,
            scene: scene.clone(),
            config: config.clone(),
            opts,
            tracker,
            clock: Clock::default(),
            held: VecDeque::new(),
            t,
            recorded: Default::default(),
            tiers,
            region: None,
            updates_skipped: 0,
        })
    }

    /// A session over a region's fields ([`Region`]): each aircraft tracked in the frame of
    /// its field, forecast by its field's model, probed and written in the region frame.
    /// `config` is the history and forecast shape every model shares.
    pub fn start_region(
        feed: Box<dyn Feed>,
        region: Region,
        config: &Config,
        opts: SessionOptions,
    ) -> Result<Session> {
        let mut s = Session::start(feed, region.scene(), config, opts)?;
        s.tracker = Tracker::with_router(region.router().clone(), config, s.opts.tracker)?;
        s.region = Some(region);
        Ok(s)
    }

    /// The region's fields, if this is a region's session.
    pub fn region(&self) -> Option<&Region> {
        self.region.as_ref()
    }

    /// Moves a region's session onto new fields (its folder changed): tracks of fields that
    /// are still there (same name, same frame) stay theirs; the others go to the field their
    /// last position is in now, or are dropped. Returns how many fields were kept.
    pub fn set_region(&mut self, region: Region) -> usize {
        let remap: Vec<Option<u32>> = match &self.region {
            Some(old) => old
                .fields()
                .iter()
                .map(|f| {
                    region
                        .index_of(&f.name)
                        .filter(|&n| region.fields()[n as usize].scene == f.scene)
                })
                .collect(),
            None => vec![],
        };
        let kept = remap.iter().flatten().count();
        self.tracker.set_router(region.router().clone(), &remap);
        self.scene = region.scene().clone();
        self.region = Some(region);
        kept
    }

    /// Feed time of the next update, s since the epoch.
    pub fn next_time_s(&self) -> f64 {
        self.t
    }

    pub fn tracker(&self) -> &Tracker {
        &self.tracker
    }

    pub fn clock(&self) -> &Clock {
        &self.clock
    }

    /// Every pair's alert tier now (held ones included).
    pub fn tiers(&self) -> &Tiers {
        &self.tiers
    }

    /// Updates skipped so far because the update before ran late.
    pub fn updates_skipped(&self) -> u64 {
        self.updates_skipped
    }

    pub fn feed_stats(&self) -> &FeedStats {
        self.feed.stats()
    }

    /// Reads the feed up to the next update time, tracks what the clock policy admits, runs the
    /// update, and moves the clock on: by `every_s`, to the wall clock when a live update ran
    /// late, or to a replay's new time after a jump (with a fresh tracker: the tracks before it
    /// are from another time).
    pub fn step(&mut self, mut forward: Forward) -> Result<Step> {
        self.step_models(std::slice::from_mut(&mut forward))
    }

    /// [`Session::step`] with the models of a region's fields: `forwards[m]` runs model `m`.
    pub fn step_models(&mut self, forwards: &mut [Forward]) -> Result<Step> {
        let t = self.t;
        let live = self.feed.is_live();
        let late_ms = self.feed.late_s(t) * 1e3;
        let started = Instant::now();
        let mut track = std::time::Duration::ZERO;
        let mut positions = Vec::new();
        let record = self.opts.record_positions;
        let (tracker, clock, recorded) = (&mut self.tracker, &mut self.clock, &mut self.recorded);
        let held = &mut self.held;
        let mut ingest = |r: &Report| {
            if let (Some(alt_ft), true) = (tracker.ingest(r), record) {
                let (Some(icao), Some((lat_deg, lon_deg))) = (r.icao, r.position) else {
                    unreachable!("a tracked position has an address and a position")
                };
                let second = r.time_s.floor() as i64;
                if recorded.insert(icao, second) != Some(second) {
                    positions.push(Position {
                        icao,
                        time_s: r.time_s,
                        lat_deg,
                        lon_deg,
                        alt_ft,
                    });
                }
            }
        };
        let state = self.feed.read_until(t, &mut |r| {
            let at = Instant::now();
            // Live input is on the wall clock: a report dated too far from the update is not
            // tracked. A replay runs on the log's own clock.
            if !live {
                ingest(&r);
            } else if clock.admit(r.time_s, t) {
                // A report dated ahead of the clock waits for its time: ingested at once it would
                // be the track's newest sample and every true report until then "out of order".
                let due = r.time_s.min(t + HOLD_SLACK_S);
                while held.front().is_some_and(|h| h.time_s <= due) {
                    ingest(&held.pop_front().expect("front above"));
                }
                if r.time_s > t + HOLD_SLACK_S {
                    if held.len() < MAX_HELD {
                        let i = held.partition_point(|h| h.time_s <= r.time_s);
                        held.insert(i, r);
                        clock.counts.held += 1;
                    } else {
                        clock.counts.held_dropped += 1;
                    }
                } else {
                    ingest(&r);
                }
            }
            track += at.elapsed();
        })?;
        let at = Instant::now();
        while held.front().is_some_and(|h| h.time_s <= t + HOLD_SLACK_S) {
            ingest(&held.pop_front().expect("front above"));
        }
        track += at.elapsed();
        let ingest_ms = (started.elapsed().saturating_sub(track)).as_secs_f64() * 1e3;
        let at = Instant::now();
        if live {
            self.clock.end_update();
        }
        self.tracker.expire(t);
        if record {
            // Only aircraft still tracked: the map cannot grow with every address ever heard.
            let tracker = &self.tracker;
            self.recorded.retain(|icao, _| tracker.is_tracked(*icao));
        }
        let track_ms = (track + at.elapsed()).as_secs_f64() * 1e3;
        let update = update::run_region(
            &self.tracker,
            forwards,
            self.region.as_ref(),
            &self.opts.envelope,
            &self.opts.conflict,
            self.config.hist_dt_s,
            t,
        )?;
        let graded = update::graded(
            &update.aircraft,
            &update.alerts,
            &self.opts.tiers,
            self.config.hist_dt_s,
        );
        let tiers = self.tiers.update(t, &graded);
        let every = self.opts.every_s;
        let mut jumped = None;
        if let State::Jumped { to_s, .. } = state {
            self.held.clear();
            self.tracker = match &self.region {
                Some(r) => {
                    Tracker::with_router(r.router().clone(), &self.config, self.opts.tracker)?
                }
                None => Tracker::new(&self.scene, &self.config, self.opts.tracker)?,
            };
            self.tiers = Tiers::new(self.opts.tiers)?;
            self.t = on_step(to_s, every);
            jumped = Some(
                self.feed
                    .stats()
                    .last_jump
                    .clone()
                    .unwrap_or_else(|| "the log's clock jumped".into()),
            );
        } else {
            self.t = t + every;
            if let Some(now) = self.feed.paced_now_s() {
                // An update that ran late does not queue up: the next one is for now (a replay
                // still reads every report in between).
                let due = (now / every).floor() * every;
                if due > self.t {
                    self.updates_skipped += ((due - self.t) / every).round() as u64;
                    self.t = due;
                }
            }
        }
        Ok(Step {
            update,
            state,
            ingest_ms,
            track_ms,
            jumped,
            positions,
            tiers,
            late_ms,
        })
    }
}

/// The first multiple of `every_s` at or after `t_s`.
fn on_step(t_s: f64, every_s: f64) -> f64 {
    (t_s / every_s).ceil() * every_s
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::data::Icao;
    use crate::live::feed::FeedStats;
    use crate::live::update::Forward;

    /// A live feed on a scripted clock: each report arrives at its `arrival` time.
    struct Scripted {
        lines: Vec<(f64, Report)>,
        next: usize,
        now: f64,
        stats: FeedStats,
    }

    impl Feed for Scripted {
        fn start_s(&mut self) -> Result<f64> {
            Ok(self.lines[0].0)
        }
        fn read_until(&mut self, until_s: f64, sink: &mut dyn FnMut(Report)) -> Result<State> {
            while self.next < self.lines.len() && self.lines[self.next].0 <= until_s {
                sink(self.lines[self.next].1.clone());
                self.next += 1;
            }
            self.now = until_s;
            Ok(State::Open)
        }
        fn stats(&self) -> &FeedStats {
            &self.stats
        }
        fn is_live(&self) -> bool {
            true
        }
        fn now_s(&self) -> f64 {
            self.now
        }
    }

    const T0: f64 = 1_797_360_000.0;

    /// The aircraft's true position at `t`: east along a line north of KBTP, about 60 m/s.
    fn truth(t: f64) -> (f64, f64) {
        (40.80, -80.05 + 0.0007 * (t - T0))
    }

    fn report(t: f64, (lat, lon): (f64, f64)) -> Report {
        Report {
            icao: Some(Icao(0xA0BEEF)),
            time_s: t,
            position: Some((lat, lon)),
            alt_ft: Some(2500.0),
            ..Report::default()
        }
    }

    #[test]
    fn a_report_dated_ahead_waits_for_its_time_instead_of_taking_the_track() {
        // Two reports a second, each arriving when it is dated, and one line that arrives at
        // T0 + 20 dated T0 + 28, 1.5 km north of the path. Tracked at once it was the track's
        // newest sample: the true reports until T0 + 28 were "out of order" and the histories
        // ran towards it. Held until its time, it is one sample among the true ones.
        let mut lines: Vec<(f64, Report)> = (0..80)
            .map(|k| T0 + 0.5 * f64::from(k))
            .map(|t| (t, report(t, truth(t))))
            .collect();
        let (lat, lon) = truth(T0 + 28.0);
        lines.insert(41, (T0 + 20.0, report(T0 + 28.0, (lat + 0.0135, lon))));
        // A second one dated later must not release the first before its time.
        let (lat2, lon2) = truth(T0 + 30.0);
        lines.insert(43, (T0 + 20.5, report(T0 + 30.0, (lat2 + 0.0135, lon2))));
        let feed = Scripted {
            lines,
            next: 0,
            now: T0,
            stats: FeedStats::default(),
        };
        let scene = Scene::kbtp();
        let w = crate::weights::embedded().expect("the embedded model");
        let opts = SessionOptions {
            every_s: 1.0,
            tracker: TrackerOptions::default(),
            conflict: ConflictOptions::default(),
            envelope: Envelope::default(),
            record_positions: false,
            tiers: Default::default(),
        };
        let mut s = Session::start(Box::new(feed), &scene, &w.config, opts).unwrap();
        let mut p = crate::Predictor::new(&w, crate::Backend::Cpu, &Default::default()).unwrap();
        let proj = crate::geo::Projection::new(&scene);
        let mut forecast = 0;
        for _ in 0..38 {
            let step = s
                .step(Forward {
                    predictor: &mut p,
                    fallback: None,
                })
                .unwrap();
            let t = step.update.time_s;
            for a in &step.update.aircraft {
                forecast += 1;
                let last = a.history.points.last().unwrap();
                let (lat, lon) = truth(t);
                let want = proj.to_scene(lat, lon, 2500.0);
                let off = ((f64::from(last[0]) - want[0]).powi(2)
                    + (f64::from(last[1]) - want[1]).powi(2))
                .sqrt();
                // A bogus sample may pull the points near its time; not a track's worth.
                let near = |b: f64| (t - (T0 + b)).abs() <= 1.0;
                let bound = if near(28.0) || near(30.0) { 1.6 } else { 0.05 };
                assert!(
                    off <= bound,
                    "at T0 + {} s the history ends {off:.3} km off the path",
                    t - T0
                );
            }
        }
        assert!(forecast >= 20, "forecast at {forecast} updates");
        assert_eq!(s.clock.counts.held, 2);
    }
}
