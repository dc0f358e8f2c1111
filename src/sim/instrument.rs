//! Faster traffic on instruments (SIMULATED; figures in docs/DATA.md, "Helicopters and
//! instrument traffic"): turboprops and light jets flying a straight-in approach from 12-16 km
//! on a 3° path at 140-170 kt, slowing to 110-135 kt on final, and departing straight out at
//! 130-180 kt climbing at 1,500-2,500 ft/min. They use the runway, so the pattern traffic
//! sequences behind an arrival on final.

use crate::rng::Rng;
use crate::sim::airport::{Airfield, Runway};
use crate::sim::flight::{Aircraft, Direction, Leg, Waypoint};
use crate::sim::pilot::{Pilot, FPM_KM_S, KT_KM_S};

fn pilot(rng: &mut Rng) -> Pilot {
    Pilot {
        cruise: rng.range(140.0, 170.0) * KT_KM_S,
        pattern: rng.range(140.0, 170.0) * KT_KM_S,
        climb_speed: rng.range(130.0, 180.0) * KT_KM_S,
        approach: rng.range(110.0, 135.0) * KT_KM_S,
        turn_rate: rng.range(2.0, 3.0).to_radians(),
        max_bank: 25f64.to_radians(),
        climb: rng.range(1500.0, 2500.0) * FPM_KM_S,
        descent: rng.range(900.0, 1300.0) * FPM_KM_S,
        downwind_offset: 0.0,
        upwind: 0.0,
        base_extension: 0.0,
        altitude_offset: 0.0,
    }
}

fn wp(rwy: Runway, along: f64, z: f64, speed: f64, leg: Leg, arrive: bool) -> Waypoint {
    Waypoint {
        p: rwy.point(along, 0.0),
        z,
        speed,
        leg,
        arrive,
        lift: 0.0,
    }
}

/// An arrival or a departure on `rwy` at `field`.
pub fn build(id: u64, dir: Direction, field: &Airfield, rwy: Runway, rng: &mut Rng) -> Aircraft {
    let p = pilot(rng);
    let ground = rwy.elevation_km;
    let glide = 3f64.to_radians().tan();
    let d = rwy.dir();
    let heading = d[1].atan2(d[0]);
    let (route, pos, speed) = match dir {
        Direction::Arrival => {
            let start = -rng.range(12.0, 16.0);
            let route = vec![
                wp(
                    rwy,
                    -5.0,
                    ground + 5.3 * glide,
                    p.approach,
                    Leg::Final,
                    true,
                ),
                wp(rwy, 0.3, ground, p.approach, Leg::Final, true),
            ];
            let s = rwy.point(start, 0.0);
            (
                route,
                [s[0], s[1], ground + (0.3 - start) * glide],
                p.cruise,
            )
        }
        Direction::Departure => {
            let top = field.ceiling_km() + 0.3;
            let route = vec![
                wp(
                    rwy,
                    rwy.length_km + 3.0,
                    top,
                    p.climb_speed,
                    Leg::Upwind,
                    false,
                ),
                wp(
                    rwy,
                    rwy.length_km + 25.0,
                    top,
                    p.climb_speed,
                    Leg::Enroute,
                    false,
                ),
            ];
            let s = rwy.point(0.6, 0.0);
            (route, [s[0], s[1], ground], p.approach)
        }
    };
    Aircraft::new(id, pos, heading, speed, route, p, rwy, true)
}
