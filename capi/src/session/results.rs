//! One update's results as C reads them: the update's counts, each aircraft forecast (its
//! points in the scene frame and geodetic), each alert with its tier, each aircraft not
//! forecast and why. Kept in the session until the next update runs.

use std::ffi::c_char;

use ascent::conflict::tier::Tier;
use ascent::conflict::Alert;
use ascent::data::Icao;
use ascent::geo::Projection;
use ascent::live::session::{Session, Step};
use ascent::live::tracker::{NotPredicted, Tracked};
use ascent::{Predictions, Scene};

use super::AscentSession;
use crate::args;
use crate::error::{guard, AscentStatus, Failure, Result};

/// An alert's tier, graded with hysteresis over the updates as `watch` grades it
/// (docs/LIVE.md, "What an alert means").
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum AscentTier {
    /// Alerted, but not yet on 2 of the last 4 updates.
    None = 0,
    Advisory = 1,
    Caution = 2,
    Warning = 3,
}

impl From<Tier> for AscentTier {
    fn from(t: Tier) -> AscentTier {
        match t {
            Tier::None => AscentTier::None,
            Tier::Advisory => AscentTier::Advisory,
            Tier::Caution => AscentTier::Caution,
            Tier::Warning => AscentTier::Warning,
        }
    }
}

/// What one update did.
#[repr(C)]
#[derive(Clone, Copy, Debug)]
pub struct AscentUpdate {
    /// The update's time, s since the epoch on the reports' clock.
    pub time_s: f64,
    /// Aircraft forecast (`ascent_session_aircraft`, `ascent_session_forecast`).
    pub aircraft: usize,
    /// Alerts (`ascent_session_alert`), most probable first.
    pub alerts: usize,
    /// Tracked aircraft not forecast, with the reason (`ascent_session_skipped`).
    pub skipped: usize,
    /// Aircraft tracked now.
    pub tracked: usize,
    /// The forecasts' shape: K modes of F steps `fut_dt_s` apart.
    pub modes: usize,
    pub fut_len: usize,
    pub fut_dt_s: f64,
    /// Messages pushed so far, and the malformed among them.
    pub messages: u64,
    pub malformed: u64,
    /// The last update: `ascent_session_finish` was called and every report has been read.
    pub ended: bool,
    /// The reports' clock jumped by over 600 s after this update's reports: the next update
    /// starts afresh (new tracks, new tiers) at the new time.
    pub jumped: bool,
}

/// One aircraft forecast at the update.
#[repr(C)]
#[derive(Clone, Copy, Debug)]
pub struct AscentAircraft {
    pub address: u32,
    /// The address as `watch` writes it: six hex digits (`"a0beef"`; `"~a0beef"` for a non-ICAO
    /// address), NUL-terminated.
    pub id: [c_char; 8],
    /// The last callsign heard (`""` when none), NUL-terminated.
    pub callsign: [c_char; 9],
    /// When its last position was heard, s since the epoch.
    pub last_position_s: f64,
    /// Its position now (the last point of its history), scene frame, km.
    pub position_km: [f32; 3],
    /// The same, geodetic: degrees and ft.
    pub lat_deg: f64,
    pub lon_deg: f64,
    pub alt_ft: f64,
}

/// A pair of aircraft likely to lose separation.
#[repr(C)]
#[derive(Clone, Copy, Debug)]
pub struct AscentAlert {
    /// The two aircraft: indices into the update's aircraft (`a < b`), and their addresses.
    pub a: usize,
    pub b: usize,
    pub address_a: u32,
    pub address_b: u32,
    pub tier: AscentTier,
    /// The probability of a loss of separation within the forecast's horizon.
    pub probability: f64,
    /// The probability of a first loss within `alert_within_s`: what the alert rule compares
    /// with `alert_threshold`.
    pub probability_within: f64,
    /// Seconds from the update to the first loss of the most likely pair of modes that loses
    /// separation, and of the earliest.
    pub first_loss_s: f64,
    pub earliest_loss_s: f64,
    /// That most likely pair: each aircraft's mode, and its probability.
    pub modes: [u32; 2],
    pub modes_probability: f64,
    /// Where the two are then (their midpoint): geodetic, degrees and ft, and in the scene
    /// frame, km.
    pub place_lat_deg: f64,
    pub place_lon_deg: f64,
    pub place_alt_ft: f64,
    pub place_km: [f64; 3],
}

/// A tracked aircraft not forecast at the update.
#[repr(C)]
#[derive(Clone, Copy, Debug)]
pub struct AscentSkipped {
    pub address: u32,
    pub id: [c_char; 8],
    /// Why, NUL-terminated (cut at 255 bytes).
    pub reason: [c_char; 256],
}

/// An update, kept for the result calls.
pub struct Results {
    info: AscentUpdate,
    aircraft: Vec<AscentAircraft>,
    predictions: Predictions,
    alerts: Vec<AscentAlert>,
    skipped: Vec<NotPredicted>,
    proj: Projection,
}

fn aircraft(t: &Tracked, proj: &Projection) -> AscentAircraft {
    let now = t.history.points.last().copied().unwrap_or_default();
    let (lat_deg, lon_deg, alt_ft) = proj.to_geodetic(now.map(f64::from));
    let mut a = AscentAircraft {
        address: t.icao.0,
        id: [0; 8],
        callsign: [0; 9],
        last_position_s: t.last_position_s,
        position_km: now,
        lat_deg,
        lon_deg,
        alt_ft,
    };
    args::fill(&mut a.id, &t.id);
    args::fill(&mut a.callsign, t.callsign.as_deref().unwrap_or(""));
    a
}

fn alert(
    al: &Alert,
    tier: Tier,
    within_s: f64,
    forecast: &[Tracked],
    proj: &Projection,
) -> AscentAlert {
    let l = &al.likely;
    let (place_lat_deg, place_lon_deg, place_alt_ft) = proj.to_geodetic(l.place_km);
    AscentAlert {
        a: al.a,
        b: al.b,
        address_a: forecast[al.a].icao.0,
        address_b: forecast[al.b].icao.0,
        tier: tier.into(),
        probability: al.probability,
        probability_within: al.within(within_s),
        first_loss_s: l.first_loss_s,
        earliest_loss_s: al.earliest.first_loss_s,
        modes: l.modes.map(|m| m as u32),
        modes_probability: l.probability,
        place_lat_deg,
        place_lon_deg,
        place_alt_ft,
        place_km: l.place_km,
    }
}

impl Results {
    pub fn new(
        step: &Step,
        session: &Session,
        scene: &Scene,
        within_s: f64,
        ended: bool,
    ) -> Results {
        let u = &step.update;
        let proj = Projection::new(scene);
        let stats = session.feed_stats();
        let p = &u.predictions;
        Results {
            info: AscentUpdate {
                time_s: u.time_s,
                aircraft: u.aircraft.len(),
                alerts: u.alerts.len(),
                skipped: u.skipped.len(),
                tracked: session.tracker().len(),
                modes: p.modes,
                fut_len: p.fut_len,
                fut_dt_s: p.fut_dt_s,
                messages: stats.messages,
                malformed: stats.malformed,
                ended,
                jumped: step.jumped.is_some(),
            },
            aircraft: u.aircraft.iter().map(|t| aircraft(t, &proj)).collect(),
            alerts: u
                .alerts
                .iter()
                .zip(&step.tiers)
                .map(|(al, &tier)| alert(al, tier, within_s, &u.aircraft, &proj))
                .collect(),
            predictions: p.clone(),
            skipped: u.skipped.clone(),
            proj,
        }
    }
}

impl AscentSession {
    /// Runs `f` on the latest update's results.
    fn results<T>(&self, f: impl FnOnce(&Results) -> Result<T>) -> Result<T> {
        self.with(|s| match &s.results {
            Some(r) => f(r),
            None => Err(Failure::new(
                AscentStatus::State,
                "no update has run yet: call ascent_session_step until it runs one",
            )),
        })
    }
}

fn index(i: usize, n: usize, what: &str) -> Result<usize> {
    match i < n {
        true => Ok(i),
        false => Err(Failure::argument(format!(
            "`index` is {i}; the update has {n} {what}"
        ))),
    }
}

/// Writes the latest update's counts into `*out`. `ASCENT_STATUS_STATE` before the first.
///
/// # Safety
/// `session` is NULL or a live session; `out` is NULL or points to a writable `AscentUpdate`.
#[no_mangle]
pub unsafe extern "C" fn ascent_session_update(
    session: *const AscentSession,
    out: *mut AscentUpdate,
) -> AscentStatus {
    guard("ascent_session_update", || {
        let s = unsafe { args::required(session, "session")? };
        let out = unsafe { args::output(out, "out")? };
        *out = s.results(|r| Ok(r.info))?;
        Ok(())
    })
}

/// Writes aircraft `index` (below the update's `aircraft`) of the latest update into `*out`.
///
/// # Safety
/// `session` is NULL or a live session; `out` is NULL or points to a writable `AscentAircraft`.
#[no_mangle]
pub unsafe extern "C" fn ascent_session_aircraft(
    session: *const AscentSession,
    index: usize,
    out: *mut AscentAircraft,
) -> AscentStatus {
    guard("ascent_session_aircraft", || {
        let s = unsafe { args::required(session, "session")? };
        let out = unsafe { args::output(out, "out")? };
        *out = s.results(|r| Ok(r.aircraft[self::index(index, r.aircraft.len(), "aircraft")?]))?;
        Ok(())
    })
}

/// Writes the forecast of aircraft `index` of the latest update: `K * F * 3` floats into
/// `points_km` (per mode in the model's order, per step, x y z km in the scene frame),
/// `K * F * 3` doubles into `geodetic` (the same points as latitude and longitude, degrees,
/// and altitude, ft) and `K` floats into `probabilities` (summing to 1). Each buffer may be
/// NULL with its length 0, for what is not wanted; the others need their exact length.
///
/// # Safety
/// `session` is NULL or a live session; each buffer is NULL or points to its length of
/// writable elements, and none overlaps another.
#[no_mangle]
pub unsafe extern "C" fn ascent_session_forecast(
    session: *const AscentSession,
    index: usize,
    points_km: *mut f32,
    points_len: usize,
    geodetic: *mut f64,
    geodetic_len: usize,
    probabilities: *mut f32,
    probabilities_len: usize,
) -> AscentStatus {
    guard("ascent_session_forecast", || {
        let s = unsafe { args::required(session, "session")? };
        s.results(|r| {
            let b = self::index(index, r.aircraft.len(), "aircraft")?;
            let p = &r.predictions;
            let (k, f) = (p.modes, p.fut_len);
            let rule = |n: &str| format!("{k} modes of {f} {n}");
            let wanted = |ptr: bool, len: usize| ptr || len > 0;
            let points = match wanted(!points_km.is_null(), points_len) {
                true => Some(unsafe {
                    args::buffer_mut(
                        points_km,
                        points_len,
                        k * f * 3,
                        ("points_km", "points_len"),
                        || rule("points of x, y, z"),
                    )?
                }),
                false => None,
            };
            let geo = match wanted(!geodetic.is_null(), geodetic_len) {
                true => Some(unsafe {
                    args::buffer_mut(
                        geodetic,
                        geodetic_len,
                        k * f * 3,
                        ("geodetic", "geodetic_len"),
                        || rule("points of latitude, longitude, altitude"),
                    )?
                }),
                false => None,
            };
            let probs = match wanted(!probabilities.is_null(), probabilities_len) {
                true => Some(unsafe {
                    args::buffer_mut(
                        probabilities,
                        probabilities_len,
                        k,
                        ("probabilities", "probabilities_len"),
                        || format!("{k} modes"),
                    )?
                }),
                false => None,
            };
            let empty: &[u8] = &[];
            args::disjoint(&[
                points
                    .as_deref()
                    .map_or(args::span("points_km", empty), |v| {
                        args::span("points_km", v)
                    }),
                geo.as_deref()
                    .map_or(args::span("geodetic", empty), |v| args::span("geodetic", v)),
                probs
                    .as_deref()
                    .map_or(args::span("probabilities", empty), |v| {
                        args::span("probabilities", v)
                    }),
            ])?;
            let path = &p.positions[b * k * f..(b + 1) * k * f];
            if let Some(out) = points {
                for (o, q) in out.chunks_exact_mut(3).zip(path) {
                    o.copy_from_slice(q);
                }
            }
            if let Some(out) = geo {
                for (o, q) in out.chunks_exact_mut(3).zip(path) {
                    let (lat, lon, alt) = r.proj.to_geodetic(q.map(f64::from));
                    o.copy_from_slice(&[lat, lon, alt]);
                }
            }
            if let Some(out) = probs {
                out.copy_from_slice(&p.probabilities[b * k..(b + 1) * k]);
            }
            Ok(())
        })
    })
}

/// Writes alert `index` (below the update's `alerts`) of the latest update into `*out`.
///
/// # Safety
/// `session` is NULL or a live session; `out` is NULL or points to a writable `AscentAlert`.
#[no_mangle]
pub unsafe extern "C" fn ascent_session_alert(
    session: *const AscentSession,
    index: usize,
    out: *mut AscentAlert,
) -> AscentStatus {
    guard("ascent_session_alert", || {
        let s = unsafe { args::required(session, "session")? };
        let out = unsafe { args::output(out, "out")? };
        *out = s.results(|r| Ok(r.alerts[self::index(index, r.alerts.len(), "alerts")?]))?;
        Ok(())
    })
}

/// Writes tracked aircraft `index` (below the update's `skipped`) that the latest update did
/// not forecast, with the reason, into `*out`.
///
/// # Safety
/// `session` is NULL or a live session; `out` is NULL or points to a writable `AscentSkipped`.
#[no_mangle]
pub unsafe extern "C" fn ascent_session_skipped(
    session: *const AscentSession,
    index: usize,
    out: *mut AscentSkipped,
) -> AscentStatus {
    guard("ascent_session_skipped", || {
        let s = unsafe { args::required(session, "session")? };
        let out = unsafe { args::output(out, "out")? };
        *out = s.results(|r| {
            let n = &r.skipped[self::index(index, r.skipped.len(), "skipped aircraft")?];
            let mut k = AscentSkipped {
                address: Icao::parse(&n.id).map_or(0, |i| i.0),
                id: [0; 8],
                reason: [0; 256],
            };
            args::fill(&mut k.id, &n.id);
            args::fill(&mut k.reason, &n.reason);
            Ok(k)
        })?;
        Ok(())
    })
}
