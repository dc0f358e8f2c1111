//! What every live input gives the tracker: one report about one aircraft at one time.

/// A 24-bit ICAO aircraft address.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Icao(pub u32);

impl Icao {
    /// Parses six hex digits (an optional leading `~` marks a non-ICAO TIS-B address in
    /// dump1090's JSON; it is kept apart by setting bit 24).
    pub fn parse(s: &str) -> Option<Icao> {
        let (s, flag) = match s.strip_prefix('~') {
            Some(rest) => (rest, 1 << 24),
            None => (s, 0),
        };
        if s.len() != 6 || !s.bytes().all(|b| b.is_ascii_hexdigit()) {
            return None;
        }
        u32::from_str_radix(s, 16).ok().map(|v| Icao(v | flag))
    }
}

impl std::fmt::Display for Icao {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        if self.0 >> 24 != 0 {
            write!(f, "~{:06x}", self.0 & 0xff_ffff)
        } else {
            write!(f, "{:06x}", self.0)
        }
    }
}

/// What one message (or one aircraft.json entry) says about an aircraft. Fields the message does
/// not carry are `None`.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Report {
    pub icao: Option<Icao>,
    /// Seconds since the Unix epoch, UTC.
    pub time_s: f64,
    /// (latitude, longitude), degrees.
    pub position: Option<(f64, f64)>,
    /// Barometric altitude, ft.
    pub alt_ft: Option<f64>,
    pub callsign: Option<String>,
    /// True when the aircraft reports being on the ground.
    pub on_ground: Option<bool>,
    /// Ground speed (kt), track (degrees true) and vertical rate (ft/min), from a velocity
    /// message (SBS-1 MSG 4). The tracker forecasts from positions alone; these are reported.
    pub velocity: Option<Velocity>,
}

/// What an airborne velocity message says.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct Velocity {
    pub ground_speed_kt: Option<f64>,
    pub track_deg: Option<f64>,
    pub vertical_rate_fpm: Option<f64>,
}

/// One airborne position inside the radius that went onto a track, as heard (what
/// `watch --record` writes).
#[derive(Clone, Debug, PartialEq)]
pub struct Position {
    pub icao: Icao,
    pub time_s: f64,
    pub lat_deg: f64,
    pub lon_deg: f64,
    /// As the tracker used it (a position without one borrows the altitude heard up to 10 s
    /// before).
    pub alt_ft: f64,
}
