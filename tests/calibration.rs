//! `calibration`: the reliability table, the NLL of the closest mode and the fitted temperature
//! on hand-built forecasts whose calibration is known.

use ascent::calibration::Calibration;
use ascent::rng::Rng;

mod common;
use common::Scratch;

/// `n` aircraft, K = 2, one step: the top mode (probability `p`) is the closest with probability
/// `hit`.
fn feed(c: &mut Calibration, n: usize, p: f32, hit: f64, rng: &mut Rng) {
    let mut truth = Vec::new();
    let mut pred = Vec::new();
    let mut probs = Vec::new();
    for _ in 0..n {
        let y = [
            rng.range(-5.0, 5.0),
            rng.range(-5.0, 5.0),
            rng.range(0.3, 1.5),
        ];
        truth.push(y);
        let (near, far) = ([y[0] + 0.1, y[1], y[2]], [y[0] + 2.0, y[1], y[2]]);
        let top_is_closest = rng.uniform() < hit;
        // Mode 0 is the top one.
        pred.push(if top_is_closest { near } else { far });
        pred.push(if top_is_closest { far } else { near });
        probs.extend([p, 1.0 - p]);
    }
    c.add(&truth, &pred, &probs);
}

#[test]
fn calibrated_probabilities_have_a_small_ece_and_a_temperature_near_one() {
    let mut rng = Rng::new(5);
    let mut c = Calibration::new(2, 1);
    for p in [0.55f32, 0.65, 0.75, 0.85, 0.95] {
        feed(&mut c, 4000, p, f64::from(p), &mut rng);
    }
    let r = c.report().unwrap();
    assert_eq!(r.samples, 20_000);
    assert!(r.as_given.ece < 0.015, "ECE {}", r.as_given.ece);
    assert!(
        (0.85..1.2).contains(&r.best.temperature),
        "T {}",
        r.best.temperature
    );
    let b = &r.as_given.bins[7];
    assert_eq!(b.count, 4000);
    assert!(
        (b.mean_p - 0.75).abs() < 1e-6 && (b.hit_rate - 0.75).abs() < 0.03,
        "{b:?}"
    );
    assert!(r.as_given.nll < r.nll_uniform);
}

#[test]
fn overconfident_probabilities_are_found_and_a_temperature_above_one_mends_them() {
    let mut rng = Rng::new(9);
    let mut c = Calibration::new(2, 1);
    // Says 0.9 where the top mode is right 65 % of the time.
    feed(&mut c, 10_000, 0.9, 0.65, &mut rng);
    let r = c.report().unwrap();
    assert!(
        (r.as_given.ece - 0.25).abs() < 0.02,
        "ECE {}",
        r.as_given.ece
    );
    // p^(1/T) / (p^(1/T) + (1-p)^(1/T)) = h, the measured hit rate (about 0.65), at
    // T = ln 9 / ln(h / (1 − h)); the grid finds it within one step (5.5 %).
    let h = r
        .as_given
        .bins
        .iter()
        .find(|b| b.count > 0)
        .unwrap()
        .hit_rate;
    let want = 9f64.ln() / (h / (1.0 - h)).ln();
    assert!(
        (r.best.temperature / want - 1.0).abs() < 0.06,
        "T {} for hit rate {h} (want {want})",
        r.best.temperature
    );
    assert!(r.best.ece < 0.03 && r.best.nll < r.as_given.nll);
}

#[test]
fn probabilities_that_underflow_to_zero_give_a_finite_nll() {
    let mut c = Calibration::new(2, 1);
    let truth = [[0.0, 0.0, 1.0]];
    let pred = [[0.0f32, 0.0, 1.0], [3.0, 0.0, 1.0]];
    c.add(&truth, &pred, &[0.0, 1.0]);
    let r = c.report().unwrap();
    assert!(
        r.as_given.nll.is_finite() && r.as_given.nll > 60.0,
        "{}",
        r.as_given.nll
    );
    assert_eq!(r.as_given.bins[9].hit_rate, 0.0);
    assert!(Calibration::new(5, 12).report().is_none());
}

fn ascent(args: &[&str]) -> std::process::Output {
    std::process::Command::new(env!("CARGO_BIN_EXE_ascent"))
        .args(args)
        .output()
        .unwrap()
}

#[test]
fn eval_reports_the_calibration_of_every_scored_aircraft() {
    let dir = Scratch::new("calib");
    let out = ascent(&[
        "simulate",
        "--out",
        dir.to_str().unwrap(),
        "--hours",
        "0",
        "--test-hours",
        "0.5",
        "--seed",
        "31",
    ]);
    assert!(out.status.success());
    let test = dir.join("test");
    let o = ascent(&[
        "eval",
        "--backend",
        "cpu",
        "--json",
        "--calibration",
        "--stride",
        "5",
        test.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let c = &v["calibration"];
    assert_eq!(c["samples"], v["aircraft"]);
    assert_eq!(c["k"], 5);
    let binned: u64 = c["as_given"]["bins"]
        .as_array()
        .unwrap()
        .iter()
        .map(|b| b["count"].as_u64().unwrap())
        .sum();
    assert_eq!(serde_json::json!(binned), v["aircraft"]);
    let (nll, best) = (
        c["as_given"]["nll"].as_f64().unwrap(),
        c["best"]["nll"].as_f64().unwrap(),
    );
    assert!(
        best <= nll && nll < 5.0f64.ln() + 0.5,
        "NLL {nll}, best {best}"
    );
    let text = ascent(&[
        "eval",
        "--backend",
        "cpu",
        "--calibration",
        "--stride",
        "5",
        test.to_str().unwrap(),
    ]);
    let t = String::from_utf8_lossy(&text.stdout);
    assert!(
        t.contains("NLL of the closest mode") && t.contains("best temperature"),
        "{t}"
    );
    let cv = ascent(&[
        "eval",
        "--baseline",
        "cv",
        "--calibration",
        test.to_str().unwrap(),
    ]);
    assert_eq!(
        cv.status.code(),
        Some(2),
        "a baseline has no probabilities to calibrate"
    );
}
