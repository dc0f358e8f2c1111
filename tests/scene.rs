//! `ascent scene`: a scene from a runway's two thresholds, as TrajAir defines KBTP's.

use std::process::Command;

use ascent::data::scene_json::{from_runway, read};
use ascent::geo::Projection;
use ascent::Scene;

mod common;
use common::Scratch;

#[test]
fn kbtp_from_its_runway_is_the_shipped_frame() {
    let kbtp = Scene::kbtp();
    // The runway 26 threshold: on the frame's +x axis, 1.4 km out (about KBTP's 4,600 ft).
    let (lat, lon, _) = Projection::new(&kbtp).to_geodetic([1.4, 0.0, 0.0]);
    let def = from_runway(
        "KBTP",
        [kbtp.origin_lat_deg, kbtp.origin_lon_deg],
        [lat, lon],
        Some(1248.0),
    )
    .unwrap();
    assert!(
        (def.frame.x_bearing_deg - kbtp.x_bearing_deg).abs() < 1e-6,
        "{def:?}"
    );
    assert!((def.runway.unwrap().length_m - 1400.0).abs() < 1e-3);
}

#[test]
fn the_second_threshold_lies_on_the_x_axis_for_any_heading() {
    for (a, b) in [
        ([33.9521, -118.4023], [33.9488, -118.4344]), // KLAX 24R → 06L
        ([43.6179, 1.3732], [43.6373, 1.3576]),       // LFBO 32L → 14R side
        ([-33.96, 151.18], [-33.95, 151.19]),
        ([64.81, -147.87], [64.80, -147.83]),
    ] {
        let def = from_runway("X", a, b, None).unwrap();
        let p = Projection::new(&def.frame).to_scene(b[0], b[1], 0.0);
        assert!(p[1].abs() < 1e-9 && p[0] > 0.2, "{a:?} {b:?}: {p:?}");
    }
}

#[test]
fn the_cli_writes_a_scene_that_watch_and_predict_read_and_refuses_bad_runways() {
    let dir = Scratch::new("scene");
    let out = dir.join("klax.json");
    let run = |args: &[&str]| {
        Command::new(env!("CARGO_BIN_EXE_ascent"))
            .args(args)
            .output()
            .unwrap()
    };
    let o = run(&[
        "scene",
        "--runway",
        "33.9521,-118.4023",
        "33.9488,-118.4344",
        "--name",
        "KLAX",
        "--elevation-ft",
        "128",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let s = read(&out).unwrap();
    assert_eq!(s.name, "KLAX");
    assert!((s.x_bearing_deg - 263.0).abs() < 0.5, "{s:?}");
    let with_elevation = |args: &[&'static str]| {
        let mut v = args.to_vec();
        v.extend(["--elevation-ft", "100"]);
        v
    };
    for bad in [
        with_elevation(&[
            "scene",
            "--runway",
            "33.95,-118.40",
            "33.95,-118.40",
            "--name",
            "X",
        ]),
        with_elevation(&[
            "scene",
            "--runway",
            "33.95,-118.40",
            "35.95,-118.40",
            "--name",
            "X",
        ]),
        with_elevation(&["scene", "--runway", "95,0", "33.95,-118.40", "--name", "X"]),
        with_elevation(&["scene", "--runway", "33.95", "33.95,-118.40", "--name", "X"]),
        vec![
            "scene",
            "--runway",
            "33.9521,-118.4023",
            "33.9488,-118.4344",
            "--name",
            "X",
            "--elevation-ft",
            "1e9",
        ],
    ] {
        let o = run(&bad);
        assert_eq!(
            o.status.code(),
            Some(1),
            "{bad:?}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
    }
    // A scene the simulator could not use is not written: no elevation is a usage error.
    let no_elevation = dir.join("no-elevation.json");
    let o = run(&[
        "scene",
        "--runway",
        "33.9521,-118.4023",
        "33.9488,-118.4344",
        "--name",
        "KLAX",
        "--out",
        no_elevation.to_str().unwrap(),
    ]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("--elevation-ft"), "{err}");
    assert!(!no_elevation.exists());
}

fn simulate(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_ascent"))
        .arg("simulate")
        .args(args)
        .output()
        .unwrap()
}

fn files_under(dir: &std::path::Path) -> Vec<(String, Vec<u8>)> {
    let mut out = Vec::new();
    for split in ["train", "test"] {
        let mut names: Vec<_> = std::fs::read_dir(dir.join(split))
            .unwrap()
            .map(|e| e.unwrap().path())
            .collect();
        names.sort();
        for p in names {
            out.push((
                format!("{split}/{}", p.file_name().unwrap().to_string_lossy()),
                std::fs::read(&p).unwrap(),
            ));
        }
    }
    out
}

#[test]
fn simulate_with_the_kbtp_scene_writes_what_simulate_writes() {
    let root = Scratch::new("sim-scene");
    let (a, b) = (root.join("default"), root.join("scene"));
    let kbtp = concat!(env!("CARGO_MANIFEST_DIR"), "/scenes/kbtp.json");
    let common = ["--hours", "1.5", "--test-hours", "0.5", "--seed", "11"];
    let out = simulate(&[&["--out", a.to_str().unwrap()], &common[..]].concat());
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let out = simulate(
        &[
            &["--out", b.to_str().unwrap(), "--scene", kbtp],
            &common[..],
        ]
        .concat(),
    );
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let (fa, fb) = (files_under(&a), files_under(&b));
    assert_eq!(fa.len(), 3);
    assert!(
        fa == fb,
        "KBTP from its scene file differs from the built-in KBTP"
    );
    let written = ascent::data::scene_json::read_def(&b.join("scene.json")).unwrap();
    assert_eq!(written.frame, Scene::kbtp());
    // Another field gives other traffic, in its own frame.
    let c = root.join("lfbo");
    let lfbo = concat!(env!("CARGO_MANIFEST_DIR"), "/scenes/lfbo.json");
    let out = simulate(
        &[
            &["--out", c.to_str().unwrap(), "--scene", lfbo],
            &common[..],
        ]
        .concat(),
    );
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(String::from_utf8_lossy(&out.stderr).contains("at LFBO"));
    assert!(files_under(&c) != fa);
    assert_eq!(read(&c.join("scene.json")).unwrap().name, "LFBO");
}

/// Thresholds far apart are measured along the Earth, not in the tangent plane where they fold
/// back: antipodal ones were taken for a 334 m runway, a quarter of the globe for 6,378 km.
#[test]
fn scene_measures_far_thresholds_along_the_earth_and_refuses_them() {
    for (b, words) in [
        ("0,179.997", "20015 km apart"),
        ("0,90", "10008 km apart"),
        ("0.07,0", "7784 m apart"),
    ] {
        let o = Command::new(env!("CARGO_BIN_EXE_ascent"))
            .args([
                "scene",
                "--runway",
                "0,0",
                b,
                "--name",
                "X",
                "--elevation-ft",
                "100",
            ])
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(1), "{b}: {err}");
        assert!(err.contains(words), "{b}: {err}");
    }
}

/// One change to a scene definition.
type Edit = fn(&mut serde_json::Value);

/// A scene file's runway, origin and bearing must agree, and its bearing be one: thresholds in
/// Sydney with the origin at KBTP, a length the thresholds do not have, x_bearing_deg 1e308.
#[test]
fn simulate_refuses_a_scene_whose_parts_disagree() {
    let root = Scratch::new("sim-disagree");
    let lfbo: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/scenes/lfbo.json")).unwrap(),
    )
    .unwrap();
    let edits: [(&str, Edit, &str); 5] = [
        (
            "sydney",
            |d| d["runway"]["thresholds"] = serde_json::json!([[-33.96, 151.18], [-33.94, 151.17]]),
            "from the first runway threshold",
        ),
        (
            "length",
            |d| d["runway"]["length_m"] = serde_json::json!(9.0),
            "length_m 9",
        ),
        (
            "bearing",
            |d| d["x_bearing_deg"] = serde_json::json!(1e308),
            "not a bearing",
        ),
        (
            "negative",
            |d| d["x_bearing_deg"] = serde_json::json!(-5.0),
            "not a bearing",
        ),
        (
            "turned",
            |d| {
                let b = d["x_bearing_deg"].as_f64().unwrap();
                d["x_bearing_deg"] = serde_json::json!((b + 90.0) % 360.0);
            },
            "lies at",
        ),
    ];
    for (name, edit, words) in edits {
        let mut def = lfbo.clone();
        edit(&mut def);
        let path = root.join(format!("{name}.json"));
        std::fs::write(&path, def.to_string()).unwrap();
        let out = simulate(&[
            "--out",
            root.join("o").to_str().unwrap(),
            "--scene",
            path.to_str().unwrap(),
        ]);
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(!out.status.success(), "{name}: accepted");
        assert!(
            err.contains(&format!("{name}.json")) && err.contains(words),
            "{name}: {err}"
        );
        assert!(!root.join("o").exists(), "{name}: nothing written");
    }
    // The shipped scene itself agrees.
    let path = root.join("lfbo.json");
    std::fs::write(&path, lfbo.to_string()).unwrap();
    assert!(ascent::data::scene_json::read_def(&path).is_ok());
}

#[test]
fn simulate_refuses_a_scene_without_what_the_simulator_needs() {
    let root = Scratch::new("sim-bad");
    let frame_only = root.join("frame.json");
    std::fs::write(
        &frame_only,
        r#"{"name":"X","origin_lat_deg":40,"origin_lon_deg":-80,"x_bearing_deg":10}"#,
    )
    .unwrap();
    let out = simulate(&[
        "--out",
        root.join("o").to_str().unwrap(),
        "--scene",
        frame_only.to_str().unwrap(),
    ]);
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("frame.json") && err.contains("no `runway`"),
        "{err}"
    );
    assert!(
        !root.join("o").exists(),
        "nothing written for a refused scene"
    );
    let typo = root.join("typo.json");
    let mut def: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/scenes/lfbo.json")).unwrap(),
    )
    .unwrap();
    def["pattern"]["side"] = serde_json::json!(["left", "left"]);
    std::fs::write(&typo, def.to_string()).unwrap();
    let out = simulate(&[
        "--out",
        root.join("o").to_str().unwrap(),
        "--scene",
        typo.to_str().unwrap(),
    ]);
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("typo.json") && err.contains("unknown field `side`"),
        "{err}"
    );
}

#[test]
fn the_cli_writes_the_pattern_the_simulator_then_flies() {
    let dir = Scratch::new("scene-pattern");
    let out = dir.join("x.json");
    let o = Command::new(env!("CARGO_BIN_EXE_ascent"))
        .args([
            "scene",
            "--runway",
            "43.6451,1.3449",
            "43.6179,1.3732",
            "--elevation-ft",
            "499",
        ])
        .args([
            "--pattern",
            "right,left",
            "--pattern-altitude-ft",
            "1500",
            "--name",
            "X",
        ])
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let def = ascent::data::scene_json::read_def(&out).unwrap();
    let field = ascent::sim::airport::Airfield::from_scene(&def).unwrap();
    use ascent::sim::airport::Side;
    assert_eq!(field.sides, [Side::Right, Side::Left]);
    assert_eq!(field.pattern_agl_ft, 1500.0);
    let bad = Command::new(env!("CARGO_BIN_EXE_ascent"))
        .args([
            "scene",
            "--runway",
            "43.6451,1.3449",
            "43.6179,1.3732",
            "--name",
            "X",
            "--elevation-ft",
            "499",
        ])
        .args(["--pattern-altitude-ft", "90000"])
        .output()
        .unwrap();
    assert!(!bad.status.success());
    assert!(String::from_utf8_lossy(&bad.stderr).contains("400 to 3000"));
}
