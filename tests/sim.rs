//! The simulator's traffic is physically plausible, stays in the recording area, is
//! deterministic for a seed, and its measurement model does what `docs/DATA.md` says.

use std::collections::BTreeMap;

use ascent::data::scene_json::OperationsPerHour;
use ascent::data::SceneFile;
use ascent::geo::FT_KM;
use ascent::sim::airport::{Airfield, End, Side};
use ascent::sim::{derive_seed, simulate_hour, write_dataset, Sample, SimOptions};

mod common;
use common::Scratch;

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
fn check_dynamics(samples: &[Sample], field_km: f64) -> usize {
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
            let on_runway = [a, b, c].iter().any(|p| p.truth[2] < field_km + 0.001);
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
    let s = simulate_hour(
        &Airfield::kbtp(),
        derive_seed(&[SEED, 0]),
        3,
        3600,
        6,
        false,
    );
    assert!(
        s.len() > 1500,
        "only {} samples in a simulated hour",
        s.len()
    );
    let field = Airfield::kbtp();
    for x in &s {
        assert_eq!(x.truth, x.measured);
        assert!(field.distance_to_runway_ends([x.truth[0], x.truth[1]]) <= 5.0);
        assert!(
            x.truth[2] >= field.field_km() - 1e-9 && x.truth[2] < field.ceiling_km(),
            "altitude {}",
            x.truth[2]
        );
        assert!(
            x.wind[0] >= -1e-9,
            "the active runway is into the wind: headwind {}",
            x.wind[0]
        );
    }
    assert!(check_dynamics(&s, Airfield::kbtp().field_km()) > 1500);
}

#[test]
fn noisy_flights_keep_plausible_truth_and_adsb_measurements() {
    let s = simulate_hour(&Airfield::kbtp(), derive_seed(&[SEED, 1]), 5, 3600, 6, true);
    check_dynamics(&s, Airfield::kbtp().field_km());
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
        let s = simulate_hour(
            &Airfield::kbtp(),
            derive_seed(&[SEED, 2]),
            hour,
            3600,
            6,
            false,
        );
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
    let a = simulate_hour(&Airfield::kbtp(), derive_seed(&[SEED, 3]), 0, 900, 6, true);
    let b = simulate_hour(&Airfield::kbtp(), derive_seed(&[SEED, 3]), 0, 900, 6, true);
    let c = simulate_hour(
        &Airfield::kbtp(),
        derive_seed(&[SEED + 1, 3]),
        0,
        900,
        6,
        true,
    );
    assert_eq!(a, b);
    assert_ne!(a, c);
}

#[test]
fn left_traffic_sides() {
    let kbtp = Airfield::kbtp();
    assert_eq!(
        kbtp.runway(End::First).side(),
        [0.0, 1.0],
        "08 lands east: the pattern is north (+y)"
    );
    assert_eq!(
        kbtp.runway(End::Second).side(),
        [0.0, -1.0],
        "26 lands west: the pattern is south (−y)"
    );
}

#[test]
fn write_dataset_writes_train_and_test_scene_files() {
    let dir = Scratch::new("sim");
    let opts = SimOptions {
        train_hours: 1.5,
        test_hours: 0.25,
        seed: 9,
        max_aircraft: 4,
        noise: true,
        archive_share: 0.0,
        airfield: Airfield::kbtp(),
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
    let again = Scratch::new("sim-b");
    write_dataset(&again, &opts).unwrap();
    let same = std::fs::read(again.join("train/hour-0001.txt")).unwrap();
    assert_eq!(
        same,
        std::fs::read(dir.join("train/hour-0001.txt")).unwrap()
    );
}

/// FNV-1a, 64 bits: a fingerprint of the simulator's text output.
fn fingerprint(text: &str) -> u64 {
    text.bytes().fold(0xcbf2_9ce4_8422_2325, |h, b| {
        (h ^ b as u64).wrapping_mul(0x0100_0000_01b3)
    })
}

/// The KBTP traffic of these seeds, as the simulator wrote it before it took other airports
/// (commit 935d11e): generalising it to any scene must not change one byte of KBTP's.
const KBTP_FINGERPRINTS: [(u64, u64, bool, u64); 4] = [
    (1, 0, true, 0x2deb_77b4_fa5e_72f6),
    (1, 3, false, 0xece8_cf1d_8600_47bc),
    (7, 1, true, 0x7644_8476_6157_0820),
    (20240611, 2, false, 0xd027_04ba_340d_8ee2),
];

#[test]
fn kbtp_traffic_is_byte_for_byte_what_it_was_for_a_seed() {
    for (seed, hour, noise, want) in KBTP_FINGERPRINTS {
        let s = simulate_hour(
            &Airfield::kbtp(),
            derive_seed(&[seed, 0]),
            hour,
            3600,
            6,
            noise,
        );
        let got = fingerprint(&ascent::sim::scene_text(&s));
        assert_eq!(got, want, "seed {seed} hour {hour} noise {noise}: {got:#x}");
    }
}

fn shipped(name: &str) -> ascent::data::scene_json::SceneDef {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("scenes")
        .join(name);
    ascent::data::scene_json::read_def(&path).unwrap()
}

#[test]
fn the_shipped_kbtp_scene_is_the_simulators_kbtp_and_the_models_frame() {
    let def = shipped("kbtp.json");
    assert_eq!(def.frame, ascent::Scene::kbtp());
    assert_eq!(Airfield::from_scene(&def).unwrap(), Airfield::kbtp());
}

#[test]
fn every_shipped_scene_has_its_second_threshold_on_the_x_axis_at_the_runway_length() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes");
    let mut n = 0;
    for entry in std::fs::read_dir(&dir).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_none_or(|e| e != "json") {
            continue;
        }
        let def = ascent::data::scene_json::read_def(&path).unwrap();
        let field = Airfield::from_scene(&def).unwrap();
        let rwy = def.runway.as_ref().unwrap();
        let proj = ascent::geo::Projection::new(&def.frame);
        let a = proj.to_scene(rwy.thresholds[0][0], rwy.thresholds[0][1], 0.0);
        let b = proj.to_scene(rwy.thresholds[1][0], rwy.thresholds[1][1], 0.0);
        assert!(
            a[0].hypot(a[1]) < 1e-6,
            "{}: first threshold {a:?}",
            path.display()
        );
        assert!(
            b[1].abs() < 1e-4,
            "{}: second threshold off the x axis: {b:?}",
            path.display()
        );
        assert!(
            (b[0] - field.runway_km).abs() < 1e-3,
            "{}: second threshold at x = {} km, runway {} km",
            path.display(),
            b[0],
            field.runway_km
        );
        n += 1;
    }
    assert!(n >= 3, "only {n} scenes shipped");
}

/// Hours of exact traffic at `field`, several seeds, so that the wind turns the runway.
fn hours_at(field: &Airfield, seeds: std::ops::Range<u64>, hours: u64) -> Vec<Sample> {
    let mut all = Vec::new();
    for seed in seeds {
        for hour in 0..hours {
            let mut s = simulate_hour(field, derive_seed(&[seed, 0]), hour, 3600, 6, false);
            for x in &mut s {
                x.id += seed * 1_000_000;
            }
            all.extend(s);
        }
    }
    all
}

#[test]
fn other_fields_fly_plausible_traffic_at_their_own_elevation_and_runway() {
    for name in ["lfbo.json", "klax.json"] {
        let field = Airfield::from_scene(&shipped(name)).unwrap();
        let s = hours_at(&field, 0..2, 2);
        assert!(s.len() > 4000, "{name}: only {} samples in 4 h", s.len());
        assert!(check_dynamics(&s, field.field_km()) > 4000);
        let mut on_runway = 0;
        let mut in_pattern = 0;
        for x in &s {
            let p = x.truth;
            assert!(
                field.distance_to_runway_ends([p[0], p[1]]) <= 5.0,
                "{name}: {p:?}"
            );
            assert!(
                p[2] >= field.field_km() - 1e-9 && p[2] < field.ceiling_km(),
                "{name}: altitude {} km",
                p[2]
            );
            // On the runway: at field elevation, near the centreline (the simulated roll drifts
            // with the crosswind by tens of metres), between the thresholds.
            if p[2] < field.field_km() + 1e-6 {
                assert!(
                    p[1].abs() < 0.1 && (-0.1..field.runway_km + 0.1).contains(&p[0]),
                    "{name}: on the ground away from the runway at {p:?}"
                );
                on_runway += 1;
            }
            if (p[2] - field.pattern_km()).abs() < 150.0 * FT_KM {
                in_pattern += 1;
            }
        }
        assert!(on_runway > 50, "{name}: {on_runway} samples on the runway");
        assert!(
            in_pattern > 1000,
            "{name}: {in_pattern} samples at pattern altitude"
        );
    }
}

/// The share of downwind samples (at pattern altitude, 0.5 to 2.5 km off the centreline, beside
/// the runway) on the +y side.
fn downwind_on_plus_y(field: &Airfield, s: &[Sample]) -> (f64, usize) {
    let downwind: Vec<&Sample> = s
        .iter()
        .filter(|x| {
            let p = x.truth;
            (p[2] - field.pattern_km()).abs() < 100.0 * FT_KM
                && (0.5..2.5).contains(&p[1].abs())
                && (0.0..field.runway_km).contains(&p[0])
        })
        .collect();
    let plus = downwind.iter().filter(|x| x.truth[1] > 0.0).count();
    (plus as f64 / downwind.len().max(1) as f64, downwind.len())
}

#[test]
fn the_pattern_is_on_the_side_the_scene_gives_for_each_landing_direction() {
    // KLAX's file: left traffic landing towards +x (pattern at +y), right traffic landing
    // towards −x (pattern at +y too): every downwind is north of the centreline.
    let klax = Airfield::from_scene(&shipped("klax.json")).unwrap();
    assert_eq!(klax.runway(End::First).side(), [-0.0, 1.0]);
    assert_eq!(klax.runway(End::Second).side(), [0.0, 1.0]);
    let s = hours_at(&klax, 0..6, 2);
    let (plus, n) = downwind_on_plus_y(&klax, &s);
    assert!(
        n > 300 && plus > 0.95,
        "KLAX: {plus:.2} of {n} downwind samples at +y"
    );
    // The same field with left traffic both ways has its downwind on both sides, as the wind
    // turns the runway.
    let left = Airfield {
        sides: [Side::Left, Side::Left],
        ..klax.clone()
    };
    let (plus, n) = downwind_on_plus_y(&left, &hours_at(&left, 0..6, 2));
    assert!(
        n > 300 && (0.1..0.9).contains(&plus),
        "left-left: {plus:.2} of {n} at +y"
    );
}

#[test]
fn operation_rates_from_the_scene_shape_the_traffic() {
    let base = Airfield::from_scene(&shipped("lfbo.json")).unwrap();
    let quiet = Airfield {
        rates: ascent::sim::airport::Rates {
            transient: 0.0,
            touch_and_go: 0.0,
            ..base.rates
        },
        ..base.clone()
    };
    let busy = Airfield {
        rates: ascent::sim::airport::Rates {
            touch_and_go: 12.0,
            ..quiet.rates
        },
        ..base.clone()
    };
    let count = |f: &Airfield| {
        let s = hours_at(f, 0..2, 2);
        let mut ids: Vec<u64> = s.iter().map(|x| x.id).collect();
        ids.dedup();
        ids.sort_unstable();
        ids.dedup();
        (ids.len(), s.len())
    };
    let (q, qs) = count(&quiet);
    let (b, bs) = count(&busy);
    assert!(
        b > q && bs > qs * 3 / 2,
        "quiet {q} aircraft {qs} samples, busy {b} / {bs}"
    );
    let bad = Airfield {
        rates: ascent::sim::airport::Rates {
            transient: -1.0,
            ..base.rates
        },
        ..base
    };
    let e = bad.validate().unwrap_err().to_string();
    assert!(e.contains("outside 0 to 60"), "{e}");
}

/// No traffic of any kind: what a test adds to it is all there is.
fn no_traffic() -> OperationsPerHour {
    OperationsPerHour {
        straight_out: 0.0,
        crosswind_departure: 0.0,
        downwind_departure: 0.0,
        forty_five_entry: 0.0,
        straight_in: 0.0,
        base_entry: 0.0,
        touch_and_go: 0.0,
        transient: 0.0,
        aerotow: 0.0,
        winch_launch: 0.0,
        helicopter: 0.0,
        instrument: 0.0,
        go_around: 0.0,
    }
}

/// KBTP's frame and runway with gliding instead of powered traffic.
fn gliding_field() -> Airfield {
    let mut def = shipped("kbtp.json");
    def.operations_per_hour = Some(OperationsPerHour {
        aerotow: 8.0,
        winch_launch: 6.0,
        ..no_traffic()
    });
    Airfield::from_scene(&def).unwrap()
}

#[test]
fn a_gliding_field_has_aerotows_winch_launches_and_thermals_sampled_as_flarm_does() {
    let field = gliding_field();
    let ground = field.field_km();
    let mut climbs = 0;
    let mut circling = 0;
    let mut ids = std::collections::BTreeSet::new();
    let mut unquantized = 0;
    for hour in 0..3 {
        let s = simulate_hour(&field, derive_seed(&[SEED, 7]), hour, 3600, 12, true);
        assert!(!s.is_empty(), "hour {hour}: nothing flew");
        for (id, t) in tracks(&s) {
            ids.insert(id);
            let top = t.iter().map(|p| p.truth[2]).fold(f64::MIN, f64::max);
            if top - ground > 0.35 {
                climbs += 1;
            }
            // Turning at 10°/s or more for a minute on end: circling in a thermal.
            let mut run = 0;
            for w in t.windows(3) {
                let d = |p: &Sample, q: &Sample| [q.truth[0] - p.truth[0], q.truth[1] - p.truth[1]];
                let (u, v) = (d(w[0], w[1]), d(w[1], w[2]));
                let turn = (u[0] * v[1] - u[1] * v[0]).atan2(u[0] * v[0] + u[1] * v[1]);
                run = if turn.to_degrees().abs() > 10.0 {
                    run + 1
                } else {
                    0
                };
                if run == 60 {
                    circling += 1;
                }
            }
        }
        // FLARM heights are to the metre, not in ADS-B's 25 ft steps.
        unquantized += s
            .iter()
            .filter(|p| {
                let steps = p.measured[2] / (25.0 * FT_KM);
                (steps - steps.round()).abs() > 0.05
            })
            .count();
    }
    assert!(ids.len() >= 15, "{} aircraft in 3 hours", ids.len());
    assert!(
        climbs >= 10,
        "{climbs} aircraft climbed 350 m above the field"
    );
    assert!(circling >= 5, "{circling} minutes-long circles");
    assert!(
        unquantized > 1000,
        "{unquantized} heights off the 25 ft grid"
    );
}

#[test]
fn a_scene_without_gliding_writes_no_glider_rates() {
    let def = shipped("kbtp.json");
    let text = serde_json::to_string(&def).unwrap();
    assert!(
        !text.contains("aerotow") && !text.contains("winch"),
        "{text}"
    );
    let f = gliding_field();
    assert_eq!(f.rates.other_kinds(), [8.0, 6.0, 0.0, 0.0]);
}

/// KBTP's frame and runway with only `helicopter` and `instrument` traffic, per hour.
fn field_with(helicopter: f64, instrument: f64) -> Airfield {
    let mut def = shipped("kbtp.json");
    def.operations_per_hour = Some(OperationsPerHour {
        helicopter,
        instrument,
        ..no_traffic()
    });
    Airfield::from_scene(&def).unwrap()
}

/// Ground speeds between consecutive seconds, kt, with the height above `ground` (km).
fn speeds(t: &[&Sample], ground: f64) -> Vec<(f64, f64)> {
    t.windows(2)
        .filter(|w| w[1].frame == w[0].frame + 1)
        .map(|w| {
            let v = (w[1].truth[0] - w[0].truth[0]).hypot(w[1].truth[1] - w[0].truth[1]) / KT;
            (v, w[0].truth[2] - ground)
        })
        .collect()
}

#[test]
fn helicopters_keep_below_125_kt_and_come_down_at_their_pad_beside_the_runway() {
    let field = field_with(12.0, 0.0);
    let ground = field.field_km();
    let mut landed_or_left = 0;
    for hour in 0..3 {
        let s = simulate_hour(&field, derive_seed(&[SEED, 9]), hour, 3600, 12, false);
        for (id, t) in tracks(&s) {
            for (v, _) in speeds(&t, ground) {
                // 120 kt at most through the air, plus the wind.
                assert!(v <= 140.0, "helicopter {id}: {v:.0} kt");
            }
            for w in t.windows(2).filter(|w| w[1].frame == w[0].frame + 1) {
                let fpm = (w[1].truth[2] - w[0].truth[2]) / FT_KM * 60.0;
                assert!(fpm.abs() <= 1300.0, "helicopter {id}: {fpm:.0} fpm");
            }
            // Down low only at the pad, 300 m to the side of the runway, never over it.
            for p in t.iter().filter(|p| p.truth[2] - ground < 0.03) {
                assert!(
                    p.truth[1].abs() > 0.2,
                    "helicopter {id} low over the runway: {:?}",
                    p.truth
                );
                landed_or_left += 1;
            }
        }
    }
    assert!(landed_or_left > 20, "{landed_or_left} seconds near the pad");
}

#[test]
fn instrument_traffic_flies_fast_and_arrives_on_a_three_degree_path() {
    let field = field_with(0.0, 10.0);
    let ground = field.field_km();
    let (mut n, mut on_glide_path) = (0, 0);
    for hour in 0..3 {
        let s = simulate_hour(&field, derive_seed(&[SEED, 11]), hour, 3600, 12, false);
        for (id, t) in tracks(&s) {
            n += 1;
            for (v, agl) in speeds(&t, ground) {
                assert!(v <= 190.0, "instrument {id}: {v:.0} kt");
                if agl > 0.05 {
                    assert!(v >= 90.0, "instrument {id}: {v:.0} kt airborne");
                }
            }
            // Arrivals (they end on the runway): 4 km before the threshold they landed from
            // (the recorded area ends at 5 km), about 3° up (225 m above the touchdown point
            // 0.3 km past it), within 60 m.
            let last = t.last().unwrap().truth;
            if last[2] - ground > 0.05 {
                continue;
            }
            let l = field.runway_km;
            let out = if last[0] < l / 2.0 { -4.0 } else { l + 4.0 };
            for p in t
                .iter()
                .filter(|p| (p.truth[0] - out).abs() < 0.05 && p.truth[1].abs() < 0.1)
            {
                let agl = p.truth[2] - ground;
                assert!(
                    (agl - 0.225).abs() < 0.06,
                    "instrument {id}: {agl} km up 4 km out"
                );
                on_glide_path += 1;
            }
        }
    }
    assert!(n >= 8, "{n} instrument flights in 3 hours");
    assert!(on_glide_path >= 1, "no instrument arrival passed 4 km out");
}

#[test]
fn go_arounds_climb_away_from_a_low_final_and_fly_the_circuit_again() {
    let mut def = shipped("kbtp.json");
    def.operations_per_hour = Some(OperationsPerHour {
        go_around: 50.0, // per cent of finals
        ..OperationsPerHour::KBTP
    });
    let field = Airfield::from_scene(&def).unwrap();
    let ground = field.field_km();
    let mut went_around = 0;
    for hour in 0..8 {
        let s = simulate_hour(&field, derive_seed(&[SEED, 13]), hour, 3600, 8, false);
        check_dynamics(&s, ground);
        for (_, t) in tracks(&s) {
            // Descending below 400 ft on the extended centre line, then back up to 700 ft
            // without touching the runway (a touch-and-go touches it, a departure never
            // descends there).
            let z = |k: usize| t[k].truth[2] - ground;
            let low = |k: usize| {
                z(k) < 400.0 * FT_KM
                    && z(k) > 0.01
                    && z(k - 10) > z(k) + 0.015
                    && t[k].truth[1].abs() < 0.2
            };
            let climbs_away = |i: usize| {
                let up = (i..t.len()).find(|&k| z(k) > 700.0 * FT_KM);
                up.is_some_and(|u| (i..u).all(|k| z(k) > 0.005))
            };
            if (10..t.len()).any(|k| low(k) && climbs_away(k)) {
                went_around += 1;
            }
        }
    }
    assert!(
        went_around >= 6,
        "{went_around} go-arounds in 8 hours, 50 % of finals"
    );
}

#[test]
fn made_up_fields_differ_in_runway_elevation_and_traffic_and_each_flies() {
    use ascent::sim::fields::{synthetic, Profile};
    let mut bearings = Vec::new();
    for k in 0..8 {
        let def = synthetic(k, 1).unwrap();
        assert!(
            def.frame.name.starts_with(&format!("SYN-{k:03}-")),
            "{}",
            def.frame.name
        );
        assert_eq!(
            def,
            synthetic(k, 1).unwrap(),
            "field {k} is not the same for a seed"
        );
        bearings.push(def.frame.x_bearing_deg);
        let field = Airfield::from_scene(&def).unwrap();
        let rates = field.rates;
        match Profile::of(k) {
            Profile::Gliding => assert!(rates.aerotow > 0.0),
            Profile::Helicopters => assert!(rates.helicopter > 0.0),
            Profile::Regional => assert!(rates.instrument > 0.0),
            Profile::GeneralAviation => assert!(rates.go_around > 0.0),
        }
        let s = simulate_hour(&field, derive_seed(&[SEED, k as u64]), 0, 3600, 10, true);
        assert!(
            tracks(&s).len() >= 3,
            "field {k}: {} aircraft in an hour",
            tracks(&s).len()
        );
    }
    bearings.sort_by(f64::total_cmp);
    bearings.dedup();
    assert_eq!(bearings.len(), 8, "{bearings:?}");
}

#[test]
fn simulate_fields_writes_one_data_set_per_made_up_field_with_its_scene() {
    let out = Scratch::new("fields");
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_ascent"))
        .args([
            "simulate",
            "--fields",
            "3",
            "--hours",
            "0.2",
            "--test-hours",
            "0.1",
            "--out",
        ])
        .arg(out.path())
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let mut names: Vec<String> = std::fs::read_dir(&out)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    assert_eq!(names, ["SYN-000-ga", "SYN-001-gliding", "SYN-002-heli"]);
    for n in &names {
        let def = ascent::data::scene_json::read_def(&out.join(n).join("scene.json")).unwrap();
        assert_eq!(&def.frame.name, n);
        for split in ["train", "test"] {
            let files = std::fs::read_dir(out.join(n).join(split)).unwrap().count();
            assert!(files >= 1, "{n}/{split}: {files} files");
        }
    }
}

/// The frames of `t` (one aircraft, frame order) where its measured track bends: the second
/// difference is not zero.
fn kinks(t: &[&Sample]) -> Vec<i64> {
    t.windows(3)
        .filter(|w| w[0].frame + 1 == w[1].frame && w[1].frame + 1 == w[2].frame)
        .filter(|w| {
            (0..3).any(|c| {
                (w[0].measured[c] - 2.0 * w[1].measured[c] + w[2].measured[c]).abs() > 1e-9
            })
        })
        .map(|w| w[1].frame)
        .collect()
}

#[test]
fn archive_sampling_keeps_one_report_every_five_seconds_interpolated_between() {
    use ascent::sim::archive::{resample, ARCHIVE_INTERVAL_S};
    let raw = simulate_hour(
        &Airfield::kbtp(),
        derive_seed(&[SEED, 21]),
        0,
        3600,
        6,
        true,
    );
    assert_eq!(
        resample(raw.clone(), 0.0, 7),
        raw,
        "share 0 leaves the hour as it was"
    );
    let measured: BTreeMap<(u64, i64), [f64; 3]> =
        raw.iter().map(|s| ((s.id, s.frame), s.measured)).collect();
    let all = resample(raw.clone(), 1.0, 7);
    assert!(all
        .windows(2)
        .all(|w| (w[0].frame, w[0].id) < (w[1].frame, w[1].id)));
    let (mut aircraft, mut bends) = (0, 0);
    for (id, t) in tracks(&all) {
        aircraft += 1;
        // The reports are the rows the receiver measured, unchanged; all in one second of the
        // interval; the track bends only there.
        let reports: Vec<i64> = t
            .iter()
            .filter(|s| measured.get(&(id, s.frame)) == Some(&s.measured))
            .map(|s| s.frame)
            .collect();
        assert!(!reports.is_empty(), "aircraft {id}: no report kept");
        let phase = reports[0].rem_euclid(ARCHIVE_INTERVAL_S);
        assert!(
            reports
                .iter()
                .all(|f| f.rem_euclid(ARCHIVE_INTERVAL_S) == phase),
            "aircraft {id}: reports {reports:?} in more than one second of the interval"
        );
        for f in kinks(&t) {
            assert_eq!(
                f.rem_euclid(ARCHIVE_INTERVAL_S),
                phase,
                "aircraft {id} bends at {f}"
            );
            bends += 1;
        }
        for s in &t {
            let off = (0..3)
                .map(|c| (s.measured[c] - s.truth[c]).powi(2))
                .sum::<f64>()
                .sqrt();
            assert!(s.measured.iter().all(|v| v.is_finite()), "aircraft {id}");
            assert!(
                off < 0.25,
                "aircraft {id} frame {}: {off} km from the truth",
                s.frame
            );
        }
        // Every second between the first and last report of a piece is there.
        for w in t.windows(2) {
            let gap = w[1].frame - w[0].frame;
            assert!(
                gap == 1 || gap > ARCHIVE_INTERVAL_S,
                "aircraft {id}: a hole of {gap} s"
            );
        }
    }
    assert!(
        aircraft >= 10 && bends > aircraft * 20,
        "{aircraft} aircraft, {bends} bends"
    );
    // About half of the aircraft at share 0.5, the others exactly as measured; the same for a seed.
    let half = resample(raw.clone(), 0.5, 7);
    assert_eq!(resample(raw.clone(), 0.5, 7), half);
    let raw_tracks = tracks(&raw);
    let kept = tracks(&half)
        .iter()
        .filter(|(id, t)| raw_tracks[id] == **t)
        .count();
    let n = raw_tracks.len();
    assert!(
        kept * 4 > n && kept * 4 < n * 3,
        "{kept} of {n} aircraft untouched at 0.5"
    );
    let opts = |share| SimOptions {
        train_hours: 1.0,
        test_hours: 0.0,
        seed: 1,
        max_aircraft: 6,
        noise: true,
        archive_share: share,
        airfield: Airfield::kbtp(),
    };
    for bad in [-0.1, 1.5, f64::NAN] {
        let e = opts(bad).validate().unwrap_err().to_string();
        assert!(e.contains("archive share"), "{e}");
    }
    assert!(opts(0.5).validate().is_ok());
}

#[test]
fn a_receivers_coverage_records_distant_traffic_out_to_its_radius() {
    use ascent::sim::coverage::{Coverage, WIDE_CEILING_AGL_FT};
    let mut field = Airfield::kbtp();
    field.coverage = Coverage::receiver(40.0);
    let s: Vec<Sample> = (0..4)
        .flat_map(|h| simulate_hour(&field, derive_seed(&[SEED, 31]), h, 3600, 6, false))
        .collect();
    let ceiling = (field.field_ft + WIDE_CEILING_AGL_FT) * FT_KM;
    let (mut beyond_20, mut high) = (0, 0);
    for x in &s {
        let r = field.distance_to_runway_ends([x.truth[0], x.truth[1]]);
        assert!(
            r <= 40.0 + 1e-9 && x.truth[2] < ceiling,
            "{x:?} outside the coverage"
        );
        beyond_20 += usize::from(r > 20.0);
        high += usize::from(x.truth[2] > field.ceiling_km() - 1.0);
    }
    assert!(
        beyond_20 * 10 > s.len(),
        "{beyond_20} of {} samples beyond 20 km",
        s.len()
    );
    assert!(high > 0, "no traffic in the top kilometre of the coverage");
    // Ground speeds (exact positions, wind below 4 m/s) of light aircraft to jets below 250 kt.
    let mut fast = 0;
    for t in tracks(&s).values() {
        for w in t.windows(2).filter(|w| w[1].frame == w[0].frame + 1) {
            let v = (w[1].truth[0] - w[0].truth[0]).hypot(w[1].truth[1] - w[0].truth[1]) / KT;
            assert!(v < 260.0, "aircraft {} at {v:.0} kt", w[0].id);
            fast += usize::from(v > 200.0);
        }
    }
    assert!(fast > 0, "no jet");
    // TrajAir's area stays the default, and a radius outside 5-100 km is refused.
    assert_eq!(Airfield::kbtp().coverage, Coverage::TRAJAIR);
    assert_eq!(Coverage::receiver(5.0), Coverage::TRAJAIR);
    for bad in [4.0, 150.0, f64::NAN] {
        assert!(
            Coverage::receiver(bad).validate().is_err(),
            "{bad} km accepted"
        );
    }
}
