//! The simulator's traffic is physically plausible, stays in the recording area, is
//! deterministic for a seed, and its measurement model does what `docs/DATA.md` says.

use std::collections::BTreeMap;

use ascent::data::SceneFile;
use ascent::geo::FT_KM;
use ascent::sim::airport::{distance_to_runway_ends, Runway, CEILING_KM, FIELD_KM};
use ascent::sim::{derive_seed, simulate_hour, write_dataset, Sample, SimOptions};

const KT: f64 = 0.000_514_444;
const SEED: u64 = 20240611;

fn tracks(samples: &[Sample]) -> BTreeMap<u64, Vec<&Sample>> {
    let mut t: BTreeMap<u64, Vec<&Sample>> = BTreeMap::new();
    for s in samples {
        t.entry(s.id).or_default().push(s);
    }
    t
}

/// Checks speed, turn rate and climb rate between consecutive exact positions.
fn check_dynamics(samples: &[Sample]) -> usize {
    let mut pairs = 0;
    for (id, t) in tracks(samples) {
        for w in t.windows(3) {
            let (a, b, c) = (w[0], w[1], w[2]);
            if b.frame != a.frame + 1 || c.frame != b.frame + 1 {
                continue;
            }
            let d = |p: &Sample, q: &Sample| {
                [
                    q.truth[0] - p.truth[0],
                    q.truth[1] - p.truth[1],
                    q.truth[2] - p.truth[2],
                ]
            };
            let (u, v) = (d(a, b), d(b, c));
            let speed_kt = u[0].hypot(u[1]) / KT;
            assert!(
                (55.0..=130.0).contains(&speed_kt),
                "aircraft {id} frame {}: {speed_kt:.1} kt",
                a.frame
            );
            let fpm = u[2] / FT_KM * 60.0;
            assert!(
                fpm.abs() <= 1000.0,
                "aircraft {id} frame {}: {fpm:.0} fpm",
                a.frame
            );
            let turn = (u[0] * v[1] - u[1] * v[0])
                .atan2(u[0] * v[0] + u[1] * v[1])
                .to_degrees();
            assert!(
                turn.abs() <= 5.0,
                "aircraft {id} frame {}: turns {turn:.2}°/s",
                a.frame
            );
            // Climb rate changes gradually: at most 0.5 m/s per second (except at touchdown,
            // where the runway stops the descent).
            let on_runway = [a, b, c].iter().any(|p| p.truth[2] < FIELD_KM + 0.001);
            assert!(
                on_runway || (v[2] - u[2]).abs() <= 0.0005,
                "aircraft {id} frame {}: vertical jerk",
                a.frame
            );
            pairs += 1;
        }
    }
    pairs
}

#[test]
fn exact_flights_are_plausible_and_inside_the_area() {
    let s = simulate_hour(derive_seed(&[SEED, 0]), 3, 3600, 6, false);
    assert!(
        s.len() > 1500,
        "only {} samples in a simulated hour",
        s.len()
    );
    for x in &s {
        assert_eq!(x.truth, x.measured);
        assert!(distance_to_runway_ends([x.truth[0], x.truth[1]]) <= 5.0);
        assert!(
            x.truth[2] >= FIELD_KM - 1e-9 && x.truth[2] < CEILING_KM,
            "altitude {}",
            x.truth[2]
        );
        assert!(
            x.wind[0] >= -1e-9,
            "the active runway is into the wind: headwind {}",
            x.wind[0]
        );
    }
    assert!(check_dynamics(&s) > 1500);
}

#[test]
fn noisy_flights_keep_plausible_truth_and_adsb_measurements() {
    let s = simulate_hour(derive_seed(&[SEED, 1]), 5, 3600, 6, true);
    check_dynamics(&s);
    let step = 25.0 * FT_KM;
    let mut gaps = 0;
    for x in &s {
        let q = x.measured[2] / step;
        assert!(
            (q - q.round()).abs() < 1e-6,
            "altitude not in 25 ft steps: {}",
            x.measured[2]
        );
        let h = (x.measured[0] - x.truth[0]).hypot(x.measured[1] - x.truth[1]);
        assert!(h < 0.1, "horizontal error {h} km");
    }
    for t in tracks(&s).values() {
        gaps += t.windows(2).filter(|w| w[1].frame > w[0].frame + 1).count();
    }
    assert!(gaps > 0, "no dropouts in an hour of traffic");
    let errs: Vec<f64> = s
        .iter()
        .map(|x| (x.measured[0] - x.truth[0]).powi(2))
        .collect();
    let rms_m = (errs.iter().sum::<f64>() / errs.len() as f64).sqrt() * 1000.0;
    assert!((7.0..=22.0).contains(&rms_m), "x error {rms_m:.1} m rms");
}

#[test]
fn aircraft_are_not_on_top_of_each_other() {
    for hour in 0..3 {
        let s = simulate_hour(derive_seed(&[SEED, 2]), hour, 3600, 6, false);
        let mut by_frame: BTreeMap<i64, Vec<&Sample>> = BTreeMap::new();
        for x in &s {
            by_frame.entry(x.frame).or_default().push(x);
        }
        for (f, xs) in by_frame {
            for i in 0..xs.len() {
                for j in i + 1..xs.len() {
                    let (a, b) = (xs[i].truth, xs[j].truth);
                    let d = ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2))
                        .sqrt();
                    assert!(
                        d > 0.05,
                        "hour {hour} frame {f}: aircraft {} and {} {d:.3} km apart",
                        xs[i].id,
                        xs[j].id
                    );
                }
            }
        }
    }
}

#[test]
fn the_simulation_is_deterministic_for_a_seed() {
    let a = simulate_hour(derive_seed(&[SEED, 3]), 0, 900, 6, true);
    let b = simulate_hour(derive_seed(&[SEED, 3]), 0, 900, 6, true);
    let c = simulate_hour(derive_seed(&[SEED + 1, 3]), 0, 900, 6, true);
    assert_eq!(a, b);
    assert_ne!(a, c);
}

#[test]
fn left_traffic_sides() {
    assert_eq!(
        Runway::R08.side(),
        [0.0, 1.0],
        "08 lands east: the pattern is north (+y)"
    );
    assert_eq!(
        Runway::R26.side(),
        [0.0, -1.0],
        "26 lands west: the pattern is south (−y)"
    );
}

#[test]
fn write_dataset_writes_train_and_test_scene_files() {
    let dir = std::env::temp_dir().join(format!("ascent-sim-{}", std::process::id()));
    let opts = SimOptions {
        train_hours: 1.5,
        test_hours: 0.25,
        seed: 9,
        max_aircraft: 4,
        noise: true,
    };
    let r = write_dataset(&dir, &opts).unwrap();
    assert_eq!(r.files, 3);
    let train0 = SceneFile::read(dir.join("train/hour-0000.txt")).unwrap();
    let train1 = SceneFile::read(dir.join("train/hour-0001.txt")).unwrap();
    let test0 = SceneFile::read(dir.join("test/hour-0000.txt")).unwrap();
    assert!(
        train1.last_frame().unwrap() < 1800,
        "the half hour is shorter"
    );
    assert_ne!(
        train0.rows, test0.rows,
        "train and test use different seeds"
    );
    let again = std::env::temp_dir().join(format!("ascent-sim-{}-b", std::process::id()));
    write_dataset(&again, &opts).unwrap();
    let same = std::fs::read(again.join("train/hour-0001.txt")).unwrap();
    assert_eq!(
        same,
        std::fs::read(dir.join("train/hour-0001.txt")).unwrap()
    );
    for d in [dir, again] {
        std::fs::remove_dir_all(d).unwrap();
    }
}
