//! The conflict probe on hand-built forecasts whose answer is known: head-on, parallel, a
//! crossing between two steps, vertical separation only, and mode mixtures.

use ascent::conflict::{probe, ConflictOptions};
use ascent::Predictions;

const DT: f64 = 10.0;
const STEPS: usize = 12;

/// One aircraft's modes: (probability, start, velocity km/s).
type Modes = Vec<(f32, [f64; 3], [f64; 3])>;

/// Forecasts of straight flights; every aircraft has the same number of modes.
fn forecasts(aircraft: &[Modes]) -> (Vec<[f32; 3]>, Predictions) {
    let modes = aircraft[0].len();
    let mut p = Predictions {
        modes,
        fut_len: STEPS,
        fut_dt_s: DT,
        positions: Vec::new(),
        probabilities: Vec::new(),
    };
    let mut current = Vec::new();
    for a in aircraft {
        assert_eq!(a.len(), modes);
        current.push(a[0].1.map(|v| v as f32));
        for (prob, start, vel) in a {
            p.probabilities.push(*prob);
            for j in 1..=STEPS {
                let t = DT * j as f64;
                p.positions
                    .push([0, 1, 2].map(|c| (start[c] + vel[c] * t) as f32));
            }
        }
    }
    (current, p)
}

fn opts(threshold: f64) -> ConflictOptions {
    ConflictOptions {
        horizontal_km: 0.5,
        vertical_km: 0.15,
        threshold,
        // The whole horizon.
        within_s: 3600.0,
    }
}

#[test]
fn head_on_alerts_at_the_time_the_distance_drops_below_the_minimum() {
    // 10 km apart at the same altitude, each at 0.05 km/s towards the other: closing 0.1 km/s,
    // below 0.5 km after 95 s, at the middle.
    let (now, p) = forecasts(&[
        vec![(1.0, [-5.0, 0.0, 1.0], [0.05, 0.0, 0.0])],
        vec![(1.0, [5.0, 0.0, 1.0], [-0.05, 0.0, 0.0])],
    ]);
    let alerts = probe(&now, &p, &opts(0.5)).unwrap();
    assert_eq!(alerts.len(), 1);
    let a = &alerts[0];
    assert_eq!((a.a, a.b), (0, 1));
    assert!((a.probability - 1.0).abs() < 1e-6);
    assert!((a.earliest.first_loss_s - 95.0).abs() < 1e-3, "{a:?}");
    assert!(a.earliest.place_km[0].abs() < 1e-4 && (a.earliest.place_km[2] - 1.0).abs() < 1e-6);
    // They pass through each other at 100 s: the loss lasts from 95 to 105 s, steps 10 and 11.
    let want = [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0, 1.0, 0.0];
    assert_eq!(a.per_step, want);
}

#[test]
fn parallel_tracks_alert_only_when_closer_than_the_minimum() {
    for (dy, conflict) in [(0.3, true), (0.7, false)] {
        let (now, p) = forecasts(&[
            vec![(1.0, [0.0, 0.0, 1.0], [0.06, 0.0, 0.0])],
            vec![(1.0, [0.0, dy, 1.0], [0.06, 0.0, 0.0])],
        ]);
        let alerts = probe(&now, &p, &opts(0.5)).unwrap();
        assert_eq!(!alerts.is_empty(), conflict, "dy = {dy}");
        if conflict {
            assert_eq!(
                alerts[0].earliest.first_loss_s, 0.0,
                "already too close now"
            );
        }
    }
}

#[test]
fn a_crossing_between_two_steps_is_not_missed() {
    // Crossing paths that meet at x = y = 0 at t = 15 s, between the steps at 10 and 20 s, where
    // the aircraft are 0.71 km apart: sampled at the steps, no loss would show.
    let v = 0.1;
    let (now, p) = forecasts(&[
        vec![(1.0, [-15.0 * v, 0.0, 1.0], [v, 0.0, 0.0])],
        vec![(1.0, [0.0, -15.0 * v, 1.0], [0.0, v, 0.0])],
    ]);
    let d = |t: f64| ((t - 15.0) * v * 2f64.sqrt()).abs();
    assert!(d(10.0) > 0.5 && d(20.0) > 0.5, "no step sees the loss");
    let alerts = probe(&now, &p, &opts(0.5)).unwrap();
    assert_eq!(alerts.len(), 1);
    let t = alerts[0].earliest.first_loss_s;
    let want = 15.0 - 0.5 / (v * 2f64.sqrt());
    assert!((t - want).abs() < 1e-3, "{t} vs {want}");
    assert!(alerts[0].per_step[1] > 0.99 && alerts[0].per_step[3] == 0.0);
}

#[test]
fn vertical_separation_alone_prevents_an_alert() {
    for (dz, conflict) in [(0.2, false), (0.1, true)] {
        let (now, p) = forecasts(&[
            vec![(1.0, [-3.0, 0.0, 1.0], [0.05, 0.0, 0.0])],
            vec![(1.0, [3.0, 0.0, 1.0 + dz], [-0.05, 0.0, 0.0])],
        ]);
        assert_eq!(
            !probe(&now, &p, &opts(0.5)).unwrap().is_empty(),
            conflict,
            "dz = {dz}"
        );
    }
}

#[test]
fn the_probability_sums_the_mode_pairs_that_conflict() {
    // Aircraft 0 flies east (0.7) or turns away north (0.3); aircraft 1 flies west (0.6) or
    // climbs away (0.4). Only (east, west) meet: 0.7 × 0.6 = 0.42.
    let (now, p) = forecasts(&[
        vec![
            (0.7, [-5.0, 0.0, 1.0], [0.05, 0.0, 0.0]),
            (0.3, [-5.0, 0.0, 1.0], [0.0, 0.05, 0.0]),
        ],
        vec![
            (0.6, [5.0, 0.0, 1.0], [-0.05, 0.0, 0.0]),
            (0.4, [5.0, 0.0, 1.0], [-0.05, 0.0, 0.02]),
        ],
        // Far away: never paired.
        vec![
            (0.5, [40.0, 40.0, 1.0], [0.0, 0.0, 0.0]),
            (0.5, [40.0, 40.0, 1.0], [0.0, 0.0, 0.0]),
        ],
    ]);
    let alerts = probe(&now, &p, &opts(0.4)).unwrap();
    assert_eq!(alerts.len(), 1);
    let a = &alerts[0];
    assert!((a.probability - 0.42).abs() < 1e-6, "{a:?}");
    assert_eq!(a.likely.modes, [0, 0]);
    assert!(
        probe(&now, &p, &opts(0.45)).unwrap().is_empty(),
        "below threshold"
    );
}

#[test]
fn a_probability_never_passes_one_and_a_threshold_of_one_never_alerts() {
    // Five modes of 0.2 each, as the model's f32 softmax gives them: 0.2f32 is 0.2000000030,
    // so the 25 mode pairs' products summed in f64 came to 1.0000000298 before the probe
    // renormalized them. Every mode pair here is head-on.
    let head_on = |x: f64, v: f64| vec![(0.2f32, [x, 0.0, 1.0], [v, 0.0, 0.0]); 5];
    let (now, p) = forecasts(&[head_on(-5.0, 0.05), head_on(5.0, -0.05)]);
    let alerts = probe(&now, &p, &opts(0.5)).unwrap();
    assert_eq!(alerts.len(), 1);
    let a = &alerts[0];
    assert!(a.probability <= 1.0, "{}", a.probability);
    assert!((a.probability - 1.0).abs() < 1e-12, "{}", a.probability);
    assert!(
        a.per_step.iter().all(|&v| (0.0..=1.0).contains(&v)),
        "{a:?}"
    );
    assert!(
        probe(&now, &p, &opts(1.0)).unwrap().is_empty(),
        "a threshold of 1 alerts on nothing: no probability exceeds it"
    );
}

/// Spoofed traffic packed into 2 km × 0.5 km: every pair's boxes overlap and every pair
/// conflicts. The bounded probe keeps the closest pairs and the most probable alerts, counts
/// the rest, and its memory follows its bounds, not the n² pairs.
#[test]
fn a_dense_spoofed_cluster_is_probed_within_the_bounds_and_the_rest_counted() {
    use ascent::conflict::{probe_bounded, ProbeLimits};
    let mut rng = ascent::rng::Rng::new(5);
    let n = 400;
    let aircraft: Vec<Modes> = (0..n)
        .map(|_| {
            let start = [rng.range(-1.0, 1.0), rng.range(-0.25, 0.25), 1.0];
            vec![(
                1.0,
                start,
                [rng.range(-0.001, 0.001), rng.range(-0.001, 0.001), 0.0],
            )]
        })
        .collect();
    let (now, p) = forecasts(&aircraft);
    // A 2.5 km minimum: every pair of the cluster is within it, all the time.
    let wide = ConflictOptions {
        horizontal_km: 2.5,
        ..opts(0.5)
    };
    let limits = ProbeLimits {
        max_pairs: 5_000,
        max_alerts: 50,
    };
    let r = probe_bounded(&now, &p, &wide, limits).unwrap();
    let all = n * (n - 1) / 2;
    assert_eq!(r.candidate_pairs, all);
    assert_eq!(r.pairs_not_probed, all - 5_000);
    assert_eq!(r.alerts.len(), 50);
    assert!(r.alerts_not_listed > 0, "{r:?}");
    assert!(r
        .alerts
        .windows(2)
        .all(|w| w[0].probability >= w[1].probability));
    // The defaults bound an update the same way; unbounded, the probe finds every pair.
    let d = probe_bounded(&now, &p, &wide, ProbeLimits::default()).unwrap();
    assert_eq!(d.alerts.len(), ProbeLimits::default().max_alerts);
    assert_eq!(
        d.pairs_not_probed,
        all.saturating_sub(ProbeLimits::default().max_pairs)
    );
    assert_eq!(
        d.alerts.len() + d.alerts_not_listed,
        ProbeLimits::default().max_pairs
    );
    assert_eq!(probe(&now, &p, &wide).unwrap().len(), all);
}

#[test]
fn bad_options_and_mismatched_inputs_are_refused() {
    let (now, p) = forecasts(&[vec![(1.0, [0.0, 0.0, 1.0], [0.0; 3])]]);
    for bad in [
        ConflictOptions {
            horizontal_km: 0.0,
            ..opts(0.1)
        },
        ConflictOptions {
            vertical_km: f64::NAN,
            ..opts(0.1)
        },
        ConflictOptions {
            horizontal_km: 1e9,
            ..opts(0.1)
        },
        opts(1.5),
    ] {
        assert!(probe(&now, &p, &bad).is_err(), "{bad:?}");
    }
    assert!(probe(&[], &p, &opts(0.1)).is_err());
    assert!(
        probe(&now, &p, &opts(0.1)).unwrap().is_empty(),
        "one aircraft, no pair"
    );
}

/// Dense sampling of two linear-interpolated paths: is there a sample where both separations
/// are below the minima?
fn sampled_loss(a: &[[f64; 3]], b: &[[f64; 3]], h: f64, v: f64, per_step: usize) -> bool {
    (0..a.len() - 1).any(|j| {
        (0..=per_step).any(|k| {
            let t = k as f64 / per_step as f64;
            let at = |p: &[[f64; 3]], c: usize| p[j][c] + t * (p[j + 1][c] - p[j][c]);
            let (dx, dy, dz) = (
                at(b, 0) - at(a, 0),
                at(b, 1) - at(a, 1),
                at(b, 2) - at(a, 2),
            );
            dx.hypot(dy) < h && dz.abs() < v
        })
    })
}

/// On SIMULATED KBTP traffic forecast by the shipped model, the probe's probability for every
/// pair equals the sum over mode pairs that dense sampling (0.1 s) finds losing separation,
/// except for grazes shorter than a sample; and pruning keeps every such pair.
#[test]
fn on_simulated_traffic_the_probe_agrees_with_dense_sampling() {
    use ascent::data::{select_histories, SceneFile};
    let samples = ascent::sim::simulate_hour(
        &ascent::sim::airport::Airfield::kbtp(),
        ascent::sim::derive_seed(&[7, 0]),
        0,
        3600,
        32,
        true,
    );
    let text = ascent::sim::scene_text(&samples);
    let scene = SceneFile::parse(text.as_bytes(), std::path::Path::new("sim.txt")).unwrap();
    let weights = ascent::weights::embedded().unwrap();
    let mut model =
        ascent::Predictor::new(&weights, ascent::Backend::Cpu, &Default::default()).unwrap();
    // Wide minima, so that pattern traffic gives pairs to compare.
    let opts = ConflictOptions {
        horizontal_km: 1.5,
        vertical_km: 0.3,
        threshold: 0.0,
        within_s: 3600.0,
    };
    let (mut pairs, mut grazes) = (0, 0);
    for frame in (60..3600).step_by(10) {
        // A frame without traffic is not in the file.
        let Ok(sel) = select_histories(&scene, &weights.config, Some(frame)) else {
            continue;
        };
        let histories: Vec<_> = sel.aircraft.iter().map(|(_, h)| h.clone()).collect();
        if histories.len() < 2 {
            continue;
        }
        let p = model.predict(&histories).unwrap();
        let now: Vec<[f32; 3]> = histories
            .iter()
            .map(|h| *h.points.last().unwrap())
            .collect();
        let alerts = probe(&now, &p, &opts).unwrap();
        let path = |a: usize, m: usize| -> Vec<[f64; 3]> {
            std::iter::once(now[a])
                .chain(p.trajectory(a, m).iter().copied())
                .map(|q| q.map(f64::from))
                .collect()
        };
        let sum = |a: usize| -> f64 { (0..p.modes).map(|k| f64::from(p.probability(a, k))).sum() };
        for a in 0..histories.len() {
            for b in a + 1..histories.len() {
                let mut sampled = 0.0;
                for k in 0..p.modes {
                    for l in 0..p.modes {
                        if sampled_loss(
                            &path(a, k),
                            &path(b, l),
                            opts.horizontal_km,
                            opts.vertical_km,
                            100,
                        ) {
                            // As the probe weighs them: each aircraft's f32 probabilities
                            // renormalized to sum to 1.
                            sampled += f64::from(p.probability(a, k)) / sum(a)
                                * f64::from(p.probability(b, l))
                                / sum(b);
                        }
                    }
                }
                let found = alerts
                    .iter()
                    .find(|al| (al.a, al.b) == (a, b))
                    .map_or(0.0, |al| al.probability);
                assert!(
                    found + 1e-9 >= sampled,
                    "frame {frame}, pair {a},{b}: probe {found} < sampled {sampled}"
                );
                if found > 0.0 {
                    pairs += 1;
                    if found - sampled > 1e-6 {
                        grazes += 1;
                    }
                }
            }
        }
    }
    eprintln!("{pairs} pairs with a loss of separation, {grazes} differ from sampling");
    assert!(
        pairs >= 10,
        "the simulated traffic gives pairs to compare ({pairs})"
    );
    assert!(
        grazes * 10 <= pairs,
        "{grazes} of {pairs} pairs differ from sampling by more than a graze"
    );
}
