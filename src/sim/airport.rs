//! KBTP in the TrajAir frame: runway 08/26 along x, the left-traffic pattern geometry, and the
//! recording area.
//!
//! Runway 08 lands along +x from its threshold at the origin; runway 26 lands along −x from its
//! threshold at (1.4595, 0). Left traffic means every pattern turn is a left turn, so the pattern
//! lies to the left of the landing direction: +y (north) for 08, −y (south) for 26.

use crate::geo::FT_KM;

/// Field elevation, km MSL (1248 ft).
pub const FIELD_KM: f64 = 1248.0 * FT_KM;
/// Pattern altitude, km MSL (1000 ft above the field).
pub const PATTERN_KM: f64 = FIELD_KM + 1000.0 * FT_KM;
/// Runway length, threshold to threshold, km.
pub const RUNWAY_KM: f64 = 1.4595;
/// Recording radius around either runway end, km (TrajAir's filter).
pub const AREA_RADIUS_KM: f64 = 5.0;
/// Recording ceiling, km MSL (6000 ft).
pub const CEILING_KM: f64 = 6000.0 * FT_KM;

/// The runway in use, named by its landing direction.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Runway {
    R08,
    R26,
}

impl Runway {
    /// Threshold (landing end), km.
    pub fn threshold(self) -> [f64; 2] {
        match self {
            Runway::R08 => [0.0, 0.0],
            Runway::R26 => [RUNWAY_KM, 0.0],
        }
    }

    /// Unit landing direction.
    pub fn dir(self) -> [f64; 2] {
        match self {
            Runway::R08 => [1.0, 0.0],
            Runway::R26 => [-1.0, 0.0],
        }
    }

    /// Unit vector towards the pattern side: the landing direction turned 90° left.
    pub fn side(self) -> [f64; 2] {
        let d = self.dir();
        [-d[1], d[0]]
    }

    /// Scene point at `along` km past the threshold in the landing direction and `side` km
    /// towards the pattern.
    pub fn point(self, along: f64, side: f64) -> [f64; 2] {
        let (t, d, s) = (self.threshold(), self.dir(), self.side());
        [
            t[0] + along * d[0] + side * s[0],
            t[1] + along * d[1] + side * s[1],
        ]
    }
}

/// Distance to the nearer runway end, km.
pub fn distance_to_runway_ends(p: [f64; 2]) -> f64 {
    let d0 = p[0].hypot(p[1]);
    let d1 = (p[0] - RUNWAY_KM).hypot(p[1]);
    d0.min(d1)
}

/// Whether TrajAir would keep a sample at `p` (km): within 5 km of a runway end, below 6000 ft.
pub fn recorded(p: [f64; 3]) -> bool {
    distance_to_runway_ends([p[0], p[1]]) <= AREA_RADIUS_KM && p[2] < CEILING_KM
}
