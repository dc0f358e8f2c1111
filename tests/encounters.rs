//! `ascent simulate --encounters`: SIMULATED encounter sets from MIT LL's encounter models,
//! written as one geodetic CSV that reads back through the project's own reader, the same for a
//! seed, and refused whole (nothing written) past its limits.

use std::collections::BTreeMap;
use std::path::Path;
use std::process::{Command, Output};

use ascent::data::geodetic_csv;
use ascent::geo::{Projection, FT_KM};
use ascent::Scene;

mod common;
use common::Scratch;

const N: usize = 50;

fn simulate(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_ascent"))
        .arg("simulate")
        .args(args)
        .output()
        .expect("run ascent simulate")
}

/// Runs the CLI on `N` encounters of `model` at `scene` (KBTP when `None`) into `out`.
fn encounters(model: &str, seed: &str, out: &Path, scene: Option<&str>) -> String {
    let mut args = vec![
        "--encounters",
        "50",
        "--encounter-model",
        model,
        "--seed",
        seed,
    ];
    let out_s = out.to_str().unwrap();
    args.extend(["--encounter-out", out_s]);
    if let Some(s) = scene {
        args.extend(["--scene", s]);
    }
    let o = simulate(&args);
    let stderr = String::from_utf8_lossy(&o.stderr).into_owned();
    assert!(o.status.success(), "{model}: {stderr}");
    stderr
}

/// The file's rows per id: (time, lat, lon, alt).
fn rows(path: &Path) -> BTreeMap<String, Vec<(usize, f64, f64, f64)>> {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some("time_s,id,lat,lon,alt_ft"));
    let mut by_id: BTreeMap<String, Vec<_>> = BTreeMap::new();
    for l in lines {
        let f: Vec<&str> = l.split(',').collect();
        assert_eq!(f.len(), 5, "{l}");
        let num = |i: usize| f[i].parse::<f64>().unwrap();
        by_id.entry(f[1].to_string()).or_default().push((
            f[0].parse().unwrap(),
            num(2),
            num(3),
            num(4),
        ));
    }
    by_id
}

#[test]
fn fifty_uncorrelated_encounters_read_back_in_their_layout_and_repeat_for_a_seed() {
    let dir = Scratch::new("encounters-uncor");
    let (a, b, c) = (dir.join("a.csv"), dir.join("b.csv"), dir.join("c.csv"));
    let stderr = encounters("uncor", "7", &a, None);
    assert!(
        stderr.contains("simulated 50 encounters") && stderr.contains("SIMULATED"),
        "{stderr}"
    );
    encounters("uncor", "7", &b, None);
    encounters("uncor", "8", &c, None);
    assert_eq!(
        std::fs::read(&a).unwrap(),
        std::fs::read(&b).unwrap(),
        "same seed, same file"
    );
    assert_ne!(std::fs::read(&a).unwrap(), std::fs::read(&c).unwrap());

    let by_id = rows(&a);
    assert_eq!(by_id.len(), 2 * N);
    let proj = Projection::new(&Scene::kbtp());
    for k in 0..N {
        for tag in ['a', 'b'] {
            let id = format!("e{k:06}{tag}");
            let r = &by_id[&id];
            // 181 points at 1 Hz from 270·k.
            assert_eq!(r.len(), 181, "{id}");
            assert!(
                r.iter().enumerate().all(|(s, p)| p.0 == 270 * k + s),
                "{id}"
            );
            for &(_, lat, lon, alt) in r {
                // The model's altitude scope, 500 to 12,500 ft above KBTP's 1,248 ft.
                assert!((1748.0 - 0.05..=13_748.05).contains(&alt), "{id}: {alt} ft");
                assert!(proj.distance_km(lat, lon) < 25.0, "{id}: {lat},{lon}");
            }
        }
    }
    // The project's own reader takes it whole: 100 aircraft of 181 seconds each.
    let read = geodetic_csv::read(&a, &Scene::kbtp()).unwrap();
    let tracks = read.scene.tracks();
    assert_eq!(tracks.len(), 2 * N);
    assert!(tracks.values().all(|t| t.len() == 181));
    // About half lose separation somewhere (drawn so); all come within 3,000 ft and 900 ft.
    let mut losses = 0;
    for k in 0..N {
        let (own, int) = (
            &tracks[format!("e{k:06}a").as_str()],
            &tracks[format!("e{k:06}b").as_str()],
        );
        let closest = own
            .iter()
            .map(|(f, p)| {
                let q = int[f];
                (
                    (q[0] - p[0]).hypot(q[1] - p[1]) / FT_KM,
                    (q[2] - p[2]).abs() / FT_KM,
                )
            })
            .min_by(|x, y| x.0.total_cmp(&y.0))
            .unwrap();
        assert!(
            closest.0 <= 3000.5 && closest.1 <= 900.5,
            "encounter {k}: {closest:?}"
        );
        losses += usize::from(closest.0 < 1500.0 && closest.1 < 450.0);
    }
    assert!(
        (12..=38).contains(&losses),
        "{losses} of {N} lose separation"
    );
}

#[test]
fn glider_and_terminal_sets_and_another_scene() {
    let dir = Scratch::new("encounters-models");
    for model in ["glider", "terminal"] {
        let out = dir.join(format!("{model}.csv"));
        encounters(model, "3", &out, None);
        let by_id = rows(&out);
        assert_eq!(by_id.len(), 2 * N, "{model}");
        for r in by_id.values() {
            assert!(
                r.iter().all(|p| p.3 >= 1248.0 - 0.05),
                "{model}: below the field"
            );
        }
    }
    // At LFBO (499 ft), around its origin.
    let out = dir.join("lfbo.csv");
    let scene = concat!(env!("CARGO_MANIFEST_DIR"), "/scenes/lfbo.json");
    encounters("uncor", "3", &out, Some(scene));
    let def = ascent::data::scene_json::read_def(Path::new(scene)).unwrap();
    let proj = Projection::new(&def.frame);
    for r in rows(&out).values() {
        for &(_, lat, lon, alt) in r {
            assert!(proj.distance_km(lat, lon) < 25.0 && alt >= 999.0 - 0.05);
        }
    }
}

#[test]
fn field_scenarios_fly_two_aircraft_per_encounter_in_its_window() {
    let dir = Scratch::new("encounters-field");
    let out = dir.join("mixed.csv");
    let o = simulate(&[
        "--encounters",
        "16",
        "--encounter-scenario",
        "mixed",
        "--seed",
        "4",
        "--encounter-out",
        out.to_str().unwrap(),
    ]);
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{stderr}");
    assert!(stderr.contains("16 `mixed` encounters at KBTP") && stderr.contains("SIMULATED"));
    let by_id = rows(&out);
    assert_eq!(by_id.len(), 32, "two aircraft per encounter");
    for (id, rows) in &by_id {
        let k: usize = id[1..7].parse().unwrap();
        let (lo, hi) = (270 * k, 270 * k + 180);
        assert!(rows.len() >= 30, "{id}: {} rows", rows.len());
        // One row a second, in the encounter's window, at heights near the field's.
        assert!(rows.windows(2).all(|w| w[1].0 == w[0].0 + 1), "{id}");
        assert!(rows.iter().all(|r| (lo..=hi).contains(&r.0)), "{id}");
        assert!(
            rows.iter().all(|r| (1_200.0..12_000.0).contains(&r.3)),
            "{id}"
        );
    }
}

#[test]
fn bad_counts_models_and_scenes_are_refused_with_nothing_written() {
    let dir = Scratch::new("encounters-bad");
    let out = dir.join("out.csv");
    let out_s = out.to_str().unwrap();
    let bad_model = dir.join("bad.txt");
    std::fs::write(&bad_model, "# labels_initial\n\"a\"\n# G_initial\n2\n").unwrap();
    let no_elevation = dir.join("scene.json");
    std::fs::write(
        &no_elevation,
        r#"{"name":"X","origin_lat_deg":40.0,"origin_lon_deg":-80.0,"x_bearing_deg":90.0}"#,
    )
    .unwrap();
    let cases: Vec<(Vec<&str>, &str)> = vec![
        (vec!["--encounters", "0"], "give 1 to 100000"),
        (vec!["--encounters", "100001"], "give 1 to 100000"),
        (
            vec![
                "--encounters",
                "5",
                "--encounter-model",
                bad_model.to_str().unwrap(),
            ],
            "bad.txt:4:",
        ),
        (
            vec!["--encounters", "5", "--encounter-model", "no-such-model"],
            "uncor, glider, terminal or a model file",
        ),
        (
            vec![
                "--encounters",
                "5",
                "--scene",
                no_elevation.to_str().unwrap(),
            ],
            "field_elevation_ft",
        ),
        (
            vec![
                "--encounters",
                "5",
                "--encounter-scenario",
                "no-such-scenario",
            ],
            "not a scenario (give one of overshoot, opposite-ends,",
        ),
        (
            vec![
                "--encounters",
                "5",
                "--encounter-scenario",
                "parallel",
                "--scene",
                no_elevation.to_str().unwrap(),
            ],
            "has no `runway`",
        ),
    ];
    for (args, needle) in cases {
        let mut all = args.clone();
        all.extend(["--encounter-out", out_s]);
        let o = simulate(&all);
        let stderr = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(1), "{args:?}: {stderr}");
        assert!(
            stderr.contains(needle),
            "{args:?}: `{stderr}` lacks `{needle}`"
        );
        assert!(!out.exists(), "{args:?} wrote a file");
    }
    // The output may not be the model it reads; traffic flags do not mix with it.
    let o = simulate(&[
        "--encounters",
        "5",
        "--encounter-model",
        out_s,
        "--encounter-out",
        out_s,
    ]);
    assert_eq!(o.status.code(), Some(1));
    let o = simulate(&[
        "--encounters",
        "5",
        "--hours",
        "2",
        "--encounter-out",
        out_s,
    ]);
    assert_eq!(o.status.code(), Some(2), "a usage error");
    assert!(!out.exists());
    let traffic = dir.join("traffic");
    let o = simulate(&[
        "--encounter-model",
        "glider",
        "--out",
        traffic.to_str().unwrap(),
    ]);
    assert_eq!(
        o.status.code(),
        Some(2),
        "--encounter-model without --encounters"
    );
    assert!(!traffic.exists());
}
