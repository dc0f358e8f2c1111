//! The field the simulator flies at, in its scene frame: one runway along x from its first
//! threshold at the origin to the second at (length, 0), the pattern geometry, the recording
//! area, and how much of each operation the field sees. [`Airfield::kbtp`] is TrajAir's KBTP;
//! [`Airfield::from_scene`] builds any other from a scene file (`docs/DATA.md`).
//!
//! A landing towards +x uses the first threshold, one towards −x the second. Left traffic means
//! every pattern turn is a left turn, so the pattern lies to the left of the landing direction.

use crate::data::scene_json::{PatternSide, SceneDef};
use crate::error::{Error, Result};
use crate::geo::FT_KM;
pub use crate::sim::coverage::Coverage;

/// KBTP's field elevation, ft MSL.
pub const KBTP_FIELD_FT: f64 = 1248.0;
/// KBTP's runway length, threshold to threshold, km (TrajAir's frame).
pub const KBTP_RUNWAY_KM: f64 = 1.4595;
/// Recording radius around either runway end, km (TrajAir's filter).
pub const AREA_RADIUS_KM: f64 = 5.0;
/// Recording ceiling above the field, ft (KBTP's 6000 ft MSL).
pub const CEILING_AGL_FT: f64 = 6000.0 - KBTP_FIELD_FT;
/// The pattern altitude of most fields, ft above the field.
pub const PATTERN_AGL_FT: f64 = 1000.0;

/// Where the pattern lies, seen along the landing direction.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Side {
    Left,
    Right,
}

impl From<PatternSide> for Side {
    fn from(s: PatternSide) -> Self {
        match s {
            PatternSide::Left => Side::Left,
            PatternSide::Right => Side::Right,
        }
    }
}

/// Which way a landing goes along the runway: towards +x (from the first threshold, KBTP's 08)
/// or towards −x (from the second, KBTP's 26).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum End {
    First,
    Second,
}

impl End {
    /// Unit landing direction in the scene frame.
    pub fn dir(self) -> [f64; 2] {
        match self {
            End::First => [1.0, 0.0],
            End::Second => [-1.0, 0.0],
        }
    }
}

/// The runway in use: its landing direction, and what of the field its geometry needs.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Runway {
    pub end: End,
    /// Threshold to threshold, km.
    pub length_km: f64,
    /// Touchdown elevation, km MSL.
    pub elevation_km: f64,
    pub side: Side,
}

impl Runway {
    /// Threshold (landing end), km.
    pub fn threshold(self) -> [f64; 2] {
        match self.end {
            End::First => [0.0, 0.0],
            End::Second => [self.length_km, 0.0],
        }
    }

    /// Unit landing direction.
    pub fn dir(self) -> [f64; 2] {
        self.end.dir()
    }

    /// Unit vector towards the pattern side: the landing direction turned 90° left (left
    /// traffic) or right.
    pub fn side(self) -> [f64; 2] {
        let d = self.dir();
        match self.side {
            Side::Left => [-d[1], d[0]],
            Side::Right => [d[1], -d[0]],
        }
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

/// Mean operations per hour at traffic intensity 1, by kind: the scene file's
/// `operations_per_hour`.
pub use crate::data::scene_json::OperationsPerHour as Rates;

/// One field, as the simulator needs it.
#[derive(Clone, Debug, PartialEq)]
pub struct Airfield {
    pub name: String,
    /// Threshold to threshold, km.
    pub runway_km: f64,
    /// Field elevation, ft MSL.
    pub field_ft: f64,
    /// Pattern altitude, ft above the field.
    pub pattern_agl_ft: f64,
    /// Pattern side for landings towards +x (first threshold) and towards −x.
    pub sides: [Side; 2],
    pub rates: Rates,
    /// Where samples are recorded (TrajAir's 5 km and 6,000 ft unless asked otherwise); a wide
    /// coverage also brings distant traffic ([`crate::sim::coverage`]).
    pub coverage: Coverage,
}

impl Airfield {
    /// KBTP (Butler County): runway 08/26, left traffic both ways, 1000 ft pattern.
    pub fn kbtp() -> Self {
        Airfield {
            name: "KBTP".into(),
            runway_km: KBTP_RUNWAY_KM,
            field_ft: KBTP_FIELD_FT,
            pattern_agl_ft: PATTERN_AGL_FT,
            sides: [Side::Left, Side::Left],
            rates: Rates::KBTP,
            coverage: Coverage::TRAJAIR,
        }
    }

    /// The field of a scene file; it needs the runway and the field elevation that `ascent
    /// scene --runway … --elevation-ft …` writes.
    pub fn from_scene(def: &SceneDef) -> Result<Self> {
        let name = &def.frame.name;
        let runway = def.runway.as_ref().ok_or_else(|| {
            Error::Config(format!(
                "scene `{name}` has no `runway`: the simulator needs its thresholds (write the scene with `ascent scene --runway LAT,LON LAT,LON`)"
            ))
        })?;
        let field_ft = def.field_elevation_ft.ok_or_else(|| {
            Error::Config(format!(
                "scene `{name}` has no `field_elevation_ft`: the simulator needs it (`ascent scene --elevation-ft N`)"
            ))
        })?;
        let pattern = def.pattern.clone().unwrap_or_default();
        let f = Airfield {
            name: name.clone(),
            runway_km: runway.length_m / 1000.0,
            field_ft,
            pattern_agl_ft: pattern.altitude_agl_ft,
            sides: [pattern.sides[0].into(), pattern.sides[1].into()],
            rates: def.operations_per_hour.unwrap_or_default(),
            coverage: Coverage::TRAJAIR,
        };
        f.validate()?;
        Ok(f)
    }

    /// Checks the numbers against the limits of `docs/LIMITS.md`.
    pub fn validate(&self) -> Result<()> {
        let (lo, hi) = crate::data::scene_json::RUNWAY_M;
        if !(lo / 1000.0..=hi / 1000.0).contains(&self.runway_km) {
            return Err(Error::Config(format!(
                "scene `{}`: runway length {} m is outside {lo} to {hi} m",
                self.name,
                self.runway_km * 1000.0
            )));
        }
        crate::data::scene_json::check_elevation(self.field_ft)?;
        crate::data::scene_json::check_pattern_altitude(self.pattern_agl_ft)?;
        self.coverage
            .validate()
            .map_err(|e| Error::Config(format!("scene `{}`: {e}", self.name)))?;
        let all = self
            .rates
            .in_order()
            .into_iter()
            .chain(self.rates.other_kinds());
        for (kind, r) in all.enumerate() {
            if !(0.0..=Rates::MAX_PER_HOUR).contains(&r) {
                return Err(Error::Config(format!(
                    "scene `{}`: operation rate #{kind} = {r} per hour is outside 0 to {}",
                    self.name,
                    Rates::MAX_PER_HOUR
                )));
            }
        }
        Ok(())
    }

    /// Field elevation, km MSL.
    pub fn field_km(&self) -> f64 {
        self.field_ft * FT_KM
    }

    /// Pattern altitude, km MSL.
    pub fn pattern_km(&self) -> f64 {
        self.field_km() + self.pattern_agl_ft * FT_KM
    }

    /// Recording ceiling, km MSL.
    pub fn ceiling_km(&self) -> f64 {
        (self.field_ft + self.coverage.ceiling_agl_ft) * FT_KM
    }

    /// `lo..hi` ft above the field, as ft MSL (KBTP's historical MSL bands, moved with the
    /// field).
    pub fn band_ft(&self, lo_agl: f64, hi_agl: f64) -> (f64, f64) {
        (self.field_ft + lo_agl, self.field_ft + hi_agl)
    }

    /// The runway landing towards `end`.
    pub fn runway(&self, end: End) -> Runway {
        Runway {
            end,
            length_km: self.runway_km,
            elevation_km: self.field_km(),
            side: match end {
                End::First => self.sides[0],
                End::Second => self.sides[1],
            },
        }
    }

    /// Distance to the nearer runway end, km.
    pub fn distance_to_runway_ends(&self, p: [f64; 2]) -> f64 {
        let d0 = p[0].hypot(p[1]);
        let d1 = (p[0] - self.runway_km).hypot(p[1]);
        d0.min(d1)
    }

    /// Whether a sample at `p` (km) is kept: within the coverage radius of a runway end (TrajAir's
    /// 5 km by default), below the ceiling.
    pub fn recorded(&self, p: [f64; 3]) -> bool {
        self.distance_to_runway_ends([p[0], p[1]]) <= self.coverage.radius_km
            && p[2] < self.ceiling_km()
    }
}
