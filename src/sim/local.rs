//! Local traffic for the region generator: aircraft flying about the country between fields
//! (cross-country legs, training areas, sightseeing), each around a home field. **Simulated**:
//! straight legs of 30 s to 4 min joined by standard-rate turns (1.5-3 °/s) of 20-180°, 45-75
//! m/s (a few at 100-130 m/s), level most of the time and otherwise climbing or descending at
//! 300-800 ft/min between 1,000 and 9,000 ft above the home field; turning back towards home
//! near the edge of its disk, and at once when it flies out of it. Positions in a local tangent frame of the home field, km; the ADS-B
//! measurement model of [`super::noise`] on top.

use crate::geo::FT_KM;
use crate::rng::Rng;

use super::noise::Measurement;

/// One aircraft of local traffic.
#[derive(Clone, Debug)]
pub struct Local {
    /// Position in the home field's frame, km (z above mean sea level).
    pub pos: [f64; 3],
    heading: f64,
    speed_km_s: f64,
    turn_rate: f64,
    /// Turn still to fly, radians (signed); 0 on a straight leg.
    turn_left: f64,
    straight_s: f64,
    target_z: f64,
    climb_km_s: f64,
    floor_z: f64,
    ceiling_z: f64,
    home_radius_km: f64,
    /// Seconds until it leaves the feed (lands, or flies out of the region).
    pub life_s: f64,
    pub measurement: Measurement,
}

impl Local {
    /// A new aircraft somewhere within `radius_km` of its home field (elevation `elev_ft`).
    pub fn spawn(radius_km: f64, elev_ft: f64, rng: &mut Rng) -> Local {
        let r = radius_km * 0.9 * rng.uniform().sqrt();
        let a = rng.range(0.0, std::f64::consts::TAU);
        let floor_z = (elev_ft + 1000.0) * FT_KM;
        let ceiling_z = (elev_ft + 9000.0) * FT_KM;
        let z = rng.range(floor_z, ceiling_z);
        let fast = rng.chance(0.1);
        Local {
            pos: [r * a.cos(), r * a.sin(), z],
            heading: rng.range(0.0, std::f64::consts::TAU),
            speed_km_s: if fast {
                rng.range(0.100, 0.130)
            } else {
                rng.range(0.045, 0.075)
            },
            turn_rate: rng.range(1.5, 3.0).to_radians(),
            turn_left: 0.0,
            straight_s: rng.range(30.0, 240.0),
            target_z: z,
            climb_km_s: 0.0,
            floor_z,
            ceiling_z,
            home_radius_km: radius_km,
            life_s: rng.range(1200.0, 5400.0),
            measurement: Measurement::random(rng),
        }
    }

    /// One second of flight.
    pub fn step(&mut self, rng: &mut Rng) {
        self.life_s -= 1.0;
        if self.turn_left != 0.0 {
            let d = self.turn_left.clamp(-self.turn_rate, self.turn_rate);
            self.heading += d;
            self.turn_left -= d;
            if self.turn_left.abs() < 1e-9 {
                self.turn_left = 0.0;
                self.straight_s = rng.range(30.0, 240.0);
            }
        } else {
            self.straight_s -= 1.0;
            let (s, c) = self.heading.sin_cos();
            let dist = self.pos[0].hypot(self.pos[1]);
            let outward = self.pos[0] * c + self.pos[1] * s > 0.0;
            if self.straight_s <= 0.0 || (dist > self.home_radius_km && outward) {
                let far = dist > self.home_radius_km - 8.0;
                self.turn_left = if far {
                    // Back towards home: the turn that points at the origin.
                    let home = (-self.pos[1]).atan2(-self.pos[0]);
                    let d = (home - self.heading + std::f64::consts::PI)
                        .rem_euclid(std::f64::consts::TAU)
                        - std::f64::consts::PI;
                    if d.abs() < 1e-6 {
                        1e-6
                    } else {
                        d
                    }
                } else {
                    let d = rng.range(20.0, 180.0).to_radians();
                    if rng.chance(0.5) {
                        d
                    } else {
                        -d
                    }
                };
            }
        }
        if (self.pos[2] - self.target_z).abs() < 0.01 {
            self.climb_km_s = 0.0;
            if rng.chance(1.0 / 300.0) {
                self.target_z = rng.range(self.floor_z, self.ceiling_z);
                let fpm = rng.range(300.0, 800.0);
                self.climb_km_s = (fpm * FT_KM / 60.0).copysign(self.target_z - self.pos[2]);
            }
        }
        let (s, c) = self.heading.sin_cos();
        self.pos[0] += self.speed_km_s * c;
        self.pos[1] += self.speed_km_s * s;
        let dz = self.climb_km_s;
        if dz > 0.0 {
            self.pos[2] = (self.pos[2] + dz).min(self.target_z);
        } else if dz < 0.0 {
            self.pos[2] = (self.pos[2] + dz).max(self.target_z);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn local_traffic_stays_near_home_at_plausible_speeds_and_heights() {
        let mut rng = Rng::new(3);
        for _ in 0..50 {
            let mut a = Local::spawn(40.0, 500.0, &mut rng);
            let mut prev = a.pos;
            for _ in 0..3600 {
                a.step(&mut rng);
                let v = (a.pos[0] - prev[0]).hypot(a.pos[1] - prev[1]);
                assert!((0.04..0.14).contains(&v), "{v}");
                assert!((a.pos[2] - prev[2]).abs() < 800.0 * FT_KM / 60.0 + 1e-9);
                assert!(a.pos[2] >= 1499.0 * FT_KM && a.pos[2] <= 9501.0 * FT_KM);
                // The radius, and at most a 180° turn at 130 m/s and 1.5 °/s beyond it.
                assert!(a.pos[0].hypot(a.pos[1]) < 40.0 + 10.5, "{:?}", a.pos);
                prev = a.pos;
            }
        }
    }
}
