//! `/aircraft.json` of `watch --http`: dump1090's schema (the one `data::aircraft_json` reads and
//! tar1090-style maps poll), each aircraft's forecast and alert tier added under keys dump1090
//! does not use, so a client that knows only dump1090 reads it unchanged.

use serde::Serialize;

use crate::conflict::tier::Tier;

use super::map_feed::MapUpdate;

/// The document.
#[derive(Debug, Serialize)]
pub struct Document<'a> {
    /// Feed time of the update, s since the epoch.
    pub now: f64,
    /// Messages read from the feed so far.
    pub messages: u64,
    pub aircraft: Vec<Entry<'a>>,
}

/// One aircraft: dump1090's keys, then ours.
#[derive(Debug, Serialize)]
pub struct Entry<'a> {
    pub hex: &'a str,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub flight: Option<&'a str>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub lat: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub lon: Option<f64>,
    /// Pressure altitude, ft.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub altitude: Option<f64>,
    /// ft/min.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub vert_rate: Option<f64>,
    /// Degrees clockwise from true north.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub track: Option<f64>,
    /// Ground speed, kt.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub speed: Option<f64>,
    /// Seconds since its last position report.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub seen_pos: Option<f64>,
    /// The forecast: `t_s` the time of each path point from now, `modes` the most probable first.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub forecast: Option<Forecast<'a>>,
    /// The most urgent tier of its alerts (`none` without one).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub alert: Option<Tier>,
    /// Why a tracked aircraft was not forecast at this update.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub not_forecast: Option<&'a str>,
    /// Its field, in a region's watch (ours).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub field: Option<&'a str>,
}

#[derive(Debug, Serialize)]
pub struct Forecast<'a> {
    pub t_s: &'a [f64],
    pub modes: Vec<ForecastMode<'a>>,
}

#[derive(Debug, Serialize)]
pub struct ForecastMode<'a> {
    pub probability: f64,
    /// [lat, lon, alt_ft] at each of `t_s`.
    pub path: &'a [[f64; 3]],
}

/// The document of `map`: `seen_pos_s[b]` is how old aircraft `b`'s last position is;
/// `not_forecast` the (id, reason) of each tracked aircraft left out of the forecast.
pub fn document<'a>(
    map: &'a MapUpdate,
    seen_pos_s: &[f64],
    not_forecast: &'a [(String, String)],
    messages: u64,
) -> Document<'a> {
    let mut aircraft: Vec<Entry> = map
        .aircraft
        .iter()
        .enumerate()
        .map(|(b, a)| Entry {
            hex: a.id,
            flight: a.callsign,
            lat: Some(a.lat),
            lon: Some(a.lon),
            altitude: Some(a.alt_ft),
            vert_rate: a.vr_fpm,
            track: a.track_deg,
            speed: a.gs_kt,
            seen_pos: seen_pos_s
                .get(b)
                .map(|s| (s.max(0.0) * 10.0).round() / 10.0),
            forecast: Some(Forecast {
                t_s: &map.t_s,
                modes: a
                    .modes
                    .iter()
                    .map(|m| ForecastMode {
                        probability: m.p,
                        path: &m.path,
                    })
                    .collect(),
            }),
            alert: Some(a.tier),
            not_forecast: None,
            field: a.field,
        })
        .collect();
    aircraft.extend(not_forecast.iter().map(|(id, why)| Entry {
        hex: id,
        flight: None,
        lat: None,
        lon: None,
        altitude: None,
        vert_rate: None,
        track: None,
        speed: None,
        seen_pos: None,
        forecast: None,
        alert: None,
        not_forecast: Some(why),
        field: None,
    }));
    Document {
        now: map.time_s,
        messages,
        aircraft,
    }
}
