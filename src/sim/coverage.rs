//! What a receiver at the field hears beyond TrajAir's 5 km: its coverage (a radius and a
//! ceiling) and the distant traffic in it (SIMULATED; figures in docs/DATA.md, "A receiver's
//! coverage").
//!
//! TrajAir keeps only what is within 5 km of the runway and below 6,000 ft, and so did the
//! simulator; a real receiver hears aircraft tens of kilometres out (the `traffic` package's
//! recordings near airports lie at a median of 10 to 40 km from the field). A model that never
//! saw a position that far meets, there, inputs it never learned (its pose embedding takes the
//! position itself). With a wide [`Coverage`] the field also gets [`distant`] traffic:
//! crossings with turns and level changes, arrivals from the edge onto a long straight-in,
//! departures climbing out to the edge, and holds (circles round a fix) far out, flown by
//! light aircraft, turboprops and jets below 250 kt.

use std::f64::consts::{PI, TAU};

use crate::geo::FT_KM;
use crate::rng::Rng;
use crate::sim::airport::{Airfield, Runway, AREA_RADIUS_KM, CEILING_AGL_FT};
use crate::sim::flight::{Aircraft, Leg, Waypoint};
use crate::sim::pilot::{Pilot, FPM_KM_S, KT_KM_S};

/// The largest coverage radius, km (a receiver's line of sight to low traffic is less).
pub const MAX_RADIUS_KM: f64 = 100.0;
/// The ceiling of a wide coverage above the field, ft (below 10,000 ft MSL, the 250 kt limit,
/// at most fields).
pub const WIDE_CEILING_AGL_FT: f64 = 10_000.0;
/// Distant aircraft a wide coverage gets per hour at intensity 1.
pub const DISTANT_PER_HOUR: f64 = 5.0;
/// The most distant aircraft flying at once (on top of the field's own `max_aircraft`).
pub const MAX_DISTANT: usize = 8;

/// Where samples are recorded: within `radius_km` of either runway end, below `ceiling_agl_ft`
/// above the field.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Coverage {
    pub radius_km: f64,
    pub ceiling_agl_ft: f64,
}

impl Coverage {
    /// TrajAir's recording area (KBTP's, and every field's unless asked otherwise).
    pub const TRAJAIR: Coverage = Coverage {
        radius_km: AREA_RADIUS_KM,
        ceiling_agl_ft: CEILING_AGL_FT,
    };

    /// A receiver hearing to `radius_km` (at most [`MAX_RADIUS_KM`]) and, beyond TrajAir's 5 km,
    /// up to [`WIDE_CEILING_AGL_FT`] with distant traffic; at 5 km, TrajAir's area exactly.
    pub fn receiver(radius_km: f64) -> Coverage {
        let ceiling_agl_ft = if radius_km > AREA_RADIUS_KM {
            WIDE_CEILING_AGL_FT
        } else {
            CEILING_AGL_FT
        };
        Coverage {
            radius_km,
            ceiling_agl_ft,
        }
    }

    /// Wider than TrajAir's area: the field gets distant traffic.
    pub fn wide(&self) -> bool {
        self.radius_km > AREA_RADIUS_KM
    }

    /// Checks the radius against its limits (docs/LIMITS.md).
    pub fn validate(&self) -> Result<(), String> {
        if !(self.radius_km.is_finite()
            && (AREA_RADIUS_KM..=MAX_RADIUS_KM).contains(&self.radius_km))
        {
            return Err(format!(
                "coverage radius {} km: it must be between {AREA_RADIUS_KM} and {MAX_RADIUS_KM} km",
                self.radius_km
            ));
        }
        Ok(())
    }
}

/// One distant aircraft's performance, drawn by class: light aircraft (90-140 kt), turboprops
/// (150-220 kt) and jets (210-250 kt).
fn pilot(rng: &mut Rng) -> Pilot {
    let class = rng.below(3);
    let (v, climb, descent) = match class {
        0 => (rng.range(90.0, 140.0), (500.0, 1000.0), (400.0, 800.0)),
        1 => (rng.range(150.0, 220.0), (1000.0, 2000.0), (800.0, 1500.0)),
        _ => (rng.range(210.0, 250.0), (1500.0, 3000.0), (1000.0, 2000.0)),
    };
    Pilot {
        cruise: v * KT_KM_S,
        pattern: v * KT_KM_S,
        climb_speed: v * 0.85 * KT_KM_S,
        approach: (v * 0.6).max(70.0) * KT_KM_S,
        turn_rate: rng.range(1.5, 3.0).to_radians(),
        max_bank: rng.range(20.0, 30.0).to_radians(),
        climb: rng.range(climb.0, climb.1) * FPM_KM_S,
        descent: rng.range(descent.0, descent.1) * FPM_KM_S,
        downwind_offset: 0.0,
        upwind: 0.0,
        base_extension: 0.0,
        altitude_offset: 0.0,
    }
}

/// A point at `r` km from the runway's middle, at bearing `b` (scene frame).
fn at(field: &Airfield, r: f64, b: f64) -> [f64; 2] {
    [field.runway_km / 2.0 + r * b.cos(), r * b.sin()]
}

fn enroute(p: [f64; 2], z: f64, speed: f64) -> Waypoint {
    Waypoint {
        p,
        z,
        speed,
        leg: Leg::Enroute,
        arrive: false,
        lift: 0.0,
    }
}

/// A height above the field between 1,500 ft and the coverage ceiling less 500 ft, km MSL.
fn level(field: &Airfield, rng: &mut Rng) -> f64 {
    let top = field.coverage.ceiling_agl_ft - 500.0;
    field.field_km() + rng.range(1500.0, top.max(2000.0)) * FT_KM
}

/// A distant aircraft at `field` (whose coverage is wide), id `id`, with `rwy` in use.
pub fn distant(id: u64, field: &Airfield, rwy: Runway, rng: &mut Rng) -> Aircraft {
    let p = pilot(rng);
    let r_edge = field.coverage.radius_km - 0.2;
    let b0 = rng.range(0.0, TAU);
    let kind = rng.below(10);
    let mut route = Vec::new();
    let (start, z0, in_pattern) = match kind {
        // Crossing: from the edge to the edge, 0-2 turns at points at least 6 km out, a new
        // level at each.
        0..=4 => {
            let turns = rng.below(3);
            for _ in 0..turns {
                let q = at(field, rng.range(6.0, r_edge), rng.range(0.0, TAU));
                route.push(enroute(q, level(field, rng), p.cruise));
            }
            let out = at(field, r_edge + 2.0, b0 + PI + rng.range(-0.9, 0.9));
            route.push(enroute(out, level(field, rng), p.cruise));
            (at(field, r_edge, b0), level(field, rng), false)
        }
        // Arrival: from the edge to an intercept 12-25 km out on the extended centreline,
        // then a 3° straight-in to the threshold (sequenced with the pattern, as instrument
        // arrivals are).
        5..=6 => {
            let glide = 3f64.to_radians().tan();
            let ground = rwy.elevation_km;
            let along = -rng.range(12.0, 25.0_f64.min(r_edge));
            let fix = rwy.point(along, 0.0);
            route.push(enroute(fix, ground + (0.3 - along) * glide, p.cruise));
            for (a, leg) in [(-5.0, Leg::Final), (0.3, Leg::Final)] {
                route.push(Waypoint {
                    p: rwy.point(a, 0.0),
                    z: ground + (0.3 - a) * glide,
                    speed: p.approach,
                    leg,
                    arrive: true,
                    lift: 0.0,
                });
            }
            let z = (ground + (0.3 - along) * glide + rng.range(0.0, 0.6)).min(level(field, rng));
            (at(field, r_edge, b0), z, true)
        }
        // Departure: from 6-8 km out, climbing to a level, out to the edge.
        7..=8 => {
            let out = at(field, r_edge + 2.0, b0 + rng.range(-0.5, 0.5));
            route.push(enroute(out, level(field, rng), p.climb_speed));
            let z = field.field_km() + rng.range(1500.0, 2500.0) * FT_KM;
            (at(field, rng.range(6.0, 8.0), b0), z, false)
        }
        // A hold far out: to a fix, 1-3 circles of 1-3 km radius round it, out to the edge.
        _ => {
            let fix = at(field, rng.range(8.0, r_edge * 0.8), rng.range(0.0, TAU));
            let z = level(field, rng);
            let radius = rng.range(1.0, 3.0);
            let sense = if rng.chance(0.5) { 1.0 } else { -1.0 };
            let circles = 1 + rng.below(3);
            for k in 0..=circles * 6 {
                let a = sense * k as f64 * TAU / 6.0;
                route.push(enroute(
                    [fix[0] + radius * a.cos(), fix[1] + radius * a.sin()],
                    z,
                    p.cruise,
                ));
            }
            route.push(enroute(
                at(field, r_edge + 2.0, rng.range(0.0, TAU)),
                level(field, rng),
                p.cruise,
            ));
            (at(field, r_edge, b0), z, false)
        }
    };
    let first = route[0].p;
    let heading = (first[1] - start[1]).atan2(first[0] - start[0]);
    let mut a = Aircraft::new(
        id,
        [start[0], start[1], z0],
        heading,
        p.cruise,
        route,
        p,
        rwy,
        in_pattern,
    );
    a.distant = true;
    a
}
