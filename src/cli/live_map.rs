//! `watch --http ADDR:PORT [--tiles URL]`: the live map (docs/LIVE.md, "The live map"). Each
//! update's event, `/aircraft.json` and `/forecast.geojson` are written here (by `output/`) and
//! handed to the server (`serve::map`), which sends them to whoever is connected.

use std::path::Path;

use anyhow::Context;
use ascent::conflict::tier::Tier;
use ascent::conflict::Alert;
use ascent::data::scene_json;
use ascent::forecast::Predictions;
use ascent::geo::Projection;
use ascent::output::geojson::MapAircraft;
use ascent::output::{aircraft_json, map_feed};
use ascent::serve::map::{MapServer, Published, ServerOptions, ServerStats};
use ascent::Scene;

/// The longest `--tiles` URL template.
pub const MAX_TILES_URL: usize = 2048;

/// The map server and what every event repeats.
pub struct LiveMap {
    server: MapServer,
    field: map_feed::Field,
    tiles: Option<String>,
    every_s: f64,
    seq: u64,
}

/// One update, as the map needs it.
pub struct MapFrame<'a> {
    pub time_s: f64,
    pub proj: &'a Projection,
    pub x_bearing_deg: f64,
    pub hist_dt_s: f64,
    pub aircraft: &'a [MapAircraft<'a>],
    /// How old each aircraft's last position is, s.
    pub seen_pos_s: &'a [f64],
    pub predictions: &'a Predictions,
    pub alerts: &'a [Alert],
    pub tiers: &'a [Tier],
    /// (id, reason) of each tracked aircraft not forecast.
    pub not_forecast: &'a [(String, String)],
    pub messages: u64,
    /// The update's GeoJSON, when `--out-geojson` made it already.
    pub geojson: Option<&'a str>,
}

/// `--tiles URL`: a slippy-map template with `{z}`, `{x}` and `{y}`, over http(s).
pub fn check_tiles(url: &str) -> anyhow::Result<()> {
    let ok = url.len() <= MAX_TILES_URL
        && (url.starts_with("http://") || url.starts_with("https://"))
        && ["{z}", "{x}", "{y}"].iter().all(|k| url.contains(k))
        && !url
            .chars()
            .any(|c| c.is_whitespace() || c.is_control() || "\"'<>\\`".contains(c));
    anyhow::ensure!(
        ok,
        "--tiles `{}`: give a tile server's URL template, http(s)://HOST/{{z}}/{{x}}/{{y}}.png (at most {MAX_TILES_URL} characters, no spaces or quotes)",
        url.chars().take(100).collect::<String>()
    );
    Ok(())
}

/// The runway to draw: the scene file's, or KBTP's when the scene is the shipped model's frame.
fn runway(scene: &Scene, scene_file: Option<&Path>) -> Option<[[f64; 2]; 2]> {
    let def = match scene_file {
        Some(p) => scene_json::read_def(p).ok()?,
        None => {
            serde_json::from_str::<scene_json::SceneDef>(include_str!("../../scenes/kbtp.json"))
                .ok()?
        }
    };
    let same = def.frame.origin_lat_deg == scene.origin_lat_deg
        && def.frame.origin_lon_deg == scene.origin_lon_deg;
    same.then_some(def.runway?.thresholds)
}

impl LiveMap {
    /// Checks the flags and starts serving on `addr`.
    pub fn start(
        addr: &str,
        tiles: Option<&str>,
        scene: &Scene,
        scene_file: Option<&Path>,
        radius_km: f64,
        every_s: f64,
    ) -> anyhow::Result<LiveMap> {
        if let Some(t) = tiles {
            check_tiles(t)?;
        }
        // Port 0 asks for a free one (the address is printed): for scripts and tests.
        let checked = match addr.strip_suffix(":0") {
            Some(host) => format!("{host}:1"),
            None => addr.to_string(),
        };
        ascent::live::feed::check_address(&checked).map_err(|e| anyhow::anyhow!("--http {e}"))?;
        let server = MapServer::bind(addr, ServerOptions::default()).context("--http")?;
        eprintln!("watch: the live map is on http://{}/", server.local_addr());
        Ok(LiveMap {
            server,
            field: map_feed::Field {
                name: scene.name.clone(),
                lat: scene.origin_lat_deg,
                lon: scene.origin_lon_deg,
                runway: runway(scene, scene_file),
                radius_km,
            },
            tiles: tiles.map(str::to_string),
            every_s,
            seq: 0,
        })
    }

    /// Sends one update to every client.
    pub fn publish(&mut self, f: &MapFrame) -> anyhow::Result<()> {
        self.seq += 1;
        let update = map_feed::update(
            self.seq,
            f.time_s,
            self.every_s,
            &self.field,
            self.tiles.as_deref(),
            f.proj,
            f.x_bearing_deg,
            f.hist_dt_s,
            f.aircraft,
            f.predictions,
            f.alerts,
            f.tiers,
            f.not_forecast.len(),
        );
        let doc = aircraft_json::document(&update, f.seen_pos_s, f.not_forecast, f.messages);
        let geojson = match f.geojson {
            Some(g) => g.to_string(),
            None => serde_json::to_string(&ascent::output::feature_collection(
                f.proj,
                f.aircraft,
                f.predictions,
                f.alerts,
                Some(f.time_s),
            ))?,
        };
        self.server.publish(Published {
            event: serde_json::to_string(&update)?,
            aircraft_json: serde_json::to_string(&doc)?,
            geojson,
        });
        Ok(())
    }

    /// What the server has done (for the status block).
    pub fn stats(&self) -> ServerStats {
        self.server.stats()
    }
}
