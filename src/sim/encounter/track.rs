//! One aircraft's track from an uncorrelated model (MATLAB's `sample2track`, with the rejection
//! of `UncorEncounterModel/sample` and `/track`).
//!
//! The initial network gives the altitude layer `L` (ft above ground), the speed `v` (kt) and the
//! first acceleration `\dot v` (kt/s), vertical rate `\dot h` (ft/min) and turn rate `\dot \psi`
//! (°/s); the transition network moves the last three second by second ([`super::dbn`]), each
//! bin made a value as [`super::values`] says. From heading 0 (north) at the origin, at 1 Hz:
//!
//! ```text
//! h[k+1] = h[k] + ḣ[k] / 60            (ft)
//! v[k+1] = v[k] + v̇[k]                 (kt)
//! ψ[k+1] = ψ[k] + ψ̇[k]                 (°, clockwise from north)
//! (e, n)[k+1] = (e, n)[k] + v[k]·(sin ψ[k], cos ψ[k])·1.68781 ft/s per kt
//! ```
//!
//! A track is drawn again (up to [`MAX_TRIES`] times) unless its first vertical rate is below its
//! airspeed and, at every second, its altitude, speed and vertical rate keep the
//! [`limits`](super::limits) of its initial state.

use super::bn::{self, Prior, Start};
use super::dbn;
use super::limits::{limits, Limits};
use super::model::Model;
use super::values::{over_time, Values};
use crate::error::{Error, Result};
use crate::rng::Rng;

/// Feet per second in a knot (1852 m per nautical mile, 0.3048 m per foot).
pub const KT_FTPS: f64 = 1852.0 / 0.3048 / 3600.0;
/// The longest track, seconds.
pub const MAX_SECONDS: usize = 3600;
/// Draws per accepted track before giving up with an error.
pub const MAX_TRIES: usize = 10_000;

/// The labels the uncorrelated sampler needs, in the order of [`Kinematics`]' fields.
pub const LABELS: [&str; 5] = ["L", "v", "\\dot v", "\\dot h", "\\dot \\psi"];

/// Where a model keeps the variables a track is made of.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Kinematics {
    pub altitude: usize,
    pub speed: usize,
    pub accel: usize,
    pub vertical: usize,
    pub turn: usize,
}

impl Kinematics {
    /// The variables of [`LABELS`] in `model`: the first two with bin edges, the last three
    /// changing over time.
    pub fn find(model: &Model) -> Result<Kinematics> {
        let origin = model.origin.display();
        let mut idx = [0; 5];
        for (slot, label) in idx.iter_mut().zip(LABELS) {
            *slot = model.variable(label).ok_or_else(|| {
                Error::Config(format!(
                    "{origin}: no variable `{label}`; a track needs {}",
                    LABELS.join(", ")
                ))
            })?;
        }
        let [altitude, speed, accel, vertical, turn] = idx;
        for v in [altitude, speed, accel, vertical, turn] {
            if model.values[v] == Values::Categorical {
                return Err(Error::Config(format!(
                    "{origin}: `{}` has no bin edges (`*`); a track needs its values",
                    model.initial.labels[v]
                )));
            }
        }
        let dynamic = model.dynamic();
        for v in [accel, vertical, turn] {
            if !dynamic.contains(&v) {
                return Err(Error::Config(format!(
                    "{origin}: `{}` does not change over time (no `(t+1)` variable)",
                    model.initial.labels[v]
                )));
            }
        }
        Ok(Kinematics {
            altitude,
            speed,
            accel,
            vertical,
            turn,
        })
    }
}

/// A sampled track at 1 Hz from second 0.
#[derive(Clone, Debug, PartialEq)]
pub struct Track {
    /// (east, north, up) ft; up is above ground.
    pub points: Vec<[f64; 3]>,
    /// Speed at each point, kt.
    pub speed_kt: Vec<f64>,
    /// The vertical rate (ft/min) and turn rate (°/s) flown from each point to the next.
    pub vertical_fpm: Vec<f64>,
    pub turn_dps: Vec<f64>,
    /// The initial network's bins.
    pub initial: Vec<usize>,
    /// The limits it was checked against.
    pub limits: Limits,
}

/// Counts of what sampling did, for the summary line and the tests.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Stats {
    /// Tracks drawn and drawn again for breaking a limit.
    pub drawn: u64,
    pub rejected: u64,
    /// Draws from a column without counts (initial: uniform; transition: kept its bin).
    pub empty_initial: u64,
    pub held_transition: u64,
    /// Pairs of tracks that could not be placed as an encounter ([`super::pair::place`]).
    pub unplaced: u64,
}

/// Tracks of one uncorrelated model.
#[derive(Clone, Debug)]
pub struct Uncorrelated<'m> {
    pub model: &'m Model,
    pub kin: Kinematics,
    pub prior: Prior,
}

impl<'m> Uncorrelated<'m> {
    /// The sampler of `model`, which needs a transition network and the variables of [`LABELS`].
    pub fn new(model: &'m Model) -> Result<Uncorrelated<'m>> {
        if model.transition.is_none() {
            return Err(Error::Config(format!(
                "{}: no transition network (`# labels_transition` …); an uncorrelated track needs one",
                model.origin.display()
            )));
        }
        Ok(Uncorrelated {
            model,
            kin: Kinematics::find(model)?,
            prior: Prior::Constant(0.0),
        })
    }

    /// A track of `seconds` seconds (`seconds + 1` points) from the presets `start`, whatever
    /// limits it breaks.
    pub fn draw(&self, start: &Start, seconds: usize, rng: &mut Rng, stats: &mut Stats) -> Track {
        let m = self.model;
        let k = self.kin;
        let mut x = vec![0; m.initial.labels.len()];
        stats.empty_initial += bn::sample(&m.initial, start, self.prior, rng, &mut x) as u64;
        let transition = m.transition.as_ref().expect("checked in new");
        let run = dbn::run(transition, &x, seconds, self.prior, rng);
        stats.held_transition += run.held as u64;
        let series = |v: usize, rng: &mut Rng| {
            over_time(&m.values[v], &run.series(v), m.resample_rates[v], rng)
        };
        let accel = series(k.accel, rng);
        let vertical_fpm = series(k.vertical, rng);
        let turn_dps = series(k.turn, rng);
        let mut h = m.values[k.altitude].value(x[k.altitude], rng);
        let mut v = m.values[k.speed].value(x[k.speed], rng);
        let (mut e, mut n, mut psi) = (0.0f64, 0.0f64, 0.0f64);
        let mut points = Vec::with_capacity(seconds + 1);
        let mut speed_kt = Vec::with_capacity(seconds + 1);
        points.push([e, n, h]);
        speed_kt.push(v);
        for s in 0..seconds {
            let (sin, cos) = psi.to_radians().sin_cos();
            e += v * KT_FTPS * sin;
            n += v * KT_FTPS * cos;
            h += vertical_fpm[s] / 60.0;
            v += accel[s];
            psi += turn_dps[s];
            points.push([e, n, h]);
            speed_kt.push(v);
        }
        let limits = limits(m, &x, k.speed, k.vertical, k.altitude);
        Track {
            points,
            speed_kt,
            vertical_fpm,
            turn_dps,
            initial: x,
            limits,
        }
    }

    /// Whether `t` keeps its limits (and climbs or descends slower than it flies).
    pub fn accepts(&self, t: &Track) -> bool {
        let l = t.limits;
        let within = |x: f64, (lo, hi): (f64, f64)| x >= lo && x <= hi;
        t.speed_kt[0] * KT_FTPS > t.vertical_fpm.first().map_or(0.0, |h| h.abs() / 60.0)
            && t.points.iter().all(|p| within(p[2], l.agl_ft))
            && t.speed_kt.iter().all(|&v| within(v, l.speed_kt))
            && t.vertical_fpm.iter().all(|h| h.abs() <= l.vertical_fpm)
    }

    /// A track that keeps its limits, from at most [`MAX_TRIES`] draws.
    pub fn track(
        &self,
        start: &Start,
        seconds: usize,
        rng: &mut Rng,
        stats: &mut Stats,
    ) -> Result<Track> {
        if !(1..=MAX_SECONDS).contains(&seconds) {
            return Err(Error::Config(format!(
                "a track of {seconds} s: give 1 to {MAX_SECONDS} s"
            )));
        }
        for _ in 0..MAX_TRIES {
            let t = self.draw(start, seconds, rng, stats);
            stats.drawn += 1;
            if self.accepts(&t) {
                return Ok(t);
            }
            stats.rejected += 1;
        }
        Err(Error::Config(format!(
            "{}: no track of {seconds} s within the model's dynamic limits in {MAX_TRIES} draws",
            self.model.origin.display()
        )))
    }
}
