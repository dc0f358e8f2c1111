//! Gliding at the field: aerotows (a towplane and its glider on one tow, the towplane's steep
//! descent back to land after the release) and winch launches, then thermals (circling, drifting
//! with the wind, up to a cloud base), and either a cross-country departure or a circuit to land.
//! The figures, with their sources, are in docs/DATA.md ("Gliders and towplanes"). SIMULATED.
//!
//! Routes are in runway coordinates, as in [`super::routes`] (km along the landing direction
//! from the threshold, km towards the pattern side).

use crate::geo::FT_KM;
use crate::rng::Rng;
use crate::sim::airport::{Airfield, Runway};
use crate::sim::flight::{Aircraft, Glider, Leg, Polar, Waypoint};
use crate::sim::pilot::{Pilot, FPM_KM_S};

/// How a glider gets airborne.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Launch {
    /// Behind a towplane, released at 400-600 m above the field.
    Aerotow,
    /// On a winch cable: a steep climb to 300-450 m within the runway's length.
    Winch,
}

const KMH_KM_S: f64 = 1.0 / 3600.0;

/// A club two-seater or single-seater: minimum sink 0.6-0.75 m/s at 70-80 km/h, and 1.0-1.3 m/s
/// at 110 km/h (the polars of the ASK 21, ASK 13, Grob 103 and LS4 class, docs/DATA.md).
fn polar(rng: &mut Rng) -> Polar {
    let min_sink_speed = rng.range(70.0, 80.0) * KMH_KM_S;
    let min_sink = rng.range(0.60, 0.75) / 1000.0;
    let at_110 = rng.range(1.0, 1.3) / 1000.0;
    let k = (at_110 - min_sink) / (110.0 * KMH_KM_S - min_sink_speed).powi(2);
    Polar {
        min_sink_speed,
        min_sink,
        k,
    }
}

/// A glider pilot: 90-110 km/h between thermals, 95-105 km/h on the circuit and approach,
/// airbrakes for up to 3-5 m/s of descent, circles at 35-50° of bank.
fn glider_pilot(rng: &mut Rng) -> Pilot {
    Pilot {
        cruise: rng.range(90.0, 110.0) * KMH_KM_S,
        pattern: rng.range(95.0, 105.0) * KMH_KM_S,
        climb_speed: rng.range(75.0, 85.0) * KMH_KM_S,
        approach: rng.range(95.0, 105.0) * KMH_KM_S,
        turn_rate: rng.range(8.0, 12.0).to_radians(),
        max_bank: rng.range(30.0, 45.0).to_radians(),
        climb: 0.0,
        descent: rng.range(3.0, 5.0) / 1000.0,
        downwind_offset: rng.range(0.6, 1.0),
        upwind: 0.0,
        base_extension: rng.range(0.4, 0.8),
        altitude_offset: 0.0,
    }
}

fn wp(rwy: Runway, along: f64, side: f64, z: f64, speed: f64, leg: Leg, lift: f64) -> Waypoint {
    Waypoint {
        p: rwy.point(along, side),
        z,
        speed,
        leg,
        // Circuit points are reached at their height (a glider sheds what is left with airbrakes).
        arrive: !matches!(leg, Leg::Tow | Leg::Thermal),
        lift,
    }
}

/// The tow's waypoints: straight out past the far end, then a wide turn to the pattern side and
/// back along it, climbing at `climb` (km/s) and `speed` to `release` (km MSL); the last point is
/// far enough that the release comes first.
fn tow(rwy: Runway, side: f64, release: f64, speed: f64, climb: f64) -> Vec<Waypoint> {
    let l = rwy.length_km;
    vec![
        wp(rwy, l + 1.2, 0.0, release, speed, Leg::Tow, climb),
        wp(rwy, l + 2.2, 2.0 * side, release, speed, Leg::Tow, climb),
        wp(rwy, 0.0, 3.0 * side, release, speed, Leg::Tow, climb),
        wp(rwy, -3.0, 3.0 * side, release, speed, Leg::Tow, climb),
        wp(rwy, -3.0, -3.0 * side, release, speed, Leg::Tow, climb),
    ]
}

/// The glider's flight after the release: 0 to 3 thermals 1.5-4 km from the field, then (a
/// third of the flights that found a thermal) a cross-country departure gliding out of the
/// area, or a circuit: high key abeam the far end at 250-330 m, downwind, base, final.
fn soar_and_land(
    field: &Airfield,
    rwy: Runway,
    pilot: &Pilot,
    polar: Polar,
    rng: &mut Rng,
) -> Vec<Waypoint> {
    let ground = rwy.elevation_km;
    let mut route = Vec::new();
    let thermals = rng.below(4);
    for _ in 0..thermals {
        let bearing = rng.range(0.0, std::f64::consts::TAU);
        let r = rng.range(1.5, 4.0);
        let centre = [rwy.length_km / 2.0 + r * bearing.cos(), r * bearing.sin()];
        // Cloud base 900-1400 m above the field (below the recording ceiling), rising air at
        // 1.5-3.5 m/s (0.8-2.9 m/s of climb after the glider's own sink).
        let top = (ground + rng.range(0.9, 1.4)).min(field.ceiling_km() - 0.05);
        let lift = rng.range(1.5, 3.5) / 1000.0;
        route.push(wp(
            rwy,
            centre[0],
            centre[1],
            top,
            polar.min_sink_speed * rng.range(1.05, 1.2),
            Leg::Thermal,
            lift,
        ));
    }
    if thermals > 0 && rng.chance(1.0 / 3.0) {
        let bearing = rng.range(0.0, std::f64::consts::TAU);
        // Out of the area at best glide: a target above the glider, which cannot climb to it,
        // so it sinks as its polar says.
        route.push(Waypoint {
            p: rwy.point(25.0 * bearing.cos(), 25.0 * bearing.sin()),
            z: ground + 3.0,
            speed: pilot.cruise,
            leg: Leg::Enroute,
            arrive: false,
            lift: 0.0,
        });
        return route;
    }
    let w = pilot.downwind_offset;
    let high_key = ground + rng.range(250.0, 330.0) / 1000.0;
    let e = pilot.base_extension;
    route.push(wp(
        rwy,
        rwy.length_km + 0.3,
        w,
        high_key,
        pilot.cruise,
        Leg::Enroute,
        0.0,
    ));
    route.push(wp(
        rwy,
        -e,
        w,
        ground + rng.range(150.0, 200.0) / 1000.0,
        pilot.pattern,
        Leg::Downwind,
        0.0,
    ));
    route.push(wp(
        rwy,
        -e,
        0.0,
        ground + e * 0.12,
        pilot.approach,
        Leg::Base,
        0.0,
    ));
    route.push(wp(rwy, 0.3, 0.0, ground, pilot.approach, Leg::Final, 0.0));
    route
}

fn airborne(
    id: u64,
    route: Vec<Waypoint>,
    pilot: Pilot,
    rwy: Runway,
    glider: Option<Glider>,
) -> Aircraft {
    let d = rwy.dir();
    let start = rwy.point(0.05, 0.0);
    let speed = route[0].speed;
    let pos = [start[0], start[1], rwy.elevation_km];
    // Gliders and tows do not take part in the powered traffic's sequencing.
    let mut a = Aircraft::new(id, pos, d[1].atan2(d[0]), speed, route, pilot, rwy, false);
    a.glider = glider;
    a
}

/// A glider launched by `launch` on `rwy`, with id `id`; for an aerotow also its towplane
/// (id `id + 1`), which climbs on the same tow, then descends at 5-7.5 m/s (1000-1500 ft/min)
/// to fly the powered circuit and land.
pub fn launch(
    id: u64,
    launch: Launch,
    field: &Airfield,
    rwy: Runway,
    rng: &mut Rng,
) -> (Aircraft, Option<Aircraft>) {
    let pilot = glider_pilot(rng);
    let polar = polar(rng);
    let thermal_bank =
        rng.range(35.0, 50.0).to_radians() * if rng.chance(0.5) { 1.0 } else { -1.0 };
    let glider = Glider {
        polar,
        thermal_bank,
    };
    let side = 1.0; // the pattern side, as `Runway::point` counts it
    let ground = rwy.elevation_km;
    match launch {
        Launch::Aerotow => {
            // Tow at 110-130 km/h, climbing 2-4 m/s, released at 400-600 m above the field.
            let speed = rng.range(110.0, 130.0) * KMH_KM_S;
            let climb = rng.range(2.0, 4.0) / 1000.0;
            let release = ground + rng.range(0.4, 0.6);
            let towed = tow(rwy, side, release, speed, climb);
            let mut route = towed.clone();
            route.extend(soar_and_land(field, rwy, &pilot, polar, rng));
            let g = airborne(id, route, pilot, rwy, Some(glider));
            let mut tp = Pilot::random(rng);
            tp.descent = rng.range(1000.0, 1500.0) * FPM_KM_S;
            let mut troute = towed;
            let w = tp.downwind_offset;
            let pattern = field.pattern_km();
            troute.push(wp(rwy, -1.0, w, pattern, tp.pattern, Leg::Downwind, 0.0));
            troute.push(wp(
                rwy,
                -tp.base_extension,
                w,
                pattern - 250.0 * FT_KM,
                tp.pattern,
                Leg::Downwind,
                0.0,
            ));
            troute.push(wp(
                rwy,
                -tp.base_extension,
                0.0,
                ground + tp.base_extension * 0.052,
                tp.approach,
                Leg::Base,
                0.0,
            ));
            troute.push(wp(rwy, 0.3, 0.0, ground, tp.approach, Leg::Final, 0.0));
            let mut towplane = airborne(id + 1, troute, tp, rwy, None);
            // Ahead of the glider by the rope, about 60 m.
            for _ in 0..2 {
                towplane.step([0.0, 0.0], false, false);
            }
            (g, Some(towplane))
        }
        Launch::Winch => {
            // On the cable at 95-110 km/h, climbing 8-12 m/s to 300-450 m.
            let speed = rng.range(95.0, 110.0) * KMH_KM_S;
            let top = ground + rng.range(0.30, 0.45);
            let mut route = vec![
                wp(
                    rwy,
                    rwy.length_km * 0.9,
                    0.0,
                    top,
                    speed,
                    Leg::Tow,
                    rng.range(8.0, 12.0) / 1000.0,
                ),
                wp(rwy, rwy.length_km + 3.0, 0.0, top, speed, Leg::Tow, 0.0),
            ];
            route.extend(soar_and_land(field, rwy, &pilot, polar, rng));
            (airborne(id, route, pilot, rwy, Some(glider)), None)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::airport::End;

    #[test]
    fn a_polar_has_its_minimum_at_its_min_sink_speed() {
        let mut rng = Rng::new(3);
        for _ in 0..20 {
            let p = polar(&mut rng);
            let at = |kmh: f64| p.sink(kmh * KMH_KM_S) * 1000.0;
            assert!(
                at(75.0) < 0.8 && at(110.0) > 0.95 && at(110.0) < 1.35,
                "{p:?}"
            );
            assert!(p.sink(p.min_sink_speed) <= p.sink(p.min_sink_speed * 1.1));
        }
    }

    /// Flies `a` in a steady wind (km/s) until it is done or 2 hours pass: (position, vz, leg,
    /// circling) each second.
    fn fly(a: &mut Aircraft, wind: [f64; 2]) -> Vec<([f64; 3], f64, Leg, bool)> {
        let mut out = Vec::new();
        for _ in 0..7200 {
            if a.done {
                break;
            }
            let leg = a.leg();
            a.step(wind, false, false);
            out.push((a.pos, a.vz, leg, a.circling));
        }
        out
    }

    #[test]
    fn aerotows_climb_together_release_in_the_band_and_the_towplane_comes_down_steeply() {
        let field = Airfield::kbtp();
        let rwy = field.runway(End::First);
        let ground = rwy.elevation_km;
        for seed in 0..12 {
            let mut rng = Rng::new(100 + seed);
            let (mut g, tp) = launch(1, Launch::Aerotow, &field, rwy, &mut rng);
            let mut tp = tp.expect("an aerotow has a towplane");
            let wind = [0.004, -0.002];
            let (gt, tt) = (fly(&mut g, wind), fly(&mut tp, wind));
            // On tow: the glider follows the towplane at the rope's length (the towplane is two
            // seconds ahead), both climbing 2-4 m/s once established.
            let on_tow: Vec<usize> = (0..gt.len().min(tt.len()))
                .filter(|&i| gt[i].2 == Leg::Tow && tt[i].2 == Leg::Tow)
                .collect();
            assert!(on_tow.len() > 60, "seed {seed}: {} s on tow", on_tow.len());
            for &i in &on_tow {
                let d = (0..3)
                    .map(|c| (gt[i].0[c] - tt[i].0[c]).powi(2))
                    .sum::<f64>()
                    .sqrt();
                assert!(d < 0.12, "seed {seed} t {i}: {d} km from the towplane");
            }
            let mid = on_tow[on_tow.len() / 2];
            assert!(
                (0.0019..=0.0041).contains(&gt[mid].1),
                "seed {seed}: climbs {}",
                gt[mid].1
            );
            let release = on_tow.last().map(|&i| gt[i].0[2] - ground).unwrap();
            assert!(
                (0.38..=0.61).contains(&release),
                "seed {seed}: released at {release} km"
            );
            // After the release the towplane descends at 5-7.5 m/s at some point and lands.
            let fastest = tt
                .iter()
                .skip(on_tow.len())
                .map(|s| -s.1)
                .fold(0.0, f64::max);
            assert!(
                fastest > 0.0045,
                "seed {seed}: towplane descends at most {fastest} km/s"
            );
            assert!(tp.done, "seed {seed}: the towplane did not land");
            // The glider never climbs off tow and out of a thermal (once the climb has had 10 s
            // to stop: vertical speed changes at most 0.4 m/s²).
            let mut lifted = 0;
            for (i, s) in gt.iter().enumerate() {
                if s.2 == Leg::Tow || s.3 || s.2 == Leg::Thermal {
                    lifted = i;
                } else if i > lifted + 10 {
                    assert!(
                        s.1 <= 1e-6,
                        "seed {seed} t {i}: a glider climbs at {} on {:?}",
                        s.1,
                        s.2
                    );
                }
            }
            assert!(
                g.done,
                "seed {seed}: the glider neither landed nor left in 2 h"
            );
        }
    }

    #[test]
    fn thermals_are_circled_climbing_and_drift_with_the_wind() {
        let field = Airfield::kbtp();
        let rwy = field.runway(End::First);
        let wind = [0.006, 0.0]; // 6 m/s towards +x
        let mut circled = 0;
        for seed in 0..30 {
            let mut rng = Rng::new(500 + seed);
            let (mut g, _) = launch(1, Launch::Winch, &field, rwy, &mut rng);
            let t = fly(&mut g, wind);
            let circling: Vec<usize> = (0..t.len()).filter(|&i| t[i].3).collect();
            if circling.len() < 120 {
                continue;
            }
            circled += 1;
            let (a, b) = (circling[0], circling[0] + 100);
            assert!(
                t[b].0[2] > t[a].0[2] + 0.03,
                "seed {seed}: no climb while circling"
            );
            // Over 100 s of circling the glider moves downwind by about the wind's 600 m.
            let drift = t[b].0[0] - t[a].0[0];
            assert!(
                (0.3..=0.9).contains(&drift),
                "seed {seed}: drifted {drift} km"
            );
            let across = (t[b].0[1] - t[a].0[1]).abs();
            assert!(across < 0.35, "seed {seed}: {across} km across the wind");
        }
        assert!(
            circled >= 10,
            "only {circled} of 30 winch launches found a thermal"
        );
    }
}
