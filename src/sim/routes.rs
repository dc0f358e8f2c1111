//! The operations flown at the field, as waypoint routes in runway coordinates (km along the
//! landing direction from the threshold, km towards the pattern side; see [`Runway::point`]).
//!
//! The circuit: lift-off 0.45 km past the threshold, upwind to `upwind` km past the far end,
//! crosswind out to `downwind_offset`, downwind past abeam the threshold, base turn
//! `base_extension` km beyond it, final, touchdown 0.3 km past the threshold.

use crate::geo::FT_KM;
use crate::rng::Rng;
use crate::sim::airport::{Airfield, Runway};
use crate::sim::flight::{Aircraft, Leg, Waypoint};
use crate::sim::pilot::Pilot;

/// What an aircraft does.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Operation {
    StraightOut,
    CrosswindDeparture,
    DownwindDeparture,
    FortyFiveEntry,
    StraightIn,
    BaseEntry,
    /// Closed pattern: this many touch-and-goes, then a full-stop landing.
    TouchAndGo(u8),
    Transient,
}

struct Builder<'a> {
    field: &'a Airfield,
    rwy: Runway,
    pilot: Pilot,
    route: Vec<Waypoint>,
}

impl Builder<'_> {
    fn wp(&mut self, along: f64, side: f64, z: f64, speed: f64, leg: Leg, arrive: bool) {
        let p = self.rwy.point(along, side);
        self.route.push(Waypoint {
            p,
            z,
            speed,
            leg,
            arrive,
            lift: 0.0,
        });
    }

    fn pattern_alt(&self) -> f64 {
        self.field.pattern_km() + self.pilot.altitude_offset
    }

    /// Upwind and crosswind legs after lift-off.
    fn climb_out(&mut self, rng: &mut Rng) {
        let p = self.pilot.clone();
        let u = self.rwy.length_km + p.upwind;
        self.wp(
            u,
            0.0,
            self.pattern_alt() - 150.0 * FT_KM,
            p.climb_speed,
            Leg::Upwind,
            false,
        );
        self.wp(
            u + rng.range(0.0, 0.2),
            p.downwind_offset,
            self.pattern_alt(),
            p.pattern,
            Leg::Crosswind,
            false,
        );
    }

    /// Downwind from the abeam point, base and final to touchdown.
    fn downwind_to_touchdown(&mut self, rng: &mut Rng) {
        let p = self.pilot.clone();
        let w = p.downwind_offset;
        self.wp(0.0, w, self.pattern_alt(), p.pattern, Leg::Downwind, false);
        let e = p.base_extension;
        let base_alt = self.pattern_alt() - rng.range(200.0, 350.0) * FT_KM;
        self.wp(
            -e,
            w,
            base_alt,
            p.pattern * 0.9 + p.approach * 0.1,
            Leg::Downwind,
            true,
        );
        self.final_from(-e, rng);
    }

    /// Base leg from the base turn at `along`, final and touchdown.
    fn final_from(&mut self, along: f64, rng: &mut Rng) {
        let p = self.pilot.clone();
        let glide = 3.0f64.to_radians().tan();
        let turn = along + rng.range(-0.05, 0.05);
        self.wp(
            turn,
            0.0,
            self.rwy.elevation_km + (0.3 - turn) * glide,
            p.approach,
            Leg::Base,
            true,
        );
        self.wp(
            0.3,
            0.0,
            self.rwy.elevation_km,
            p.approach,
            Leg::Final,
            true,
        );
    }

    /// Ground roll after a touch-and-go, to lift-off.
    fn roll(&mut self) {
        let v = self.pilot.climb_speed.min(self.pilot.approach);
        self.wp(0.45 + 0.5, 0.0, self.rwy.elevation_km, v, Leg::Roll, false);
    }
}

fn aircraft(
    id: u64,
    b: Builder<'_>,
    pos: [f64; 3],
    heading: f64,
    speed: f64,
    in_pattern: bool,
) -> Aircraft {
    Aircraft::new(id, pos, heading, speed, b.route, b.pilot, b.rwy, in_pattern)
}

/// A go-around for `a`, on final: full power from where it is, climbing straight ahead over the
/// runway, then the circuit again (upwind, crosswind, downwind, base, final) to a full stop.
pub fn go_around(a: &mut Aircraft, field: &Airfield, rng: &mut Rng) {
    let mut b = Builder {
        field,
        rwy: a.runway,
        pilot: a.pilot.clone(),
        route: Vec::new(),
    };
    b.climb_out(rng);
    b.downwind_to_touchdown(rng);
    a.route = b.route;
    a.next = 0;
    a.extension = 0.0;
    a.went_around = true;
}

/// Cruising band of aircraft outside the pattern, ft above the field (KBTP: 2500-5500 ft MSL).
const CRUISE_AGL_FT: (f64, f64) = (1252.0, 4252.0);

/// Cruising altitude of aircraft outside the pattern, km MSL.
fn cruise_alt(field: &Airfield, rng: &mut Rng) -> f64 {
    let (lo, hi) = field.band_ft(CRUISE_AGL_FT.0, CRUISE_AGL_FT.1);
    rng.range(lo, hi) * FT_KM
}

/// Where an operation starts, for spacing checks before it is spawned: runway coordinates.
pub fn spawn_point(op: Operation, rwy: Runway) -> [f64; 2] {
    match op {
        Operation::FortyFiveEntry => rwy.point(rwy.length_km / 2.0 + 4.0, 5.3),
        Operation::StraightIn => rwy.point(-6.5, 0.0),
        Operation::BaseEntry => rwy.point(-1.2, 5.5),
        Operation::Transient => [f64::NAN, f64::NAN],
        _ => rwy.point(0.45, 0.0),
    }
}

/// A new aircraft flying `op` on `rwy` at `field`.
pub fn build(id: u64, op: Operation, field: &Airfield, rwy: Runway, rng: &mut Rng) -> Aircraft {
    let pilot = Pilot::random(rng);
    let mut b = Builder {
        field,
        rwy,
        pilot: pilot.clone(),
        route: Vec::new(),
    };
    let d = rwy.dir();
    let rwy_heading = d[1].atan2(d[0]);
    let lift_off = |b: &Builder| {
        let p = b.rwy.point(0.45, 0.0);
        [p[0], p[1], b.rwy.elevation_km]
    };
    let far = 9.0;
    match op {
        Operation::StraightOut | Operation::CrosswindDeparture => {
            let z = cruise_alt(field, rng);
            let upwind = rwy.length_km + pilot.upwind;
            b.wp(upwind, 0.0, z, pilot.climb_speed, Leg::Upwind, false);
            let exit = if op == Operation::StraightOut {
                (far, rng.range(-1.0, 1.0))
            } else {
                (upwind + rng.range(0.0, 1.5), far)
            };
            b.wp(exit.0, exit.1, z, pilot.cruise, Leg::Enroute, false);
            let pos = lift_off(&b);
            aircraft(id, b, pos, rwy_heading, pilot.climb_speed, true)
        }
        Operation::DownwindDeparture => {
            b.climb_out(rng);
            let z = cruise_alt(field, rng);
            b.wp(
                -0.5,
                pilot.downwind_offset,
                z,
                pilot.cruise,
                Leg::Downwind,
                false,
            );
            b.wp(
                -far * 0.7,
                pilot.downwind_offset + far * 0.7,
                z,
                pilot.cruise,
                Leg::Enroute,
                false,
            );
            let pos = lift_off(&b);
            aircraft(id, b, pos, rwy_heading, pilot.climb_speed, true)
        }
        Operation::TouchAndGo(n) => {
            for i in 0..=n {
                b.climb_out(rng);
                b.downwind_to_touchdown(rng);
                if i < n {
                    b.roll();
                }
            }
            let pos = lift_off(&b);
            aircraft(id, b, pos, rwy_heading, pilot.climb_speed, true)
        }
        Operation::FortyFiveEntry => {
            let w = pilot.downwind_offset;
            let mid = rwy.length_km / 2.0 + rng.range(-0.3, 0.3);
            b.wp(
                mid + 1.0,
                w + 1.0,
                b.pattern_alt(),
                pilot.pattern,
                Leg::Enroute,
                true,
            );
            b.wp(
                mid - 0.3,
                w,
                b.pattern_alt(),
                pilot.pattern,
                Leg::Downwind,
                false,
            );
            b.downwind_to_touchdown(rng);
            let s = rwy.point(mid + 5.0, w + 5.0);
            let p = rwy.point(mid, w);
            let heading = (p[1] - s[1]).atan2(p[0] - s[0]);
            let (lo, hi) = field.band_ft(1352.0, 2252.0);
            let pos = [s[0], s[1], rng.range(lo, hi) * FT_KM];
            aircraft(id, b, pos, heading, pilot.cruise, true)
        }
        Operation::StraightIn => {
            let glide = 3.0f64.to_radians().tan();
            let start = -rng.range(6.5, 7.5);
            let off = rng.range(-0.6, 0.6);
            b.wp(
                -3.0,
                0.0,
                rwy.elevation_km + 3.3 * glide,
                pilot.approach,
                Leg::Final,
                true,
            );
            b.wp(0.3, 0.0, rwy.elevation_km, pilot.approach, Leg::Final, true);
            let s = rwy.point(start, off);
            let pos = [
                s[0],
                s[1],
                rwy.elevation_km + (0.3 - start) * glide + rng.range(0.0, 0.1),
            ];
            aircraft(id, b, pos, rwy_heading, pilot.pattern, true)
        }
        Operation::BaseEntry => {
            let e = pilot.base_extension;
            b.wp(
                -e,
                1.0,
                field.pattern_km() - 250.0 * FT_KM,
                pilot.pattern,
                Leg::Base,
                true,
            );
            b.final_from(-e, rng);
            // From the pattern side, so that the turn onto final is a pattern-side turn.
            let s = rwy.point(-e - rng.range(0.0, 0.8), 6.0);
            let p = rwy.point(-e, 0.0);
            let heading = (p[1] - s[1]).atan2(p[0] - s[0]);
            let (lo, hi) = field.band_ft(1052.0, 1752.0);
            let pos = [s[0], s[1], rng.range(lo, hi) * FT_KM];
            aircraft(id, b, pos, heading, pilot.pattern, true)
        }
        Operation::Transient => {
            let bearing = rng.range(0.0, std::f64::consts::TAU);
            let chord = rng.range(-4.0, 4.0);
            let mid = [rwy.length_km / 2.0, 0.0];
            let (s, c) = bearing.sin_cos();
            let start = [mid[0] + 6.5 * c - chord * s, mid[1] + 6.5 * s + chord * c];
            let end = [mid[0] - 8.0 * c - chord * s, mid[1] - 8.0 * s + chord * c];
            let z0 = cruise_alt(field, rng);
            let (lo, hi) = field.band_ft(CRUISE_AGL_FT.0, CRUISE_AGL_FT.1);
            let z1 = (z0 + rng.range(-300.0, 300.0) * FT_KM).clamp(lo * FT_KM, hi * FT_KM);
            b.route.push(Waypoint {
                p: end,
                z: z1,
                speed: pilot.cruise,
                leg: Leg::Enroute,
                arrive: true,
                lift: 0.0,
            });
            let heading = (end[1] - start[1]).atan2(end[0] - start[0]);
            aircraft(
                id,
                b,
                [start[0], start[1], z0],
                heading,
                pilot.cruise,
                false,
            )
        }
    }
}
