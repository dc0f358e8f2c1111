//! Geodetic samples (one per DataFrame row) to forecasts with geodetic columns: the path of
//! `ascent predict` on a geodetic CSV, reached without a file. Each row is checked first, so
//! that a bad one is reported by its position and column; then the rows go through the same
//! [`Collector`] (projection, 1 Hz resampling), [`select_histories_in`] (histories, the
//! plausibility envelope, the reasons for every aircraft left out) and
//! [`output::without_non_finite`] as the command's.

use std::path::Path;

use numpy::{IntoPyArray, PyReadonlyArray1};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use ascent::data::envelope::{Envelope, KT_KM_S};
use ascent::data::geodetic::{
    Collector, Converted, Sample, MAX_ALT_FT, MAX_DISTANCE_KM, MAX_GAP_S, MAX_ID_BYTES, MAX_ROWS,
    MAX_TIME_S,
};
use ascent::data::{select_histories_in, Skipped};
use ascent::geo::{Projection, FT_KM};
use ascent::{output, History, Scene, Weights};

use crate::errors::{Failure, Result};
use crate::predictor::Engine;

/// What the rows of a DataFrame are called in messages of the library's readers.
pub const SOURCE: &str = "<DataFrame>";

/// The most rows one call takes (docs/LIMITS.md: the most 1 Hz rows a geodetic conversion
/// writes).
pub const MAX_SAMPLES: usize = MAX_ROWS;

/// `radius_km`, `floor_ft`, `ceiling_ft`, `max_speed_kt`; `None` is `ascent predict`'s default.
pub type EnvelopeArgs = (Option<f64>, Option<f64>, Option<f64>, Option<f64>);

/// The plausibility envelope of `a`, checked (the flags of `ascent predict`).
pub fn envelope(a: EnvelopeArgs) -> Result<Envelope> {
    let d = Envelope::default();
    let e = Envelope {
        radius_km: a.0.unwrap_or(d.radius_km),
        floor_km: a.1.map_or(d.floor_km, |ft| ft * FT_KM),
        ceiling_km: a.2.map_or(d.ceiling_km, |ft| ft * FT_KM),
        max_speed_km_s: a.3.map_or(d.max_speed_km_s, |kt| kt * KT_KM_S),
    };
    e.validate().map_err(|err| {
        Failure::Value(format!(
            "{err} (radius_km, floor_ft, ceiling_ft, max_speed_kt)"
        ))
    })?;
    Ok(e)
}

/// The scene to project onto: `json` (a scene definition's JSON; the keys `ascent scene` adds
/// are ignored, as `--scene` ignores them) or the model's. The second value warns when the
/// scene is neither the model's nor one of the real `fields` it was trained at, as `ascent
/// predict --scene` does.
pub fn scene(
    model: &Scene,
    fields: &[Scene],
    json: Option<&str>,
) -> Result<(Scene, Option<String>)> {
    let Some(text) = json else {
        return Ok((model.clone(), None));
    };
    let s: Scene = serde_json::from_str(text).map_err(|e| {
        Failure::Value(format!(
            "not a scene (name, origin_lat_deg, origin_lon_deg, x_bearing_deg): {e}"
        ))
    })?;
    s.validate()?;
    let warning = ascent::weights::fields::mismatch(&s, model, fields);
    Ok((s, warning))
}

/// The columns of the rows, borrowed from numpy; `code[i]` indexes `ids` (pandas' factorize).
pub struct Columns<'a> {
    pub time_s: &'a [f64],
    pub code: &'a [i64],
    pub lat: &'a [f64],
    pub lon: &'a [f64],
    pub alt_ft: &'a [f64],
    pub ids: Vec<String>,
}

fn slice<'a, T: numpy::Element>(a: &'a PyReadonlyArray1<'_, T>, name: &str) -> Result<&'a [T]> {
    a.as_slice()
        .map_err(|_| Failure::Value(format!("{name} must be a contiguous 1-D array")))
}

impl<'a> Columns<'a> {
    pub fn from_arrays(
        time_s: &'a PyReadonlyArray1<'_, f64>,
        code: &'a PyReadonlyArray1<'_, i64>,
        lat: &'a PyReadonlyArray1<'_, f64>,
        lon: &'a PyReadonlyArray1<'_, f64>,
        alt_ft: &'a PyReadonlyArray1<'_, f64>,
        ids: Vec<String>,
    ) -> Result<Columns<'a>> {
        let c = Columns {
            time_s: slice(time_s, "time_s")?,
            code: slice(code, "code")?,
            lat: slice(lat, "lat")?,
            lon: slice(lon, "lon")?,
            alt_ft: slice(alt_ft, "alt_ft")?,
            ids,
        };
        let n = c.time_s.len();
        if [c.code.len(), c.lat.len(), c.lon.len(), c.alt_ft.len()]
            .iter()
            .any(|&l| l != n)
        {
            return Err(Failure::Value("the columns differ in length".to_string()));
        }
        if n > MAX_SAMPLES {
            return Err(Failure::Value(format!(
                "{n} rows; at most {MAX_SAMPLES} in one call (docs/LIMITS.md): split the data"
            )));
        }
        if c.ids.len() > n.max(1) {
            return Err(Failure::Value(format!(
                "{} aircraft ids for {n} rows: at most one per row",
                c.ids.len()
            )));
        }
        Ok(c)
    }

    pub fn len(&self) -> usize {
        self.time_s.len()
    }
}

/// The first problem of row `i`, as (column, message); `last[a]` is the time and row of
/// aircraft `a`'s previous row.
fn check_row(
    c: &Columns,
    proj: &Projection,
    origin: (f64, f64),
    i: usize,
    last: &mut [Option<(f64, usize)>],
) -> std::result::Result<(), (&'static str, String)> {
    let t = c.time_s[i];
    if !t.is_finite() {
        return Err(("timestamp", format!("timestamp is {t}")));
    }
    if t.abs() > MAX_TIME_S {
        return Err((
            "timestamp",
            format!("timestamp {t} s is outside ±{MAX_TIME_S:e} s of the epoch (docs/LIMITS.md)"),
        ));
    }
    let code = c.code[i];
    let Some(id) = usize::try_from(code).ok().and_then(|a| c.ids.get(a)) else {
        return Err(("icao24", "icao24 is missing".to_string()));
    };
    let (lat, lon, alt) = (c.lat[i], c.lon[i], c.alt_ft[i]);
    if lat.is_nan() || lat.abs() > 90.0 {
        return Err(("latitude", format!("latitude {lat} is outside -90 to 90")));
    }
    if lon.is_nan() || lon.abs() > 180.0 {
        return Err((
            "longitude",
            format!("longitude {lon} is outside -180 to 180"),
        ));
    }
    if alt.is_nan() || alt.abs() > MAX_ALT_FT {
        return Err((
            "altitude",
            format!("altitude {alt} ft is outside ±{MAX_ALT_FT} ft (docs/LIMITS.md)"),
        ));
    }
    // Surely near (no trigonometry): the path along a meridian then a parallel is at most
    // 6,400 km per radian (the largest radius of curvature of the ellipsoid), and the
    // straight line is shorter than any path.
    let surely_near = ((lat - origin.0).abs() + (lon - origin.1).abs()).to_radians() * 6400.0
        < MAX_DISTANCE_KM - 1.0;
    let far = if surely_near {
        0.0
    } else {
        proj.distance_km(lat, lon)
    };
    if far > MAX_DISTANCE_KM {
        return Err((
            "latitude",
            format!(
                "latitude {lat}, longitude {lon} is {far:.0} km from the scene origin; points more than {MAX_DISTANCE_KM} km away are refused (docs/LIMITS.md): pass a scene near the data"
            ),
        ));
    }
    let a = code as usize;
    if let Some((before, row)) = last[a] {
        if t <= before {
            let how = if t == before {
                "repeats"
            } else {
                "goes back from"
            };
            return Err((
                "timestamp",
                format!(
                    "time {t} s of aircraft {id} {how} {before} s (its row at position {row}): each aircraft's rows must go forward in time"
                ),
            ));
        }
    }
    last[a] = Some((t, i));
    Ok(())
}

/// Checks every row and every id (the first bad one is an error naming its position and
/// column); returns each aircraft's rows in time order (the order they were given).
pub fn check(c: &Columns, scene: &Scene) -> Result<Vec<Vec<usize>>> {
    let proj = Projection::new(scene);
    let origin = (scene.origin_lat_deg, scene.origin_lon_deg);
    let mut last = vec![None; c.ids.len()];
    let mut rows: Vec<Vec<usize>> = vec![Vec::new(); c.ids.len()];
    for i in 0..c.len() {
        if let Err((column, msg)) = check_row(c, &proj, origin, i, &mut last) {
            return Err(Failure::Row {
                position: i,
                column,
                msg,
            });
        }
        rows[c.code[i] as usize].push(i);
    }
    for (a, id) in c.ids.iter().enumerate() {
        let Some(&first) = rows[a].first() else {
            continue;
        };
        if id.is_empty() || id.contains(char::is_whitespace) || id.len() > MAX_ID_BYTES {
            return Err(Failure::Row {
                position: first,
                column: "icao24",
                msg: format!(
                    "icao24 `{}` must be 1 to {MAX_ID_BYTES} bytes without spaces",
                    id.chars().take(80).collect::<String>()
                ),
            });
        }
    }
    if c.len() == 0 {
        return Err(Failure::Value("no rows: nothing to forecast".to_string()));
    }
    Ok(rows)
}

/// Projects and resamples rows `which` (checked) onto `scene`, through the one [`Collector`]
/// of every geodetic input; a sample's "line" is its row's position.
fn collect(c: &Columns, scene: &Scene, which: impl Iterator<Item = usize>) -> Result<Converted> {
    let mut collector = Collector::new(Path::new(SOURCE), scene);
    for i in which {
        collector.push(Sample {
            t: c.time_s[i],
            id: c.ids[c.code[i] as usize].clone(),
            lat: c.lat[i],
            lon: c.lon[i],
            alt_ft: c.alt_ft[i],
            line: i,
        })?;
    }
    Ok(collector.finish()?)
}

/// Checks every row, then projects and resamples all of them onto `scene`.
pub fn convert(c: &Columns, scene: &Scene) -> Result<Converted> {
    check(c, scene)?;
    collect(c, scene, 0..c.len())
}

/// A gap that splits a track: (aircraft, time before it, time after it).
type Gap = (usize, f64, f64);

/// The whole seconds the resampling covers, over every aircraft: a gap-free piece of samples
/// (consecutive samples at most [`MAX_GAP_S`] apart) covers `ceil(first)..=last`. Also the
/// gaps that split tracks, as (aircraft, from, to).
fn coverage(c: &Columns, rows: &[Vec<usize>]) -> (Option<(f64, f64)>, Vec<Gap>) {
    let mut span: Option<(f64, f64)> = None;
    let mut splits = Vec::new();
    for (a, r) in rows.iter().enumerate() {
        let mut start = 0;
        for k in 1..=r.len() {
            let end = k == r.len() || c.time_s[r[k]] - c.time_s[r[k - 1]] > MAX_GAP_S;
            if !end {
                continue;
            }
            let (first, last) = (c.time_s[r[start]].ceil(), c.time_s[r[k - 1]]);
            if first <= last {
                let (lo, hi) = span.unwrap_or((first, last.floor()));
                span = Some((lo.min(first), hi.max(last.floor())));
            }
            if k < r.len() {
                splits.push((a, c.time_s[r[k - 1]], c.time_s[r[k]]));
            }
            start = k;
        }
    }
    (span, splits)
}

/// The forecasts of one call, as columns: one row per aircraft, mode (most probable first) and
/// step.
pub struct Forecast {
    /// Predicted aircraft, in id order.
    pub aircraft: Vec<String>,
    pub row_aircraft: Vec<i64>,
    pub mode: Vec<i64>,
    pub rank: Vec<i64>,
    pub probability: Vec<f64>,
    pub t_s: Vec<f64>,
    pub xyz: [Vec<f64>; 3],
    pub latitude: Vec<f64>,
    pub longitude: Vec<f64>,
    pub altitude_ft: Vec<f64>,
    pub skipped: Vec<Skipped>,
    /// The time forecast from, seconds (the rows' clock).
    pub at_s: f64,
    /// Seconds of frame 0 of the resampled rows, and the frame forecast from.
    pub t0_s: f64,
    pub frame: i64,
    /// Gaps longer than [`MAX_GAP_S`] that split an aircraft's track: (id, from s, to s).
    pub splits: Vec<(String, f64, f64)>,
    /// Per aircraft (by code), the position of its last row (-1: none).
    pub last_row: Vec<i64>,
    pub warning: Option<String>,
    pub backend: String,
    pub fallback: Option<String>,
}

/// Forecasts of every aircraft of `c` at `at_s` (default: the latest whole second of the data),
/// as `ascent predict` makes them from a geodetic CSV of the same rows.
///
/// Only the rows near the forecast time are resampled for the forecasts: a history point at a
/// whole second s is interpolated between the samples on either side of s, which lie within
/// [`MAX_GAP_S`] of it, so the rows within `MAX_GAP_S` (plus a second) of the history give the
/// same points, bit for bit, as all the rows. The aircraft that are not forecast are then
/// selected again from all of their own rows (with the earliest row of the data, so that frame
/// numbers count from the same frame 0), which gives the command's reasons word for word. For
/// 1,000 aircraft with 10 minutes each this is 5 % of the rows.
pub fn predict(
    engine: &mut Engine,
    weights: &Weights,
    c: &Columns,
    scene_json: Option<&str>,
    at_s: Option<f64>,
    envelope_args: EnvelopeArgs,
) -> Result<Forecast> {
    let envelope = envelope(envelope_args)?;
    let config = &weights.config;
    let (scene, warning) = scene(&config.scene, &weights.fields, scene_json)?;
    let rows = check(c, &scene)?;
    let (span, splits) = coverage(c, &rows);
    let Some((lo, hi)) = span else {
        return Err(Failure::Value(
            "no aircraft's samples cover a whole second: nothing to forecast".to_string(),
        ));
    };
    let t_min = c.time_s.iter().copied().fold(f64::INFINITY, f64::min);
    let t0 = t_min.ceil();
    let at = match at_s {
        None => hi,
        Some(at) => {
            let f = at.floor();
            if !(f >= lo && f <= hi) {
                return Err(Failure::Value(format!(
                    "at = {at} s is outside the data, whose whole seconds run from {lo} to {hi} s"
                )));
            }
            f
        }
    };
    let frame = (at - t0) as i64;
    let step = ascent::data::history::frame_step(config)? as f64;
    let from = at - step * (config.hist_len as f64 - 1.0) - MAX_GAP_S - 1.0;
    let until = at + MAX_GAP_S + 1.0;
    let near = collect(
        c,
        &scene,
        (0..c.len()).filter(|&i| (from..=until).contains(&c.time_s[i])),
    )?;
    let near_frame = (at - near.t0_s) as i64;
    if !near.scene.rows.iter().any(|r| r.frame == near_frame) {
        return Err(Failure::Value(format!(
            "no aircraft is seen at {at} s (between tracks; the whole seconds of the data run from {lo} to {hi} s)"
        )));
    }
    let mut selection = select_histories_in(&near.scene, config, Some(near_frame), &envelope)?;
    selection.frame = frame;
    // Every aircraft not forecast, from all its rows: the command's reasons and lines.
    let forecast: std::collections::HashSet<&str> = selection
        .aircraft
        .iter()
        .map(|(id, _)| id.as_str())
        .collect();
    let others: Vec<usize> = (0..c.ids.len())
        .filter(|&a| !rows[a].is_empty() && !forecast.contains(c.ids[a].as_str()))
        .collect();
    selection.skipped = if others.is_empty() {
        Vec::new()
    } else {
        // The earliest row (frame 0 where the command has it) and, so that the frame is in the
        // file, one forecast aircraft's rows; their own verdicts are not wanted.
        let first_row = (0..c.len())
            .find(|&i| c.time_s[i] == t_min)
            .unwrap_or_default();
        let mut which: Vec<usize> = others
            .iter()
            .flat_map(|&a| rows[a].iter().copied())
            .collect();
        which.push(first_row);
        if let Some((id, _)) = selection.aircraft.first() {
            if let Some(a) = c.ids.iter().position(|x| x == id) {
                which.extend(rows[a].iter().copied());
            }
        }
        which.sort_unstable();
        which.dedup();
        let all = collect(c, &scene, which.into_iter())?;
        debug_assert_eq!(all.t0_s, t0);
        let again = select_histories_in(&all.scene, config, Some(frame), &envelope)?;
        let wanted: std::collections::HashSet<&str> =
            others.iter().map(|&a| c.ids[a].as_str()).collect();
        if let Some((id, _)) = again
            .aircraft
            .iter()
            .find(|(id, _)| wanted.contains(id.as_str()))
        {
            return Err(Failure::Value(format!(
                "internal: aircraft {id} has a history from all its rows but not from the rows near the time (please report it)"
            )));
        }
        // Aircraft the resampling left without a row are in no scene: their reason comes from
        // the conversion, so that every aircraft is forecast or skipped.
        let mut skipped: Vec<Skipped> = again
            .skipped
            .into_iter()
            .chain(all.unrowed())
            .filter(|s| wanted.contains(s.id.as_str()))
            .collect();
        // Never silently: an aircraft neither forecast nor given a reason is listed anyway.
        let told: std::collections::HashSet<String> =
            skipped.iter().map(|s| s.id.clone()).collect();
        for &a in &others {
            if !told.contains(&c.ids[a]) {
                skipped.push(Skipped {
                    id: c.ids[a].clone(),
                    reason: "not forecast, for no reason the engine could name (please report it)"
                        .to_string(),
                    line: rows[a].last().copied(),
                });
            }
        }
        skipped.sort_by(|a, b| a.id.cmp(&b.id));
        skipped
    };
    let histories: Vec<History> = selection.aircraft.iter().map(|(_, h)| h.clone()).collect();
    let predictions = if histories.is_empty() {
        ascent::Predictions::empty(config)
    } else {
        engine.predict(weights, &histories)?
    };
    let (selection, p) = output::without_non_finite(selection, predictions);
    let proj = Projection::new(&scene);
    let n = p.len() * p.modes * p.fut_len;
    let mut f = Forecast {
        aircraft: selection
            .aircraft
            .iter()
            .map(|(id, _)| id.clone())
            .collect(),
        row_aircraft: Vec::with_capacity(n),
        mode: Vec::with_capacity(n),
        rank: Vec::with_capacity(n),
        probability: Vec::with_capacity(n),
        t_s: Vec::with_capacity(n),
        xyz: [(); 3].map(|_| Vec::with_capacity(n)),
        latitude: Vec::with_capacity(n),
        longitude: Vec::with_capacity(n),
        altitude_ft: Vec::with_capacity(n),
        skipped: selection.skipped,
        at_s: at,
        t0_s: t0,
        frame,
        splits: splits
            .into_iter()
            .map(|(a, from, to)| (c.ids[a].clone(), from, to))
            .collect(),
        last_row: rows
            .iter()
            .map(|r| r.last().map_or(-1, |&i| i as i64))
            .collect(),
        warning,
        backend: engine.predictor.describe(),
        fallback: engine.fallback.clone(),
    };
    for b in 0..p.len() {
        for (rank, m) in p.ranked(b).into_iter().enumerate() {
            for (j, q) in p.trajectory(b, m).iter().enumerate() {
                f.row_aircraft.push(b as i64);
                f.mode.push(m as i64);
                f.rank.push(rank as i64);
                f.probability.push(f64::from(p.probability(b, m)));
                f.t_s.push(p.time_s(j));
                let q = q.map(f64::from);
                for (col, v) in f.xyz.iter_mut().zip(q) {
                    col.push(v);
                }
                let (lat, lon, alt) = proj.to_geodetic(q);
                f.latitude.push(lat);
                f.longitude.push(lon);
                f.altitude_ft.push(alt);
            }
        }
    }
    Ok(f)
}

impl Forecast {
    pub fn into_dict(self, py: Python<'_>) -> PyResult<Bound<'_, PyDict>> {
        let d = PyDict::new(py);
        d.set_item("aircraft", self.aircraft)?;
        d.set_item("row_aircraft", self.row_aircraft.into_pyarray(py))?;
        d.set_item("mode", self.mode.into_pyarray(py))?;
        d.set_item("rank", self.rank.into_pyarray(py))?;
        d.set_item("probability", self.probability.into_pyarray(py))?;
        d.set_item("t_s", self.t_s.into_pyarray(py))?;
        let [x, y, z] = self.xyz;
        d.set_item("x_km", x.into_pyarray(py))?;
        d.set_item("y_km", y.into_pyarray(py))?;
        d.set_item("z_km", z.into_pyarray(py))?;
        d.set_item("latitude", self.latitude.into_pyarray(py))?;
        d.set_item("longitude", self.longitude.into_pyarray(py))?;
        d.set_item("altitude", self.altitude_ft.into_pyarray(py))?;
        // The line of a skipped aircraft is the position of the row its reason is about.
        let skipped: Vec<(String, String, Option<usize>)> = self
            .skipped
            .into_iter()
            .map(|s| (s.id, s.reason, s.line))
            .collect();
        d.set_item("skipped", skipped)?;
        d.set_item("at_s", self.at_s)?;
        d.set_item("t0_s", self.t0_s)?;
        d.set_item("frame", self.frame)?;
        d.set_item("splits", self.splits)?;
        d.set_item("last_row", self.last_row.into_pyarray(py))?;
        d.set_item("warning", self.warning)?;
        d.set_item("backend", self.backend)?;
        d.set_item("fallback", self.fallback)?;
        Ok(d)
    }
}
