//! Two flights of the field simulator made one encounter ([`super::scenario`]): each aircraft is
//! flown alone, second by second, from its own start; a pair of seconds where their paths come
//! close in the parts of the flights the scenario names (`Zone`s) is drawn, and the second
//! aircraft's whole flight shifted in time so that it is there then, give or take a jitter of
//! up to [`JITTER_S`] s. The jitter makes some encounters lose separation and others pass near,
//! as the LL pairing does with its miss distances ([`super::pair`]): an [`Outcome`] drawn once
//! per encounter, with probability ½ a loss of separation (1,500 ft / 450 ft), otherwise a pass
//! within twice that box without one, and the encounter drawn until it has it.
//!
//! The 180 s encounter window puts the closest approach 60 … 100 s in (as [`super::pair`]),
//! and an encounter is drawn again unless both aircraft are in the air and out of the loss box
//! for at least [`MIN_LEAD_S`] s before the loss (or the closest approach): a warning 30 s ahead
//! is possible for every loss in the set.

use super::pair::{LOSS_FT, SECONDS, TCA_S};
use super::Encounter;
use crate::geo::FT_KM;
use crate::rng::Rng;
use crate::sim::flight::{Aircraft, Leg};

/// How far the second aircraft's flight is moved in time from the drawn meeting, s (either way).
pub const JITTER_S: i64 = 25;
/// Seconds both aircraft fly, apart, in the encounter before its loss or closest approach.
pub const MIN_LEAD_S: i64 = 45;
/// Longest flight flown for a scenario, s.
pub const MAX_FLIGHT_S: usize = 2400;
/// Jitters tried per meeting before the pair is drawn again.
const JITTER_TRIES: usize = 24;
/// Paths "come close" at a meeting within this horizontally (km) and vertically (ft).
const MEET_KM: f64 = 0.35;
const MEET_FT: f64 = 300.0;

/// One second of a flight.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct State {
    /// Scene frame, km (height MSL).
    pub pos: [f64; 3],
    pub leg: Leg,
    pub circling: bool,
    pub went_around: bool,
    /// Above the ground by more than 50 ft.
    pub airborne: bool,
}

/// Which seconds of a flight a meeting may be drawn at.
pub type Zone = fn(&State) -> bool;

/// A flight: its states from its first second.
pub type Flight = Vec<State>;

/// Flies `a` alone in a steady `wind` (km/s) until it lands or leaves, at most
/// [`MAX_FLIGHT_S`]; `hook` sees it before each second (a go-around is started there).
pub fn fly(mut a: Aircraft, wind: [f64; 2], mut hook: impl FnMut(&mut Aircraft)) -> Flight {
    let ground = a.runway.elevation_km;
    let mut out = Vec::with_capacity(600);
    for _ in 0..MAX_FLIGHT_S {
        out.push(State {
            pos: a.pos,
            leg: a.leg(),
            circling: a.circling,
            went_around: a.went_around,
            airborne: a.pos[2] > ground + 50.0 * FT_KM,
        });
        if a.done {
            break;
        }
        hook(&mut a);
        a.step(wind, false, false);
    }
    out
}

/// Two flights and where each may meet the other.
pub struct Pair {
    pub a: Flight,
    pub b: Flight,
    pub zone_a: Zone,
    pub zone_b: Zone,
}

/// Why a pair gave no encounter.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Miss {
    /// Their zones never come close.
    NoMeeting,
    /// No jitter gave the drawn outcome with the lead the window needs.
    NoOutcome,
}

/// The normalised distance at a second: below 1 inside the loss box.
fn box_distance(a: &State, b: &State) -> f64 {
    let h = (a.pos[0] - b.pos[0]).hypot(a.pos[1] - b.pos[1]) / FT_KM;
    let v = (a.pos[2] - b.pos[2]).abs() / FT_KM;
    (h / LOSS_FT.0).max(v / LOSS_FT.1)
}

/// What an encounter is drawn to do.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Outcome {
    /// Lose separation.
    Loss,
    /// Pass within twice the loss box without losing separation.
    Near,
    /// Either, as the jitter falls (gliders sharing a thermal, which lose separation nearly
    /// whenever they meet there).
    Either,
}

impl Outcome {
    /// Loss or near, ½ each.
    pub fn draw(rng: &mut Rng) -> Outcome {
        if rng.chance(0.5) {
            Outcome::Loss
        } else {
            Outcome::Near
        }
    }
}

/// `pair` made an encounter with outcome `want`, or why not. `field_km` is the field elevation
/// (heights in the encounter are above it).
pub fn place(pair: &Pair, want: Outcome, field_km: f64, rng: &mut Rng) -> Result<Encounter, Miss> {
    let meet: Vec<(usize, usize)> = (0..pair.a.len())
        .step_by(2)
        .filter(|&i| pair.a[i].airborne && (pair.zone_a)(&pair.a[i]))
        .flat_map(|i| {
            (0..pair.b.len())
                .step_by(2)
                .filter(move |&j| pair.b[j].airborne && (pair.zone_b)(&pair.b[j]))
                .map(move |j| (i, j))
        })
        .filter(|&(i, j)| {
            let (p, q) = (pair.a[i].pos, pair.b[j].pos);
            (p[0] - q[0]).hypot(p[1] - q[1]) < MEET_KM && (p[2] - q[2]).abs() < MEET_FT * FT_KM
        })
        .collect();
    if meet.is_empty() {
        return Err(Miss::NoMeeting);
    }
    let (i, j) = meet[rng.below(meet.len())];
    for _ in 0..JITTER_TRIES {
        let jitter = rng.below(2 * JITTER_S as usize + 1) as i64 - JITTER_S;
        // b's second k flies at a's second k + shift.
        let shift = i as i64 - j as i64 + jitter;
        if let Some(e) = window(pair, shift, want, field_km, rng) {
            return Ok(e);
        }
    }
    Err(Miss::NoOutcome)
}

/// The encounter of `pair` with b shifted by `shift` s, if it has the outcome wanted and the
/// lead the window needs.
fn window(
    pair: &Pair,
    shift: i64,
    want: Outcome,
    field_km: f64,
    rng: &mut Rng,
) -> Option<Encounter> {
    let (a, b) = (&pair.a, &pair.b);
    let lo = shift.max(0);
    let hi = (a.len() as i64).min(b.len() as i64 + shift);
    let both = |t: i64| {
        let (p, q) = (&a[t as usize], &b[(t - shift) as usize]);
        (p.airborne && q.airborne).then(|| box_distance(p, q))
    };
    // Closest approach and first loss over the seconds both fly.
    let (mut tca, mut best, mut onset) = (None, f64::INFINITY, None);
    for t in lo..hi {
        if let Some(d) = both(t) {
            if d < best {
                (tca, best) = (Some(t), d);
            }
            if d < 1.0 && onset.is_none() {
                onset = Some(t);
            }
        }
    }
    let tca = tca?;
    let lost = best < 1.0;
    let fits = match want {
        Outcome::Loss => lost,
        Outcome::Near => !lost,
        Outcome::Either => true,
    };
    if !fits || best >= 2.0 {
        return None;
    }
    let w0 = tca - rng.range(TCA_S.0 as f64, TCA_S.1 as f64 + 1.0).floor() as i64;
    // Both flying, apart, for the lead before the loss (or the closest approach).
    let key = onset.unwrap_or(tca);
    let from = key - MIN_LEAD_S;
    if from < w0.max(lo) || (from..key).any(|t| both(t).is_none_or(|d| d < 1.0)) {
        return None;
    }
    let track = |f: &Flight, offset: i64| {
        let first = (offset - w0).max(0);
        let points: Vec<[f64; 3]> = (w0 + first..=w0 + SECONDS as i64)
            .map(|t| t - offset)
            .take_while(|&k| (k as usize) < f.len())
            .map(|k| {
                let p = f[k as usize].pos;
                [p[0] / FT_KM, p[1] / FT_KM, (p[2] - field_km) / FT_KM]
            })
            .collect();
        (first as usize, points)
    };
    let (p, q) = (&a[tca as usize], &b[(tca - shift) as usize]);
    Some(Encounter {
        tracks: [track(a, 0), track(b, shift)],
        tca_s: (tca - w0) as usize,
        hmd_ft: (p.pos[0] - q.pos[0]).hypot(p.pos[1] - q.pos[1]) / FT_KM,
        vmd_ft: (q.pos[2] - p.pos[2]) / FT_KM,
    })
}
