//! A scene definition file: the JSON of [`Scene`] (`name`, `origin_lat_deg`, `origin_lon_deg`,
//! `x_bearing_deg`), as `--scene FILE` takes it, and what `ascent scene` adds for the field: its
//! elevation, the runway the frame was built from, and the traffic the simulator draws there
//! ([`SceneDef`]; `ascent simulate --scene FILE`). `--scene` ignores the fields it does not use.

use std::path::Path;

use crate::config::Scene;
use crate::error::{Error, Result};

/// The largest scene file read, bytes.
pub const MAX_BYTES: u64 = 1 << 20;

/// The runway a scene was built from: origin at the first threshold, x towards the second.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Runway {
    /// (latitude, longitude) of the two thresholds, degrees.
    pub thresholds: [[f64; 2]; 2],
    pub length_m: f64,
}

/// Which side of the landing direction the traffic pattern lies on.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum PatternSide {
    Left,
    Right,
}

/// The traffic pattern: its altitude and its side for each landing direction.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Pattern {
    /// Pattern altitude above the field, ft (1000 unless published otherwise).
    #[serde(default = "default_pattern_agl")]
    pub altitude_agl_ft: f64,
    /// The side for landings from the first threshold (towards +x) and from the second.
    #[serde(default = "default_sides")]
    pub sides: [PatternSide; 2],
}

fn default_pattern_agl() -> f64 {
    1000.0
}

fn default_sides() -> [PatternSide; 2] {
    [PatternSide::Left, PatternSide::Left]
}

impl Default for Pattern {
    fn default() -> Self {
        Pattern {
            altitude_agl_ft: default_pattern_agl(),
            sides: default_sides(),
        }
    }
}

/// How many of each operation the field sees per hour at average traffic (the simulator scales
/// each simulated hour by a random intensity of 0.3 to 1.6). Missing kinds take KBTP's rate.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct OperationsPerHour {
    pub straight_out: f64,
    pub crosswind_departure: f64,
    pub downwind_departure: f64,
    /// Arrivals entering the downwind at 45°, straight-in finals and base entries: the field's
    /// typical entries.
    pub forty_five_entry: f64,
    pub straight_in: f64,
    pub base_entry: f64,
    /// Closed patterns (0 to 3 touch-and-goes, then a full stop).
    pub touch_and_go: f64,
    /// Overflights across the area.
    pub transient: f64,
    /// Gliders launched behind a towplane (each also a towplane's climb, descent and landing).
    #[serde(skip_serializing_if = "is_zero")]
    pub aerotow: f64,
    /// Gliders launched by winch.
    #[serde(skip_serializing_if = "is_zero")]
    pub winch_launch: f64,
    /// Helicopters, half arriving at a pad beside the runway and half leaving it.
    #[serde(skip_serializing_if = "is_zero")]
    pub helicopter: f64,
    /// Turboprops and light jets, half on a straight-in instrument approach, half departing.
    #[serde(skip_serializing_if = "is_zero")]
    pub instrument: f64,
    /// Go-arounds, as a percentage (not per hour) of the circuit flyers' finals: abandoned more
    /// than 0.5 km out, climbing away to fly the circuit again.
    #[serde(skip_serializing_if = "is_zero")]
    pub go_around: f64,
}

/// Rates a field does not have are left out of the file it is written to.
fn is_zero(v: &f64) -> bool {
    *v == 0.0
}

impl OperationsPerHour {
    /// KBTP's mix, as the simulator has always drawn it.
    pub const KBTP: OperationsPerHour = OperationsPerHour {
        straight_out: 2.5,
        crosswind_departure: 2.0,
        downwind_departure: 2.0,
        forty_five_entry: 4.0,
        straight_in: 2.0,
        base_entry: 1.5,
        touch_and_go: 2.0,
        transient: 6.0,
        aerotow: 0.0,
        winch_launch: 0.0,
        helicopter: 0.0,
        instrument: 0.0,
        go_around: 0.0,
    };
    /// The most of one kind per hour (a pattern does not hold more).
    pub const MAX_PER_HOUR: f64 = 60.0;

    /// The other kinds of traffic: aerotows, winch launches, helicopters, instrument traffic
    /// (drawn after the powered operations, and only at a field that has them: KBTP's traffic is
    /// drawn as it always was).
    pub fn other_kinds(&self) -> [f64; 4] {
        [
            self.aerotow,
            self.winch_launch,
            self.helicopter,
            self.instrument,
        ]
    }

    /// Every rate, for checking.
    pub fn all(&self) -> impl Iterator<Item = f64> {
        self.in_order()
            .into_iter()
            .chain(self.other_kinds())
            .chain([self.go_around])
    }

    /// The powered operations' rates in the simulator's fixed draw order.
    pub fn in_order(&self) -> [f64; 8] {
        [
            self.straight_out,
            self.crosswind_departure,
            self.downwind_departure,
            self.forty_five_entry,
            self.straight_in,
            self.base_entry,
            self.touch_and_go,
            self.transient,
        ]
    }
}

impl Default for OperationsPerHour {
    fn default() -> Self {
        Self::KBTP
    }
}

/// What `ascent scene` writes: the frame, and what a simulator needs of the field.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct SceneDef {
    #[serde(flatten)]
    pub frame: Scene,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub field_elevation_ft: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub runway: Option<Runway>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub pattern: Option<Pattern>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub operations_per_hour: Option<OperationsPerHour>,
}

/// Field elevations a scene may have, ft MSL (the Dead Sea to the highest airfields).
pub const ELEVATION_FT: (f64, f64) = (-1500.0, 15_000.0);
/// Pattern altitudes a scene may have, ft above the field.
pub const PATTERN_AGL_FT: (f64, f64) = (400.0, 3000.0);

/// Checks a field elevation against [`ELEVATION_FT`].
pub fn check_elevation(ft: f64) -> Result<()> {
    if (ELEVATION_FT.0..=ELEVATION_FT.1).contains(&ft) {
        Ok(())
    } else {
        Err(Error::Config(format!(
            "field elevation {ft} ft is outside {} to {} ft",
            ELEVATION_FT.0, ELEVATION_FT.1
        )))
    }
}

/// Checks a pattern altitude against [`PATTERN_AGL_FT`].
pub fn check_pattern_altitude(ft: f64) -> Result<()> {
    if (PATTERN_AGL_FT.0..=PATTERN_AGL_FT.1).contains(&ft) {
        Ok(())
    } else {
        Err(Error::Config(format!(
            "pattern altitude {ft} ft above the field is outside {} to {} ft",
            PATTERN_AGL_FT.0, PATTERN_AGL_FT.1
        )))
    }
}

/// The shortest and longest runway `from_runway` takes, m (a typo in a coordinate usually lands
/// outside).
pub const RUNWAY_M: (f64, f64) = (200.0, 6000.0);

/// The scene of a runway, as TrajAir defines KBTP's: origin at threshold `a`, x towards
/// threshold `b` (so `b` lies on the +x axis), z above mean sea level.
pub fn from_runway(
    name: &str,
    a: [f64; 2],
    b: [f64; 2],
    elevation_ft: Option<f64>,
) -> Result<SceneDef> {
    let frame = Scene {
        name: name.to_string(),
        origin_lat_deg: a[0],
        origin_lon_deg: a[1],
        x_bearing_deg: 0.0,
    };
    frame.validate()?;
    if !(b[0].abs() <= 90.0 && b[1].abs() <= 180.0) {
        return Err(Error::Config(format!(
            "threshold ({}, {}) is not a place on Earth",
            b[0], b[1]
        )));
    }
    if let Some(e) = elevation_ft {
        check_elevation(e)?;
    }
    // The length along the Earth first: in the tangent plane below, far thresholds fold back
    // (antipodal ones would be 0 m apart, a quarter of the globe 6,378 km).
    let apart_m = crate::geo::great_circle_km(a, b) * 1000.0;
    if !(RUNWAY_M.0..=RUNWAY_M.1).contains(&apart_m) {
        return Err(Error::Config(format!(
            "the thresholds are {} apart; a runway is {} to {} m long",
            distance_text(apart_m),
            RUNWAY_M.0,
            RUNWAY_M.1
        )));
    }
    // With bearing 0, x is north and y west of the origin: b's bearing is atan2(east, north).
    let p = crate::geo::Projection::new(&frame).to_scene(b[0], b[1], 0.0);
    let length_m = p[0].hypot(p[1]) * 1000.0;
    // In [0, 360): rem_euclid of a tiny negative angle rounds to 360, and -0 prints as such.
    let bearing = match (-p[1]).atan2(p[0]).to_degrees().rem_euclid(360.0) {
        b if b >= 360.0 => 0.0,
        b => b + 0.0,
    };
    Ok(SceneDef {
        frame: Scene {
            x_bearing_deg: bearing,
            ..frame
        },
        field_elevation_ft: elevation_ft,
        runway: Some(Runway {
            thresholds: [a, b],
            length_m,
        }),
        pattern: None,
        operations_per_hour: None,
    })
}

/// A distance for a message: metres below 10 km, km above.
fn distance_text(m: f64) -> String {
    if m < 10_000.0 {
        format!("{m:.0} m")
    } else {
        format!("{:.0} km", m / 1000.0)
    }
}

/// How far a scene file's runway may disagree with its frame: the origin from the first
/// threshold, the length from the thresholds' distance, the bearing from the direction of one
/// threshold to the other (what `ascent scene` writes agrees to rounding).
const RUNWAY_ORIGIN_TOLERANCE_M: f64 = 1.0;
const RUNWAY_LENGTH_TOLERANCE_M: f64 = 5.0;
const RUNWAY_BEARING_TOLERANCE_DEG: f64 = 0.1;

/// Checks that a scene definition's parts agree: a runway's thresholds in range and a runway's
/// length apart, the first at the origin, the second along x at the stated length.
pub fn check_def(def: &SceneDef) -> Result<()> {
    def.frame.validate()?;
    if let Some(e) = def.field_elevation_ft {
        check_elevation(e)?;
    }
    let Some(r) = &def.runway else {
        return Ok(());
    };
    let [a, b] = r.thresholds;
    let want = from_runway(&def.frame.name, a, b, None)
        .map_err(|e| Error::Config(format!("scene `{}`: its runway: {e}", def.frame.name)))?;
    let origin_off_m =
        crate::geo::great_circle_km(a, [def.frame.origin_lat_deg, def.frame.origin_lon_deg])
            * 1000.0;
    let w = want.runway.as_ref().expect("from_runway gives a runway");
    let bearing_off =
        (want.frame.x_bearing_deg - def.frame.x_bearing_deg + 180.0).rem_euclid(360.0) - 180.0;
    let name = &def.frame.name;
    if origin_off_m > RUNWAY_ORIGIN_TOLERANCE_M {
        return Err(Error::Config(format!(
            "scene `{name}`: the origin is {} from the first runway threshold; they must be the same point",
            distance_text(origin_off_m)
        )));
    }
    if (w.length_m - r.length_m).abs() > RUNWAY_LENGTH_TOLERANCE_M {
        return Err(Error::Config(format!(
            "scene `{name}`: length_m {} but the thresholds are {:.0} m apart",
            r.length_m, w.length_m
        )));
    }
    if bearing_off.abs() > RUNWAY_BEARING_TOLERANCE_DEG {
        return Err(Error::Config(format!(
            "scene `{name}`: x_bearing_deg {} but the second threshold lies at {:.3} degrees from the first",
            def.frame.x_bearing_deg, want.frame.x_bearing_deg
        )));
    }
    Ok(())
}

/// Reads and checks the scene at `path`.
pub fn read(path: &Path) -> Result<Scene> {
    let bytes = crate::files::read_limited(path, MAX_BYTES, "scene file")?;
    let scene: Scene = serde_json::from_slice(&bytes).map_err(|e| {
        Error::parse(
            path,
            e.line(),
            format!("not a scene (name, origin_lat_deg, origin_lon_deg, x_bearing_deg): {e}"),
        )
    })?;
    scene.validate()?;
    Ok(scene)
}

/// Reads the whole scene definition at `path` (what the simulator needs as well as the frame).
pub fn read_def(path: &Path) -> Result<SceneDef> {
    let bytes = crate::files::read_limited(path, MAX_BYTES, "scene file")?;
    let def: SceneDef = serde_json::from_slice(&bytes)
        .map_err(|e| Error::parse(path, e.line(), format!("not a scene definition: {e}")))?;
    check_def(&def).map_err(|e| Error::Config(format!("{}: {e}", path.display())))?;
    Ok(def)
}
