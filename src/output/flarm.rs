//! FLARM's NMEA data port, as gliding computers (XCSoar, LK8000) and SkyDemon read it: `$PFLAU`
//! (the most urgent alarm), `$PFLAA` (each aircraft around ownship), and `$GPRMC`/`$GPGGA` for
//! ownship's position, each with its checksum, fields as the FLARM data port ICD (FTD-012)
//! defines them. Every number is clamped to its field's range; an unknown one is left empty, as
//! the ICD allows.

use std::fmt::Write as _;

/// A sentence body (between `$` and `*`) with its checksum and line end.
pub fn sentence(body: &str) -> String {
    let sum = body.bytes().fold(0u8, |a, b| a ^ b);
    format!("${body}*{sum:02X}\r\n")
}

/// An alarm level (ICD: 0 none, 1 low, about 13-18 s to impact, 2 important, 9-12 s, 3 urgent,
/// 0-8 s); here from the predicted time to the first loss of separation (`docs/LIVE.md`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, PartialOrd, Ord)]
pub enum AlarmLevel {
    #[default]
    None = 0,
    Low = 1,
    Important = 2,
    Urgent = 3,
}

/// FLARM's aircraft types (`AcftType`, hexadecimal).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum AircraftType {
    #[default]
    Unknown = 0x0,
    Glider = 0x1,
    TowPlane = 0x2,
    Helicopter = 0x3,
    Powered = 0x8,
    Jet = 0x9,
    Balloon = 0xB,
    Uav = 0xD,
}

/// Ownship's GPS state in `$PFLAU`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Gps {
    #[default]
    None = 0,
    Ground = 1,
    Airborne = 2,
}

/// The alarm `$PFLAU` reports: the most urgent one.
#[derive(Clone, Debug, PartialEq)]
pub struct Alarm {
    pub level: AlarmLevel,
    /// Relative to ownship's track, degrees, -180 to 180 (positive: right).
    pub bearing_deg: f64,
    /// Intruder above ownship, m.
    pub vertical_m: f64,
    /// Horizontal distance, m.
    pub distance_m: f64,
    /// The intruder's 24-bit ICAO address.
    pub id: u32,
}

/// `$PFLAU`: how many aircraft are received, ownship's GPS state and the most urgent alarm.
pub fn pflau(received: usize, gps: Gps, alarm: Option<&Alarm>) -> String {
    let mut b = format!("PFLAU,{},1,{},1,", received.min(99), gps as u8);
    match alarm {
        Some(a) if a.level != AlarmLevel::None => {
            let _ = write!(
                b,
                "{},{},2,{},{},{:06X}",
                a.level as u8,
                clamp_int(wrap_180(a.bearing_deg), -180.0, 180.0),
                clamp_int(a.vertical_m, -32768.0, 32767.0),
                clamp_int(a.distance_m, 0.0, 2_147_483_647.0),
                a.id & 0xFF_FFFF
            );
        }
        _ => b.push_str("0,,0,,,"),
    }
    sentence(&b)
}

/// One aircraft around ownship, for `$PFLAA`.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Target {
    pub level: AlarmLevel,
    /// Relative to ownship, m: north, east and up.
    pub north_m: f64,
    pub east_m: f64,
    pub vertical_m: f64,
    /// The 24-bit ICAO address.
    pub id: u32,
    /// True track, degrees.
    pub track_deg: Option<f64>,
    pub ground_speed_m_s: Option<f64>,
    pub climb_m_s: Option<f64>,
    pub aircraft_type: AircraftType,
}

/// `$PFLAA` for one aircraft (ID type 1: an ICAO address).
pub fn pflaa(t: &Target) -> String {
    let opt = |v: Option<f64>, f: &dyn Fn(f64) -> String| {
        v.filter(|x| x.is_finite()).map_or(String::new(), f)
    };
    let body = format!(
        "PFLAA,{},{},{},{},1,{:06X},{},,{},{},{:X}",
        t.level as u8,
        clamp_int(t.north_m, -32768.0, 32767.0),
        clamp_int(t.east_m, -32768.0, 32767.0),
        clamp_int(t.vertical_m, -32768.0, 32767.0),
        t.id & 0xFF_FFFF,
        opt(t.track_deg, &|v| format!(
            "{}",
            (v.rem_euclid(360.0).round() as i64) % 360
        )),
        opt(t.ground_speed_m_s, &|v| clamp_int(v, 0.0, 32767.0)
            .to_string()),
        opt(t.climb_m_s, &|v| format!("{:.1}", v.clamp(-32.7, 32.7))),
        t.aircraft_type as u8
    );
    sentence(&body)
}

/// Ownship's fix for `$GPRMC` and `$GPGGA`.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Fix {
    /// Seconds since the epoch, UTC.
    pub time_s: f64,
    pub lat_deg: f64,
    pub lon_deg: f64,
    /// Altitude above mean sea level, m.
    pub alt_m: f64,
    pub ground_speed_kt: Option<f64>,
    pub track_deg: Option<f64>,
}

/// `$GPRMC`: time, status A, position, speed and track, date.
pub fn gprmc(f: &Fix) -> String {
    let (date, time) = crate::data::time::format(f.time_s);
    let (lat, ns, lon, ew) = nmea_position(f.lat_deg, f.lon_deg);
    let ddmmyy = format!("{}{}{}", &date[8..10], &date[5..7], &date[2..4]);
    let speed = f
        .ground_speed_kt
        .filter(|v| v.is_finite())
        .map_or(String::new(), |v| format!("{:.1}", v.clamp(0.0, 9999.9)));
    let track = f
        .track_deg
        .filter(|v| v.is_finite())
        .map_or(String::new(), |v| format!("{:.1}", v.rem_euclid(360.0)));
    sentence(&format!(
        "GPRMC,{},A,{lat},{ns},{lon},{ew},{speed},{track},{ddmmyy},,,A",
        hhmmss(&time)
    ))
}

/// `$GPGGA`: time, position, a GPS fix, altitude above mean sea level.
pub fn gpgga(f: &Fix) -> String {
    let (_, time) = crate::data::time::format(f.time_s);
    let (lat, ns, lon, ew) = nmea_position(f.lat_deg, f.lon_deg);
    sentence(&format!(
        "GPGGA,{},{lat},{ns},{lon},{ew},1,08,1.0,{:.1},M,,M,,",
        hhmmss(&time),
        if f.alt_m.is_finite() {
            f.alt_m.clamp(-9999.9, 99999.9)
        } else {
            0.0
        }
    ))
}

/// `HH:MM:SS.sss` as NMEA's `hhmmss.ss`.
fn hhmmss(time: &str) -> String {
    let t = time.replace(':', "");
    t[..t.len().min(9)].to_string()
}

/// Latitude and longitude as NMEA's `ddmm.mmmm`, `N`/`S`, `dddmm.mmmm`, `E`/`W`.
fn nmea_position(lat: f64, lon: f64) -> (String, char, String, char) {
    let lat = if lat.is_finite() {
        lat.clamp(-90.0, 90.0)
    } else {
        0.0
    };
    let lon = if lon.is_finite() { wrap_180(lon) } else { 0.0 };
    let part = |v: f64, width: usize| {
        // Minutes to 1e-4 (0.2 m), rounded once so 59.99996 carries into the degrees.
        let total = (v.abs() * 600_000.0).round() as u64;
        let (deg, min) = (total / 600_000, (total % 600_000) as f64 / 10_000.0);
        format!("{deg:0width$}{min:07.4}")
    };
    (
        part(lat, 2),
        if lat < 0.0 { 'S' } else { 'N' },
        part(lon, 3),
        if lon < 0.0 { 'W' } else { 'E' },
    )
}

/// Degrees in [-180, 180).
fn wrap_180(deg: f64) -> f64 {
    (deg + 180.0).rem_euclid(360.0) - 180.0
}

/// A rounded integer within [lo, hi] (0 for a non-finite value).
fn clamp_int(v: f64, lo: f64, hi: f64) -> i64 {
    if v.is_finite() {
        v.round().clamp(lo, hi) as i64
    } else {
        0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_checksum_is_the_xor_between_dollar_and_star() {
        // The NMEA examples everyone quotes, with their published checksums.
        assert_eq!(
            sentence("GPGGA,123519,4807.038,N,01131.000,E,1,08,0.9,545.4,M,46.9,M,,"),
            "$GPGGA,123519,4807.038,N,01131.000,E,1,08,0.9,545.4,M,46.9,M,,*47\r\n"
        );
        assert_eq!(
            sentence("GPRMC,123519,A,4807.038,N,01131.000,E,022.4,084.4,230394,003.1,W"),
            "$GPRMC,123519,A,4807.038,N,01131.000,E,022.4,084.4,230394,003.1,W*6A\r\n"
        );
    }

    #[test]
    fn pflau_with_and_without_an_alarm() {
        let a = Alarm {
            level: AlarmLevel::Important,
            bearing_deg: 330.0,
            vertical_m: -32.4,
            distance_m: 755.2,
            id: 0xDD8F12,
        };
        assert!(
            pflau(3, Gps::Airborne, Some(&a)).starts_with("$PFLAU,3,1,2,1,2,-30,2,-32,755,DD8F12*")
        );
        assert!(pflau(200, Gps::Airborne, None).starts_with("$PFLAU,99,1,2,1,0,,0,,,*"));
    }

    #[test]
    fn pflaa_fields_are_clamped_and_unknown_ones_empty() {
        let t = Target {
            level: AlarmLevel::Urgent,
            north_m: 1e9,
            east_m: -12.4,
            vertical_m: f64::NAN,
            id: 0xA0BEEF,
            track_deg: Some(-1.0),
            ground_speed_m_s: Some(51.4),
            climb_m_s: None,
            aircraft_type: AircraftType::Powered,
        };
        assert!(
            pflaa(&t).starts_with("$PFLAA,3,32767,-12,0,1,A0BEEF,359,,51,,8*"),
            "{}",
            pflaa(&t)
        );
    }

    #[test]
    fn positions_are_degrees_and_minutes() {
        let f = Fix {
            time_s: 1_797_360_000.25,
            lat_deg: 40.774548,
            lon_deg: -79.959237,
            alt_m: 380.4,
            ground_speed_kt: Some(95.0),
            track_deg: Some(271.0),
        };
        let rmc = gprmc(&f);
        assert!(
            rmc.starts_with("$GPRMC,184000.25,A,4046.4729,N,07957.5542,W,95.0,271.0,151226,,,A*"),
            "{rmc}"
        );
        let gga = gpgga(&f);
        assert!(
            gga.starts_with("$GPGGA,184000.25,4046.4729,N,07957.5542,W,1,08,1.0,380.4,M,,M,,*"),
            "{gga}"
        );
        // 59.99999' carries into the degree.
        assert_eq!(nmea_position(10.999_999_9, 0.0).0, "1100.0000");
    }
}
