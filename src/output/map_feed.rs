//! What the live map of `watch --http` (docs/LIVE.md, "The live map") is sent each update, one
//! Server-Sent Event: the field (origin, runway, range), every aircraft forecast with its
//! position, speed and modes, and the alerts with their tiers. Geodetic, rounded to what a map
//! can show (1e-5 degree is about a metre), so an update of 200 aircraft stays near 200 KB.

use serde::Serialize;

use crate::conflict::tier::Tier;
use crate::conflict::Alert;
use crate::forecast::Predictions;
use crate::geo::Projection;

use super::geojson::MapAircraft;
use super::traffic;

/// The field the map is centred on.
#[derive(Clone, Debug, Serialize)]
pub struct Field {
    pub name: String,
    pub lat: f64,
    pub lon: f64,
    /// (latitude, longitude) of the two runway thresholds, when the scene file gives them.
    pub runway: Option<[[f64; 2]; 2]>,
    /// Positions farther than this from the origin are not tracked, km (the outer range ring).
    pub radius_km: f64,
}

/// One update of the map: what [`update`] returns, serialised as the event's data.
#[derive(Debug, Serialize)]
pub struct MapUpdate<'a> {
    /// Counts the updates sent, from 1.
    pub seq: u64,
    /// Feed time of the update, s since the epoch.
    pub time_s: f64,
    /// Seconds between updates (the page calls the map stale after three missed).
    pub every_s: f64,
    pub field: &'a Field,
    /// A tile server's URL template (`{z}/{x}/{y}`), when `--tiles` gave one.
    pub tiles: Option<&'a str>,
    /// The time of each point of every mode's path from now, s (0 first).
    pub t_s: Vec<f64>,
    pub aircraft: Vec<Aircraft<'a>>,
    pub alerts: Vec<MapAlert<'a>>,
    /// Aircraft tracked but not forecast at this update (short history, stale, implausible).
    pub not_forecast: usize,
}

/// One aircraft on the map.
#[derive(Debug, Serialize)]
pub struct Aircraft<'a> {
    pub id: &'a str,
    /// Its field, in a region's watch.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub field: Option<&'a str>,
    pub callsign: Option<&'a str>,
    pub lat: f64,
    pub lon: f64,
    pub alt_ft: f64,
    pub gs_kt: Option<f64>,
    pub track_deg: Option<f64>,
    pub vr_fpm: Option<f64>,
    /// The most urgent tier of its alerts.
    pub tier: Tier,
    /// The positions the model saw, oldest first: [lat, lon].
    pub history: Vec<[f64; 2]>,
    /// Its forecast modes, the most probable first.
    pub modes: Vec<Mode>,
}

/// One forecast mode: its probability and path from now, [lat, lon, alt_ft] at the update's
/// `t_s`.
#[derive(Debug, Serialize)]
pub struct Mode {
    pub p: f64,
    pub path: Vec<[f64; 3]>,
}

/// One alert: the pair, how likely a loss of separation is, when the first one is predicted,
/// and where.
#[derive(Debug, Serialize)]
pub struct MapAlert<'a> {
    pub a: &'a str,
    pub b: &'a str,
    pub probability: f64,
    pub first_loss_s: f64,
    /// Inside the volume now ([`crate::conflict::Alert::inside_now`]): no loss to come.
    pub inside_now: bool,
    pub tier: Tier,
    pub at: [f64; 2],
}

fn round(v: f64, per_unit: f64) -> f64 {
    (v * per_unit).round() / per_unit
}

fn lat_lon(proj: &Projection, p: [f32; 3]) -> [f64; 3] {
    let (lat, lon, alt_ft) = proj.to_geodetic(p.map(f64::from));
    [round(lat, 1e5), round(lon, 1e5), round(alt_ft, 1.0)]
}

/// What the page is sent for one update: `aircraft[b]` is forecast `b` of `predictions`,
/// `alerts[i]` has tier `tiers[i]` and indexes into `aircraft`.
#[allow(clippy::too_many_arguments)]
pub fn update<'a>(
    seq: u64,
    time_s: f64,
    every_s: f64,
    field: &'a Field,
    tiles: Option<&'a str>,
    proj: &Projection,
    x_bearing_deg: f64,
    hist_dt_s: f64,
    aircraft: &[MapAircraft<'a>],
    predictions: &Predictions,
    alerts: &[Alert],
    tiers: &[Tier],
    not_forecast: usize,
) -> MapUpdate<'a> {
    let mut tier_of = vec![Tier::None; aircraft.len()];
    for (al, &t) in alerts.iter().zip(tiers) {
        tier_of[al.a] = tier_of[al.a].max(t);
        tier_of[al.b] = tier_of[al.b].max(t);
    }
    let t_s: Vec<f64> = std::iter::once(0.0)
        .chain((0..predictions.fut_len).map(|j| predictions.time_s(j)))
        .collect();
    let mut out = Vec::with_capacity(aircraft.len());
    for (b, a) in aircraft.iter().enumerate() {
        let Some(&now) = a.history.last() else {
            continue;
        };
        let state = traffic::state(proj, x_bearing_deg, a, hist_dt_s);
        let here = lat_lon(proj, now);
        let modes = predictions
            .ranked(b)
            .into_iter()
            .map(|m| {
                let mut path = vec![here];
                path.extend(
                    predictions
                        .trajectory(b, m)
                        .iter()
                        .map(|p| lat_lon(proj, *p)),
                );
                Mode {
                    p: round(f64::from(predictions.probability(b, m)), 1e4),
                    path,
                }
            })
            .collect();
        let r1 = |v: Option<f64>| v.map(|v| round(v, 10.0));
        out.push(Aircraft {
            id: a.id,
            field: a.field,
            callsign: a.callsign,
            lat: here[0],
            lon: here[1],
            alt_ft: here[2],
            gs_kt: r1(state.as_ref().and_then(|s| s.ground_speed_kt)),
            track_deg: r1(state.as_ref().and_then(|s| s.track_deg)),
            vr_fpm: r1(state.as_ref().and_then(|s| s.vertical_rate_fpm)),
            tier: tier_of[b],
            history: a
                .history
                .iter()
                .map(|p| {
                    let g = lat_lon(proj, *p);
                    [g[0], g[1]]
                })
                .collect(),
            modes,
        });
    }
    let alerts = alerts
        .iter()
        .zip(tiers)
        .map(|(al, &tier)| {
            let at = lat_lon(proj, al.likely.place_km.map(|v| v as f32));
            MapAlert {
                a: aircraft[al.a].id,
                b: aircraft[al.b].id,
                probability: round(al.probability.clamp(0.0, 1.0), 1e4),
                first_loss_s: round(al.likely.first_loss_s, 10.0),
                inside_now: al.inside_now,
                tier,
                at: [at[0], at[1]],
            }
        })
        .collect();
    MapUpdate {
        seq,
        time_s,
        every_s,
        field,
        tiles,
        t_s,
        aircraft: out,
        alerts,
        not_forecast,
    }
}
