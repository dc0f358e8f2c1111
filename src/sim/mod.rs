//! A traffic simulator for KBTP in the TrajAir frame, or any field of a scene file
//! ([`airport::Airfield`]). **The data it writes are simulated**, not
//! recorded: they imitate the kinds of flight TrajAir holds (see `docs/DATA.md` for the model).
//!
//! Each simulated hour is computed on its own from a seed derived from the data-set seed, the
//! split and the hour index, after 15 minutes of warm-up so that it starts with traffic already
//! in the air; the wind is one smooth function of time for the whole split. So a data set is the
//! same for a seed however many threads write it.

pub mod airport;
pub mod archive;
pub mod coverage;
#[cfg(not(target_arch = "wasm32"))]
pub mod encounter;
pub mod fields;
pub mod flight;
pub mod glider;
pub mod helicopter;
pub mod instrument;
pub mod local;
pub mod noise;
pub mod pilot;
pub mod region;
pub mod routes;
pub mod sbs_log;
pub mod sbs_stream;
pub mod wind;

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};

use crate::data::scene_writer::push_row;
use crate::error::{Error, Result};
use crate::rng::Rng;
use airport::{Airfield, Runway};
use flight::{Aircraft, Leg};
use noise::Measurement;
use routes::Operation;
use wind::Wind;

/// What to simulate.
#[derive(Clone, Debug)]
pub struct SimOptions {
    /// Hours of training data (`train/`) and of test data (`test/`).
    pub train_hours: f64,
    pub test_hours: f64,
    pub seed: u64,
    /// Most aircraft flying in and around the area at once.
    pub max_aircraft: usize,
    /// Apply the ADS-B measurement model (off: exact positions, every second).
    pub noise: bool,
    /// The share of aircraft (0 to 1) recorded as an archive keeps them, one report every 5 s
    /// interpolated to whole seconds ([`archive::resample`]); 0 writes every second measured.
    pub archive_share: f64,
    /// The field (KBTP unless a scene file says otherwise).
    pub airfield: Airfield,
}

/// One recorded sample.
#[derive(Clone, Debug, PartialEq)]
pub struct Sample {
    pub frame: i64,
    pub id: u64,
    /// Exact position, km.
    pub truth: [f64; 3],
    /// What the receiver got (equal to `truth` without noise).
    pub measured: [f64; 3],
    /// (headwind, crosswind) m/s for the active runway.
    pub wind: [f64; 2],
}

/// Mixes numbers into one seed (SplitMix64 finalizer), so derived streams are independent.
pub fn derive_seed(parts: &[u64]) -> u64 {
    let mut h = 0x243F_6A88_85A3_08D3u64;
    for &p in parts {
        h = (h ^ p).wrapping_add(0x9E37_79B9_7F4A_7C15);
        h = (h ^ (h >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        h = (h ^ (h >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        h ^= h >> 31;
    }
    h
}

/// The operations in the order of [`airport::Rates::in_order`] (the draw order of each second).
const OPERATIONS: [Operation; 8] = [
    Operation::StraightOut,
    Operation::CrosswindDeparture,
    Operation::DownwindDeparture,
    Operation::FortyFiveEntry,
    Operation::StraightIn,
    Operation::BaseEntry,
    Operation::TouchAndGo(2),
    Operation::Transient,
];

/// The kinds a field has only when its scene gives their rates ([`airport::Rates::other_kinds`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum OtherKind {
    Aerotow,
    Winch,
    Helicopter,
    Instrument,
}

const OTHER_KINDS: [OtherKind; 4] = [
    OtherKind::Aerotow,
    OtherKind::Winch,
    OtherKind::Helicopter,
    OtherKind::Instrument,
];

/// The aircraft of one `kind` (an aerotow is two), each with whether it carries FLARM (gliders
/// and towplanes) rather than only ADS-B. Ids `id` and `id + 1`.
fn spawn_other(
    kind: OtherKind,
    id: u64,
    field: &Airfield,
    runway: Runway,
    rng: &mut Rng,
) -> Vec<(Aircraft, bool)> {
    match kind {
        OtherKind::Aerotow | OtherKind::Winch => {
            let launch = if kind == OtherKind::Aerotow {
                glider::Launch::Aerotow
            } else {
                glider::Launch::Winch
            };
            let (g, towplane) = glider::launch(id, launch, field, runway, rng);
            std::iter::once(g)
                .chain(towplane)
                .map(|a| (a, true))
                .collect()
        }
        OtherKind::Helicopter | OtherKind::Instrument => {
            let dir = if rng.chance(0.5) {
                flight::Direction::Arrival
            } else {
                flight::Direction::Departure
            };
            let a = if kind == OtherKind::Helicopter {
                helicopter::build(id, dir, runway, rng)
            } else {
                instrument::build(id, dir, field, runway, rng)
            };
            vec![(a, false)]
        }
    }
}

const WARM_UP_S: i64 = 900;
/// Pattern aircraft closer than this to a spawn point (horizontally, with < 300 m height
/// difference) hold the spawn back, km.
const SPAWN_CLEAR_KM: f64 = 2.0;

/// Simulates `seconds` seconds of hour `hour` of a split whose seed is `split_seed` at `field`.
/// Frames run from 0; ids are `hour · 1000 + n`.
pub fn simulate_hour(
    field: &Airfield,
    split_seed: u64,
    hour: u64,
    seconds: i64,
    max_aircraft: usize,
    noise: bool,
) -> Vec<Sample> {
    let mut sim = HourSim::new(field, split_seed, hour, max_aircraft, noise);
    let mut out = Vec::new();
    while sim.next_second() < seconds {
        sim.step(&mut out);
    }
    out
}

/// One simulated hour of a field, second by second: what [`simulate_hour`] collects, for a
/// caller that cannot hold an hour of samples (a region's hundreds of fields). It starts with
/// the 15 minutes of warm-up, which record nothing.
pub struct HourSim<'a> {
    field: &'a Airfield,
    wind: Wind,
    rng: Rng,
    intensity: f64,
    flying: Vec<(Aircraft, Measurement)>,
    pending: Vec<(Operation, i64)>,
    others: Vec<(OtherKind, i64)>,
    next_id: u64,
    hour: u64,
    max_aircraft: usize,
    noise: bool,
    /// The second the next [`HourSim::step`] simulates (from `-WARM_UP_S`).
    t: i64,
}

impl<'a> HourSim<'a> {
    pub fn new(
        field: &'a Airfield,
        split_seed: u64,
        hour: u64,
        max_aircraft: usize,
        noise: bool,
    ) -> HourSim<'a> {
        let wind = Wind::new(split_seed);
        let mut rng = Rng::new(derive_seed(&[split_seed, hour]));
        let intensity = rng.range(0.3, 1.6);
        HourSim {
            field,
            wind,
            rng,
            intensity,
            flying: Vec::new(),
            pending: Vec::new(),
            others: Vec::new(),
            next_id: hour * 1000,
            hour,
            max_aircraft,
            noise,
            t: -WARM_UP_S,
        }
    }

    /// The second (frame) the next step simulates; negative during the warm-up.
    pub fn next_second(&self) -> i64 {
        self.t
    }

    /// Aircraft in the air now.
    pub fn flying(&self) -> usize {
        self.flying.len()
    }

    /// Simulates one second, appending what the receiver recorded of it to `out`.
    pub fn step(&mut self, out: &mut Vec<Sample>) {
        let (field, hour, max_aircraft, noise) =
            (self.field, self.hour, self.max_aircraft, self.noise);
        let (rng, flying, pending, others) = (
            &mut self.rng,
            &mut self.flying,
            &mut self.pending,
            &mut self.others,
        );
        let mut next_id = self.next_id;
        let t = self.t;
        self.t += 1;
        let intensity = self.intensity;
        let rates = field.rates.in_order();
        let t_base = hour as i64 * 3600;
        let t_abs = (t_base + t) as f64;
        let wind = &self.wind;
        let end = wind.active_end(t_abs);
        let runway = field.runway(end);
        for (&op, &rate) in OPERATIONS.iter().zip(&rates) {
            if rng.chance(rate * intensity / 3600.0) {
                let op = match op {
                    Operation::TouchAndGo(_) => Operation::TouchAndGo(rng.below(4) as u8),
                    o => o,
                };
                pending.push((op, t));
            }
        }
        // The other kinds, only at a field that has them (no draws otherwise).
        for (kind, rate) in OTHER_KINDS.into_iter().zip(field.rates.other_kinds()) {
            if rate > 0.0 && rng.chance(rate * intensity / 3600.0) {
                others.push((kind, t));
            }
        }
        others.retain(|&(_, since)| t - since < 600);
        if let Some(&(kind, _)) = others.first() {
            let uses_runway = kind != OtherKind::Helicopter;
            let own = flying.iter().filter(|(a, _)| !a.distant).count();
            if own + 2 <= max_aircraft
                && (!uses_runway || clear_to_spawn(Operation::StraightOut, field, runway, flying))
                && next_id + 2 < hour * 1000 + 999
            {
                for (a, flarm) in spawn_other(kind, next_id, field, runway, rng) {
                    let m = if flarm {
                        Measurement::flarm(rng)
                    } else {
                        Measurement::random(rng)
                    };
                    flying.push((a, m));
                }
                next_id += 2;
                others.remove(0);
            }
        }
        // Distant traffic, only with a wide coverage (no draws otherwise), on top of the
        // field's own aircraft.
        if field.coverage.wide()
            && rng.chance(coverage::DISTANT_PER_HOUR * intensity / 3600.0)
            && flying.iter().filter(|(a, _)| a.distant).count() < coverage::MAX_DISTANT
            && next_id < hour * 1000 + 999
        {
            let a = coverage::distant(next_id, field, runway, rng);
            next_id += 1;
            flying.push((a, Measurement::random(rng)));
        }
        // Spawn what is clear to go; requests wait up to 10 minutes, then are given up.
        pending.retain(|&(_, since)| t - since < 600);
        let mut i = 0;
        while i < pending.len() {
            let (op, _) = pending[i];
            if flying.iter().filter(|(a, _)| !a.distant).count() < max_aircraft
                && clear_to_spawn(op, field, runway, flying)
                && next_id < hour * 1000 + 999
            {
                let a = routes::build(next_id, op, field, runway, rng);
                next_id += 1;
                flying.push((a, Measurement::random(rng)));
                pending.remove(i);
            } else {
                i += 1;
            }
        }
        // Go-arounds, only at a field that has them: about `go_around` % of the circuit flyers'
        // finals (not gliders, nor instrument traffic, which has no circuit) are abandoned
        // between 3 and 0.5 km out (some 40 s of final at pattern speeds).
        if field.rates.go_around > 0.0 {
            let per_second = 1.0 - (1.0 - field.rates.go_around / 100.0).powf(1.0 / 40.0);
            for (a, _) in flying.iter_mut() {
                let thr = a.runway.threshold();
                let candidate = a.glider.is_none()
                    && a.pilot.downwind_offset > 0.0
                    && !a.went_around
                    && a.leg() == Leg::Final
                    && (0.5..3.0).contains(&(a.pos[0] - thr[0]).hypot(a.pos[1] - thr[1]));
                if candidate && rng.chance(per_second) {
                    routes::go_around(a, field, rng);
                }
            }
        }
        let air = wind.velocity(t_abs).map(|v| v / 1000.0);
        let components = wind.components(t_abs, end);
        for k in 0..flying.len() {
            let (slow, extend) = sequencing(k, flying);
            flying[k].0.step(air, slow, extend);
        }
        for (a, m) in flying.iter_mut() {
            let from_ends = field.distance_to_runway_ends([a.pos[0], a.pos[1]]);
            let radius = field.coverage.radius_km;
            a.entered |= from_ends <= radius;
            if a.entered && from_ends > radius + 0.5 {
                a.done = true;
            }
            let measured = if noise {
                m.measure(a.pos, rng)
            } else {
                Some(a.pos)
            };
            if t >= 0 && !a.done {
                if let Some(p) = measured.filter(|p| field.recorded(*p)) {
                    out.push(Sample {
                        frame: t,
                        id: a.id,
                        truth: a.pos,
                        measured: p,
                        wind: components,
                    });
                }
            }
        }
        flying.retain(|(a, _)| !a.done);
        self.next_id = next_id;
    }
}

/// Whether `op` may start now without putting two aircraft on top of each other.
fn clear_to_spawn(
    op: Operation,
    field: &Airfield,
    runway: Runway,
    flying: &[(Aircraft, Measurement)],
) -> bool {
    if op == Operation::Transient {
        return true;
    }
    let departure = !matches!(
        op,
        Operation::FortyFiveEntry | Operation::StraightIn | Operation::BaseEntry
    );
    let at = routes::spawn_point(op, runway);
    flying.iter().all(|(a, _)| {
        if !a.in_pattern {
            return true;
        }
        let near = (a.pos[0] - at[0]).hypot(a.pos[1] - at[1]) < SPAWN_CLEAR_KM
            && a.pos[2] < field.pattern_km() + 0.3;
        let runway_busy =
            departure && matches!(a.leg(), Leg::Final | Leg::Roll | Leg::Base | Leg::Upwind);
        !near && !runway_busy
    })
}

/// (slow down, extend downwind) for aircraft `k`: slow when another aircraft is within 1.2 km
/// ahead at a similar height; extend the downwind while an aircraft on base or final is still
/// more than 1.5 km from the threshold.
fn sequencing(k: usize, flying: &[(Aircraft, Measurement)]) -> (bool, bool) {
    let a = &flying[k].0;
    if !a.in_pattern {
        return (false, false);
    }
    let (s, c) = a.heading.sin_cos();
    let mut slow = false;
    let mut extend = false;
    for (j, (b, _)) in flying.iter().enumerate() {
        if j == k || !b.in_pattern {
            continue;
        }
        let (dx, dy) = (b.pos[0] - a.pos[0], b.pos[1] - a.pos[1]);
        let dist = dx.hypot(dy);
        let ahead = dx * c + dy * s > dist * 0.7;
        if ahead && dist < 1.2 && (b.pos[2] - a.pos[2]).abs() < 0.15 {
            slow = true;
        }
        if a.leg() == Leg::Downwind && a.next + 1 < a.route.len() && a.route[a.next].arrive {
            let t = b.runway.threshold();
            let to_threshold = (b.pos[0] - t[0]).hypot(b.pos[1] - t[1]);
            if matches!(b.leg(), Leg::Base | Leg::Final) && to_threshold > 1.5 {
                extend = true;
            }
        }
    }
    (slow, extend)
}

/// The scene-file text of `samples` (measured positions).
pub fn scene_text(samples: &[Sample]) -> String {
    let mut s = String::with_capacity(samples.len() * 48);
    for x in samples {
        push_row(&mut s, x.frame, &x.id.to_string(), x.measured, x.wind);
    }
    s
}

/// The most simulated hours per split: the hour files are numbered with four digits (so that
/// path order is time order), and 9,999 hours of six aircraft is about 10 GB of text.
pub const MAX_HOURS: f64 = 9999.0;
/// The most aircraft flying at once (the pattern of one field does not hold more).
pub const MAX_AIRCRAFT: usize = 64;

impl SimOptions {
    /// Checks the options against [`MAX_HOURS`] and [`MAX_AIRCRAFT`] before anything is written.
    pub fn validate(&self) -> Result<()> {
        for (name, h) in [("train", self.train_hours), ("test", self.test_hours)] {
            if !(h.is_finite() && (0.0..=MAX_HOURS).contains(&h)) {
                return Err(Error::Config(format!(
                    "{name} hours = {h}: it must be between 0 and {MAX_HOURS} (docs/LIMITS.md)"
                )));
            }
        }
        self.airfield.validate()?;
        if !(self.archive_share.is_finite() && (0.0..=1.0).contains(&self.archive_share)) {
            return Err(Error::Config(format!(
                "archive share = {}: it must be between 0 and 1",
                self.archive_share
            )));
        }
        if !(1..=MAX_AIRCRAFT).contains(&self.max_aircraft) {
            return Err(Error::Config(format!(
                "max_aircraft = {}: it must be between 1 and {MAX_AIRCRAFT} (docs/LIMITS.md)",
                self.max_aircraft
            )));
        }
        Ok(())
    }
}

/// Mixed into the seed of the draws of [`archive::resample`], apart from the hour's own stream.
const ARCHIVE_STREAM: u64 = 0xA5C1_1E5A;

/// What [`write_dataset`] wrote.
#[derive(Clone, Debug, Default)]
pub struct Report {
    pub files: usize,
    pub rows: usize,
    pub aircraft: usize,
}

/// Writes `out/train/hour-NNNN.txt` and `out/test/hour-NNNN.txt`, one file per simulated hour
/// (the last one shorter for a fractional hour count), on all available cores.
pub fn write_dataset(out: &Path, opts: &SimOptions) -> Result<Report> {
    opts.validate()?;
    let mut jobs: Vec<(PathBuf, u64, u64, i64)> = Vec::new();
    for (split, (name, hours)) in [("train", opts.train_hours), ("test", opts.test_hours)]
        .into_iter()
        .enumerate()
    {
        let dir = out.join(name);
        std::fs::create_dir_all(&dir).map_err(|e| Error::io(&dir, e))?;
        let split_seed = derive_seed(&[opts.seed, split as u64]);
        let total_s = (hours * 3600.0).round() as i64;
        let mut h = 0;
        while h * 3600 < total_s {
            let seconds = (total_s - h * 3600).min(3600);
            jobs.push((
                dir.join(format!("hour-{h:04}.txt")),
                split_seed,
                h as u64,
                seconds,
            ));
            h += 1;
        }
    }
    let next = AtomicUsize::new(0);
    let threads = std::thread::available_parallelism()
        .map_or(1, |n| n.get())
        .min(jobs.len().max(1));
    let results: Vec<Result<Report>> = std::thread::scope(|scope| {
        let handles: Vec<_> = (0..threads)
            .map(|_| {
                scope.spawn(|| {
                    let mut r = Report::default();
                    loop {
                        let i = next.fetch_add(1, Ordering::Relaxed);
                        let Some((path, seed, hour, seconds)) = jobs.get(i) else {
                            return Ok(r);
                        };
                        let samples = simulate_hour(
                            &opts.airfield,
                            *seed,
                            *hour,
                            *seconds,
                            opts.max_aircraft,
                            opts.noise,
                        );
                        let samples = archive::resample(
                            samples,
                            opts.archive_share,
                            derive_seed(&[*seed, *hour, ARCHIVE_STREAM]),
                        );
                        let mut ids: Vec<u64> = samples.iter().map(|s| s.id).collect();
                        ids.sort_unstable();
                        ids.dedup();
                        crate::files::write_atomically(path, scene_text(&samples).as_bytes())?;
                        r.files += 1;
                        r.rows += samples.len();
                        r.aircraft += ids.len();
                    }
                })
            })
            .collect();
        handles
            .into_iter()
            .map(|h| {
                h.join()
                    .unwrap_or_else(|_| Err(Error::Config("simulator thread panicked".into())))
            })
            .collect()
    });
    let mut total = Report::default();
    for r in results {
        let r = r?;
        total.files += r.files;
        total.rows += r.rows;
        total.aircraft += r.aircraft;
    }
    Ok(total)
}
