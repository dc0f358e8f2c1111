//! SBS-1 ("BaseStation") lines, as dump1090 and readsb serve them on port 30003:
//! `MSG,type,session,aircraft,hex,flight,date_gen,time_gen,date_log,time_log,callsign,altitude,
//! ground_speed,track,lat,lon,vertical_rate,squawk,alert,emergency,spi,is_on_ground` (22 fields).
//!
//! Used: MSG 1 (callsign), MSG 2 (surface position: on the ground), MSG 3 (airborne position and
//! altitude), MSG 4 (ground speed, track, vertical rate), MSG 5 and 7 (altitude), the ground flag
//! of any type. MSG 6 and 8 carry nothing the tracker needs beyond that flag. The time is the generated date and time,
//! in the receiver's zone (`offset_s` ahead of UTC; dump1090 writes its local time).

use super::report::{Icao, Report};
use super::time;

/// The longest line accepted, bytes (a real one is about 120).
pub const MAX_LINE_BYTES: usize = 512;

/// What a line is.
#[derive(Clone, Debug, PartialEq)]
pub enum Line {
    /// A message about an aircraft.
    Report(Report),
    /// A well-formed line that says nothing the tracker uses (SEL, ID, AIR, STA, CLK records, a
    /// velocity message, a blank line).
    Ignored,
}

/// Parses one line (without its line ending). An error says what is wrong.
pub fn parse_line(line: &str, offset_s: f64) -> Result<Line, String> {
    if line.len() > MAX_LINE_BYTES {
        return Err(format!("line longer than {MAX_LINE_BYTES} bytes"));
    }
    let line = line.trim();
    if line.is_empty() {
        return Ok(Line::Ignored);
    }
    let f: Vec<&str> = line.split(',').map(str::trim).collect();
    match f[0] {
        "MSG" => {}
        "SEL" | "ID" | "AIR" | "STA" | "CLK" => return Ok(Line::Ignored),
        other => return Err(format!("unknown record type `{}`", clip(other))),
    }
    if f.len() != 22 {
        return Err(format!("MSG with {} fields, SBS-1 has 22", f.len()));
    }
    let kind: u8 = f[1]
        .parse()
        .ok()
        .filter(|k| (1..=8).contains(k))
        .ok_or_else(|| format!("MSG type `{}` is not 1 to 8", clip(f[1])))?;
    let icao = Icao::parse(f[4])
        .ok_or_else(|| format!("hex ident `{}` is not 6 hex digits", clip(f[4])))?;
    let time_s = time::parse(f[6], f[7], offset_s).ok_or_else(|| {
        format!(
            "date/time `{} {}` is not YYYY/MM/DD HH:MM:SS.sss",
            clip(f[6]),
            clip(f[7])
        )
    })?;
    let num = |i: usize, name: &str, lo: f64, hi: f64| -> Result<Option<f64>, String> {
        if f[i].is_empty() {
            return Ok(None);
        }
        match f[i].parse::<f64>() {
            Ok(v) if v.is_finite() && (lo..=hi).contains(&v) => Ok(Some(v)),
            _ => Err(format!(
                "{name} `{}` is not a number in {lo} to {hi}",
                clip(f[i])
            )),
        }
    };
    let ground = match f[21] {
        "" => None,
        "0" => Some(false),
        "-1" | "1" => Some(true),
        other => return Err(format!("is_on_ground `{}` is not 0 or -1", clip(other))),
    };
    let mut r = Report {
        icao: Some(icao),
        time_s,
        on_ground: ground,
        ..Report::default()
    };
    match kind {
        1 => {
            let c = f[10].trim();
            if c.len() > 8 || !c.bytes().all(|b| b.is_ascii_alphanumeric()) {
                return Err(format!(
                    "callsign `{}` is not up to 8 letters and digits",
                    clip(c)
                ));
            }
            r.callsign = (!c.is_empty()).then(|| c.to_string());
        }
        2 | 3 => {
            r.alt_ft = num(11, "altitude", -2000.0, 100_000.0)?;
            let lat = num(14, "lat", -90.0, 90.0)?;
            let lon = num(15, "lon", -180.0, 180.0)?;
            r.position = lat.zip(lon);
            if kind == 2 {
                r.on_ground = Some(true);
            }
        }
        4 => {
            let v = super::report::Velocity {
                ground_speed_kt: num(12, "ground speed", 0.0, 4000.0)?,
                track_deg: num(13, "track", 0.0, 360.0)?,
                vertical_rate_fpm: num(16, "vertical rate", -40_000.0, 40_000.0)?,
            };
            let any = v.ground_speed_kt.is_some()
                || v.track_deg.is_some()
                || v.vertical_rate_fpm.is_some();
            r.velocity = any.then_some(v);
        }
        5..=7 => r.alt_ft = num(11, "altitude", -2000.0, 100_000.0)?,
        _ => {}
    }
    let says_something = r.position.is_some()
        || r.alt_ft.is_some()
        || r.callsign.is_some()
        || r.on_ground.is_some()
        || r.velocity.is_some();
    Ok(if says_something {
        Line::Report(r)
    } else {
        Line::Ignored
    })
}

/// At most 24 characters of `s`, for messages about hostile input.
fn clip(s: &str) -> String {
    let mut c: String = s.chars().take(24).collect();
    if c.len() < s.len() {
        c.push('…');
    }
    c
}

#[cfg(test)]
mod tests {
    use super::*;

    const POS: &str = "MSG,3,1,1,A1B2C3,1,2026/12/15,18:55:24.125,2026/12/15,18:55:24.130,,2475,,,40.77898,-79.94910,,,0,0,0,0";

    #[test]
    fn a_position_message_gives_position_altitude_and_time() {
        let Line::Report(r) = parse_line(POS, 0.0).unwrap() else {
            panic!()
        };
        assert_eq!(r.icao, Some(Icao(0xa1b2c3)));
        assert_eq!(r.time_s, 1_797_360_924.125);
        assert_eq!(r.position, Some((40.77898, -79.9491)));
        assert_eq!(r.alt_ft, Some(2475.0));
        assert_eq!(r.on_ground, Some(false));
        // The receiver two hours ahead of UTC: the same line is two hours earlier in UTC.
        let Line::Report(r2) = parse_line(POS, 7200.0).unwrap() else {
            panic!()
        };
        assert_eq!(r.time_s - r2.time_s, 7200.0);
    }

    #[test]
    fn other_types_and_records() {
        let id = "MSG,1,1,1,A1B2C3,1,2026/12/15,18:55:24.125,2026/12/15,18:55:24.130,N123AB  ,,,,,,,,,,,";
        let Line::Report(r) = parse_line(id, 0.0).unwrap() else {
            panic!()
        };
        assert_eq!(r.callsign.as_deref(), Some("N123AB"));
        let vel = "MSG,4,1,1,A1B2C3,1,2026/12/15,18:55:24.125,2026/12/15,18:55:24.130,,,105,271,,,-640,,,,,";
        let Line::Report(r) = parse_line(vel, 0.0).unwrap() else {
            panic!()
        };
        let v = r.velocity.unwrap();
        assert_eq!(
            (v.ground_speed_kt, v.track_deg, v.vertical_rate_fpm),
            (Some(105.0), Some(271.0), Some(-640.0))
        );
        let bad = vel.replace(",271,", ",400,");
        assert!(parse_line(&bad, 0.0).unwrap_err().contains("track"));
        let surface = "MSG,2,1,1,A1B2C3,1,2026/12/15,18:55:24.125,2026/12/15,18:55:24.130,,0,12,90,40.7745,-79.959,,,,,,-1";
        let Line::Report(r) = parse_line(surface, 0.0).unwrap() else {
            panic!()
        };
        assert_eq!(r.on_ground, Some(true));
        assert_eq!(
            parse_line(
                "STA,,5,179,400AE7,10103,2008/11/28,14:58:51.153,2008/11/28,14:58:51.153,RM",
                0.0
            )
            .unwrap(),
            Line::Ignored
        );
        assert_eq!(parse_line("  ", 0.0).unwrap(), Line::Ignored);
    }

    #[test]
    fn malformed_lines_say_why() {
        let bad = [
            ("garbage", "record type"),
            ("MSG,3,1,1", "fields"),
            (&POS.replace("MSG,3", "MSG,9") as &str, "MSG type"),
            (&POS.replace("A1B2C3", "XYZ"), "hex ident"),
            (
                &POS.replace("2026/12/15,18:55:24.125", "2026/12/15,25:00:00"),
                "date/time",
            ),
            (&POS.replace("40.77898", "91.5"), "lat"),
            (&POS.replace("2475", "NaN"), "altitude"),
            (&POS.replace(",0,0,0,0", ",0,0,0,7"), "is_on_ground"),
            (&"MSG,".repeat(200), "longer"),
        ];
        for (line, why) in bad {
            let e = parse_line(line, 0.0).unwrap_err();
            assert!(e.contains(why), "{line}: {e}");
        }
    }
}
