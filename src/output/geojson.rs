//! GeoJSON for web maps (`ascent predict --format geojson`, `ascent watch --out-geojson`): per
//! aircraft its recent track and each forecast mode as a LineString of [lon, lat, alt_m]
//! (RFC 7946 order; altitude in metres above mean sea level), and each conflict alert as a Point.

use serde::ser::{SerializeMap, SerializeSeq};
use serde::{Serialize, Serializer};

use crate::conflict::Alert;
use crate::forecast::Predictions;
use crate::geo::{Projection, FT_KM};

/// One aircraft on the map; `history` is what the model saw, oldest first.
pub struct MapAircraft<'a> {
    pub id: &'a str,
    pub callsign: Option<&'a str>,
    /// The last velocity report, when the input has them (live feeds).
    pub velocity: Option<crate::data::report::Velocity>,
    pub history: &'a [[f32; 3]],
    /// The field it belongs to, in a region's watch (every output then names it).
    pub field: Option<&'a str>,
}

/// A scene point as a GeoJSON position: degrees to 1e-7 (1 cm), metres to 0.1.
fn position(proj: &Projection, p: [f32; 3]) -> [f64; 3] {
    let (lat, lon, alt_ft) = proj.to_geodetic(p.map(f64::from));
    // Multiply then divide by the power of ten: the result prints as the short decimal.
    let round = |v: f64, per_unit: f64| (v * per_unit).round() / per_unit;
    [
        round(lon, 1e7),
        round(lat, 1e7),
        round(alt_ft * FT_KM * 1000.0, 10.0),
    ]
}

/// The FeatureCollection of one forecast, serialized straight from the forecasts (no JSON tree
/// in between): `aircraft[b]` is forecast `b` of `predictions`; `alerts` index into `aircraft`.
/// `time_s` (seconds since the epoch, when known) goes into every feature's properties.
pub struct FeatureCollection<'a> {
    pub proj: &'a Projection,
    pub aircraft: &'a [MapAircraft<'a>],
    pub predictions: &'a Predictions,
    pub alerts: &'a [Alert],
    pub time_s: Option<f64>,
}

/// The FeatureCollection of one forecast (see [`FeatureCollection`]).
pub fn feature_collection<'a>(
    proj: &'a Projection,
    aircraft: &'a [MapAircraft<'a>],
    predictions: &'a Predictions,
    alerts: &'a [Alert],
    time_s: Option<f64>,
) -> FeatureCollection<'a> {
    FeatureCollection {
        proj,
        aircraft,
        predictions,
        alerts,
        time_s,
    }
}

impl Serialize for FeatureCollection<'_> {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let mut map = s.serialize_map(Some(2))?;
        map.serialize_entry("type", "FeatureCollection")?;
        map.serialize_entry("features", &Features(self))?;
        map.end()
    }
}

struct Features<'r, 'a>(&'r FeatureCollection<'a>);

impl Serialize for Features<'_, '_> {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let c = self.0;
        let p = c.predictions;
        let n = c.aircraft.len() * (1 + p.modes) + c.alerts.len();
        let mut seq = s.serialize_seq(Some(n))?;
        let times: Vec<f64> = std::iter::once(0.0)
            .chain((0..p.fut_len).map(|j| p.time_s(j)))
            .collect();
        for (b, a) in c.aircraft.iter().enumerate() {
            seq.serialize_element(&Feature {
                geometry: Geometry::Line(Line::Track(c.proj, a.history)),
                properties: Properties::Track {
                    id: a.id,
                    field: a.field,
                    callsign: a.callsign,
                    velocity: a.velocity,
                    time_s: c.time_s,
                },
            })?;
            let now = a.history.last().copied().unwrap_or_default();
            for (rank, m) in p.ranked(b).into_iter().enumerate() {
                seq.serialize_element(&Feature {
                    geometry: Geometry::Line(Line::Forecast(c.proj, now, p.trajectory(b, m))),
                    properties: Properties::Forecast {
                        id: a.id,
                        field: a.field,
                        callsign: a.callsign,
                        mode: m,
                        rank,
                        probability: p.probability(b, m),
                        t_s: &times,
                        time_s: c.time_s,
                    },
                })?;
            }
        }
        for al in c.alerts {
            let place = al.likely.place_km.map(|v| v as f32);
            seq.serialize_element(&Feature {
                geometry: Geometry::Point(position(c.proj, place)),
                properties: Properties::Alert {
                    ids: [c.aircraft[al.a].id, c.aircraft[al.b].id],
                    fields: fields_of(&c.aircraft[al.a], &c.aircraft[al.b]),
                    probability: al.probability,
                    first_loss_s: al.likely.first_loss_s,
                    earliest_loss_s: al.earliest.first_loss_s,
                    inside_now: al.inside_now,
                    modes: al.likely.modes,
                    time_s: c.time_s,
                },
            })?;
        }
        seq.end()
    }
}

/// The two aircraft's fields, in a region's watch.
pub(crate) fn fields_of<'a>(a: &MapAircraft<'a>, b: &MapAircraft<'a>) -> Option<[&'a str; 2]> {
    Some([a.field?, b.field?])
}

struct Feature<'a> {
    geometry: Geometry<'a>,
    properties: Properties<'a>,
}

impl Serialize for Feature<'_> {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let mut map = s.serialize_map(Some(3))?;
        map.serialize_entry("type", "Feature")?;
        map.serialize_entry("geometry", &self.geometry)?;
        map.serialize_entry("properties", &self.properties)?;
        map.end()
    }
}

enum Geometry<'a> {
    Line(Line<'a>),
    Point([f64; 3]),
}

impl Serialize for Geometry<'_> {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let mut map = s.serialize_map(Some(2))?;
        match self {
            Geometry::Line(l) => {
                map.serialize_entry("type", "LineString")?;
                map.serialize_entry("coordinates", l)?;
            }
            Geometry::Point(p) => {
                map.serialize_entry("type", "Point")?;
                map.serialize_entry("coordinates", p)?;
            }
        }
        map.end()
    }
}

/// A LineString's positions, projected as they are written.
enum Line<'a> {
    /// The history the model saw, oldest first.
    Track(&'a Projection, &'a [[f32; 3]]),
    /// From the aircraft's position now along one mode's path.
    Forecast(&'a Projection, [f32; 3], &'a [[f32; 3]]),
}

impl Serialize for Line<'_> {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        match *self {
            Line::Track(proj, points) => {
                let mut seq = s.serialize_seq(Some(points.len()))?;
                for q in points {
                    seq.serialize_element(&position(proj, *q))?;
                }
                seq.end()
            }
            Line::Forecast(proj, now, path) => {
                let mut seq = s.serialize_seq(Some(1 + path.len()))?;
                seq.serialize_element(&position(proj, now))?;
                for q in path {
                    seq.serialize_element(&position(proj, *q))?;
                }
                seq.end()
            }
        }
    }
}

#[derive(Serialize)]
#[serde(tag = "kind", rename_all = "lowercase")]
enum Properties<'a> {
    Track {
        id: &'a str,
        #[serde(skip_serializing_if = "Option::is_none")]
        field: Option<&'a str>,
        callsign: Option<&'a str>,
        velocity: Option<crate::data::report::Velocity>,
        time_s: Option<f64>,
    },
    Forecast {
        id: &'a str,
        #[serde(skip_serializing_if = "Option::is_none")]
        field: Option<&'a str>,
        callsign: Option<&'a str>,
        mode: usize,
        rank: usize,
        probability: f32,
        t_s: &'a [f64],
        time_s: Option<f64>,
    },
    Alert {
        ids: [&'a str; 2],
        #[serde(skip_serializing_if = "Option::is_none")]
        fields: Option<[&'a str; 2]>,
        probability: f64,
        first_loss_s: f64,
        earliest_loss_s: f64,
        inside_now: bool,
        modes: [usize; 2],
        time_s: Option<f64>,
    },
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::output::jsonl::tests::{random_update, same_json};
    use crate::{Config, Scene};
    use serde_json::{json, Value};

    /// The tree the typed writer replaced (`json!`), kept as the oracle.
    fn tree(
        proj: &Projection,
        aircraft: &[MapAircraft],
        p: &Predictions,
        alerts: &[Alert],
        time_s: Option<f64>,
    ) -> Value {
        let short = |v: f32| -> f64 { v.to_string().parse().unwrap() };
        let mut features = Vec::new();
        for (b, a) in aircraft.iter().enumerate() {
            let track: Vec<[f64; 3]> = a.history.iter().map(|q| position(proj, *q)).collect();
            features.push(json!({"type": "Feature", "geometry": {"type": "LineString", "coordinates": track},
                "properties": {"kind": "track", "id": a.id, "callsign": a.callsign, "velocity": a.velocity, "time_s": time_s}}));
            let now = a.history.last().copied().unwrap_or_default();
            for (rank, m) in p.ranked(b).into_iter().enumerate() {
                let mut line = vec![position(proj, now)];
                line.extend(p.trajectory(b, m).iter().map(|q| position(proj, *q)));
                let times: Vec<f64> = std::iter::once(0.0)
                    .chain((0..p.fut_len).map(|j| p.time_s(j)))
                    .collect();
                features.push(json!({"type": "Feature", "geometry": {"type": "LineString", "coordinates": line},
                    "properties": {"kind": "forecast", "id": a.id, "callsign": a.callsign, "mode": m, "rank": rank,
                        "probability": short(p.probability(b, m)), "t_s": times, "time_s": time_s}}));
            }
        }
        for al in alerts {
            let place = al.likely.place_km.map(|v| v as f32);
            features.push(json!({"type": "Feature", "geometry": {"type": "Point", "coordinates": position(proj, place)},
                "properties": {"kind": "alert", "ids": [aircraft[al.a].id, aircraft[al.b].id], "probability": al.probability,
                    "first_loss_s": al.likely.first_loss_s, "earliest_loss_s": al.earliest.first_loss_s, "inside_now": al.inside_now,
                    "modes": al.likely.modes, "time_s": time_s}}));
        }
        json!({"type": "FeatureCollection", "features": features})
    }

    #[test]
    fn the_typed_collection_says_what_the_json_tree_said() {
        let c = Config::default();
        let proj = Projection::new(&Scene::kbtp());
        let mut rng = crate::rng::Rng::new(11);
        for (n, time_s) in [(0, None), (1, Some(1.5e9)), (4, None), (13, Some(1.7e9))] {
            let (ids, histories, p, alerts) = random_update(&mut rng, n, &c);
            let map: Vec<MapAircraft> = (0..n)
                .map(|i| MapAircraft {
                    id: &ids[i],
                    callsign: (i % 2 == 1).then_some("GABCD"),
                    velocity: None,
                    history: &histories[i],
                    field: None,
                })
                .collect();
            let text = serde_json::to_string(&feature_collection(&proj, &map, &p, &alerts, time_s))
                .unwrap();
            let typed: Value = serde_json::from_str(&text).unwrap();
            assert_eq!(
                typed["features"].as_array().unwrap().len(),
                n * (1 + c.modes) + alerts.len()
            );
            same_json(
                &typed,
                &tree(&proj, &map, &p, &alerts, time_s),
                &format!("n={n}"),
            );
        }
    }
}
