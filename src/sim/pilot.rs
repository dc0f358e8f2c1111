//! Per-aircraft variation: each simulated pilot flies their own speeds, bank, climb and descent
//! rates and pattern size, so that no two circuits are alike.

use crate::geo::FT_KM;
use crate::rng::Rng;

/// Knots to km/s.
pub const KT_KM_S: f64 = 0.000_514_444;
/// Feet per minute to km/s.
pub const FPM_KM_S: f64 = FT_KM / 60.0;

/// How one pilot flies.
#[derive(Clone, Debug)]
pub struct Pilot {
    /// Airspeeds, km/s: en route, pattern (downwind), climb, final approach.
    pub cruise: f64,
    pub pattern: f64,
    pub climb_speed: f64,
    pub approach: f64,
    /// Turn rate the pilot aims for, rad/s (about standard rate, 3°/s); bank follows from speed.
    pub turn_rate: f64,
    /// Largest bank angle, rad.
    pub max_bank: f64,
    /// Climb and descent rates, km/s.
    pub climb: f64,
    pub descent: f64,
    /// Pattern geometry, km: downwind offset, upwind length past the runway end, base extension
    /// past the threshold, pattern altitude offset.
    pub downwind_offset: f64,
    pub upwind: f64,
    pub base_extension: f64,
    pub altitude_offset: f64,
}

impl Pilot {
    /// A pilot drawn from `rng`.
    pub fn random(rng: &mut Rng) -> Self {
        Pilot {
            cruise: rng.range(90.0, 118.0) * KT_KM_S,
            pattern: rng.range(72.0, 100.0) * KT_KM_S,
            climb_speed: rng.range(68.0, 85.0) * KT_KM_S,
            approach: rng.range(66.0, 76.0) * KT_KM_S,
            turn_rate: rng.range(2.5, 3.8).to_radians(),
            max_bank: rng.range(20.0, 30.0).to_radians(),
            climb: rng.range(500.0, 900.0) * FPM_KM_S,
            descent: rng.range(400.0, 700.0) * FPM_KM_S,
            downwind_offset: rng.range(1.0, 1.8),
            upwind: rng.range(0.3, 1.3),
            base_extension: rng.range(0.7, 1.7),
            altitude_offset: rng.range(-100.0, 100.0) * FT_KM,
        }
    }
}
