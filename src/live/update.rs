//! One update of `ascent watch`: every tracked aircraft with a full history through one forward
//! pass, the aircraft whose history or forecast cannot be used set aside with the reason, and the
//! conflict probe over the rest.

use web_time::Instant;

use crate::conflict::tier::{PairGrade, TierPolicy};
use crate::conflict::{self, Alert, ConflictOptions, Probe};
use crate::data::Envelope;
use crate::error::{Error, Result};
use crate::forecast::Predictions;
use crate::predictor::Predictor;
use crate::region::Region;

use super::tracker::{NotPredicted, Tracked, Tracker};

/// Where one update's time went, ms.
#[derive(Clone, Debug, Default, serde::Serialize)]
pub struct Timings {
    pub histories_ms: f64,
    pub forward_ms: f64,
    pub probe_ms: f64,
}

/// What one update found.
pub struct Update {
    pub time_s: f64,
    /// The aircraft forecast, in the order of `predictions`.
    pub aircraft: Vec<Tracked>,
    pub predictions: Predictions,
    pub skipped: Vec<NotPredicted>,
    /// The most probable alerts, within the probe's bounds ([`conflict::ProbeLimits::default`]).
    pub alerts: Vec<Alert>,
    /// What the probe's bounds left out, counted (its `alerts` are moved to `alerts`).
    pub probe: Probe,
    pub timings: Timings,
    /// Why the forward pass moved from the GPU to the CPU backend at this update, if it did.
    pub fell_back: Option<String>,
}

/// Each alert's pair of ids, its grade under `policy` ([`TierPolicy::grade`]), whether the pair
/// is inside the volume now and how fast they move relative to each other: what
/// [`crate::conflict::tier::Tiers::update`] takes. `hist_dt_s` is the histories' step.
pub fn graded<'a>(
    aircraft: &'a [Tracked],
    alerts: &[Alert],
    policy: &TierPolicy,
    hist_dt_s: f64,
) -> Vec<PairGrade<'a>> {
    alerts
        .iter()
        .map(|al| {
            let (a, b) = (&aircraft[al.a], &aircraft[al.b]);
            PairGrade {
                a: a.id.as_str(),
                b: b.id.as_str(),
                grade: policy.grade(|s| al.within(s)),
                inside_now: al.inside_now,
                relative_kt: relative_kt(&a.history, &b.history, hist_dt_s),
            }
        })
        .collect()
}

/// How fast `b` moves relative to `a`, horizontally, over the last 5 s of their histories (or
/// all of them, if shorter), kt; 0 for a history of one point.
pub fn relative_kt(a: &crate::History, b: &crate::History, hist_dt_s: f64) -> f64 {
    let n = a.points.len().min(b.points.len());
    if n < 2 || hist_dt_s.is_nan() || hist_dt_s <= 0.0 {
        return 0.0;
    }
    let m = ((5.0 / hist_dt_s).round() as usize).clamp(1, n - 1);
    let rel = |i: usize| {
        let (p, q) = (a.points[i], b.points[i]);
        [f64::from(q[0] - p[0]), f64::from(q[1] - p[1])]
    };
    let (now, then) = (rel(n - 1), rel(n - 1 - m));
    let km_s = (now[0] - then[0]).hypot(now[1] - then[1]) / (m as f64 * hist_dt_s);
    km_s / crate::data::envelope::KT_KM_S
}

/// How the forward pass runs: on `predictor`, and, when `fallback` holds the weights and options
/// (the `auto` backend), on the native CPU backend instead if the GPU fails on a batch.
pub struct Forward<'a> {
    pub predictor: &'a mut Predictor,
    pub fallback: Option<(&'a crate::Weights, &'a crate::PredictorOptions)>,
}

/// Runs one update at feed time `now_s`, one model, one frame. `fell_back` says why the
/// predictor moved to the CPU backend at this update, if it did.
pub fn run(
    tracker: &Tracker,
    mut forward: Forward,
    envelope: &Envelope,
    conflict_opts: &ConflictOptions,
    hist_dt_s: f64,
    now_s: f64,
) -> Result<Update> {
    run_region(
        tracker,
        std::slice::from_mut(&mut forward),
        None,
        envelope,
        conflict_opts,
        hist_dt_s,
        now_s,
    )
}

/// Runs one update over a region's fields: the aircraft of each model through one forward pass
/// of that model (`forwards[field.model]`), every forecast then carried into the region frame,
/// where the probe compares aircraft across field borders and the outputs read them. The
/// aircraft come grouped by model, in address order within each. With `region` `None` (or
/// [`Region::single`]) nothing is mapped: the single-scene update.
pub fn run_region(
    tracker: &Tracker,
    forwards: &mut [Forward],
    region: Option<&Region>,
    envelope: &Envelope,
    conflict_opts: &ConflictOptions,
    hist_dt_s: f64,
    now_s: f64,
) -> Result<Update> {
    let t0 = Instant::now();
    let (ready, mut skipped) = tracker.histories(now_s);
    let model_of = |t: &Tracked| region.map_or(0, |r| r.fields()[t.field as usize].model);
    let mut groups: Vec<Vec<Tracked>> = (0..forwards.len()).map(|_| Vec::new()).collect();
    for t in ready {
        let points: Vec<[f64; 3]> = t.history.points.iter().map(|p| p.map(f64::from)).collect();
        match envelope.check_history(&points, hist_dt_s) {
            Some((i, why)) => skipped.push(NotPredicted {
                id: t.icao.to_string(),
                reason: format!("outside the plausibility envelope at history point {i}: {why}"),
            }),
            None => {
                let m = model_of(&t);
                match groups.get_mut(m) {
                    Some(g) => g.push(t),
                    None => {
                        return Err(Error::Config(format!(
                            "field {} names model {m}, and there are {} models",
                            t.field,
                            forwards.len()
                        )))
                    }
                }
            }
        }
    }
    let t1 = Instant::now();
    let mut fell_back = None;
    let mut aircraft: Vec<Tracked> = Vec::new();
    let mut predictions: Option<Predictions> = None;
    for (forward, group) in forwards.iter_mut().zip(groups) {
        if group.is_empty() {
            continue;
        }
        let histories: Vec<_> = group.iter().map(|t| t.history.clone()).collect();
        let p = match forward.fallback {
            Some((weights, opts)) => {
                let (p, why) = forward
                    .predictor
                    .predict_or_fall_back(weights, opts, &histories)?;
                if why.is_some() {
                    fell_back = why;
                }
                p
            }
            None => forward.predictor.predict(&histories)?,
        };
        match &mut predictions {
            None => predictions = Some(p),
            Some(all) => {
                if (all.modes, all.fut_len, all.fut_dt_s) != (p.modes, p.fut_len, p.fut_dt_s) {
                    return Err(Error::Config(format!(
                        "the models of one watch must forecast alike: {} modes of {} steps of {} s, and {} of {} of {} s",
                        all.modes, all.fut_len, all.fut_dt_s, p.modes, p.fut_len, p.fut_dt_s
                    )));
                }
                all.append(&p);
            }
        }
        aircraft.extend(group);
    }
    let mut predictions = match predictions {
        Some(p) => p,
        None => forwards
            .first_mut()
            .map(|f| f.predictor.predict(&[]))
            .transpose()?
            .ok_or_else(|| Error::Config("an update needs a model".into()))?,
    };
    let bad = predictions.non_finite();
    if !bad.is_empty() {
        for &b in &bad {
            skipped.push(NotPredicted {
                id: aircraft[b].icao.to_string(),
                reason: "its forecast is not finite".into(),
            });
        }
        let keep: Vec<usize> = (0..aircraft.len()).filter(|b| !bad.contains(b)).collect();
        predictions = predictions.select(&keep);
        aircraft = keep.iter().map(|&b| aircraft[b].clone()).collect();
    }
    if let Some(r) = region.filter(|r| r.is_region()) {
        // Into the region frame: histories and forecasts alike, so that every output and the
        // probe see one frame.
        let per = predictions.modes * predictions.fut_len;
        for (b, t) in aircraft.iter_mut().enumerate() {
            let map = r.map(t.field).expect("a region's watch has maps");
            for p in t.history.points.iter_mut() {
                *p = map.point(*p);
            }
            for p in predictions.positions[b * per..(b + 1) * per].iter_mut() {
                *p = map.point(*p);
            }
        }
    }
    let t2 = Instant::now();
    let now: Vec<[f32; 3]> = aircraft
        .iter()
        .map(|t| t.history.points.last().copied().unwrap_or_default())
        .collect();
    let histories: Vec<&crate::History> = aircraft.iter().map(|t| &t.history).collect();
    let mut probe = conflict::surface::probe_airborne(
        &now,
        &predictions,
        &histories,
        hist_dt_s,
        conflict_opts,
    )?;
    let alerts = std::mem::take(&mut probe.alerts);
    let t3 = Instant::now();
    let ms = |a: Instant, b: Instant| (b - a).as_secs_f64() * 1e3;
    Ok(Update {
        time_s: now_s,
        aircraft,
        predictions,
        skipped,
        alerts,
        probe,
        fell_back,
        timings: Timings {
            histories_ms: ms(t0, t1),
            forward_ms: ms(t1, t2),
            probe_ms: ms(t2, t3),
        },
    })
}
