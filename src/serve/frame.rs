//! One update of the live map as the server keeps it: an owned copy ([`Frame`], made from what
//! `watch` has, a [`FrameView`]) from which the server's threads write the documents
//! (`output::map_feed`, `output::aircraft_json`, `output::geojson`) when a client asks.

use std::sync::Arc;

use crate::conflict::tier::Tier;
use crate::conflict::Alert;
use crate::data::report::Velocity;
use crate::forecast::Predictions;
use crate::geo::Projection;
use crate::output::geojson::MapAircraft;
use crate::output::{aircraft_json, map_feed};

use super::map::Snapshot;

/// One update, as `watch` has it.
pub struct FrameView<'a> {
    pub time_s: f64,
    pub aircraft: &'a [MapAircraft<'a>],
    /// How old each aircraft's last position is, s.
    pub seen_pos_s: Vec<f64>,
    pub predictions: &'a Predictions,
    pub alerts: &'a [Alert],
    pub tiers: &'a [Tier],
    /// (id, reason) of each tracked aircraft not forecast.
    pub not_forecast: Vec<(String, String)>,
    pub messages: u64,
    /// The update's GeoJSON, when `--out-geojson` made it already.
    pub geojson: Option<String>,
}

/// What every update of one run shares: the field, the tiles, the frame.
pub struct MapContext {
    pub field: map_feed::Field,
    pub tiles: Option<String>,
    pub every_s: f64,
    pub proj: Projection,
    pub x_bearing_deg: f64,
    pub hist_dt_s: f64,
}

/// One update, owned, for the server's threads to write documents from.
pub struct Frame {
    context: Arc<MapContext>,
    seq: u64,
    time_s: f64,
    ids: Vec<String>,
    callsigns: Vec<Option<String>>,
    fields: Vec<Option<String>>,
    velocities: Vec<Option<Velocity>>,
    histories: Vec<Vec<[f32; 3]>>,
    seen_pos_s: Vec<f64>,
    predictions: Predictions,
    alerts: Vec<Alert>,
    tiers: Vec<Tier>,
    not_forecast: Vec<(String, String)>,
    messages: u64,
    geojson: Option<String>,
}

impl Frame {
    /// A copy of update `seq` (what the update loop pays for the map).
    pub fn new(context: Arc<MapContext>, seq: u64, f: FrameView) -> Frame {
        Frame {
            context,
            seq,
            time_s: f.time_s,
            ids: f.aircraft.iter().map(|a| a.id.to_string()).collect(),
            callsigns: f
                .aircraft
                .iter()
                .map(|a| a.callsign.map(str::to_string))
                .collect(),
            fields: f
                .aircraft
                .iter()
                .map(|a| a.field.map(str::to_string))
                .collect(),
            velocities: f.aircraft.iter().map(|a| a.velocity).collect(),
            histories: f.aircraft.iter().map(|a| a.history.to_vec()).collect(),
            seen_pos_s: f.seen_pos_s,
            predictions: f.predictions.clone(),
            alerts: f.alerts.to_vec(),
            tiers: f.tiers.to_vec(),
            not_forecast: f.not_forecast,
            messages: f.messages,
            geojson: f.geojson,
        }
    }

    fn aircraft(&self) -> Vec<MapAircraft<'_>> {
        (0..self.ids.len())
            .map(|b| MapAircraft {
                id: &self.ids[b],
                callsign: self.callsigns[b].as_deref(),
                velocity: self.velocities[b],
                history: &self.histories[b],
                field: self.fields[b].as_deref(),
            })
            .collect()
    }

    fn update<'a>(&'a self, aircraft: &[MapAircraft<'a>]) -> map_feed::MapUpdate<'a> {
        let c = &self.context;
        map_feed::update(
            self.seq,
            self.time_s,
            c.every_s,
            &c.field,
            c.tiles.as_deref(),
            &c.proj,
            c.x_bearing_deg,
            c.hist_dt_s,
            aircraft,
            &self.predictions,
            &self.alerts,
            &self.tiers,
            self.not_forecast.len(),
        )
    }
}

/// A document that cannot be written says so as JSON (serialising these types does not fail).
fn json(v: &impl serde::Serialize) -> String {
    serde_json::to_string(v).unwrap_or_else(|e| format!(r#"{{"error":"{e}"}}"#))
}

impl Snapshot for Frame {
    fn event(&self) -> String {
        let aircraft = self.aircraft();
        json(&self.update(&aircraft))
    }

    fn aircraft_json(&self) -> String {
        let aircraft = self.aircraft();
        let update = self.update(&aircraft);
        json(&aircraft_json::document(
            &update,
            &self.seen_pos_s,
            &self.not_forecast,
            self.messages,
        ))
    }

    fn geojson(&self) -> String {
        if let Some(g) = &self.geojson {
            return g.clone();
        }
        let aircraft = self.aircraft();
        json(&crate::output::feature_collection(
            &self.context.proj,
            &aircraft,
            &self.predictions,
            &self.alerts,
            Some(self.time_s),
        ))
    }
}
