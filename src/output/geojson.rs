//! GeoJSON for web maps (`ascent predict --format geojson`, `ascent watch --out-geojson`): per
//! aircraft its recent track and each forecast mode as a LineString of [lon, lat, alt_m]
//! (RFC 7946 order; altitude in metres above mean sea level), and each conflict alert as a Point.

use serde_json::{json, Value};

use crate::conflict::Alert;
use crate::forecast::Predictions;
use crate::geo::{Projection, FT_KM};

use super::json::short;

/// One aircraft on the map; `history` is what the model saw, oldest first.
pub struct MapAircraft<'a> {
    pub id: &'a str,
    pub callsign: Option<&'a str>,
    /// The last velocity report, when the input has them (live feeds).
    pub velocity: Option<crate::data::report::Velocity>,
    pub history: &'a [[f32; 3]],
}

/// A scene point as a GeoJSON position: degrees to 1e-7 (1 cm), metres to 0.1.
fn position(proj: &Projection, p: [f32; 3]) -> Value {
    let (lat, lon, alt_ft) = proj.to_geodetic(p.map(f64::from));
    // Multiply then divide by the power of ten: the result prints as the short decimal.
    let round = |v: f64, per_unit: f64| (v * per_unit).round() / per_unit;
    json!([
        round(lon, 1e7),
        round(lat, 1e7),
        round(alt_ft * FT_KM * 1000.0, 10.0)
    ])
}

/// The FeatureCollection of one forecast: `aircraft[b]` is forecast `b` of `predictions`;
/// `alerts` index into `aircraft`. `time_s` (seconds since the epoch, when known) goes into
/// every feature's properties.
pub fn feature_collection(
    proj: &Projection,
    aircraft: &[MapAircraft],
    predictions: &Predictions,
    alerts: &[Alert],
    time_s: Option<f64>,
) -> Value {
    let mut features = Vec::new();
    for (b, a) in aircraft.iter().enumerate() {
        let track: Vec<Value> = a.history.iter().map(|p| position(proj, *p)).collect();
        features.push(json!({
            "type": "Feature",
            "geometry": {"type": "LineString", "coordinates": track},
            "properties": {"kind": "track", "id": a.id, "callsign": a.callsign, "velocity": a.velocity, "time_s": time_s},
        }));
        let now = a.history.last().copied().unwrap_or_default();
        for (rank, m) in predictions.ranked(b).into_iter().enumerate() {
            let mut line = vec![position(proj, now)];
            line.extend(
                predictions
                    .trajectory(b, m)
                    .iter()
                    .map(|p| position(proj, *p)),
            );
            let times: Vec<f64> = std::iter::once(0.0)
                .chain((0..predictions.fut_len).map(|j| predictions.time_s(j)))
                .collect();
            features.push(json!({
                "type": "Feature",
                "geometry": {"type": "LineString", "coordinates": line},
                "properties": {
                    "kind": "forecast", "id": a.id, "callsign": a.callsign, "mode": m, "rank": rank,
                    "probability": short(predictions.probability(b, m)), "t_s": times, "time_s": time_s,
                },
            }));
        }
    }
    for al in alerts {
        let place = al.likely.place_km.map(|v| v as f32);
        features.push(json!({
            "type": "Feature",
            "geometry": {"type": "Point", "coordinates": position(proj, place)},
            "properties": {
                "kind": "alert",
                "ids": [aircraft[al.a].id, aircraft[al.b].id],
                "probability": al.probability,
                "first_loss_s": al.likely.first_loss_s,
                "earliest_loss_s": al.earliest.first_loss_s,
                "modes": al.likely.modes,
                "time_s": time_s,
            },
        }));
    }
    json!({"type": "FeatureCollection", "features": features})
}
