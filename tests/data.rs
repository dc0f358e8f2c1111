//! Windows, metrics, the constant-velocity baseline and `ascent eval`, on hand-made inputs.

use std::path::Path;
use std::process::Command;

use ascent::baseline::constant_velocity;
use ascent::data::dataset::scene_files;
use ascent::data::windows::{windows, WindowSpec};
use ascent::data::SceneFile;
use ascent::metrics::{most_probable, Metrics, Protocol};
use ascent::History;

mod common;

fn temp_dir(name: &str) -> common::Scratch {
    common::Scratch::new(&format!("data-{name}"))
}

/// Aircraft A at frames 0..=139, B at 5..=140 without frame 70, C at 0..=130; x = frame.
fn hand_made() -> SceneFile {
    let mut s = String::new();
    for f in 0..=140 {
        if f <= 139 {
            s += &format!("{f} A {f} 0 1\n");
        }
        if f >= 5 && f != 70 {
            s += &format!("{f} B {f} 1 1\n");
        }
        if f <= 130 {
            s += &format!("{f} C {f} 2 1\n");
        }
    }
    SceneFile::parse(s.as_bytes(), Path::new("hand.txt")).unwrap()
}

#[test]
fn window_count_matches_a_hand_count() {
    // S = 10·1 + 12·10 + 1 = 131 frames. The file spans frames 0..=140, so start frames are
    // 0..=10 (s + 130 ≤ 140). A (0..=139) covers starts 0..=9: 10 windows. B's runs 5..=69
    // (65 frames) and 71..=140 (70 frames) are both shorter than 131: none. C (0..=130) covers
    // start 0 only. So 10 windows (start 0 has A and C, 1..=9 only A) and 11 aircraft.
    let spec = WindowSpec::default();
    assert_eq!(spec.span(), 131);
    let w = windows(&hand_made(), &spec).unwrap();
    assert_eq!(w.len(), 10);
    assert_eq!(w.iter().map(|w| w.agents.len()).sum::<usize>(), 11);
    assert_eq!(
        w[0].agents
            .iter()
            .map(|a| a.id.as_str())
            .collect::<Vec<_>>(),
        ["A", "C"]
    );
    // Start 2: history frames 2..=12, future frames 22, 32, …, 132.
    let a = &w[2].agents[0];
    assert_eq!(w[2].start, 2);
    assert_eq!(
        a.history.iter().map(|p| p[0]).collect::<Vec<_>>(),
        (2..=12).map(f64::from).collect::<Vec<_>>()
    );
    assert_eq!(
        a.future.iter().map(|p| p[0]).collect::<Vec<_>>(),
        (1..=12).map(|j| f64::from(12 + 10 * j)).collect::<Vec<_>>()
    );
    // Stride 3 keeps starts 0, 3, 6, 9: four windows, A in each and C at 0.
    let w = windows(&hand_made(), &WindowSpec { stride: 3, ..spec }).unwrap();
    assert_eq!(w.iter().map(|w| w.start).collect::<Vec<_>>(), [0, 3, 6, 9]);
    assert_eq!(w.iter().map(|w| w.agents.len()).sum::<usize>(), 5);
    // The paper's 16 s history at 0.2 Hz: S = 3·5 + 120 + 1 = 136, starts 0..=4 (s + 135 ≤ 140);
    // only A is long enough, and 0..=139 allows all five (s + 135 ≤ 139): 5 windows.
    let w = windows(
        &hand_made(),
        &WindowSpec {
            hist_len: 4,
            hist_step: 5,
            ..spec
        },
    )
    .unwrap();
    assert_eq!(w.len(), 5);
    assert_eq!(
        w[1].agents[0]
            .history
            .iter()
            .map(|p| p[0])
            .collect::<Vec<_>>(),
        [1.0, 6.0, 11.0, 16.0]
    );
}

/// Distances along x from an all-zero truth: prediction point (d, 0, 0).
fn along_x(d: &[f64]) -> Vec<[f64; 3]> {
    d.iter().map(|&v| [v, 0.0, 0.0]).collect()
}

#[test]
fn metrics_match_a_hand_computed_example() {
    // K = 2, T = 2. Window 1, aircraft 0: mode 0 errors [1, 3] (ADE 2, FDE 3), mode 1 [3, 2]
    // (ADE 2.5, FDE 2). Aircraft 1: mode 0 [4, 6] (ADE 5, FDE 6), mode 1 [1, 1] (ADE 1, FDE 1).
    // Window 2, one aircraft: mode 0 [0, 0], mode 1 [2, 2].
    let w1: Vec<[f64; 3]> = [
        along_x(&[1.0, 3.0]),
        along_x(&[3.0, 2.0]),
        along_x(&[4.0, 6.0]),
        along_x(&[1.0, 1.0]),
    ]
    .concat();
    let w2: Vec<[f64; 3]> = [along_x(&[0.0, 0.0]), along_x(&[2.0, 2.0])].concat();
    let zero = |n: usize| vec![[0.0; 3]; n];
    let run = |p: Protocol| {
        let mut m = Metrics::new(p, 2, 2);
        m.add_window(&zero(4), &w1);
        m.add_window(&zero(2), &w2);
        m.summary()
    };
    // Agent: minADE (2 + 1 + 0) / 3 = 1, minFDE (2 + 1 + 0) / 3 = 1 (aircraft 0's FDE from
    // mode 1, its ADE from mode 0); per step from the ADE-best modes [1,3], [1,1], [0,0].
    let a = run(Protocol::Agent);
    assert_eq!((a.min_ade_km, a.min_fde_km), (1.0, 1.0));
    assert_eq!(a.per_step_km, [2.0 / 3.0, 4.0 / 3.0]);
    assert_eq!((a.windows, a.aircraft), (2, 3));
    // Scene: window 1 mode 0 averages (2 + 5) / 2 = 3.5, mode 1 (2.5 + 1) / 2 = 1.75: mode 1,
    // ADE 1.75, FDE (2 + 1) / 2 = 1.5, steps [2, 1.5]. Window 2: mode 0, all 0. Means over the
    // two windows: 0.875, 0.75, [1, 0.75].
    let s = run(Protocol::Scene);
    assert_eq!((s.min_ade_km, s.min_fde_km), (0.875, 0.75));
    assert_eq!(s.per_step_km, [1.0, 0.75]);
}

#[test]
fn the_most_probable_modes_are_picked_in_order_of_probability() {
    // Two aircraft, K = 3, T = 2; mode m of aircraft a sits at x = 10 a + m + step / 10.
    let pos: Vec<[f64; 3]> = (0..2)
        .flat_map(|a| {
            (0..3).flat_map(move |m| {
                (0..2).map(move |j| [f64::from(10 * a + m) + f64::from(j) / 10.0, 0.0, 0.0])
            })
        })
        .collect();
    // Aircraft 0: mode 1 most probable, then 2, then 0. Aircraft 1: modes 0 and 2 tie (the lower
    // index first), mode 1 last.
    let probs = [0.2, 0.5, 0.3, 0.4, 0.2, 0.4];
    let xs = |v: Vec<[f64; 3]>| v.iter().map(|p| p[0]).collect::<Vec<_>>();
    assert_eq!(
        xs(most_probable(&pos, &probs, 3, 2, 1)),
        [1.0, 1.1, 10.0, 10.1]
    );
    assert_eq!(
        xs(most_probable(&pos, &probs, 3, 2, 2)),
        [1.0, 1.1, 2.0, 2.1, 10.0, 10.1, 12.0, 12.1]
    );
    assert_eq!(most_probable(&pos, &probs, 3, 2, 3).len(), pos.len());
    // Scored as K = 1: aircraft 0's most probable mode is 1 km off a truth at its mode 0.
    let truth: Vec<[f64; 3]> = [along_x(&[0.0, 0.1]), along_x(&[10.0, 10.1])].concat();
    let mut m = Metrics::new(Protocol::Agent, 1, 2);
    m.add_window(&truth, &most_probable(&pos, &probs, 3, 2, 1));
    let s = m.summary();
    assert!(
        (s.min_ade_km - 0.5).abs() < 1e-12 && (s.min_fde_km - 0.5).abs() < 1e-12,
        "{s:?}"
    );
}

#[test]
fn eval_top_k_scores_the_most_probable_modes_only() {
    // Simulated pattern traffic: many aircraft, every phase of flight.
    let dir = temp_dir("top-k");
    let d = dir.to_str().unwrap();
    simulate(d, "0", "0.3", "5");
    let test = format!("{d}/test");
    let d = test.as_str();
    let model = "tests/fixtures/random-small.safetensors"; // K = 3
    let run = |top: Option<&str>| {
        let mut args = vec!["--weights", model, "--backend", "cpu", "--stride", "5"];
        if let Some(n) = top {
            args.extend(["--top-k", n]);
        }
        args.push(d);
        eval_json(&args)
    };
    let all = run(None);
    let fde = |v: &serde_json::Value| v["min_fde_km"].as_f64().unwrap();
    let ade = |v: &serde_json::Value| v["min_ade_km"].as_f64().unwrap();
    let (one, two, three) = (run(Some("1")), run(Some("2")), run(Some("3")));
    assert_eq!(
        [&one["k"], &two["k"], &three["k"]].map(|v| v.as_u64()),
        [Some(1), Some(2), Some(3)]
    );
    assert_eq!(one["model_modes"].as_u64(), Some(3));
    // All three modes are the model as it is; fewer modes can only score worse or the same.
    assert_eq!((fde(&three), ade(&three)), (fde(&all), ade(&all)));
    assert!(
        fde(&one) >= fde(&two) && fde(&two) >= fde(&three),
        "{} {} {}",
        fde(&one),
        fde(&two),
        fde(&three)
    );
    assert!(ade(&one) >= ade(&two) && ade(&two) >= ade(&three));
    assert!(
        fde(&one) > fde(&three),
        "random modes differ: the top one alone must lose something"
    );
    for (args, want) in [
        (
            vec!["--weights", model, "--top-k", "4", d],
            "the forecaster has 3",
        ),
        (
            vec!["--weights", model, "--top-k", "0", d],
            "the forecaster has 3",
        ),
        (
            vec!["--baseline", "cv", "--top-k", "1", d],
            "cannot be used with",
        ),
    ] {
        let out = ascent(&[&["eval"], &args[..]].concat());
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(!out.status.success() && err.contains(want), "{err}");
    }
}

/// A straight, constant-velocity climb: 50 m/s along (0.6, 0.8), 3 m/s up, frames 0..=199.
fn straight_file() -> String {
    (0..200)
        .map(|f| {
            let t = f64::from(f);
            format!(
                "{f} 7 {} {} {} 0 0\n",
                -2.0 + 0.03 * t,
                -1.0 + 0.04 * t,
                0.6 + 0.003 * t
            )
        })
        .collect()
}

#[test]
fn constant_velocity_is_exact_on_a_straight_constant_speed_flight() {
    let scene = SceneFile::parse(straight_file().as_bytes(), Path::new("straight.txt")).unwrap();
    let spec = WindowSpec::default();
    let ws = windows(&scene, &spec).unwrap();
    assert_eq!(ws.len(), 200 - 131 + 1);
    let mut m = Metrics::new(Protocol::Agent, 1, 12);
    for w in &ws {
        let h: Vec<History> = w
            .agents
            .iter()
            .map(|a| History::new(a.history.iter().map(|p| p.map(|v| v as f32)).collect()))
            .collect();
        let p = constant_velocity(&h, 1.0, 12, 10.0);
        let truth: Vec<[f64; 3]> = w.agents.iter().flat_map(|a| a.future.clone()).collect();
        m.add_window(&truth, &p.positions);
    }
    let s = m.summary();
    assert!(s.min_ade_km < 1e-4 && s.min_fde_km < 1e-4, "{s:?}");
}

fn ascent(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_ascent"))
        .args(args)
        .output()
        .unwrap()
}

/// Runs `ascent simulate` into `dir`, which must succeed.
fn simulate(dir: &str, hours: &str, test_hours: &str, seed: &str) -> std::process::Output {
    let out = ascent(&[
        "simulate",
        "--out",
        dir,
        "--hours",
        hours,
        "--test-hours",
        test_hours,
        "--seed",
        seed,
    ]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{err}");
    out
}

/// Runs `ascent eval --json ARGS`, which must succeed, and parses its output.
fn eval_json(args: &[&str]) -> serde_json::Value {
    let out = ascent(&[&["eval", "--json"], args].concat());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{err}");
    serde_json::from_slice(&out.stdout).unwrap()
}

#[test]
fn eval_cli_scores_cv_and_the_model() {
    let dir = temp_dir("eval");
    std::fs::create_dir_all(dir.join("test/b")).unwrap();
    std::fs::write(dir.join("test/b/one.txt"), straight_file()).unwrap();
    std::fs::write(dir.join("test/a.txt"), straight_file()).unwrap();
    std::fs::write(dir.join("notes.md"), "not a scene file").unwrap();
    let files = scene_files(&dir).unwrap();
    assert_eq!(files, [dir.join("test/a.txt"), dir.join("test/b/one.txt")]);
    let d = dir.to_str().unwrap();
    let v = eval_json(&["--baseline", "cv", d]);
    let counts = [&v["files"], &v["windows"], &v["aircraft"], &v["k"]].map(|x| x.as_u64());
    assert_eq!(counts, [Some(2), Some(140), Some(140), Some(1)]);
    assert_eq!(v["protocol"], "agent");
    assert!(v["min_ade_km"].as_f64().unwrap() < 1e-4);
    assert_eq!(v["per_step_km"].as_array().unwrap().len(), 12);
    let model = "tests/fixtures/random-small.safetensors";
    let v = eval_json(&[
        "--weights",
        model,
        "--backend",
        "cpu",
        "--protocol",
        "scene",
        "--stride",
        "10",
        d,
    ]);
    assert_eq!(
        [&v["k"], &v["windows"]].map(|x| x.as_u64()),
        [Some(3), Some(14)]
    );
    assert_eq!(v["protocol"], "scene");
    assert!(v["min_ade_km"].as_f64().unwrap().is_finite());
    // The model only takes the window shape it was trained for.
    let out = ascent(&["eval", "--weights", model, "--hist-len", "4", d]);
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("trained for hist_len 11"));
    // The table, and the paper's other history setting on the baseline.
    let out = ascent(&[
        "eval",
        "--baseline",
        "cv",
        "--hist-len",
        "4",
        "--hist-step",
        "5",
        d,
    ]);
    let table = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success() && table.contains("minADE_1") && table.contains("130 windows"),
        "{table}"
    );
}

#[test]
fn bad_scene_files_name_the_file_and_line() {
    let dir = temp_dir("bad");
    std::fs::write(dir.join("bad.txt"), "0 1 0 0 0\n1 1 0 0 0\n2 1 zero 0 0\n").unwrap();
    let out = ascent(&["eval", "--baseline", "cv", dir.to_str().unwrap()]);
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("bad.txt:3") && err.contains("`zero` is not a number"),
        "{err}"
    );
    std::fs::write(dir.join("bad.txt"), "0 1 0 0 0\n").unwrap();
    let out = ascent(&["eval", "--baseline", "cv", dir.to_str().unwrap()]);
    assert!(String::from_utf8_lossy(&out.stderr).contains("no window of 131 frames"));
}

#[test]
fn simulate_then_eval_end_to_end() {
    let dir = temp_dir("sim");
    let d = dir.to_str().unwrap();
    let out = simulate(d, "1", "0.5", "3");
    assert!(String::from_utf8_lossy(&out.stderr).contains("simulated data"));
    let v = eval_json(&["--baseline", "cv", &format!("{d}/test")]);
    assert!(v["windows"].as_u64().unwrap() > 100);
}

/// The windows of the definition in `windows.rs`, by brute force over every start frame.
fn windows_by_definition(scene: &SceneFile, spec: &WindowSpec) -> Vec<(i64, Vec<String>)> {
    let tracks = scene.tracks();
    let (Some(min), Some(max)) = (
        scene.rows.iter().map(|r| r.frame).min(),
        scene.rows.iter().map(|r| r.frame).max(),
    ) else {
        return Vec::new();
    };
    let span = spec.span() as i64;
    let mut out = Vec::new();
    for s in (min..=max - span + 1).filter(|s| (s - min) % spec.stride as i64 == 0) {
        let ids: Vec<String> = tracks
            .iter()
            .filter(|(_, t)| (s..s + span).all(|f| t.contains_key(&f)))
            .map(|(id, _)| id.to_string())
            .collect();
        if !ids.is_empty() {
            out.push((s, ids));
        }
    }
    out
}

proptest::proptest! {
    #![proptest_config(proptest::prelude::ProptestConfig { cases: 64, ..Default::default() })]

    /// The sweep over runs finds exactly the windows of the definition, with the right points,
    /// for random tracks with gaps, offsets and strides.
    #[test]
    fn sweep_matches_the_definition(
        pieces in proptest::collection::vec((0usize..5, -50i64..300, 1i64..120), 1..12),
        stride in 1usize..7,
        hist_step in 1usize..3,
        fut_step in 1usize..4,
    ) {
        let mut text = String::new();
        let mut seen = std::collections::BTreeSet::new();
        for (id, start, len) in &pieces {
            for f in *start..start + len {
                if seen.insert((*id, f)) {
                    text += &format!("{f} a{id} {} {} 0.5\n", f as f64 * 0.01, *id as f64);
                }
            }
        }
        let scene = SceneFile::parse(text.as_bytes(), Path::new("p.txt")).unwrap();
        let spec = WindowSpec { hist_len: 4, hist_step, fut_len: 3, fut_step, stride };
        let got = windows(&scene, &spec).unwrap();
        let want = windows_by_definition(&scene, &spec);
        let got_ids: Vec<(i64, Vec<String>)> = got
            .iter()
            .map(|w| (w.start, w.agents.iter().map(|a| a.id.clone()).collect()))
            .collect();
        proptest::prop_assert_eq!(&got_ids, &want);
        for w in &got {
            for a in &w.agents {
                let last = w.start + (3 * hist_step) as i64;
                proptest::prop_assert_eq!(a.history[0][0], w.start as f64 * 0.01);
                let end = last + (3 * fut_step) as i64;
                proptest::prop_assert!((a.future[2][0] - end as f64 * 0.01).abs() < 1e-12);
            }
        }
    }
}
