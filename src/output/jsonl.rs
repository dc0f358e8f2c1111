//! One line of `ascent watch --out-jsonl`: an update's forecasts (in the schema of
//! `ascent predict --format json`, plus callsigns), the aircraft not predicted and why, the
//! conflict alerts, and the status of the feed and the update.

use serde_json::{json, Value};

use crate::conflict::Alert;
use crate::forecast::Predictions;
use crate::geo::{Projection, FT_KM};

use super::geojson::MapAircraft;
use super::json::aircraft_json;

/// The JSON object of one update; `aircraft[b]` is forecast `b`, alerts index into `aircraft`,
/// `skipped` and `status` are serialized as given.
pub fn update_record(
    time_s: f64,
    proj: &Projection,
    aircraft: &[MapAircraft],
    predictions: &Predictions,
    skipped: &impl serde::Serialize,
    alerts: &[Alert],
    status: Value,
) -> Value {
    let forecasts: Vec<Value> = aircraft
        .iter()
        .enumerate()
        .map(|(b, a)| {
            let mut v = aircraft_json(a.id, a.history.last(), b, predictions);
            v["callsign"] = json!(a.callsign);
            v["velocity"] = json!(a.velocity);
            v
        })
        .collect();
    let alerts: Vec<Value> = alerts
        .iter()
        .map(|al| {
            let (lat, lon, alt_ft) = proj.to_geodetic(al.likely.place_km);
            json!({
                "ids": [aircraft[al.a].id, aircraft[al.b].id],
                "callsigns": [aircraft[al.a].callsign, aircraft[al.b].callsign],
                "probability": al.probability,
                "per_step": al.per_step,
                "first_loss_s": al.likely.first_loss_s,
                "place": {"lat": lat, "lon": lon, "alt_m": alt_ft * FT_KM * 1000.0, "scene_km": al.likely.place_km},
                "modes": al.likely.modes,
                "modes_probability": al.likely.probability,
                "earliest_loss_s": al.earliest.first_loss_s,
            })
        })
        .collect();
    json!({
        "time_s": time_s,
        "aircraft": forecasts,
        "skipped": skipped,
        "alerts": alerts,
        "status": status,
    })
}

/// The most bytes one forecast aircraft adds to a line with `modes` trajectories of `fut_len`
/// points: every number at its longest (an f32 in shortest form is at most 15 characters, an
/// f64 velocity 24), a callsign of at most 8 characters (the parsers refuse longer ones).
pub fn max_aircraft_bytes(modes: usize, fut_len: usize) -> usize {
    250 + modes * (50 + fut_len * (4 * 16 + 3))
}

/// The most bytes one alert adds to a line with `fut_len` forecast steps.
pub fn max_alert_bytes(fut_len: usize) -> usize {
    700 + fut_len * 25
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::data::report::Velocity;
    use crate::{Config, Scene};

    /// The longest shortest-form f32s and f64s there are, at every number the record writes.
    #[test]
    fn a_line_stays_within_its_stated_bound_whatever_the_numbers() {
        let c = Config::default();
        let worst32 = -1.1754944e-38_f32; // 15 characters
        let n = 3;
        let p = Predictions {
            modes: c.modes,
            fut_len: c.fut_len,
            fut_dt_s: c.fut_dt_s,
            positions: vec![[worst32; 3]; n * c.modes * c.fut_len],
            probabilities: vec![worst32; n * c.modes],
        };
        let history = vec![[worst32; 3]; c.hist_len];
        let v = Some(Velocity {
            ground_speed_kt: Some(-1.2345678901234567e-300),
            track_deg: Some(-1.2345678901234567e-300),
            vertical_rate_fpm: Some(-1.2345678901234567e-300),
        });
        let ids: Vec<String> = (0..n).map(|i| format!("a{i:05x}")).collect();
        let map: Vec<MapAircraft> = ids
            .iter()
            .map(|id| MapAircraft {
                id,
                callsign: Some("WWWWWWWW"),
                velocity: v,
                history: &history,
            })
            .collect();
        let alert = Alert {
            a: 0,
            b: 1,
            probability: -1.2345678901234567e-300,
            per_step: vec![-1.2345678901234567e-300; c.fut_len],
            earliest: crate::conflict::ModePair {
                modes: [c.modes - 1; 2],
                probability: -1.2345678901234567e-300,
                first_loss_s: -1.2345678901234567e-300,
                place_km: [worst32 as f64; 3],
            },
            likely: crate::conflict::ModePair {
                modes: [c.modes - 1; 2],
                probability: -1.2345678901234567e-300,
                first_loss_s: -1.2345678901234567e-300,
                place_km: [worst32 as f64; 3],
            },
        };
        let proj = Projection::new(&Scene::kbtp());
        let empty = update_record(
            0.0,
            &proj,
            &[],
            &Predictions::empty(&c),
            &(),
            &[],
            json!({}),
        );
        let full = update_record(
            -1.2345678901234567e-300,
            &proj,
            &map,
            &p,
            &(),
            &[alert.clone(), alert],
            json!({}),
        );
        let (e, f) = (
            serde_json::to_string(&empty).unwrap().len(),
            serde_json::to_string(&full).unwrap().len(),
        );
        let bound = n * max_aircraft_bytes(c.modes, c.fut_len) + 2 * max_alert_bytes(c.fut_len);
        assert!(f - e <= bound, "{} bytes over a bound of {bound}", f - e);
        // And the bound is not loose by more than a third: it says something.
        assert!(3 * (f - e) >= 2 * bound, "{} bytes, bound {bound}", f - e);
    }
}
