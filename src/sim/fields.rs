//! Made-up fields for pretraining a generalist (`ascent simulate --fields N`): each its own
//! place, runway (bearing, 600-3,500 m), elevation, circuit (sides, 800-1,500 ft) and traffic
//! mix, one of four kinds in turn: a GA field, a gliding site, a GA field with helicopters, a
//! regional field with instrument traffic. No field is a real one; the data are SIMULATED. The
//! real fields (`scenes/`) are what a generalist is evaluated on.

use crate::data::scene_json::{self, OperationsPerHour, Pattern, PatternSide, SceneDef};
use crate::error::Result;
use crate::rng::Rng;

use super::derive_seed;

/// At most this many made-up fields in one data set (docs/LIMITS.md).
pub const MAX_FIELDS: usize = 256;

/// What a made-up field mostly sees.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Profile {
    GeneralAviation,
    Gliding,
    Helicopters,
    Regional,
}

impl Profile {
    /// The kind of field `k` of a data set (in turn).
    pub fn of(k: usize) -> Profile {
        [
            Profile::GeneralAviation,
            Profile::Gliding,
            Profile::Helicopters,
            Profile::Regional,
        ][k % 4]
    }

    /// Its name in the field's name.
    pub fn name(self) -> &'static str {
        match self {
            Profile::GeneralAviation => "ga",
            Profile::Gliding => "gliding",
            Profile::Helicopters => "heli",
            Profile::Regional => "regional",
        }
    }
}

/// The point `km` from `(lat, lon)` on bearing `deg` (clockwise from north), on a sphere.
fn destination(from: [f64; 2], deg: f64, km: f64) -> [f64; 2] {
    // The sphere `geo::great_circle_km` measures on.
    let r = km / 6371.0088;
    let (lat, lon, b) = (from[0].to_radians(), from[1].to_radians(), deg.to_radians());
    let lat2 = (lat.sin() * r.cos() + lat.cos() * r.sin() * b.cos()).asin();
    let lon2 = lon + (b.sin() * r.sin() * lat.cos()).atan2(r.cos() - lat.sin() * lat2.sin());
    let lon2 = (lon2.to_degrees() + 540.0).rem_euclid(360.0) - 180.0;
    [lat2.to_degrees(), lon2]
}

/// KBTP's powered mix scaled by `k` (each kind by its own factor of 0.5-1.5 around it).
fn powered(k: f64, rng: &mut Rng) -> OperationsPerHour {
    let b = OperationsPerHour::KBTP;
    let mut f = |v: f64| v * k * rng.range(0.5, 1.5);
    OperationsPerHour {
        straight_out: f(b.straight_out),
        crosswind_departure: f(b.crosswind_departure),
        downwind_departure: f(b.downwind_departure),
        forty_five_entry: f(b.forty_five_entry),
        straight_in: f(b.straight_in),
        base_entry: f(b.base_entry),
        touch_and_go: f(b.touch_and_go),
        transient: f(b.transient),
        ..b
    }
}

/// Made-up field `k` of the data set of `seed`.
pub fn synthetic(k: usize, seed: u64) -> Result<SceneDef> {
    let mut rng = Rng::new(derive_seed(&[seed, 0xF1E1D, k as u64]));
    let profile = Profile::of(k);
    let a = [rng.range(-55.0, 60.0), rng.range(-170.0, 170.0)];
    let bearing = rng.range(0.0, 360.0);
    let length_km = match profile {
        Profile::Gliding => rng.range(0.6, 1.2),
        Profile::Regional => rng.range(1.8, 3.5),
        _ => rng.range(0.7, 2.2),
    };
    // Most fields are low; a few are high (up to 6,000 ft).
    let elevation_ft = (rng.range(0.0, 1.0f64).powi(2) * 6000.0).round();
    let b = destination(a, bearing, length_km);
    let name = format!("SYN-{k:03}-{}", profile.name());
    let mut def = scene_json::from_runway(&name, a, b, Some(elevation_ft))?;
    let side = |rng: &mut Rng| {
        if rng.chance(0.8) {
            PatternSide::Left
        } else {
            PatternSide::Right
        }
    };
    def.pattern = Some(Pattern {
        altitude_agl_ft: rng.range(800.0, 1500.0).round(),
        sides: [side(&mut rng), side(&mut rng)],
    });
    let rates = match profile {
        Profile::GeneralAviation => OperationsPerHour {
            go_around: rng.range(1.0, 5.0),
            ..powered(rng.range(0.5, 2.0), &mut rng)
        },
        Profile::Gliding => OperationsPerHour {
            aerotow: rng.range(3.0, 10.0),
            winch_launch: if rng.chance(0.5) {
                rng.range(2.0, 8.0)
            } else {
                0.0
            },
            ..powered(rng.range(0.1, 0.5), &mut rng)
        },
        Profile::Helicopters => OperationsPerHour {
            helicopter: rng.range(2.0, 6.0),
            go_around: rng.range(0.5, 3.0),
            ..powered(rng.range(0.5, 1.5), &mut rng)
        },
        Profile::Regional => OperationsPerHour {
            instrument: rng.range(2.0, 6.0),
            helicopter: rng.range(0.0, 2.0),
            go_around: rng.range(0.5, 3.0),
            ..powered(rng.range(0.4, 1.2), &mut rng)
        },
    };
    def.operations_per_hour = Some(rates);
    scene_json::check_def(&def)?;
    Ok(def)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_destination_is_as_far_as_asked_on_the_bearing_asked() {
        for (from, deg, km) in [
            ([45.0, 7.0], 30.0, 2.0),
            ([-33.9, 151.2], 250.0, 3.5),
            ([10.0, 179.99], 90.0, 1.0),
        ] {
            let to = destination(from, deg, km);
            let d = crate::geo::great_circle_km(from, to);
            assert!((d - km).abs() < 1e-6, "{from:?} {deg} {km}: {d}");
        }
    }
}
