//! `watch --http ADDR:PORT [--tiles URL]`: the live map (docs/LIVE.md, "The live map"). Each
//! update is handed to the server (`serve::map`) as an owned `serve::frame::Frame`, from which its event,
//! `/aircraft.json` and `/forecast.geojson` are written (by `output/`) on the server's threads
//! when a client asks: the update loop pays for a copy, not for the documents.

use std::path::Path;
use std::sync::Arc;

use anyhow::Context;
use ascent::data::scene_json;
use ascent::geo::Projection;
use ascent::output::map_feed;
use ascent::serve::frame::{Frame, FrameView, MapContext};
use ascent::serve::map::{MapServer, ServerOptions, ServerStats};
use ascent::Scene;

/// The longest `--tiles` URL template.
pub const MAX_TILES_URL: usize = 2048;

/// The map server and what every event repeats.
pub struct LiveMap {
    server: MapServer,
    context: Arc<MapContext>,
    seq: u64,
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
    /// Checks the flags and starts serving on `addr`; forecasts come `hist_dt_s` apart.
    pub fn start(
        addr: &str,
        tiles: Option<&str>,
        scene: &Scene,
        scene_file: Option<&Path>,
        radius_km: f64,
        every_s: f64,
        hist_dt_s: f64,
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
            context: Arc::new(MapContext {
                field: map_feed::Field {
                    name: scene.name.clone(),
                    lat: scene.origin_lat_deg,
                    lon: scene.origin_lon_deg,
                    runway: runway(scene, scene_file),
                    radius_km,
                },
                tiles: tiles.map(str::to_string),
                every_s,
                proj: Projection::new(scene),
                x_bearing_deg: scene.x_bearing_deg,
                hist_dt_s,
            }),
            seq: 0,
        })
    }

    /// Hands one update to the server (a copy; the documents are written when asked for).
    pub fn publish(&mut self, f: FrameView) {
        self.seq += 1;
        self.server
            .publish(Frame::new(self.context.clone(), self.seq, f));
    }

    /// What the server has done (for the status block).
    pub fn stats(&self) -> ServerStats {
        self.server.stats()
    }
}
