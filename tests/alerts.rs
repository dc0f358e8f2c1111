//! `ascent eval --alerts` end to end: scripted encounters whose losses and lead times are known
//! exactly, and a replay whose model alerts must be `watch --out-jsonl`'s, alert for alert.

use std::collections::BTreeMap;
use std::path::Path;
use std::time::Duration;

mod common;
use common::ascent_bounded as ascent;

fn json(o: &std::process::Output) -> serde_json::Value {
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    serde_json::from_slice(&o.stdout).unwrap()
}

fn lines(path: &Path) -> Vec<serde_json::Value> {
    std::fs::read_to_string(path)
        .unwrap()
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect()
}

/// `ascent eval --alerts INPUT --backend cpu --json --alert-log LOG EXTRA...`: its JSON and the
/// log's lines.
fn eval_alerts(
    input: &Path,
    log: &Path,
    extra: &[&str],
) -> (serde_json::Value, Vec<serde_json::Value>) {
    let mut args = vec![
        "eval",
        "--alerts",
        input.to_str().unwrap(),
        "--backend",
        "cpu",
        "--json",
        "--alert-log",
        log.to_str().unwrap(),
    ];
    args.extend_from_slice(extra);
    let v = json(&ascent(&args, Duration::from_secs(300)));
    (v, lines(log))
}

/// A scene file (km, 1 Hz, KBTP's frame): a head-on pair, A at x = -6 km and B at +6 km, each
/// at 100 m/s towards the other at 900 m, so that their distance 12 - 0.2 t km falls below
/// 1,500 ft (0.4572 km) after 57.71 s: the loss's onset is second 58. C and D converge as A
/// and B do, 20 km north, but D climbs 1,000 ft from t = 20 to 40 and passes above C: never a
/// loss, so every alert of that pair is a nuisance.
fn scripted() -> String {
    let mut s = String::from("Frame ID x y z\n");
    for t in 0..=200 {
        let tf = f64::from(t);
        let d = 0.1 * tf;
        let climb = 0.3048 * ((tf - 20.0) / 20.0).clamp(0.0, 1.0);
        for (id, x, y, z) in [
            ("A", -6.0 + d, 0.0, 0.9),
            ("B", 6.0 - d, 0.0, 0.9),
            ("C", -6.0 + d, 20.0, 0.9),
            ("D", 6.0 - d, 20.0, 0.9 + climb),
        ] {
            s += &format!("{t} {id} {x:.4} {y:.4} {z:.4}\n");
        }
    }
    s
}

#[test]
fn scripted_encounters_give_their_known_losses_and_lead_times() {
    let d = common::Scratch::new("alerts-scripted");
    let scene = d.join("scripted.txt");
    std::fs::write(&scene, scripted()).unwrap();
    let (v, log) = eval_alerts(&scene, &d.join("alerts.jsonl"), &["--sweep"]);
    let ev = &v["evaluation"];
    assert_eq!(ev["losses"], 1, "{ev}");
    // The operating curves: a straight line looking 20 s ahead cannot warn 30 s ahead, one
    // looking 120 s ahead warns from the first full history; the model's alerts thin out as
    // its threshold rises.
    let curve = ev["curve"].as_array().unwrap();
    let point = |source: &str, within: f64, held: bool| {
        curve
            .iter()
            .find(|p| p["source"] == source && p["rule"]["within_s"] == within && p["held"] == held)
            .unwrap_or_else(|| panic!("no {source} {within} in {curve:?}"))
    };
    assert_eq!(point("straight-line", 20.0, false)["not_warned_30_s"], 1);
    assert_eq!(point("straight-line", 120.0, false)["not_warned_30_s"], 0);
    for held in [false, true] {
        let rates: Vec<f64> = curve
            .iter()
            .filter(|p| {
                p["source"] == "model" && p["rule"]["within_s"] == 60.0 && p["held"] == held
            })
            .map(|p| p["alerted_pair_updates_per_hour"].as_f64().unwrap())
            .collect();
        assert!(rates.len() >= 5, "{rates:?}");
        assert!(rates.windows(2).all(|w| w[0] >= w[1]), "{rates:?}");
    }
    assert_eq!(ev["onsets"][0]["ids"], serde_json::json!(["A", "B"]));
    // Frame 0 is the scene epoch.
    let epoch = 1_780_315_200i64;
    assert_eq!(ev["onsets"][0]["time_s"].as_i64().unwrap() - epoch, 58);
    let system = |name: &str| {
        ev["systems"]
            .as_array()
            .unwrap()
            .iter()
            .find(|s| s["name"] == name)
            .unwrap_or_else(|| panic!("no system {name} in {ev}"))
            .clone()
    };
    let level = |s: &serde_json::Value, l: &str| {
        s["levels"]
            .as_array()
            .unwrap()
            .iter()
            .find(|x| x[0] == l)
            .unwrap()[1]
            .clone()
    };
    // The straight line's forecast is exact here. The first full 11 s history is at t = 10,
    // when the loss is 47.7 s ahead: every alert from 10 on, 48 s ahead. A tier rises on its
    // second update (2 of 4): advisory and caution (within 60 s) at 11, 47 s ahead; a warning
    // (within 30 s) is graded from t = 28 (the loss 29.7 s ahead) and raised at 29: 29 s ahead.
    for name in [
        "straight line 120 s",
        "constant turn 120 s",
        "straight line 60 s",
    ] {
        let s = system(name);
        let leads: Vec<f64> = ["any", "advisory", "caution", "warning"]
            .iter()
            .map(|l| level(&s, l)["lead_s"][0].as_f64().unwrap())
            .collect();
        assert_eq!(leads, vec![48.0, 47.0, 47.0, 29.0], "{name}: {s}");
        let any = level(&s, "any");
        assert_eq!(
            (&any["warned_30_s"], &any["warned_15_s"], &any["missed"]),
            (
                &serde_json::json!(1),
                &serde_json::json!(1),
                &serde_json::json!(0)
            )
        );
        assert_eq!(level(&s, "warning")["not_warned_30_s"], 1, "{name}");
        // C and D: alerted while they converge level, never a loss: nuisance only.
        assert!(
            any["nuisance_pair_updates"].as_u64().unwrap() > 0,
            "{name}: {any}"
        );
    }
    // The log's verdicts: the pair that lost separation has its loss 58 - t s after each
    // alert, the other none.
    assert!(!log.is_empty());
    for l in &log {
        let t = l["time_s"].as_f64().unwrap() - epoch as f64;
        let horizon = if l["system"].as_str().unwrap().ends_with("60 s") {
            60.0
        } else {
            120.0
        };
        if l["ids"] == serde_json::json!(["A", "B"]) {
            let want = (t <= 58.0 && 58.0 - t <= horizon).then_some(58.0 - t);
            // After the onset the pair is inside the volume until they have passed.
            if t <= 58.0 {
                assert_eq!(l["loss_in_s"].as_f64(), want, "{l}");
            }
        } else {
            assert_eq!(l["ids"], serde_json::json!(["C", "D"]), "{l}");
            assert!(l["loss_in_s"].is_null(), "{l}");
        }
    }
}

#[test]
fn eval_alerts_on_a_replay_lists_the_alerts_watch_writes() {
    let d = common::Scratch::new("alerts-watch");
    let sbs = d.join("sim.sbs");
    let o = ascent(
        &[
            "simulate",
            "--sbs",
            sbs.to_str().unwrap(),
            "--hours",
            "1",
            "--seed",
            "5",
        ],
        Duration::from_secs(60),
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let (jsonl, log) = (d.join("watch.jsonl"), d.join("alerts.jsonl"));
    let o = ascent(
        &[
            "watch",
            "--sbs-file",
            sbs.to_str().unwrap(),
            "--speed",
            "max",
            "--backend",
            "cpu",
            "--out-jsonl",
            jsonl.to_str().unwrap(),
        ],
        Duration::from_secs(300),
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let (v, log) = eval_alerts(&sbs, &log, &[]);
    type Key = (i64, String, String);
    let mut watch: BTreeMap<Key, (f64, String)> = BTreeMap::new();
    let records = lines(&jsonl);
    for r in &records {
        let t = (r["time_s"].as_f64().unwrap() * 1e3).round() as i64;
        for a in r["alerts"].as_array().unwrap() {
            let ids = a["ids"].as_array().unwrap();
            let (x, y) = (ids[0].as_str().unwrap(), ids[1].as_str().unwrap());
            let (x, y) = if x <= y { (x, y) } else { (y, x) };
            let k = (t, x.to_string(), y.to_string());
            let prev = watch.insert(
                k,
                (
                    a["probability"].as_f64().unwrap(),
                    a["tier"].as_str().unwrap().to_string(),
                ),
            );
            assert!(prev.is_none(), "a pair alerted twice in one update: {a}");
        }
    }
    let mut eval: BTreeMap<Key, (f64, String)> = BTreeMap::new();
    for l in log
        .iter()
        .filter(|l| l["system"] == "model" && l["listed"] == true)
    {
        let t = (l["time_s"].as_f64().unwrap() * 1e3).round() as i64;
        let ids = l["ids"].as_array().unwrap();
        let k = (
            t,
            ids[0].as_str().unwrap().to_string(),
            ids[1].as_str().unwrap().to_string(),
        );
        let prev = eval.insert(
            k,
            (
                l["probability"].as_f64().unwrap(),
                l["tier"].as_str().unwrap().to_string(),
            ),
        );
        assert!(prev.is_none(), "a pair logged twice in one update: {l}");
    }
    assert!(
        watch.len() >= 50,
        "the simulated hour should raise alerts ({} alerted pair-updates)",
        watch.len()
    );
    // The first few differences, not two maps of thousands of entries.
    let keys: std::collections::BTreeSet<&Key> = watch.keys().chain(eval.keys()).collect();
    let differ: Vec<_> = keys
        .into_iter()
        .filter(|k| watch.get(*k) != eval.get(*k))
        .take(5)
        .map(|k| (k, watch.get(k), eval.get(k)))
        .collect();
    assert!(
        differ.is_empty(),
        "eval --alerts and watch part (key, watch, eval): {differ:?}"
    );
    let ev = &v["evaluation"];
    assert_eq!(ev["updates"].as_u64().unwrap() as usize, records.len());
    // The reliability of the alert probabilities is over every judged alert listed.
    let judged = log
        .iter()
        .filter(|l| l["system"] == "model" && l["listed"] == true && l["judged"] == true)
        .count();
    let rel = &ev["reliability"];
    assert_eq!(rel["samples"].as_u64().unwrap() as usize, judged, "{rel}");
    let binned: u64 = rel["bins"]
        .as_array()
        .unwrap()
        .iter()
        .map(|b| b["count"].as_u64().unwrap())
        .sum();
    assert_eq!(binned as usize, judged);
    assert!(
        rel["ece"]
            .as_f64()
            .is_some_and(|e| (0.0..=1.0).contains(&e)),
        "{rel}"
    );
    let model = &ev["systems"][0];
    assert_eq!(model["name"], "model");
    assert_eq!(
        model["levels"][0][1]["alerted_pair_updates"]
            .as_u64()
            .unwrap() as usize,
        watch.len()
    );
}

#[test]
fn eval_alerts_refuses_what_it_cannot_score() {
    let d = common::Scratch::new("alerts-refused");
    let snap = d.join("aircraft.json");
    std::fs::write(
        &snap,
        r#"{"now": 1780315200, "aircraft": [{"hex": "a00001", "lat": 40.8, "lon": -80.0, "alt_baro": 2500}]}"#,
    )
    .unwrap();
    let o = ascent(
        &["eval", "--alerts", snap.to_str().unwrap()],
        Duration::from_secs(60),
    );
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("one moment"), "{err}");
    let scene = d.join("s.txt");
    std::fs::write(&scene, scripted()).unwrap();
    for bad in [
        ["--every", "0"],
        ["--sep-horizontal-ft", "-5"],
        // Shorter than the model's 10 s forecast step: it would read no probability at all.
        ["--alert-within-s", "5"],
        ["--warning-within-s", "5"],
    ] {
        let mut args = vec!["eval", "--alerts", scene.to_str().unwrap()];
        args.extend(bad);
        let o = ascent(&args, Duration::from_secs(60));
        assert!(!o.status.success(), "{bad:?} accepted");
    }
    // The log may not overwrite the recording.
    let o = ascent(
        &[
            "eval",
            "--alerts",
            scene.to_str().unwrap(),
            "--alert-log",
            scene.to_str().unwrap(),
        ],
        Duration::from_secs(60),
    );
    assert!(!o.status.success());
    assert_eq!(std::fs::read_to_string(&scene).unwrap(), scripted());
}

/// Two aircraft parked beside each other at a neighbouring field, their positions without a
/// surface flag (a scene file has none) and their altitude below the field's (-200 ft, as a
/// pressure altitude reads under a high QNH), and the head-on pair of [`scripted`] above: the
/// parked pair is never paired, not in the truth's losses nor in any system's alerts.
#[test]
fn parked_aircraft_without_surface_flags_are_never_paired() {
    let d = common::Scratch::new("alerts-parked");
    let mut s = scripted();
    for t in 0..=200 {
        // A few metres of position noise, as a parked transponder reports.
        let j = 0.003 * f64::from((t * 7) % 5) - 0.006;
        // Named to sort before the flying ones: the probe's indices over the airborne aircraft
        // must be carried back to the update's.
        s += &format!("{t} 0P1 {:.4} 3.0000 -0.0610\n", 4.0 + j);
        s += &format!("{t} 0P2 {:.4} 3.0100 -0.0610\n", 4.01 - j);
        // A third taxis past them at 15 kt.
        s += &format!(
            "{t} 0P3 {:.4} 3.0300 -0.0610\n",
            3.5 + 0.0077 * f64::from(t)
        );
    }
    let scene = d.join("parked.txt");
    std::fs::write(&scene, s).unwrap();
    let (v, log) = eval_alerts(&scene, &d.join("alerts.jsonl"), &[]);
    let ev = &v["evaluation"];
    assert_eq!(ev["losses"], 1, "only the head-on pair's: {ev}");
    assert_eq!(ev["inside_at_first_sight"], 0, "{ev}");
    assert_eq!(
        ev["aircraft_forecast"], 7,
        "parked aircraft are still forecast"
    );
    for l in &log {
        let ids = l["ids"].as_array().unwrap();
        assert!(
            !ids.iter().any(|i| i.as_str().unwrap().starts_with("0P")),
            "a parked aircraft alerted: {l}"
        );
    }
}

/// A scene file whose frames leave a gap of 10^9 s (a day apart would do): the replay
/// re-anchors after it, as `watch --sbs-file` does, instead of stepping through it a second at
/// a time; the hours are those of the updates.
#[test]
fn a_gap_in_a_recording_is_jumped_not_stepped_through() {
    let d = common::Scratch::new("alerts-gap");
    let mut s = String::from("Frame ID x y z\n");
    for base in [0i64, 1_000_000_000] {
        for t in 0..40 {
            s += &format!("{} A {:.4} 0.0 0.9\n", base + t, 0.06 * t as f64);
        }
    }
    let scene = d.join("gap.txt");
    std::fs::write(&scene, s).unwrap();
    let (v, _) = eval_alerts(&scene, &d.join("alerts.jsonl"), &[]);
    let ev = &v["evaluation"];
    let updates = ev["updates"].as_u64().unwrap();
    assert!((70..=90).contains(&updates), "{updates} updates: {ev}");
    assert!(ev["hours"].as_f64().unwrap() < 0.03, "{ev}");
}
