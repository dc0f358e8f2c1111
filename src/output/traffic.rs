//! What the traffic outputs (GDL90, FLARM) say about each aircraft at an update: its position
//! and altitude (the last history point), and its ground speed, track and vertical rate from the
//! last velocity message heard or, without one, from the last history step.

use crate::geo::{Projection, FT_KM};

use super::flarm::{self, AlarmLevel};
use super::gdl90::{self, Emitter};
use super::geojson::MapAircraft;

/// Knots per km/s.
const KT_PER_KM_S: f64 = 3600.0 / 1.852;
/// Feet per minute per km/s.
const FPM_PER_KM_S: f64 = 60.0 / FT_KM;

/// One aircraft as the traffic outputs see it.
#[derive(Clone, Debug, PartialEq)]
pub struct TrafficState {
    /// The 24-bit ICAO address.
    pub icao: u32,
    pub callsign: Option<String>,
    pub lat_deg: f64,
    pub lon_deg: f64,
    /// Pressure altitude, ft.
    pub alt_ft: f64,
    /// Scene frame, km.
    pub scene_km: [f64; 3],
    pub ground_speed_kt: Option<f64>,
    pub track_deg: Option<f64>,
    pub vertical_rate_fpm: Option<f64>,
}

/// The states of `aircraft` (whose histories are `hist_dt_s` apart), projected back with
/// `proj` onto the scene whose x axis points `x_bearing_deg` clockwise from north. Aircraft
/// whose id is not a 24-bit hex address are left out.
pub fn states(
    proj: &Projection,
    x_bearing_deg: f64,
    aircraft: &[MapAircraft],
    hist_dt_s: f64,
) -> Vec<TrafficState> {
    aircraft
        .iter()
        .filter_map(|a| state(proj, x_bearing_deg, a, hist_dt_s))
        .collect()
}

/// The state of one aircraft (see [`states`]); `None` when its id is not a 24-bit hex address
/// or it has no history.
pub fn state(
    proj: &Projection,
    x_bearing_deg: f64,
    a: &MapAircraft,
    hist_dt_s: f64,
) -> Option<TrafficState> {
    let (sin_b, cos_b) = x_bearing_deg.to_radians().sin_cos();
    let icao = u32::from_str_radix(a.id, 16)
        .ok()
        .filter(|v| *v < 1 << 24)?;
    let last = a.history.last()?.map(f64::from);
    let (lat_deg, lon_deg, alt_ft) = proj.to_geodetic(last);
    // From the last history step when no velocity message was heard.
    let step = a.history.len().checked_sub(2).map(|i| {
        let p = a.history[i].map(f64::from);
        let v = [0, 1, 2].map(|c| (last[c] - p[c]) / hist_dt_s);
        let (east, north) = (v[0] * sin_b - v[1] * cos_b, v[0] * cos_b + v[1] * sin_b);
        (
            east.hypot(north) * KT_PER_KM_S,
            east.atan2(north).to_degrees().rem_euclid(360.0),
            v[2] * FPM_PER_KM_S,
        )
    });
    let heard = a.velocity;
    Some(TrafficState {
        icao,
        callsign: a.callsign.map(str::to_string),
        lat_deg,
        lon_deg,
        alt_ft,
        scene_km: last,
        ground_speed_kt: heard.and_then(|v| v.ground_speed_kt).or(step.map(|s| s.0)),
        track_deg: heard.and_then(|v| v.track_deg).or(step.map(|s| s.1)),
        vertical_rate_fpm: heard
            .and_then(|v| v.vertical_rate_fpm)
            .or(step.map(|s| s.2)),
    })
}

impl TrafficState {
    /// The GDL90 Traffic or Ownship Report of this aircraft.
    pub fn gdl90_report(&self, alert: bool) -> gdl90::Report {
        gdl90::Report {
            alert,
            address: self.icao,
            lat_deg: self.lat_deg,
            lon_deg: self.lon_deg,
            pressure_alt_ft: Some(self.alt_ft),
            airborne: true,
            // ADS-B positions as dump1090 relays them: NIC and NACp are not in SBS-1, so say
            // "unknown" rather than claim an accuracy.
            nic: 0,
            nacp: 0,
            ground_speed_kt: self.ground_speed_kt,
            vertical_rate_fpm: self.vertical_rate_fpm,
            track_deg: self.track_deg,
            emitter: Emitter::Unknown,
            callsign: self.callsign.clone().unwrap_or_default(),
        }
    }

    /// This aircraft relative to `ownship` on the scene whose x axis points `x_bearing_deg`
    /// clockwise from north, as a FLARM `$PFLAA` target.
    pub fn flarm_target(
        &self,
        ownship: &TrafficState,
        x_bearing_deg: f64,
        level: AlarmLevel,
    ) -> flarm::Target {
        let (sin_b, cos_b) = x_bearing_deg.to_radians().sin_cos();
        let d = [0, 1, 2].map(|c| (self.scene_km[c] - ownship.scene_km[c]) * 1000.0);
        flarm::Target {
            level,
            north_m: d[0] * cos_b + d[1] * sin_b,
            east_m: d[0] * sin_b - d[1] * cos_b,
            vertical_m: d[2],
            id: self.icao,
            track_deg: self.track_deg,
            ground_speed_m_s: self.ground_speed_kt.map(|v| v * 1.852 / 3.6),
            climb_m_s: self.vertical_rate_fpm.map(|v| v * FT_KM * 1000.0 / 60.0),
            aircraft_type: flarm::AircraftType::Unknown,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Scene;

    #[test]
    fn speed_track_and_climb_come_from_the_last_step_without_a_velocity_message() {
        let scene = Scene::kbtp();
        let proj = Projection::new(&scene);
        // Due north at 0.05 km/s, climbing 2.54 m/s (500 ft/min).
        let b = scene.x_bearing_deg.to_radians();
        let north = [b.cos() * 0.05, b.sin() * 0.05];
        let history: Vec<[f32; 3]> = (0..3)
            .map(|k| {
                let k = k as f64;
                [
                    (1.0 + north[0] * k) as f32,
                    (2.0 + north[1] * k) as f32,
                    (0.9 + 0.00254 * k) as f32,
                ]
            })
            .collect();
        let a = MapAircraft {
            id: "a0beef",
            callsign: Some("N1"),
            velocity: None,
            history: &history,
            field: None,
        };
        let s = &states(&proj, scene.x_bearing_deg, &[a], 1.0)[0];
        assert_eq!(s.icao, 0xA0BEEF);
        assert!(
            (s.ground_speed_kt.unwrap() - 0.05 * KT_PER_KM_S).abs() < 0.5,
            "{s:?}"
        );
        let track = s.track_deg.unwrap();
        assert!(!(0.5..=359.5).contains(&track), "{track}");
        assert!((s.vertical_rate_fpm.unwrap() - 500.0).abs() < 20.0, "{s:?}");
        // Ownship 1 km south of it and 100 m lower: the target is 1 km north, 100 m up.
        let mut own = s.clone();
        own.scene_km = [
            s.scene_km[0] - north[0] * 20.0,
            s.scene_km[1] - north[1] * 20.0,
            s.scene_km[2] - 0.1,
        ];
        let t = s.flarm_target(&own, scene.x_bearing_deg, AlarmLevel::Low);
        assert!(
            (t.north_m - 1000.0).abs() < 1.0 && t.east_m.abs() < 1.0,
            "{t:?}"
        );
        assert!((t.vertical_m - 100.0).abs() < 0.5);
    }
}
