//! One track per ICAO address: reports projected onto the scene frame, kept for as long as a
//! history needs, and resampled onto the model's history times at each update.
//!
//! A history ends at the update time `now`: sample i lies at `now − (hist_len − 1 − i)·hist_dt_s`,
//! linearly interpolated between the two reports around it (never across a gap longer than
//! `max_gap_s`: such a gap restarts the track). An aircraft whose last position is up to
//! `max_stale_s` old is carried forward to `now` at the velocity of its last two seconds, so every
//! forecast of one update starts at the same instant (what the conflict probe compares).

use std::collections::{HashMap, VecDeque};

use super::samples::Samples;

use crate::config::{Config, Scene};
use crate::error::{Error, Result};
use crate::forecast::History;
use crate::geo::Projection;
use crate::region::router::{Place, RouteMemo, Router};

use crate::data::report::{Icao, Report};

/// How the tracker keeps and drops aircraft.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct TrackerOptions {
    /// A longer silence between two positions restarts the track, s.
    pub max_gap_s: f64,
    /// An aircraft not heard for this long is dropped, s.
    pub drop_after_s: f64,
    /// Positions farther than this from the scene origin are ignored, km.
    pub radius_km: f64,
    /// The oldest last position an aircraft may have and still be predicted, s.
    pub max_stale_s: f64,
    /// The most aircraft tracked at once; reports of new ones beyond it are counted and ignored.
    pub max_tracked: usize,
}

impl Default for TrackerOptions {
    fn default() -> Self {
        TrackerOptions {
            max_gap_s: 10.0,
            drop_after_s: 60.0,
            radius_km: 50.0,
            max_stale_s: 3.0,
            max_tracked: 5000,
        }
    }
}

/// The limits of [`TrackerOptions`] (docs/LIMITS.md).
pub const MAX_TRACKED: usize = 100_000;

impl TrackerOptions {
    /// Checks every option against its limit.
    pub fn validate(&self) -> Result<()> {
        let checks = [
            ("max gap", self.max_gap_s, 0.5, 60.0),
            ("drop after", self.drop_after_s, 1.0, 3600.0),
            (
                "radius",
                self.radius_km,
                0.1,
                crate::data::envelope::MAX_RADIUS_KM,
            ),
            ("max stale", self.max_stale_s, 0.0, 30.0),
            (
                "max tracked",
                self.max_tracked as f64,
                1.0,
                MAX_TRACKED as f64,
            ),
        ];
        for (name, v, lo, hi) in checks {
            if !(v >= lo && v <= hi) {
                return Err(Error::Config(format!(
                    "tracker: {name} = {v} must be within {lo} to {hi} (docs/LIMITS.md)"
                )));
            }
        }
        Ok(())
    }
}

/// Why reports were not used, counted.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize)]
pub struct Counts {
    pub reports: u64,
    pub positions: u64,
    pub without_address: u64,
    pub without_altitude: u64,
    pub on_ground: u64,
    pub out_of_radius: u64,
    pub out_of_order: u64,
    pub over_capacity: u64,
    pub track_restarts: u64,
    /// Tracks handed from one field to another (a region's watch; their samples re-projected).
    pub field_changes: u64,
    pub dropped: u64,
    /// Addresses heard without a position in range while the side table was full of others
    /// heard in the last 10 s (a spoofer's churn): forgotten, counted.
    pub not_remembered: u64,
    /// Positions set aside as too far from their track to be flown since its last sample
    /// ([`MAX_JUMP_KT`] and [`JUMP_SLACK_KM`]): a bad decode, or the first report after one.
    pub implausible_jumps: u64,
    /// Tracks whose last position was over `max_gap_s` old, given up for a new aircraft when
    /// the tracker was full (their history would restart anyway).
    pub evicted: u64,
    /// Times an address was found reporting two places at once ([`TWO_PLACES_JUMPS`]
    /// implausible jumps within [`TWO_PLACES_WINDOW_S`]: a shared, duplicated or spoofed
    /// address); not forecast while it does ([`Tracker::two_places`] names them).
    pub two_places: u64,
}

/// One aircraft ready to predict.
#[derive(Clone, Debug, PartialEq)]
pub struct Tracked {
    pub icao: Icao,
    /// The address as six hex digits, the id in every output.
    pub id: String,
    pub callsign: Option<String>,
    /// The last velocity message heard (reported, not used by the forecast).
    pub velocity: Option<crate::data::report::Velocity>,
    pub history: History,
    /// Time of its last position report, s.
    pub last_position_s: f64,
    /// The field it belongs to (the index into the region's fields; 0 for one scene), in
    /// whose frame `history` is.
    pub field: u32,
}

/// One aircraft not predicted at this update, and why.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct NotPredicted {
    pub id: String,
    pub reason: String,
}

#[derive(Clone, Debug, Default)]
struct Track {
    /// (time s, scene position km), oldest first, no gap over `max_gap_s`.
    samples: Samples,
    /// Last altitude heard and when.
    alt: Option<(f64, f64)>,
    callsign: Option<String>,
    velocity: Option<crate::data::report::Velocity>,
    last_heard_s: f64,
    on_ground: bool,
    /// The field whose frame `samples` are in.
    field: u32,
    /// The router's last full answer for this track (reset when the fields change).
    route: RouteMemo,
    /// A position set aside as implausible, (time s, scene km): if the next one agrees with it
    /// and not with the track, the track starts again from the two.
    pending: Option<(f64, [f64; 3])>,
    /// Times of its recent implausible jumps, newest last (at most [`TWO_PLACES_JUMPS`]).
    jumps: VecDeque<f64>,
}

/// An address with this many implausible jumps within [`TWO_PLACES_WINDOW_S`] reports two
/// places at once (two aircraft sharing an address, a duplicated or spoofed one): one bad decode
/// is one jump, two aircraft alternating on one address are one every report.
pub const TWO_PLACES_JUMPS: usize = 3;
pub const TWO_PLACES_WINDOW_S: f64 = 60.0;
/// It stays so until this long after its last jump: its history may still hold the other place.
pub const TWO_PLACES_HOLD_S: f64 = 60.0;

impl Track {
    /// Records an implausible jump at `t`; returns whether the address now reports two places
    /// at once and did not just before.
    fn jump(&mut self, t: f64) -> bool {
        let before = self.two_places(t);
        if self.jumps.len() == TWO_PLACES_JUMPS {
            self.jumps.pop_front();
        }
        self.jumps.push_back(t);
        !before && self.two_places(t)
    }

    /// Whether [`TWO_PLACES_JUMPS`] implausible jumps fell within [`TWO_PLACES_WINDOW_S`] and
    /// the last of them at most [`TWO_PLACES_HOLD_S`] before `now_s`.
    fn two_places(&self, now_s: f64) -> bool {
        match (self.jumps.front(), self.jumps.back()) {
            (Some(&first), Some(&last)) => {
                self.jumps.len() == TWO_PLACES_JUMPS
                    && last - first <= TWO_PLACES_WINDOW_S
                    && now_s - last <= TWO_PLACES_HOLD_S
            }
            _ => false,
        }
    }

    /// The report's identity fields: when heard, callsign, velocity, altitude, ground state.
    fn note(&mut self, r: &Report) {
        self.last_heard_s = self.last_heard_s.max(r.time_s);
        if let Some(c) = &r.callsign {
            self.callsign = Some(c.clone());
        }
        if r.velocity.is_some() {
            self.velocity = r.velocity;
        }
        if let Some(a) = r.alt_ft {
            self.alt = Some((r.time_s, a));
        }
        if let Some(g) = r.on_ground {
            self.on_ground = g;
            if g {
                self.samples.clear();
            }
        }
    }
}

/// The most samples one track keeps (a history at 1 Hz needs tens; a burst of reports must not
/// grow it).
const MAX_SAMPLES: usize = 4096;
/// The fastest a track may move between two samples, kt (the plausibility envelope's default
/// top speed), plus [`JUMP_SLACK_KM`] for position noise over short intervals.
pub const MAX_JUMP_KT: f64 = 800.0;
pub const JUMP_SLACK_KM: f64 = 0.3;

/// Whether a position at `b` km, `tb` s, can follow one at `a`, `ta` (horizontal distance).
pub(crate) fn plausible(a: [f64; 3], ta: f64, b: [f64; 3], tb: f64) -> bool {
    let d = ((b[0] - a[0]).powi(2) + (b[1] - a[1]).powi(2)).sqrt();
    d <= MAX_JUMP_KT * crate::data::envelope::KT_KM_S * (tb - ta).abs() + JUMP_SLACK_KM
}

/// The closest two samples of a track may be, s (the newest excepted, which the next report may
/// replace): five a second at most.
const MIN_SAMPLE_DT_S: f64 = 0.2;
/// A position without an altitude borrows the last one heard if it is at most this old, s.
const ALT_MAX_AGE_S: f64 = 10.0;

/// Every aircraft heard, by address.
pub struct Tracker {
    /// The fields and which one a position belongs to (one field for a single scene).
    router: Router,
    opts: TrackerOptions,
    hist_len: usize,
    hist_dt_s: f64,
    /// Aircraft with a position inside the radius: at most `max_tracked`. Hashed (with std's
    /// keyed hash, so a feed cannot choose colliding addresses): one look-up per report, where a
    /// B-tree of 20,000 tracks cost a cache miss per level.
    tracks: HashMap<Icao, Track>,
    /// Addresses heard without one (see [`Tracker::ingest`]): at most `max_tracked`.
    heard: HashMap<Icao, Track>,
    /// Feed time of the side table's last sweep.
    heard_swept_s: f64,
    /// Tracks that may be given up when full, (last position s, address), the oldest last:
    /// listed at each [`Tracker::expire`], checked again when used.
    stale: Vec<(f64, Icao)>,
    pub counts: Counts,
}

impl Tracker {
    /// A tracker for `config`'s history shape on `scene`'s frame.
    pub fn new(scene: &Scene, config: &Config, opts: TrackerOptions) -> Result<Tracker> {
        opts.validate()?;
        let origin = [[scene.origin_lat_deg, scene.origin_lon_deg]];
        let place = Place {
            proj: Projection::new(scene),
            radius_km: opts.radius_km,
        };
        let router = Router::new(vec![place], &origin, 0.0)?;
        Tracker::with_router(router, config, opts)
    }

    /// A tracker over a region's fields: each track in the frame of the field `router` gives
    /// it (`opts.radius_km` is not used: each field has its own).
    pub fn with_router(router: Router, config: &Config, opts: TrackerOptions) -> Result<Tracker> {
        opts.validate()?;
        Ok(Tracker {
            router,
            opts,
            hist_len: config.hist_len,
            hist_dt_s: config.hist_dt_s,
            tracks: HashMap::new(),
            heard: HashMap::new(),
            heard_swept_s: f64::NEG_INFINITY,
            stale: Vec::new(),
            counts: Counts::default(),
        })
    }

    /// Whether `icao` holds a tracker slot now.
    pub fn is_tracked(&self, icao: Icao) -> bool {
        self.tracks.contains_key(&icao)
    }

    /// Aircraft tracked now.
    pub fn len(&self) -> usize {
        self.tracks.len()
    }

    pub fn is_empty(&self) -> bool {
        self.tracks.is_empty()
    }

    /// Takes one report. Only a position inside the radius earns a tracker slot: an address
    /// heard without one (a callsign, a velocity, an aircraft 300 km out, or a spoofer sending
    /// 50,000 of them) is remembered in a bounded side table and cannot crowd real traffic out.
    /// Returns the altitude (ft) when the report's position went onto a track: an airborne
    /// position inside the radius, in time order (what `watch --record` writes).
    pub fn ingest(&mut self, r: &Report) -> Option<f64> {
        self.counts.reports += 1;
        let Some(icao) = r.icao else {
            self.counts.without_address += 1;
            return None;
        };
        let (current, mut memo) = self
            .tracks
            .get(&icao)
            .map_or((None, RouteMemo::default()), |t| (Some(t.field), t.route));
        // Converted once: the router measures it against its fields, the field projects it.
        let at = r.position.map(|(lat, lon)| crate::geo::ecef(lat, lon));
        let field = r
            .position
            .zip(at)
            .map(|((lat, lon), p)| self.router.route_memo(lat, lon, p, current, &mut memo));
        let in_range = field.map(|f| f.is_some());
        if current.is_none() {
            if in_range != Some(true) {
                if in_range == Some(false) {
                    self.counts.positions += 1;
                    self.counts.out_of_radius += 1;
                }
                self.remember(icao, r);
                return None;
            }
            if self.tracks.len() >= self.opts.max_tracked && !self.evict_stale(r.time_s) {
                self.counts.over_capacity += 1;
                return None;
            }
            let t = self.heard.remove(&icao).unwrap_or_default();
            self.tracks.insert(icao, t);
        }
        let t = self.tracks.get_mut(&icao).expect("tracked above");
        t.route = memo;
        t.note(r);
        r.position?;
        self.counts.positions += 1;
        if t.on_ground {
            self.counts.on_ground += 1;
            return None;
        }
        let alt = match (r.alt_ft, t.alt) {
            (Some(a), _) => a,
            (None, Some((at, a))) if (r.time_s - at).abs() <= ALT_MAX_AGE_S => a,
            _ => {
                self.counts.without_altitude += 1;
                return None;
            }
        };
        if in_range == Some(false) {
            // Left the radius: the slot goes back, what is known of the aircraft is remembered.
            self.counts.out_of_radius += 1;
            if let Some(mut t) = self.tracks.remove(&icao) {
                t.samples.clear();
                self.keep_heard(icao, t, r.time_s);
            }
            return None;
        }
        let field = field.flatten().expect("in range above");
        if t.field != field {
            if !t.samples.is_empty() {
                // Handed to another field: what the history needs is carried into its frame.
                let (from, to) = (self.router.proj(t.field), self.router.proj(field));
                for p in t.samples.positions_mut() {
                    let (la, lo, ft) = from.to_geodetic(*p);
                    *p = to.to_scene(la, lo, ft);
                }
                self.counts.field_changes += 1;
            }
            t.field = field;
        }
        let p = self
            .router
            .proj(field)
            .to_scene_ecef(at.expect("a position above"), alt);
        match t.samples.last_s() {
            Some(last) if r.time_s < last => {
                self.counts.out_of_order += 1;
                return None;
            }
            Some(last) if r.time_s == last => {
                t.samples.pop_back();
            }
            Some(last) if r.time_s - last > self.opts.max_gap_s => {
                self.counts.track_restarts += 1;
                t.samples.clear();
            }
            _ => {}
        }
        if let Some(&(lt, lp)) = t.samples.ring().back() {
            if !plausible(lp, lt, p, r.time_s) {
                // One position far off the track (a bad decode): set aside, so that it neither
                // bends the history nor makes the envelope refuse the aircraft for a history's
                // length. Two in a row that agree with each other say the track was wrong.
                match t.pending.take() {
                    Some((pt, pp))
                        if pt < r.time_s
                            && r.time_s - pt <= self.opts.max_gap_s
                            && plausible(pp, pt, p, r.time_s) =>
                    {
                        self.counts.track_restarts += 1;
                        self.counts.two_places += u64::from(t.jump(r.time_s));
                        t.samples.clear();
                        t.samples.push_back(pt, pp);
                    }
                    _ => {
                        t.pending = Some((r.time_s, p));
                        self.counts.implausible_jumps += 1;
                        self.counts.two_places += u64::from(t.jump(r.time_s));
                        return None;
                    }
                }
            } else {
                t.pending = None;
            }
        }
        if t.samples.newest_within(MIN_SAMPLE_DT_S) {
            // Kept at least this far apart (the newest excepted): a 1 Hz history needs no more,
            // and a feed at hundreds of reports a second must not cost a ring of thousands.
            t.samples.pop_back();
        }
        t.samples.push_back(r.time_s, p);
        let keep_from = r.time_s - self.hist_dt_s * (self.hist_len as f64) - self.opts.max_gap_s;
        t.samples.prune(keep_from, MAX_SAMPLES);
        Some(alt)
    }

    /// Frees a slot for an aircraft reporting at `now_s`: the track whose last position is the
    /// oldest, if that is over `max_gap_s` ago (its history would restart at its next report,
    /// and it cannot be forecast until then). Otherwise the tracker stays full: addresses that
    /// report every few tens of seconds (a spoofer's) cannot hold real aircraft out for good.
    fn evict_stale(&mut self, now_s: f64) -> bool {
        let limit = now_s - self.opts.max_gap_s;
        while let Some((_, icao)) = self.stale.pop() {
            let Some(t) = self.tracks.get(&icao) else {
                continue;
            };
            if t.samples.last_s().unwrap_or(f64::NEG_INFINITY) < limit {
                let mut t = self.tracks.remove(&icao).expect("looked up above");
                t.samples.clear();
                self.keep_heard(icao, t, now_s);
                self.counts.evicted += 1;
                return true;
            }
        }
        false
    }

    /// What an untracked address told (callsign, velocity, altitude, ground state), for when its
    /// first position inside the radius arrives.
    fn remember(&mut self, icao: Icao, r: &Report) {
        if let Some(t) = self.heard.get_mut(&icao) {
            t.note(r);
            return;
        }
        let mut t = Track::default();
        t.note(r);
        self.keep_heard(icao, t, r.time_s);
    }

    /// Adds to the side table, which holds at most `max_tracked` addresses: when full, those not
    /// heard for [`ALT_MAX_AGE_S`] are dropped (at most once a second of feed time); if it is
    /// still full the address is counted and forgotten.
    fn keep_heard(&mut self, icao: Icao, t: Track, now_s: f64) {
        if self.heard.len() >= self.opts.max_tracked && now_s - self.heard_swept_s >= 1.0 {
            self.heard_swept_s = now_s;
            self.heard
                .retain(|_, h| h.last_heard_s >= now_s - ALT_MAX_AGE_S);
        }
        if self.heard.len() < self.opts.max_tracked {
            self.heard.insert(icao, t);
        } else {
            self.counts.not_remembered += 1;
        }
    }

    /// The fields of the router now.
    pub fn router(&self) -> &Router {
        &self.router
    }

    /// Moves onto a new set of fields (a region's folder changed): `remap[i]` is the new index
    /// of old field `i` if it is still there with the same frame. A track whose field is gone
    /// goes to the field its last position belongs to now, its samples re-projected, or is
    /// dropped (counted) if none holds it.
    pub fn set_router(&mut self, router: Router, remap: &[Option<u32>]) {
        let old = std::mem::replace(&mut self.router, router);
        let mut dropped = 0;
        self.tracks.retain(|_, t| {
            // Of the old fields.
            t.route = RouteMemo::default();
            if let Some(Some(n)) = remap.get(t.field as usize) {
                t.field = *n;
                return true;
            }
            let Some(&(_, last)) = t.samples.ring().back() else {
                // No position yet: it takes a field with its first one.
                t.field = 0;
                return true;
            };
            let from = old.proj(t.field);
            let (lat, lon, _) = from.to_geodetic(last);
            match self.router.route(lat, lon, None) {
                Some(n) => {
                    let to = self.router.proj(n);
                    for p in t.samples.positions_mut() {
                        let (la, lo, ft) = from.to_geodetic(*p);
                        *p = to.to_scene(la, lo, ft);
                    }
                    t.field = n;
                    self.counts.field_changes += 1;
                    true
                }
                None => {
                    dropped += 1;
                    false
                }
            }
        });
        self.counts.dropped += dropped;
    }

    /// Drops every aircraft not heard since `now − drop_after_s`.
    pub fn expire(&mut self, now_s: f64) {
        let before = self.tracks.len();
        let limit = now_s - self.opts.drop_after_s;
        self.tracks.retain(|_, t| t.last_heard_s >= limit);
        self.counts.dropped += (before - self.tracks.len()) as u64;
        self.heard.retain(|_, t| t.last_heard_s >= limit);
        // Only a full tracker needs candidates to give up; a sort per update at most.
        self.stale.clear();
        if self.tracks.len() >= self.opts.max_tracked {
            let gap = now_s - self.opts.max_gap_s;
            self.stale
                .extend(self.tracks.iter().filter_map(|(icao, t)| {
                    let last = t.samples.last_s().unwrap_or(f64::NEG_INFINITY);
                    (last < gap).then_some((last, *icao))
                }));
            self.stale.sort_unstable_by(|a, b| b.0.total_cmp(&a.0));
        }
        // Hash tables keep their capacity: after a burst (a spoofer's, at most max_tracked) it
        // goes back once the tables are mostly empty.
        for table in [&mut self.tracks, &mut self.heard] {
            if table.capacity() > 64 && table.len() < table.capacity() / 4 {
                table.shrink_to(2 * table.len());
            }
        }
    }

    /// The addresses reporting two places at once at `now_s` (see [`TWO_PLACES_JUMPS`]), in
    /// order.
    pub fn two_places(&self, now_s: f64) -> Vec<Icao> {
        let mut v: Vec<Icao> = self
            .tracks
            .iter()
            .filter(|(_, t)| t.two_places(now_s))
            .map(|(i, _)| *i)
            .collect();
        v.sort_unstable();
        v
    }

    /// The history ending at `now_s` of every aircraft that has one, in address order, and the
    /// reason for every other aircraft heard.
    pub fn histories(&self, now_s: f64) -> (Vec<Tracked>, Vec<NotPredicted>) {
        let mut ready = Vec::new();
        let mut not = Vec::new();
        let span = self.hist_dt_s * (self.hist_len - 1) as f64;
        let mut by_address: Vec<(&Icao, &Track)> = self.tracks.iter().collect();
        by_address.sort_unstable_by_key(|(icao, _)| **icao);
        for (icao, t) in by_address {
            let skip = |reason: String| NotPredicted {
                id: icao.to_string(),
                reason,
            };
            if t.on_ground {
                not.push(skip("on the ground".into()));
                continue;
            }
            if t.two_places(now_s) {
                not.push(skip(format!(
                    "the address reports two places at once ({TWO_PLACES_JUMPS} positions too far from its track to be flown within {TWO_PLACES_WINDOW_S:.0} s): a shared, duplicated or spoofed address, not forecast or alerted as one aircraft"
                )));
                continue;
            }
            let ring = t.samples.ring();
            let (Some(&(first, _)), Some(&(last, _))) = (ring.front(), ring.back()) else {
                not.push(skip("no usable position yet".into()));
                continue;
            };
            if now_s - last > self.opts.max_stale_s {
                not.push(skip(format!("last position {:.1} s old", now_s - last)));
                continue;
            }
            if first > now_s - span {
                // Measured back from the update time, not over the samples: reports dated after
                // it (a receiver's clock ahead, within the clock policy's window) are named, so
                // the message cannot read "13 s tracked, needs 10 s".
                let ahead = if last > now_s + 0.5 {
                    format!(
                        "; its latest report is dated {:.1} s after the update time (is the receiver's clock ahead?)",
                        last - now_s
                    )
                } else {
                    String::new()
                };
                not.push(skip(format!(
                    "history too short: {:.1} s tracked up to the update time, needs {span:.0} s{ahead}",
                    (now_s.min(last) - first).max(0.0)
                )));
                continue;
            }
            let points = (0..self.hist_len)
                .map(|i| {
                    let at = now_s - self.hist_dt_s * (self.hist_len - 1 - i) as f64;
                    position_at(ring, at).map(|v| v as f32)
                })
                .collect();
            ready.push(Tracked {
                icao: *icao,
                id: icao.to_string(),
                callsign: t.callsign.clone(),
                velocity: t.velocity,
                history: History::new(points),
                last_position_s: last,
                field: t.field,
            });
        }
        (ready, not)
    }
}

/// The position at `at` (within the samples' span, or up to a few seconds after it).
fn position_at(s: &VecDeque<(f64, [f64; 3])>, at: f64) -> [f64; 3] {
    let lerp = |a: &(f64, [f64; 3]), b: &(f64, [f64; 3]), t: f64| {
        let w = if b.0 > a.0 {
            (t - a.0) / (b.0 - a.0)
        } else {
            0.0
        };
        [0, 1, 2].map(|c| a.1[c] + w * (b.1[c] - a.1[c]))
    };
    let last = s.back().expect("a track with samples");
    if at >= last.0 {
        // Carried forward at the velocity over the last two seconds or more of reports.
        let from = s.iter().rev().find(|p| last.0 - p.0 >= 2.0).or(s.front());
        return match from {
            Some(a) if last.0 > a.0 => lerp(a, last, at),
            _ => last.1,
        };
    }
    let k = s.partition_point(|p| p.0 <= at);
    if k == 0 {
        return s[0].1;
    }
    lerp(&s[k - 1], &s[k.min(s.len() - 1)], at)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_feed_of_hundreds_of_reports_a_second_keeps_a_few_samples() {
        // 200 reports a second for 30 s: the ring holds about five a second of the window a
        // history needs, not 4,096 (tests/tracker.rs checks the history is the same).
        let s = Scene::kbtp();
        let mut t = Tracker::new(&s, &Config::default(), TrackerOptions::default()).unwrap();
        for k in 0..6000 {
            let time = 1000.0 + 0.005 * f64::from(k);
            t.ingest(&Report {
                icao: Some(Icao(0xA0BEEF)),
                time_s: time,
                position: Some((s.origin_lat_deg, s.origin_lon_deg + 1e-4 * (time - 1000.0))),
                alt_ft: Some(3000.0),
                ..Report::default()
            });
        }
        let ring = t.tracks[&Icao(0xA0BEEF)].samples.ring();
        let window = t.hist_dt_s * t.hist_len as f64 + t.opts.max_gap_s;
        assert!(
            ring.len() as f64 <= window / MIN_SAMPLE_DT_S + 2.0,
            "{} samples",
            ring.len()
        );
        let gaps = ring.iter().zip(ring.iter().skip(1)).map(|(a, b)| b.0 - a.0);
        let n = ring.len() - 1;
        assert!(gaps.take(n - 1).all(|d| d >= MIN_SAMPLE_DT_S - 1e-9));
    }
}
