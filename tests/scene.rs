//! `ascent scene`: a scene from a runway's two thresholds, as TrajAir defines KBTP's.

use std::process::Command;

use ascent::data::scene_json::{from_runway, read, read_def, SceneDef};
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
    let run = ascent_cli;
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

fn ascent_cli(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_ascent"))
        .args(args)
        .output()
        .unwrap()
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

// `ascent scene --icao`: the runway database (scenes/runways.csv, OurAirports' data of 2022).

/// `ascent scene ARGS --out DIR/NAME.json`, its scene and its stderr; panics unless it succeeds.
fn scene_from_db(dir: &Scratch, name: &str, args: &[&str]) -> (SceneDef, String) {
    let out = dir.join(format!("{name}.json"));
    let mut all = vec!["scene"];
    all.extend(args);
    all.extend(["--out", out.to_str().unwrap()]);
    let o = ascent_cli(&all);
    let err = String::from_utf8_lossy(&o.stderr).into_owned();
    assert!(o.status.success(), "{args:?}: {err}");
    (read_def(&out).unwrap(), err)
}

/// How far apart two points are, m.
fn apart_m(a: [f64; 2], b: [f64; 2]) -> f64 {
    ascent::geo::great_circle_km(a, b) * 1000.0
}

/// The signed difference of two bearings, degrees in (-180, 180].
fn bearing_off(a: f64, b: f64) -> f64 {
    180.0 - (180.0 - (a - b)).rem_euclid(360.0)
}

fn shipped(name: &str) -> SceneDef {
    read_def(
        &std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("scenes")
            .join(name),
    )
    .unwrap()
}

fn origin(def: &SceneDef) -> [f64; 2] {
    [def.frame.origin_lat_deg, def.frame.origin_lon_deg]
}

#[test]
fn icao_lfbo_is_the_shipped_scene_within_the_shipped_thresholds_accuracy() {
    let dir = Scratch::new("scene-icao-lfbo");
    let (def, err) = scene_from_db(&dir, "lfbo", &["--icao", "lfbo"]);
    let want = shipped("lfbo.json");
    // The shipped thresholds come from ILS records, good to ±300 m along the runway (the
    // database's 14R end is 139 m from it) and far better across it (0.06° of bearing).
    assert!(apart_m(origin(&def), origin(&want)) < 300.0, "{def:?}");
    assert!(
        bearing_off(def.frame.x_bearing_deg, want.frame.x_bearing_deg).abs() < 0.5,
        "{def:?}"
    );
    // Its longest runway, the elevation and the name from the database.
    assert_eq!(def.frame.name, "LFBO");
    assert_eq!(def.field_elevation_ft, Some(499.0));
    assert!(
        err.contains("runway 14R/32L, the longest (also 14L/32R)"),
        "{err}"
    );
}

#[test]
fn icao_kbtp_is_trajair_s_runway_though_not_its_origin() {
    let dir = Scratch::new("scene-icao-kbtp");
    let (def, _) = scene_from_db(&dir, "kbtp", &["--icao", "KBTP", "--runway-id", "8/26"]);
    let want = shipped("kbtp.json");
    let (got_rwy, want_rwy) = (def.runway.as_ref().unwrap(), want.runway.as_ref().unwrap());
    // TrajAir's frame puts the origin 234 m west of OurAirports' 08 end, along the runway (its
    // runway is 1460 m, the database's 1224 m); the 26 ends agree to 4 m.
    assert!(apart_m(got_rwy.thresholds[1], want_rwy.thresholds[1]) < 100.0);
    assert!(apart_m(origin(&def), origin(&want)) < 300.0);
    assert!(bearing_off(def.frame.x_bearing_deg, want.frame.x_bearing_deg).abs() < 0.5);
    assert_eq!(def.field_elevation_ft, want.field_elevation_ft);
}

#[test]
fn icao_with_a_runway_id_takes_that_runway_either_way() {
    let dir = Scratch::new("scene-icao-runway");
    let (fwd, _) = scene_from_db(&dir, "fwd", &["--icao", "LFBO", "--runway-id", "14L/32R"]);
    let (back, err) = scene_from_db(&dir, "back", &["--icao", "LFBO", "--runway-id", "32r"]);
    assert!(err.contains("runway 32R/14L;"), "{err}");
    let (f, b) = (fwd.runway.as_ref().unwrap(), back.runway.as_ref().unwrap());
    assert_eq!(f.thresholds, [b.thresholds[1], b.thresholds[0]]);
    // Opposite up to the meridians' convergence over 3 km (a few hundredths of a degree).
    let off = bearing_off(fwd.frame.x_bearing_deg, back.frame.x_bearing_deg + 180.0);
    assert!(off.abs() < 0.1, "{off}");
    // 14L/32R is the shorter runway: not the default.
    let (longest, _) = scene_from_db(&dir, "longest", &["--icao", "LFBO"]);
    assert!(apart_m(origin(&longest), origin(&fwd)) > 500.0);
}

#[test]
fn icao_flags_given_override_the_database() {
    let dir = Scratch::new("scene-icao-override");
    let (def, _) = scene_from_db(
        &dir,
        "x",
        &[
            "--icao",
            "KBTP",
            "--elevation-ft",
            "1300",
            "--name",
            "BUTLER",
            "--pattern",
            "right,left",
        ],
    );
    let (ekfr, _) = scene_from_db(&dir, "ekfr", &["--icao", "EKFR", "--elevation-ft", "100"]);
    assert_eq!(
        (ekfr.frame.name.as_str(), ekfr.field_elevation_ft),
        ("EKFR", Some(100.0))
    );
    assert_eq!(def.frame.name, "BUTLER");
    assert_eq!(def.field_elevation_ft, Some(1300.0));
    assert_eq!(
        def.pattern.unwrap().sides,
        [
            ascent::data::scene_json::PatternSide::Right,
            ascent::data::scene_json::PatternSide::Left
        ]
    );
}

#[test]
fn icao_refuses_unknown_fields_and_runways_saying_what_there_is() {
    let dir = Scratch::new("scene-icao-unknown");
    let out = dir.join("never.json");
    let fails = |args: &[&str], code: i32, says: &[&str]| {
        let mut all = vec!["scene"];
        all.extend(args);
        all.extend(["--out", out.to_str().unwrap()]);
        let o = ascent_cli(&all);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(code), "{args:?}: {err}");
        for s in says {
            assert!(err.contains(s), "{args:?}: no `{s}` in {err}");
        }
        assert!(!out.exists(), "{args:?}");
    };
    // One letter too many: the field it was; BTP, KBTP without its K.
    fails(
        &["--icao", "LFBOX"],
        1,
        &[
            "no field `LFBOX`",
            "did you mean",
            "LFBO",
            "--runway LAT,LON",
        ],
    );
    fails(&["--icao", "btp"], 1, &["KBTP"]);
    fails(
        &["--icao", "QXQX"],
        1,
        &["no field `QXQX`", "--runway LAT,LON LAT,LON"],
    );
    fails(&["--icao", "LF-BO"], 1, &["not a field code"]);
    fails(
        &["--icao", "LFBO", "--runway-id", "09/27"],
        1,
        &["LFBO has no runway `09/27`; its runways: 14L/32R, 14R/32L"],
    );
    fails(
        &["--icao", "LFBO", "--runway-id", "14R/32R"],
        1,
        &["its runways"],
    );
    fails(
        &["--icao", "LFBO", "--runway-id", "14R/32L/05"],
        1,
        &["not a runway"],
    );
    // EKFR (Freerslev) is one of the 11 fields the source gives no elevation.
    fails(
        &["--icao", "EKFR"],
        1,
        &["EKFR has no elevation in the runway database: give --elevation-ft"],
    );
    // Usage errors: a designator without a field, a field and coordinates both.
    fails(
        &["--runway-id", "14R", "--elevation-ft", "499", "--name", "X"],
        2,
        &["--icao"],
    );
    fails(
        &["--icao", "LFBO", "--runway", "43.64,1.34", "43.61,1.37"],
        2,
        &["cannot be used with"],
    );
}
