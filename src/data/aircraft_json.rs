//! `aircraft.json`, the file dump1090 (`"altitude"`) and readsb (`"alt_baro"`) rewrite every
//! second for their web maps: `{"now": t, "aircraft": [{"hex", "flight", "lat", "lon",
//! "altitude" | "alt_baro" (ft or "ground"), "seen_pos", ...}]}`. A position is `seen_pos`
//! seconds older than `now`.

use super::report::{Icao, Report};

/// The largest aircraft.json read, bytes (a busy receiver writes well under 1 MB).
pub const MAX_FILE_BYTES: u64 = 16 << 20;
/// The most aircraft one file may list.
pub const MAX_AIRCRAFT: usize = 10_000;

/// The reports of one file, and the entries that could not be used with the reason.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Snapshot {
    pub now_s: f64,
    pub reports: Vec<Report>,
    pub malformed: Vec<String>,
}

/// Parses the bytes of one aircraft.json. An error means the file as a whole is unusable (not
/// JSON, half-written, no `now`): a poller retries it.
pub fn parse(bytes: &[u8]) -> Result<Snapshot, String> {
    let v: serde_json::Value =
        serde_json::from_slice(bytes).map_err(|e| format!("not JSON (half-written?): {e}"))?;
    let now_s = v["now"]
        .as_f64()
        .filter(|t| t.is_finite() && *t > 0.0 && *t < 7.3e9)
        .ok_or("no `now` time in seconds")?;
    let list = v["aircraft"].as_array().ok_or("no `aircraft` list")?;
    if list.len() > MAX_AIRCRAFT {
        return Err(format!(
            "{} aircraft, over the limit of {MAX_AIRCRAFT}",
            list.len()
        ));
    }
    let mut snap = Snapshot {
        now_s,
        ..Snapshot::default()
    };
    for (i, a) in list.iter().enumerate() {
        match entry(a, now_s) {
            Ok(Some(r)) => snap.reports.push(r),
            Ok(None) => {}
            Err(e) => snap.malformed.push(format!("aircraft[{i}]: {e}")),
        }
    }
    Ok(snap)
}

/// One entry: `None` when it carries no position, altitude, callsign or ground flag.
fn entry(a: &serde_json::Value, now_s: f64) -> Result<Option<Report>, String> {
    let hex = a["hex"].as_str().ok_or("no `hex`")?;
    let icao = Icao::parse(hex).ok_or_else(|| {
        format!(
            "hex `{}` is not 6 hex digits",
            hex.chars().take(12).collect::<String>()
        )
    })?;
    let num = |k: &str, lo: f64, hi: f64| -> Result<Option<f64>, String> {
        match &a[k] {
            serde_json::Value::Null => Ok(None),
            serde_json::Value::Number(n) => n
                .as_f64()
                .filter(|v| (lo..=hi).contains(v))
                .map(Some)
                .ok_or_else(|| format!("`{k}` {n} is outside {lo} to {hi}")),
            other if k.starts_with("alt") && other == "ground" => Ok(None),
            other => Err(format!("`{k}` is {other}, not a number")),
        }
    };
    let alt_key = if a.get("alt_baro").is_some() {
        "alt_baro"
    } else {
        "altitude"
    };
    let on_ground = (a[alt_key] == "ground").then_some(true);
    let alt_ft = num(alt_key, -2000.0, 100_000.0)?;
    let lat = num("lat", -90.0, 90.0)?;
    let lon = num("lon", -180.0, 180.0)?;
    let seen_pos = num("seen_pos", 0.0, 86_400.0)?.unwrap_or(0.0);
    let callsign = a["flight"]
        .as_str()
        .map(str::trim)
        .filter(|c| !c.is_empty() && c.len() <= 8 && c.bytes().all(|b| b.is_ascii_alphanumeric()))
        .map(str::to_string);
    let gs = match num("gs", 0.0, 4000.0)? {
        Some(v) => Some(v),
        None => num("speed", 0.0, 4000.0)?,
    };
    let vr = match num("baro_rate", -40_000.0, 40_000.0)? {
        Some(v) => Some(v),
        None => num("vert_rate", -40_000.0, 40_000.0)?,
    };
    let track = num("track", 0.0, 360.0)?;
    let velocity =
        (gs.is_some() || track.is_some() || vr.is_some()).then_some(super::report::Velocity {
            ground_speed_kt: gs,
            track_deg: track,
            vertical_rate_fpm: vr,
        });
    let r = Report {
        velocity,
        icao: Some(icao),
        time_s: now_s - seen_pos,
        position: lat.zip(lon),
        alt_ft,
        callsign,
        on_ground: on_ground.or(alt_ft.map(|_| false)),
    };
    let any =
        r.position.is_some() || r.alt_ft.is_some() || r.callsign.is_some() || r.on_ground.is_some();
    Ok(any.then_some(r))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dump1090_and_readsb_files() {
        let dump1090 = br#"{"now":1797360924.5,"messages":10,"aircraft":[
            {"hex":"a1b2c3","flight":"N123AB  ","lat":40.78,"lon":-79.95,"seen_pos":0.5,"altitude":2475,"seen":0.1,"speed":105,"track":90.5,"vert_rate":-640},
            {"hex":"a00001","altitude":"ground","lat":40.77,"lon":-79.96,"seen_pos":3},
            {"hex":"a00002","seen":20},
            {"hex":"zz","lat":1,"lon":2},
            {"hex":"a00003","lat":"north","lon":2}
        ]}"#;
        let s = parse(dump1090).unwrap();
        assert_eq!(s.reports.len(), 2);
        let r = &s.reports[0];
        assert_eq!(r.time_s, 1_797_360_924.0);
        assert_eq!(
            (r.position, r.alt_ft),
            (Some((40.78, -79.95)), Some(2475.0))
        );
        assert_eq!(r.callsign.as_deref(), Some("N123AB"));
        let v = r.velocity.unwrap();
        assert_eq!(
            (v.ground_speed_kt, v.track_deg, v.vertical_rate_fpm),
            (Some(105.0), Some(90.5), Some(-640.0))
        );
        assert_eq!(s.reports[1].on_ground, Some(true));
        assert_eq!(s.malformed.len(), 2, "{:?}", s.malformed);
        let readsb = br#"{"now":1797360924.0,"aircraft":[{"hex":"~a1b2c3","alt_baro":3000,"lat":40.7,"lon":-80.0,"seen_pos":1.0}]}"#;
        let s = parse(readsb).unwrap();
        assert_eq!(s.reports[0].alt_ft, Some(3000.0));
        assert_eq!(s.reports[0].icao.unwrap().to_string(), "~a1b2c3");
    }

    #[test]
    fn unusable_files_are_errors_to_retry() {
        for bad in [
            &b""[..],
            b"{\"now\":17973",
            b"[]",
            b"{\"aircraft\":[]}",
            b"{\"now\":1e300,\"aircraft\":[]}",
        ] {
            assert!(parse(bad).is_err(), "{}", String::from_utf8_lossy(bad));
        }
    }
}
