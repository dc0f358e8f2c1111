//! Encounters of the correlated terminal model (MATLAB's `@CorTerminalModel`): its encounter
//! geometry network samples both aircraft together at their closest point of approach near a
//! runway: each one's intent (ownship landing or taking off, intruder landing, taking off or in
//! transit), distance (nm) and bearing (°) from the runway, altitude (ft above it), speed (ft/s)
//! and heading (°), in the model's runway frame: `x` to the right of the runway, `y` along its
//! landing direction, angles counterclockwise from `x` (a heading of 90° lands).
//!
//! **The trajectories are not the model's.** MIT LL grows each aircraft's path forward and
//! backward from that state with six further trajectory networks, which are not in the copy of
//! the repository this project could read. Here each aircraft flies straight through its sampled
//! state at its sampled speed, descending on a 3° path when landing, climbing at 3° when taking
//! off, level in transit; a landing track ends within 0.25 NM of the runway (where MATLAB stops
//! propagating), a take-off track starts there, and no track goes below the ground.
//!
//! The sampled state is put at a second `t_ca` drawn as for the uncorrelated pairs
//! ([`super::pair::TCA_S`]), the runway at the scene origin with its landing direction along the
//! scene's x. As `CorTerminalModel/track` does, a sample is drawn again when either speed is
//! outside the generic aircraft's 50-506 ft/s, when the tracks' actual closest approach is more
//! than 10 s from `t_ca` or they share fewer than 30 s, or when a transit intruder passes within
//! 2.5 NM of the runway below 750 ft. The miss distances are those of the flown tracks: the
//! model's, not drawn.

use super::bn::{self, Prior, Start};
use super::pair::{SECONDS, TCA_S};
use super::track::Stats;
use super::{Encounter, Model};
use crate::error::{Error, Result};
use crate::rng::Rng;

/// The variables the terminal geometry needs, per aircraft after the intent.
pub const LABELS: [&str; 12] = [
    "own_intent",
    "own_distance",
    "own_bearing",
    "own_alt",
    "own_speed",
    "own_heading",
    "int_intent",
    "int_distance",
    "int_bearing",
    "int_alt",
    "int_speed",
    "int_heading",
];

/// Feet in a nautical mile.
const NM_FT: f64 = 6076.115;
/// The generic aircraft's speeds (`getDynamicLimits`, `GENERIC`), ft/s.
pub const SPEED_FTPS: (f64, f64) = (50.0, 506.0);
/// The climb and descent path of take-offs and landings, degrees.
pub const PATH_DEG: f64 = 3.0;
/// How far the flown closest approach may be from `t_ca`, and the least time both fly, s.
pub const MAX_CPA_SHIFT_S: usize = 10;
pub const MIN_OVERLAP_S: usize = 30;
/// Where landings end and take-offs start: this close to the runway, NM.
pub const RUNWAY_NM: f64 = 0.25;
/// A transit intruder may not pass this close to the runway (NM) this low (ft).
pub const TRANSIT_CLEAR: (f64, f64) = (2.5, 750.0);
/// Samples per encounter before giving up with an error.
pub const MAX_TRIES: usize = 100_000;

/// Intents as the model numbers them.
const LANDING: usize = 1;
const TAKEOFF: usize = 2;

/// One aircraft's sampled state at closest approach.
#[derive(Clone, Copy, Debug, PartialEq)]
struct State {
    intent: usize,
    distance_nm: f64,
    bearing_deg: f64,
    alt_ft: f64,
    speed_ftps: f64,
    heading_deg: f64,
}

/// The terminal geometry of one model.
#[derive(Clone, Debug)]
pub struct Terminal<'m> {
    pub model: &'m Model,
    pub start: Start,
    pub prior: Prior,
    /// The indices of [`LABELS`].
    idx: [usize; 12],
}

impl<'m> Terminal<'m> {
    /// Whether `model` is a terminal geometry: the variables of [`LABELS`], no transition.
    pub fn fits(model: &Model) -> bool {
        model.transition.is_none() && LABELS.iter().all(|l| model.variable(l).is_some())
    }

    /// The geometry of `model` with the variables labelled in `presets` set to their bins.
    pub fn new(model: &'m Model, presets: &[(&str, usize)]) -> Result<Terminal<'m>> {
        let origin = model.origin.display();
        let mut idx = [0; 12];
        for (slot, label) in idx.iter_mut().zip(LABELS) {
            *slot = model.variable(label).ok_or_else(|| {
                Error::Config(format!(
                    "{origin}: no variable `{label}` of the terminal geometry"
                ))
            })?;
        }
        let mut start = Start::none(&model.initial);
        for &(label, bin) in presets {
            let v = model.variable(label).ok_or_else(|| {
                Error::Config(format!("{origin}: no variable `{label}` to preset"))
            })?;
            start = start.with(&model.initial, v, bin)?;
        }
        Ok(Terminal {
            model,
            start,
            prior: Prior::Constant(0.0),
            idx,
        })
    }

    /// The two aircraft's states of one sample.
    fn sample(&self, rng: &mut Rng, stats: &mut Stats) -> [State; 2] {
        let m = self.model;
        let mut x = vec![0; m.initial.labels.len()];
        stats.empty_initial += bn::sample(&m.initial, &self.start, self.prior, rng, &mut x) as u64;
        let mut value = |i: usize| {
            let v = self.idx[i];
            m.values[v].value(x[v], rng)
        };
        let mut state = |at: usize| State {
            intent: value(at) as usize,
            distance_nm: value(at + 1),
            bearing_deg: value(at + 2),
            alt_ft: value(at + 3),
            speed_ftps: value(at + 4),
            heading_deg: value(at + 5),
        };
        [state(0), state(6)]
    }

    /// One encounter, from at most [`MAX_TRIES`] samples.
    pub fn encounter(&self, rng: &mut Rng, stats: &mut Stats) -> Result<Encounter> {
        for _ in 0..MAX_TRIES {
            let tca = TCA_S.0 + rng.below(TCA_S.1 - TCA_S.0 + 1);
            let [own, int] = self.sample(rng, stats);
            stats.drawn += 1;
            let speeds = [own.speed_ftps, int.speed_ftps];
            if speeds
                .iter()
                .all(|s| (SPEED_FTPS.0..=SPEED_FTPS.1).contains(s))
            {
                if let Some(e) = encounter(own, int, tca) {
                    return Ok(e);
                }
            }
            stats.rejected += 1;
        }
        Err(Error::Config(format!(
            "{}: no terminal encounter in {MAX_TRIES} samples",
            self.model.origin.display()
        )))
    }
}

/// Scene-frame (x along the runway, y to its left) feet of the model's runway-frame point at
/// distance `d_nm` and bearing `deg`.
fn scene_point(d_nm: f64, deg: f64) -> [f64; 2] {
    let (s, c) = deg.to_radians().sin_cos();
    [d_nm * NM_FT * s, -d_nm * NM_FT * c]
}

/// `a`'s track over the encounter's seconds, flown straight through its state at `tca`: its
/// first second and its points, or `None` if it cannot be where it was sampled.
fn fly(a: State, tca: usize, ownship: bool) -> Option<(usize, Vec<[f64; 3]>)> {
    let p = scene_point(a.distance_nm, a.bearing_deg);
    let d = scene_point(a.speed_ftps / NM_FT, a.heading_deg);
    let climb = a.speed_ftps * PATH_DEG.to_radians().tan();
    let vz = match a.intent {
        LANDING => -climb,
        TAKEOFF => climb,
        _ => 0.0,
    };
    let at = |t: usize| {
        let dt = t as f64 - tca as f64;
        [p[0] + d[0] * dt, p[1] + d[1] * dt, a.alt_ft + vz * dt]
    };
    let flying = |t: usize| {
        let q = at(t);
        let near_runway = q[0].hypot(q[1]) <= RUNWAY_NM * NM_FT;
        let ends = match a.intent {
            LANDING => t > tca && near_runway,
            TAKEOFF => t < tca && near_runway,
            _ => false,
        };
        // The ownship flies the approach or departure path: never past the runway.
        q[2] >= 0.0 && !ends && !(ownship && q[0] > RUNWAY_NM * NM_FT)
    };
    if !flying(tca) {
        return None;
    }
    let first = (0..tca)
        .rev()
        .take_while(|&t| flying(t))
        .last()
        .unwrap_or(tca);
    let last = (tca + 1..=SECONDS)
        .take_while(|&t| flying(t))
        .last()
        .unwrap_or(tca);
    Some((first, (first..=last).map(at).collect()))
}

/// The encounter of `own` and `int` sampled at `tca`, or `None` where a rule of the module
/// documentation refuses it.
fn encounter(own: State, int: State, tca: usize) -> Option<Encounter> {
    let a = fly(own, tca, true)?;
    let b = fly(int, tca, false)?;
    if int.intent != LANDING && int.intent != TAKEOFF {
        let (d, h) = TRANSIT_CLEAR;
        if b.1
            .iter()
            .any(|q| q[0].hypot(q[1]) <= d * NM_FT && q[2] <= h)
        {
            return None;
        }
    }
    let (from, to) = (a.0.max(b.0), (a.0 + a.1.len()).min(b.0 + b.1.len()));
    if to < from + MIN_OVERLAP_S {
        return None;
    }
    let point = |track: &(usize, Vec<[f64; 3]>), t: usize| track.1[t - track.0];
    let range = |t: usize| {
        let (p, q) = (point(&a, t), point(&b, t));
        (q[0] - p[0]).hypot(q[1] - p[1])
    };
    let tcpa = (from..to).min_by(|&s, &t| range(s).total_cmp(&range(t)))?;
    if tcpa.abs_diff(tca) > MAX_CPA_SHIFT_S {
        return None;
    }
    let vmd = point(&b, tcpa)[2] - point(&a, tcpa)[2];
    Some(Encounter {
        hmd_ft: range(tcpa),
        vmd_ft: vmd,
        tca_s: tcpa,
        tracks: [a, b],
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn state(intent: usize, d: f64, b: f64, alt: f64, heading: f64) -> State {
        State {
            intent,
            distance_nm: d,
            bearing_deg: b,
            alt_ft: alt,
            speed_ftps: 200.0,
            heading_deg: heading,
        }
    }

    #[test]
    fn a_landing_flies_along_x_down_a_3_degree_path_and_stops_at_the_runway() {
        // 2 NM out on the approach (bearing 270: −y in the model, −x in the scene), heading 90.
        let (first, pts) = fly(state(LANDING, 2.0, 270.0, 640.0, 90.0), 80, true).unwrap();
        assert_eq!(first, 0);
        let at_tca = pts[80];
        assert!((at_tca[0] + 2.0 * NM_FT).abs() < 1e-6 && at_tca[1].abs() < 1e-6);
        let step = [
            pts[81][0] - pts[80][0],
            pts[81][1] - pts[80][1],
            pts[81][2] - pts[80][2],
        ];
        assert!((step[0] - 200.0).abs() < 1e-9 && step[1].abs() < 1e-9);
        assert!((step[2] + 200.0 * 3f64.to_radians().tan()).abs() < 1e-9);
        let end = pts.last().unwrap();
        assert!(end[0].hypot(end[1]) > RUNWAY_NM * NM_FT && end[2] >= 0.0);
        assert!(
            pts.len() < SECONDS + 1,
            "it lands before the encounter ends"
        );
    }

    #[test]
    fn head_on_on_the_approach_meets_at_tca_and_a_low_transit_is_refused() {
        let own = state(LANDING, 3.0, 270.0, 950.0, 90.0);
        // The intruder 2,000 ft to the right of the ownship, flying the other way, 300 ft above.
        let mut int = state(TAKEOFF, 3.0, 270.0, 1250.0, 270.0);
        int.bearing_deg = 270.0 + (2000.0f64 / (3.0 * NM_FT)).atan().to_degrees();
        int.distance_nm = (9.0 + (2000.0 / NM_FT).powi(2)).sqrt();
        let e = encounter(own, int, 80).unwrap();
        assert_eq!(e.tca_s, 80);
        assert!((e.hmd_ft - 2000.0).abs() < 1.0, "{}", e.hmd_ft);
        assert!((e.vmd_ft - 300.0).abs() < 1e-6, "{}", e.vmd_ft);
        let transit = State {
            intent: 3,
            alt_ft: 500.0,
            ..int
        };
        assert_eq!(encounter(own, transit, 80), None);
    }
}
