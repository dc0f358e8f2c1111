//! A recording replayed through the live session of `watch`, and every system's alerts scored
//! against what the recording shows next: the model's (tracker, model, probe, tiers exactly as
//! `watch` runs them) and, from the same tracker's histories at the same updates, the straight
//! line's and the constant turn's.
//!
//! The replay runs once. Each update keeps every pair the model's probe found above its
//! threshold and every pair each kinematic forecast finds within the model's horizon, with
//! their first losses by step; each system is then a [`Rule`] over them (a look-ahead and a
//! threshold) graded by the tiers' hysteresis, so an operating curve costs no second replay.

use std::collections::HashMap;
use std::io::Write;

use crate::config::{Config, Scene};
use crate::conflict;
use crate::conflict::tier::{PairGrade, Tier, TierPolicy, Tiers};
use crate::data::Icao;
use crate::error::{Error, Result};
use crate::live::feed::State;
use crate::live::session::{Session, SessionOptions};
use crate::live::update::Forward;
use crate::predictor::Predictor;

use super::kinematic::{self, Kinematic};
use super::recording::Recording;
use super::score::{score, Alerted, Score};
use super::truth::{pair, Onset, Pair, Truth};

/// Where a system's candidate alerts come from.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Source {
    /// The model's forecasts through the conflict probe, as `watch` runs it.
    Model,
    StraightLine,
    ConstantTurn,
}

impl Source {
    pub fn name(self) -> &'static str {
        match self {
            Source::Model => "model",
            Source::StraightLine => Kinematic::StraightLine.name(),
            Source::ConstantTurn => Kinematic::ConstantTurn.name(),
        }
    }
}

/// When a candidate pair is alerted: its probability of a first loss of separation within
/// `within_s` is above `threshold`. The model's default is its whole horizon and the probe's
/// threshold, as `watch` alerts; a kinematic forecast's probability is 1 or 0.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct Rule {
    pub within_s: f64,
    pub threshold: f64,
}

/// One alert system: a source and its rule.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct System {
    pub source: Source,
    pub rule: Rule,
}

impl System {
    pub fn name(&self) -> String {
        match self.source {
            Source::Model => "model".into(),
            s => format!("{} {:.0} s", s.name(), self.rule.within_s),
        }
    }
}

/// The systems of the main table: the model as configured (`model`: the probe's look-ahead,
/// at most the horizon, and threshold), and the straight line and the constant turn over the
/// model's horizon and over 60 s (a caution's look-ahead).
pub fn systems(model_horizon_s: f64, model: Rule) -> Vec<System> {
    let mut v = vec![System {
        source: Source::Model,
        rule: Rule {
            within_s: model.within_s.min(model_horizon_s),
            threshold: model.threshold,
        },
    }];
    for source in [Source::StraightLine, Source::ConstantTurn] {
        for within_s in [model_horizon_s, 60.0] {
            v.push(System {
                source,
                rule: Rule {
                    within_s,
                    threshold: 0.5,
                },
            });
        }
    }
    v
}

/// Which alerts of a system count: every one listed, or those whose tier (with hysteresis) is
/// at least advisory, caution or warning.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Level {
    Any,
    Advisory,
    Caution,
    Warning,
}

impl Level {
    pub const ALL: [Level; 4] = [Level::Any, Level::Advisory, Level::Caution, Level::Warning];

    fn admits(self, tier: Tier) -> bool {
        match self {
            Level::Any => true,
            Level::Advisory => tier >= Tier::Advisory,
            Level::Caution => tier >= Tier::Caution,
            Level::Warning => tier >= Tier::Warning,
        }
    }

    pub fn name(self) -> &'static str {
        match self {
            Level::Any => "any",
            Level::Advisory => "advisory",
            Level::Caution => "caution",
            Level::Warning => "warning",
        }
    }
}

/// One system's scores, level by level.
#[derive(Clone, Debug, serde::Serialize)]
pub struct SystemScore {
    pub name: String,
    pub system: System,
    pub levels: Vec<(Level, Score)>,
}

/// One point of an operating curve: a system at one rule, every alert it lists.
#[derive(Clone, Debug, serde::Serialize)]
pub struct CurvePoint {
    pub source: Source,
    pub rule: Rule,
    /// Alerts held by the tiers' raise rule (2 of the last 4 updates) and hold, or every one.
    pub held: bool,
    pub losses: usize,
    pub warned_30_s: usize,
    pub not_warned_30_s: usize,
    pub alerted_pair_updates_per_hour: f64,
    pub nuisance_per_hour: f64,
    pub nuisance_share: Option<f64>,
}

/// What an evaluation found.
#[derive(Clone, Debug, serde::Serialize)]
pub struct Evaluation {
    pub updates: usize,
    /// Feed time of the first update, s; the others follow every `every_s` but after a jump.
    pub first_update_s: f64,
    pub every_s: f64,
    /// Hours the updates covered (updates × the update interval).
    pub hours: f64,
    pub aircraft: usize,
    /// Aircraft forecast at one update at least.
    pub aircraft_forecast: usize,
    pub losses: usize,
    pub inside_at_first_sight: usize,
    /// Each loss: the two aircraft (the recording's names) and its onset, s on its clock.
    pub onsets: Vec<OnsetName>,
    pub systems: Vec<SystemScore>,
    /// The operating curves, when asked for (`evaluate`'s `sweep`).
    pub curve: Vec<CurvePoint>,
    /// The reliability of the model's alert probabilities over its look-ahead, on every
    /// pair-update its probe listed (above the threshold; from 0.05 with `sweep`).
    pub reliability: super::reliability::Reliability,
    /// Updates at which the probe's bounds left pairs or alerts out (denser than real traffic).
    pub bounded_updates: usize,
}

#[derive(Clone, Debug, serde::Serialize)]
pub struct OnsetName {
    pub ids: [String; 2],
    pub time_s: i64,
}

/// One alerted pair at one update, for the alert log: listed by the update, or held by its
/// tier after its alerts stopped (then the alert's own fields are `null`).
#[derive(serde::Serialize)]
struct LogLine<'a> {
    time_s: f64,
    system: &'a str,
    ids: [&'a str; 2],
    listed: bool,
    /// Over the forecast's horizon, as `watch` writes it.
    probability: Option<f64>,
    /// Of a first loss within the system's look-ahead: what its rule compares.
    probability_within: Option<f64>,
    first_loss_s: Option<f64>,
    tier: Tier,
    /// Seconds from the update to the pair's first second inside the volume within the
    /// system's look-ahead; `null` when there is none.
    loss_in_s: Option<f64>,
    /// False when the recording ends within the look-ahead without a loss.
    judged: bool,
    /// The pair now: horizontal and vertical distance, km, and how fast the horizontal
    /// distance shrinks, km/s (over the last 5 s of history; negative when they part).
    range_km: Option<f64>,
    vertical_km: Option<f64>,
    closing_km_s: Option<f64>,
    /// The probability of a first loss by the end of each forecast step.
    cumulative: Option<&'a [f64]>,
    /// Seconds between those steps.
    step_s: Option<f64>,
}

/// A pair that some rule may alert, at one update.
struct Candidate {
    pair: Pair,
    /// The aircraft's ids in the update (the tiers' keys).
    ids: [String; 2],
    /// The probe's alert (its first losses by step, its most likely mode pair's).
    alert: conflict::Alert,
    /// (range km, vertical km, closing km/s) now ([`geometry`]).
    now: [f64; 3],
    /// How fast they move relative to each other, kt ([`crate::live::update::relative_kt`]).
    relative_kt: f64,
}

impl Candidate {
    /// Its probability of a first loss within `within_s`.
    fn within(&self, within_s: f64) -> f64 {
        self.alert.within(within_s)
    }
}

/// Two histories' horizontal and vertical distance at their last point, km, and how fast the
/// horizontal distance shrank over the last 5 s (or the whole history), km/s.
fn geometry(a: &crate::History, b: &crate::History, dt_s: f64) -> [f64; 3] {
    let n = a.points.len().min(b.points.len());
    let at = |i: usize| {
        let (p, q) = (a.points[i], b.points[i]);
        (
            f64::from(p[0] - q[0]).hypot(f64::from(p[1] - q[1])),
            f64::from(p[2] - q[2]).abs(),
        )
    };
    if n == 0 {
        return [0.0; 3];
    }
    let m = ((5.0 / dt_s).round() as usize).max(1).min(n - 1);
    let (r, v) = at(n - 1);
    let closing = if m > 0 {
        (at(n - 1 - m).0 - r) / (m as f64 * dt_s)
    } else {
        0.0
    };
    [r, v, closing]
}

/// The model's threshold when an operating curve is asked for: the lowest threshold it tries.
pub const SWEEP_FLOOR: f64 = 0.05;
const SWEEP_THRESHOLDS: [f64; 11] = [0.05, 0.1, 0.15, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9];

/// Replays `rec` through a session with `opts`, forecasting with `predictor`, and scores the
/// model's alerts and the kinematic systems' ([`systems`]). With `sweep`, also the operating
/// curves (the model at look-aheads of 30 to 120 s and thresholds of 0.05 to 0.9, the
/// kinematic forecasts at look-aheads of 20 to 120 s). With `log`, every alerted pair-update
/// of the main table's systems is written to it as one JSON line.
pub fn evaluate(
    rec: Recording,
    scene: &Scene,
    config: &Config,
    mut opts: SessionOptions,
    predictor: &mut Predictor,
    sweep: bool,
    mut log: Option<&mut dyn Write>,
) -> Result<Evaluation> {
    let Recording {
        feed, truth, names, ..
    } = rec;
    let conflict_opts = opts.conflict;
    let tier_policy = opts.tiers;
    let every_s = opts.every_s;
    if sweep {
        // Every pair any point of the curve may alert.
        opts.conflict.threshold = opts.conflict.threshold.min(SWEEP_FLOOR);
        opts.conflict.within_s = conflict::probe::MAX_WITHIN_S;
    }
    // The kinematic forecasts' pairs over their whole horizon: each system's rule cuts them.
    let kinematic_opts = conflict::ConflictOptions {
        within_s: conflict::probe::MAX_WITHIN_S,
        ..opts.conflict
    };
    let mut session = Session::start(feed, scene, config, opts)?;
    let horizon = config.fut_len as f64 * config.fut_dt_s;
    // Per source, per update, the candidates.
    let mut found: HashMap<Source, Vec<Vec<Candidate>>> = HashMap::new();
    let mut times: Vec<f64> = Vec::new();
    // The updates from which the session started afresh (after a replay's clock jump).
    let mut fresh: Vec<usize> = Vec::new();
    let mut forecast_seen: std::collections::HashSet<Icao> = Default::default();
    let mut bounded_updates = 0;
    loop {
        let step = session.step(Forward {
            predictor: &mut *predictor,
            fallback: None,
        })?;
        let u = &step.update;
        if let Some(&last) = times.last() {
            if u.time_s <= last {
                return Err(Error::Config(format!(
                    "the recording's clock goes back (an update at {} s after one at {last} s): score its parts one by one",
                    u.time_s
                )));
            }
        }
        times.push(u.time_s);
        if step.jumped.is_some() {
            fresh.push(times.len());
        }
        forecast_seen.extend(u.aircraft.iter().map(|a| a.icao));
        if u.probe.pairs_not_probed > 0 || u.probe.alerts_not_listed > 0 {
            bounded_updates += 1;
        }
        let candidates = |alerts: &[conflict::Alert]| -> Vec<Candidate> {
            alerts
                .iter()
                .map(|al| {
                    let (a, b) = (&u.aircraft[al.a], &u.aircraft[al.b]);
                    Candidate {
                        pair: pair(a.icao, b.icao),
                        ids: [a.id.clone(), b.id.clone()],
                        alert: al.clone(),
                        now: geometry(&a.history, &b.history, config.hist_dt_s),
                        relative_kt: crate::live::update::relative_kt(
                            &a.history,
                            &b.history,
                            config.hist_dt_s,
                        ),
                    }
                })
                .collect()
        };
        found
            .entry(Source::Model)
            .or_default()
            .push(candidates(&u.alerts));
        let histories: Vec<crate::History> = u.aircraft.iter().map(|a| a.history.clone()).collect();
        let now: Vec<[f32; 3]> = histories
            .iter()
            .map(|h| h.points.last().copied().unwrap_or_default())
            .collect();
        for (source, kind) in [
            (Source::StraightLine, Kinematic::StraightLine),
            (Source::ConstantTurn, Kinematic::ConstantTurn),
        ] {
            let dt = KINEMATIC_STEP_S;
            let steps = ((horizon / dt).round() as usize).max(1);
            let p = kinematic::forecast(kind, &histories, config.hist_dt_s, dt, steps);
            let hs: Vec<&crate::History> = histories.iter().collect();
            let probe = conflict::surface::probe_airborne(
                &now,
                &p,
                &hs,
                config.hist_dt_s,
                &kinematic_opts,
            )?;
            found
                .entry(source)
                .or_default()
                .push(candidates(&probe.alerts));
        }
        if step.state == State::Ended {
            break;
        }
    }
    let hours = times.len() as f64 * every_s / 3600.0;
    let name = |i: Icao| names.get(&i).cloned().unwrap_or_else(|| i.to_string());
    let mut scored = Vec::new();
    let model_rule = Rule {
        within_s: conflict_opts.within_s,
        threshold: conflict_opts.threshold,
    };
    for sys in systems(horizon, model_rule) {
        let graded = grade(&found[&sys.source], &times, &fresh, sys.rule, tier_policy)?;
        let name_of = sys.name();
        if let Some(w) = log.as_deref_mut() {
            for (n, update) in graded.iter().enumerate() {
                let t = times[n];
                for g in update {
                    let c = g.candidate.map(|i| &found[&sys.source][n][i]);
                    let loss = truth.loss_within(g.pair, t, t + sys.rule.within_s);
                    let (a, b) = (name(g.pair.0), name(g.pair.1));
                    let line = LogLine {
                        time_s: t,
                        system: &name_of,
                        ids: [&a, &b],
                        listed: c.is_some(),
                        probability: c.map(|c| c.alert.probability),
                        probability_within: c.map(|c| c.within(sys.rule.within_s)),
                        first_loss_s: c.map(|c| c.alert.likely.first_loss_s),
                        tier: g.tier,
                        loss_in_s: loss.map(|l| l as f64 - t),
                        judged: loss.is_some() || truth.covers(t + sys.rule.within_s),
                        range_km: c.map(|c| c.now[0]),
                        vertical_km: c.map(|c| c.now[1]),
                        closing_km_s: c.map(|c| c.now[2]),
                        cumulative: c.map(|c| c.alert.cumulative.as_slice()),
                        step_s: c.map(|c| c.alert.step_s),
                    };
                    serde_json::to_writer(&mut *w, &line)
                        .map_err(|e| Error::Config(format!("the alert log: {e}")))?;
                    w.write_all(b"\n")
                        .map_err(|e| Error::Config(format!("the alert log: {e}")))?;
                }
            }
        }
        let levels = Level::ALL
            .iter()
            .map(|&level| {
                let a = alerted(&graded, level);
                (level, score(&a, &times, &truth, sys.rule.within_s, hours))
            })
            .collect();
        scored.push(SystemScore {
            name: name_of,
            system: sys,
            levels,
        });
    }
    let look = model_rule.within_s.min(horizon);
    let outcomes: Vec<(f64, bool)> = found[&Source::Model]
        .iter()
        .zip(&times)
        .flat_map(|(update, &t)| {
            let truth = &truth;
            update.iter().filter_map(move |c| {
                let loss = truth.loss_within(c.pair, t, t + look);
                (loss.is_some() || truth.covers(t + look)).then(|| (c.within(look), loss.is_some()))
            })
        })
        .collect();
    let reliability = super::reliability::Reliability::new(look, &outcomes);
    let curve = match sweep {
        true => operating_curves(&found, &times, &fresh, &truth, horizon, tier_policy, hours)?,
        false => Vec::new(),
    };
    let onsets = truth
        .onsets
        .iter()
        .map(|&Onset { pair, time_s }| OnsetName {
            ids: [name(pair.0), name(pair.1)],
            time_s,
        })
        .collect();
    Ok(Evaluation {
        updates: times.len(),
        first_update_s: times.first().copied().unwrap_or(0.0),
        every_s,
        hours,
        aircraft: truth.aircraft,
        aircraft_forecast: forecast_seen.len(),
        losses: truth.onsets.len(),
        inside_at_first_sight: truth.inside_at_first_sight,
        onsets,
        systems: scored,
        curve,
        reliability,
        bounded_updates,
    })
}

/// One pair with an alert or a tier at one update.
struct Graded {
    pair: Pair,
    /// The update's candidate it is, when the rule alerts it now; `None` for a pair whose tier
    /// is held after its alerts stopped (what the cockpit outputs and the map still show).
    candidate: Option<usize>,
    tier: Tier,
}

/// The candidates `rule` alerts at each update and the pairs whose tier is held, graded with
/// `policy`'s hysteresis over the updates as `watch` grades.
fn grade(
    found: &[Vec<Candidate>],
    times: &[f64],
    fresh: &[usize],
    rule: Rule,
    policy: TierPolicy,
) -> Result<Vec<Vec<Graded>>> {
    let mut tiers = Tiers::new(policy)?;
    let mut out = Vec::with_capacity(found.len());
    for (n, (update, &t)) in found.iter().zip(times).enumerate() {
        if fresh.contains(&n) {
            // The session started afresh here, its tiers too.
            tiers = Tiers::new(policy)?;
        }
        let kept: Vec<usize> = (0..update.len())
            .filter(|&i| update[i].within(rule.within_s) > rule.threshold)
            .collect();
        let graded: Vec<PairGrade> = kept
            .iter()
            .map(|&i| {
                let c = &update[i];
                PairGrade {
                    a: c.ids[0].as_str(),
                    b: c.ids[1].as_str(),
                    grade: policy.grade(|s| c.within(s)),
                    inside_now: c.alert.inside_now,
                    relative_kt: c.relative_kt,
                }
            })
            .collect();
        let listed = tiers.update(t, &graded);
        let mut now: Vec<Graded> = kept
            .iter()
            .zip(listed)
            .map(|(&i, tier)| Graded {
                pair: update[i].pair,
                candidate: Some(i),
                tier,
            })
            .collect();
        let held: Vec<Graded> = tiers
            .active()
            .into_iter()
            .filter_map(|(a, b, tier)| {
                let p = pair(Icao::parse(a)?, Icao::parse(b)?);
                (!now.iter().any(|g| g.pair == p)).then_some(Graded {
                    pair: p,
                    candidate: None,
                    tier,
                })
            })
            .collect();
        now.extend(held);
        out.push(now);
    }
    Ok(out)
}

/// The pairs of `graded` that `level` counts: every alert listed for [`Level::Any`], else each
/// pair whose tier (held ones included) is at least the level's.
fn alerted(graded: &[Vec<Graded>], level: Level) -> Alerted {
    let mut a = Alerted::default();
    for (n, update) in graded.iter().enumerate() {
        for g in update {
            let counts = match level {
                Level::Any => g.candidate.is_some(),
                l => l.admits(g.tier),
            };
            if counts {
                a.push(n as u32, g.pair);
            }
        }
    }
    a
}

/// The model at every look-ahead and threshold of the sweep, the kinematic forecasts at every
/// look-ahead; each with every alert counted and with the tiers' raise rule and hold.
fn operating_curves(
    found: &HashMap<Source, Vec<Vec<Candidate>>>,
    times: &[f64],
    fresh: &[usize],
    truth: &Truth,
    horizon: f64,
    policy: TierPolicy,
    hours: f64,
) -> Result<Vec<CurvePoint>> {
    let mut rules: Vec<(Source, Rule)> = Vec::new();
    for within_s in [30.0, 60.0, 90.0, horizon] {
        for threshold in SWEEP_THRESHOLDS {
            rules.push((
                Source::Model,
                Rule {
                    within_s,
                    threshold,
                },
            ));
        }
    }
    for source in [Source::StraightLine, Source::ConstantTurn] {
        for within_s in [20.0, 30.0, 45.0, 60.0, 90.0, horizon] {
            rules.push((
                source,
                Rule {
                    within_s: within_s.min(horizon),
                    threshold: 0.5,
                },
            ));
        }
    }
    let mut out = Vec::new();
    for (source, rule) in rules {
        let graded = grade(&found[&source], times, fresh, rule, policy)?;
        for held in [false, true] {
            let level = if held { Level::Advisory } else { Level::Any };
            let a = alerted(&graded, level);
            let s = score(&a, times, truth, rule.within_s, hours);
            out.push(CurvePoint {
                source,
                rule,
                held,
                losses: s.losses,
                warned_30_s: s.warned_30_s,
                not_warned_30_s: s.not_warned_30_s,
                alerted_pair_updates_per_hour: s.alerted_pair_updates_per_hour,
                nuisance_per_hour: s.nuisance_per_hour,
                nuisance_share: s.nuisance_share,
            });
        }
    }
    Ok(out)
}

/// The step of the kinematic forecasts, s: the probe is exact between steps for straight
/// paths, and 5 s steps keep a turning one within metres of its arc.
pub const KINEMATIC_STEP_S: f64 = 5.0;
