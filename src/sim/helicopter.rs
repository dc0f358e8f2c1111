//! Helicopters at the field (SIMULATED; figures in docs/DATA.md, "Helicopters and instrument
//! traffic"): arrivals from outside the area at 90-120 kt and 600-1,500 ft above the field,
//! slowing on a 6-10° approach to a pad beside the runway, and departures from the pad climbing
//! at 60-75 kt and 700-1,200 ft/min before they speed up on course. They keep clear of the
//! runway and do not take part in the fixed-wing sequencing.

use crate::geo::FT_KM;
use crate::rng::Rng;
use crate::sim::airport::Runway;
use crate::sim::flight::{Aircraft, Direction, Leg, Waypoint};
use crate::sim::pilot::{Pilot, FPM_KM_S, KT_KM_S};

/// How a helicopter pilot flies: 90-120 kt en route, 60-75 kt climbing, 25-40 kt at the end of
/// the approach, turns at 3-6°/s up to 30° of bank, climbs at 700-1,200 ft/min and descends at
/// up to 500-900 ft/min.
fn pilot(rng: &mut Rng) -> Pilot {
    Pilot {
        cruise: rng.range(90.0, 120.0) * KT_KM_S,
        pattern: rng.range(60.0, 80.0) * KT_KM_S,
        climb_speed: rng.range(60.0, 75.0) * KT_KM_S,
        approach: rng.range(25.0, 40.0) * KT_KM_S,
        turn_rate: rng.range(3.0, 6.0).to_radians(),
        max_bank: 30f64.to_radians(),
        climb: rng.range(700.0, 1200.0) * FPM_KM_S,
        descent: rng.range(500.0, 900.0) * FPM_KM_S,
        downwind_offset: 0.0,
        upwind: 0.0,
        base_extension: 0.0,
        altitude_offset: 0.0,
    }
}

fn wp(p: [f64; 2], z: f64, speed: f64, arrive: bool) -> Waypoint {
    Waypoint {
        p,
        z,
        speed,
        leg: Leg::Enroute,
        arrive,
        lift: 0.0,
    }
}

/// A helicopter flying `dir` at `field`; its pad is 0.3 km off the runway's midpoint on the side
/// away from the pattern.
pub fn build(id: u64, dir: Direction, rwy: Runway, rng: &mut Rng) -> Aircraft {
    let p = pilot(rng);
    let pad = rwy.point(rwy.length_km / 2.0, -0.3);
    let ground = rwy.elevation_km;
    // Coming and going on the side away from the runway (within 80° of straight away from it),
    // so as not to cross it low.
    let away = rwy.side().map(|v| -v);
    let bearing = away[1].atan2(away[0]) + rng.range(-80.0, 80.0).to_radians();
    let (s, c) = bearing.sin_cos();
    let cruise_z = ground + rng.range(600.0, 1500.0) * FT_KM;
    let out = [pad[0] + 9.0 * c, pad[1] + 9.0 * s];
    let (route, pos, heading, speed) = match dir {
        Direction::Arrival => {
            // Level to where a 6-10° approach from the cruise height starts, then down it,
            // slowing, to 10 m over the pad.
            let slope = rng.range(6.0, 10.0).to_radians().tan();
            let gate_km = (cruise_z - ground) / slope;
            let gate = [pad[0] + gate_km * c, pad[1] + gate_km * s];
            // Slowing from cruise to 60-80 kt over the last 1.5 km before the approach, and to
            // 25-40 kt down it (1 kt/s at most).
            let slow = [pad[0] + (gate_km + 1.5) * c, pad[1] + (gate_km + 1.5) * s];
            let route = vec![
                wp(slow, cruise_z, p.cruise, false),
                wp(gate, cruise_z, p.pattern, false),
                wp(pad, ground + 0.01, p.approach, true),
            ];
            let heading = (pad[1] - out[1]).atan2(pad[0] - out[0]);
            (route, [out[0], out[1], cruise_z], heading, p.cruise)
        }
        Direction::Departure => {
            let first = [pad[0] + 1.5 * c, pad[1] + 1.5 * s];
            let route = vec![
                wp(
                    first,
                    ground + rng.range(300.0, 500.0) * FT_KM,
                    p.climb_speed,
                    false,
                ),
                wp(out, cruise_z, p.cruise, false),
            ];
            // From a hover taxi at 20 kt, accelerating into the climb.
            (
                route,
                [pad[0], pad[1], ground + 0.01],
                bearing,
                20.0 * KT_KM_S,
            )
        }
    };
    Aircraft::new(id, pos, heading, speed, route, p, rwy, false)
}

/// A helicopter crossing the field low, as the encounter scenarios fly one
/// ([`crate::sim::encounter::scenario`]): level at 500-1,200 ft above the field and 90-120 kt,
/// on a straight line through a point within 1.5 km of the runway's midpoint, from 6 km out on
/// a random bearing to 6 km beyond.
pub fn transit(id: u64, rwy: Runway, rng: &mut Rng) -> Aircraft {
    let p = pilot(rng);
    let mid = rwy.point(rwy.length_km / 2.0, 0.0);
    let (r, a) = (rng.range(0.0, 1.5), rng.range(0.0, std::f64::consts::TAU));
    let through = [mid[0] + r * a.cos(), mid[1] + r * a.sin()];
    let bearing = rng.range(0.0, std::f64::consts::TAU);
    let (s, c) = bearing.sin_cos();
    let z = rwy.elevation_km + rng.range(500.0, 1200.0) * FT_KM;
    let start = [through[0] - 6.0 * c, through[1] - 6.0 * s];
    let end = [through[0] + 6.0 * c, through[1] + 6.0 * s];
    let route = vec![wp(end, z, p.cruise, false)];
    Aircraft::new(
        id,
        [start[0], start[1], z],
        bearing,
        p.cruise,
        route,
        p,
        rwy,
        false,
    )
}
