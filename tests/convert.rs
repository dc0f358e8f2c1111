//! Geodetic projection, CSV conversion to 1 Hz scene files, and `ascent convert` / `predict`
//! on CSV input.

use std::path::Path;
use std::process::Command;

use ascent::data::geodetic_csv::convert;
use ascent::geo::{Projection, FT_KM};
use ascent::Scene;

mod common;
use common::Scratch;

#[test]
fn kbtp_runway_ends_land_on_the_x_axis() {
    let p = Projection::new(&Scene::kbtp());
    let a = p.to_scene(40.774548, -79.959237, 1248.0);
    let b = p.to_scene(40.778630, -79.942803, 1248.0);
    assert!(a[0].abs() < 0.001 && a[1].abs() < 0.001, "{a:?}");
    assert!((b[0] - 1.4595).abs() < 0.001 && b[1].abs() < 0.001, "{b:?}");
    assert!((a[2] - 1248.0 * FT_KM).abs() < 1e-12);
    // North of the runway is +y (the left of x, which points east-north-east).
    assert!(p.to_scene(40.79, -79.955, 0.0)[1] > 1.0);
}

const CSV: &str = "lat,extra,id,alt_ft,time_s,lon\n\
40.774548,x,N1,2000,100.5,-79.959237\n\
40.778630,y,N1,3000,104.5,-79.942803\n\
40.778630,y,N1,3000,130.0,-79.942803\n\
40.774548,z,N2,1500,101.0,-79.959237\n";

#[test]
fn csv_is_resampled_to_1_hz_and_long_gaps_split_tracks() {
    let c = convert(CSV, Path::new("t.csv"), &Scene::kbtp()).unwrap();
    // t0 = ceil(100.5) = 101. N1: 101..=104 interpolated (frames 0..=3), then a 25.5 s gap (split),
    // then 130 alone (frame 29). N2: 101 (frame 0).
    let n1: Vec<_> = c.scene.rows.iter().filter(|r| r.id == "N1").collect();
    assert_eq!(
        n1.iter().map(|r| r.frame).collect::<Vec<_>>(),
        [0, 1, 2, 3, 29]
    );
    let w = 0.5 / 4.0; // 101 is 0.5 s into the 4 s leg
    assert!((n1[0].pos[2] - (2000.0 + w * 1000.0) * FT_KM).abs() < 1e-9);
    assert!((n1[0].pos[0] - w * 1.4595).abs() < 0.002);
    assert_eq!(c.splits.len(), 1);
    assert_eq!((c.splits[0].from_s, c.splits[0].to_s), (104.5, 130.0));
    assert_eq!(c.samples, 4);
    assert_eq!(c.scene.rows.iter().filter(|r| r.id == "N2").count(), 1);
}

#[test]
fn bad_csv_names_the_file_and_line() {
    let cases = [
        ("time_s,id,lat,lon\n1,N1,40,-80\n", "a.csv:1:", "alt_ft"),
        (
            "time_s,id,lat,lon,alt_ft\n1,N1,40,-80,1000\n2,N1,forty,-80,1000\n",
            "a.csv:3:",
            "forty",
        ),
        (
            "time_s,id,lat,lon,alt_ft\n1,N1,40,-80\n",
            "a.csv:2:",
            "alt_ft",
        ),
        (
            "time_s,id,lat,lon,alt_ft\n1,N1,40,-80,1\n1,N1,40,-80,2\n",
            "a.csv:3:",
            "two samples",
        ),
        (
            "time_s,id,lat,lon,alt_ft\n1,N1,95,-80,1\n",
            "a.csv:2:",
            "out of range",
        ),
        // 1e16 s: the resampler's one-second step would not move the clock (it ran forever).
        (
            "time_s,id,lat,lon,alt_ft\n1e16,H,40.77,-79.96,2000\n",
            "a.csv:2:",
            "outside ±1e10 s",
        ),
    ];
    for (text, at, what) in cases {
        let err = convert(text, Path::new("a.csv"), &Scene::kbtp())
            .unwrap_err()
            .to_string();
        assert!(err.starts_with(at) && err.contains(what), "{err}");
    }
}

#[test]
fn repeated_samples_are_dropped_and_counted_but_a_conflicting_one_is_refused() {
    // A restarted `watch --record` (or a replay run twice) writes rows it wrote before: the same
    // aircraft, time and place. They add nothing; a different place at the same time is an error.
    let mut once = String::from("time_s,id,lat,lon,alt_ft\n");
    for i in 0..12 {
        once += &format!(
            "{},N7,40.78,{:.5},{}\n",
            100 + 2 * i,
            -79.99 + 0.0011 * i as f64,
            2000 + 10 * i
        );
    }
    let body: String = once.lines().skip(1).map(|l| format!("{l}\n")).collect();
    let twice = format!("{once}{body}");
    let a = convert(&once, Path::new("a.csv"), &Scene::kbtp()).unwrap();
    let b = convert(&twice, Path::new("b.csv"), &Scene::kbtp()).unwrap();
    assert_eq!((a.repeated, b.repeated), (0, 12));
    assert_eq!(b.samples, 24);
    assert_eq!(a.scene.rows, b.scene.rows);
    let conflicting = twice.replacen(
        "\n100,N7,40.78,-79.99000,2000\n",
        "\n100,N7,40.78,-79.99000,2000\n100,N7,40.78,-79.99000,2500\n",
        1,
    );
    let err = convert(&conflicting, Path::new("c.csv"), &Scene::kbtp()).unwrap_err();
    assert!(err.to_string().contains("two samples at time 100"), "{err}");
}

#[test]
fn convert_and_predict_cli_take_a_csv() {
    let dir = Scratch::new("convert");
    // A 60 s straight track east of the field at 90 kt, every 2 s.
    let mut csv = String::from("time_s,id,lat,lon,alt_ft\n");
    for i in 0..30 {
        let t = 2.0 * f64::from(i);
        csv += &format!("{t},N9,40.776,{},2500\n", -79.99 + t * 0.000_55);
    }
    let input = dir.join("track.csv");
    std::fs::write(&input, csv).unwrap();
    let out_txt = dir.join("track.txt");
    let bin = env!("CARGO_BIN_EXE_ascent");
    let out = Command::new(bin)
        .args(["convert", "--out"])
        .arg(&out_txt)
        .arg(&input)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(String::from_utf8_lossy(&out.stderr).contains("30 samples -> 59 rows"));
    let scene = ascent::data::SceneFile::read(&out_txt).unwrap();
    assert_eq!(scene.rows.len(), 59);
    let out = Command::new(bin)
        .args([
            "predict",
            "--weights",
            "tests/fixtures/random-small.safetensors",
            "--backend",
            "cpu",
        ])
        .arg(&input)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["aircraft"][0]["id"], "N9");
}
