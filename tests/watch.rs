//! `ascent watch` end to end: a replayed SBS-1 log with a known conflict, a simulated log, a TCP
//! receiver that restarts, and a polled aircraft.json. Bounded in time; servers on 127.0.0.1.

use std::io::Write;
use std::net::TcpListener;
use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use ascent::data::time;
use ascent::geo::Projection;
use ascent::Scene;

fn dir(name: &str) -> common::Scratch {
    common::Scratch::new(&format!("watch-{name}"))
}

mod common;
use common::ascent_bounded as ascent;

fn records(path: &Path) -> Vec<serde_json::Value> {
    std::fs::read_to_string(path)
        .unwrap()
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect()
}

/// A MSG 3 line for `hex` at `t` (seconds since the epoch) at scene point `p` (km).
fn msg3(hex: &str, t: f64, p: [f64; 3]) -> String {
    let (lat, lon, alt) = Projection::new(&Scene::kbtp()).to_geodetic(p);
    let (d, h) = time::format(t);
    format!("MSG,3,1,1,{hex},1,{d},{h},{d},{h},,{alt:.0},,,{lat:.6},{lon:.6},,,0,0,0,0\n")
}

fn msg1(hex: &str, t: f64, callsign: &str) -> String {
    let (d, h) = time::format(t);
    format!("MSG,1,1,1,{hex},1,{d},{h},{d},{h},{callsign},,,,,,,,,,,0\n")
}

const T0: f64 = 1_797_360_000.0;

/// `ascent watch --sbs-file LOG --speed max --backend cpu --out-jsonl JSONL`, within 60 s.
fn replay(log: &Path, jsonl: &Path) -> std::process::Output {
    ascent(
        &[
            "watch",
            "--sbs-file",
            log.to_str().unwrap(),
            "--speed",
            "max",
            "--backend",
            "cpu",
            "--out-jsonl",
            jsonl.to_str().unwrap(),
        ],
        Duration::from_secs(60),
    )
}

/// Two aircraft head-on at the same altitude, 5 km apart and closing at 100 m/s, a third far
/// off, and three garbage lines.
fn head_on_log() -> String {
    let mut s = String::new();
    for k in 0..30 {
        let t = T0 + k as f64 + 0.25;
        s += &msg3("A00001", t, [-2.5 + 0.05 * k as f64, 1.0, 0.9]);
        s += &msg3("A00002", t + 0.1, [2.5 - 0.05 * k as f64, 1.0, 0.9]);
        s += &msg3("A00003", t + 0.2, [8.0, -6.0 + 0.04 * k as f64, 1.5]);
        if k % 5 == 0 {
            s += &msg1("A00001", t, "N1AB");
        }
        if k % 10 == 3 {
            s += "MSG,3,garbage\n";
        }
    }
    s
}

#[test]
fn replay_finds_the_head_on_conflict_and_counts_garbage() {
    let d = dir("replay");
    let log = d.join("head-on.sbs");
    std::fs::write(&log, head_on_log()).unwrap();
    let (jsonl, geojson) = (d.join("out.jsonl"), d.join("map.geojson"));
    let o = ascent(
        &[
            "watch",
            "--sbs-file",
            log.to_str().unwrap(),
            "--speed",
            "max",
            "--backend",
            "cpu",
            "--out-jsonl",
            jsonl.to_str().unwrap(),
            "--out-geojson",
            geojson.to_str().unwrap(),
        ],
        Duration::from_secs(60),
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let recs = records(&jsonl);
    assert_eq!(recs.len(), 30, "one update per second of log");
    let last = recs.last().unwrap();
    assert_eq!(last["status"]["feed"]["malformed"], 3, "{}", last["status"]);
    assert_eq!(last["status"]["tracked"], 3);
    // Every stage of the update, in ms, and `update` is the sum from `track` to `write`.
    let ms = &last["status"]["latency_ms"];
    let stage = |k: &str| {
        ms[k]
            .as_f64()
            .filter(|v| v.is_finite() && *v >= 0.0)
            .unwrap_or_else(|| panic!("latency_ms.{k} in {ms}"))
    };
    let parts = ["track", "histories", "forward", "probe", "write"].map(stage);
    stage("ingest");
    assert!(
        (stage("update") - parts.iter().sum::<f64>()).abs() < 1e-9,
        "{ms}"
    );
    // Full 11 s histories from the 11th second on.
    assert_eq!(recs[5]["aircraft"].as_array().unwrap().len(), 0);
    assert_eq!(last["aircraft"].as_array().unwrap().len(), 3);
    let a1 = last["aircraft"]
        .as_array()
        .unwrap()
        .iter()
        .find(|a| a["id"] == "a00001")
        .unwrap();
    assert_eq!(a1["callsign"], "N1AB");
    assert_eq!(a1["modes"].as_array().unwrap().len(), 5);
    let alerts = last["alerts"].as_array().unwrap();
    assert_eq!(alerts.len(), 1, "{alerts:?}");
    let al = &alerts[0];
    assert_eq!(al["ids"], serde_json::json!(["a00001", "a00002"]));
    assert!(al["probability"].as_f64().unwrap() > 0.5, "{al}");
    // At the last update they are 2.1 km apart closing at 0.1 km/s: below 1500 ft (0.457 km)
    // in about 16 s; the forecast may bend, so allow a margin.
    let t = al["first_loss_s"].as_f64().unwrap();
    assert!((5.0..40.0).contains(&t), "{al}");
    // Graded with hysteresis: by the last update the pair has alerted on every update for a
    // while, more than 50 % within 30 s: a warning.
    assert_eq!(al["tier"], "warning", "{al}");
    let first = recs
        .iter()
        .position(|r| !r["alerts"].as_array().unwrap().is_empty())
        .unwrap();
    assert_eq!(
        recs[first]["alerts"][0]["tier"], "none",
        "one update's alert raises no tier"
    );
    for r in &recs {
        for a in r["aircraft"].as_array().unwrap() {
            for m in a["modes"].as_array().unwrap() {
                let finite = m["points"]
                    .as_array()
                    .unwrap()
                    .iter()
                    .flat_map(|p| p.as_array().unwrap())
                    .all(|v| v.as_f64().is_some_and(f64::is_finite));
                assert!(finite, "a non-finite value (JSON null) in {m}");
            }
        }
    }
    let map: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&geojson).unwrap()).unwrap();
    let kinds: Vec<&str> = map["features"]
        .as_array()
        .unwrap()
        .iter()
        .map(|f| f["properties"]["kind"].as_str().unwrap())
        .collect();
    assert_eq!(kinds.iter().filter(|k| **k == "track").count(), 3);
    assert_eq!(kinds.iter().filter(|k| **k == "forecast").count(), 15);
    assert_eq!(kinds.iter().filter(|k| **k == "alert").count(), 1);
}

#[test]
fn a_simulated_log_replays_with_aircraft_predicted() {
    let d = dir("sim");
    let log = d.join("sim.sbs");
    let o = ascent(
        &[
            "simulate",
            "--sbs",
            log.to_str().unwrap(),
            "--hours",
            "0.3",
            "--seed",
            "5",
            "--max-aircraft",
            "16",
        ],
        Duration::from_secs(60),
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let jsonl = d.join("out.jsonl");
    let o = ascent(
        &[
            "watch",
            "--sbs-file",
            log.to_str().unwrap(),
            "--speed",
            "max",
            "--backend",
            "cpu",
            "--every",
            "5",
            "--out-jsonl",
            jsonl.to_str().unwrap(),
        ],
        Duration::from_secs(120),
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let recs = records(&jsonl);
    let predicted: usize = recs
        .iter()
        .map(|r| r["aircraft"].as_array().unwrap().len())
        .sum();
    assert!(
        predicted > 20,
        "{predicted} forecasts in {} updates",
        recs.len()
    );
    let last = &recs.last().unwrap()["status"];
    assert!(
        last["feed"]["malformed"].as_u64().unwrap() > 0,
        "the log holds garbage"
    );
    for r in &recs {
        for a in r["aircraft"].as_array().unwrap() {
            let p: f64 = a["modes"]
                .as_array()
                .unwrap()
                .iter()
                .map(|m| m["probability"].as_f64().unwrap())
                .sum();
            assert!((p - 1.0).abs() < 1e-3, "{a}");
        }
    }
}

/// A receiver on 127.0.0.1 that sends a straight flight with current timestamps, drops the
/// connection after `drop_after` lines, and accepts again.
fn serve_sbs(listener: TcpListener, drop_after: usize, stop: Duration) {
    let start = Instant::now();
    let mut k = 0usize;
    listener.set_nonblocking(true).unwrap();
    while start.elapsed() < stop {
        let Ok((mut conn, _)) = listener.accept() else {
            std::thread::sleep(Duration::from_millis(20));
            continue;
        };
        conn.set_nonblocking(false).unwrap();
        let mut sent = 0;
        while start.elapsed() < stop && sent < drop_after {
            let now = time_now();
            let line = msg3("A0BEEF", now, [-2.0 + 0.05 * k as f64, 0.5, 0.8]);
            if conn.write_all(line.as_bytes()).is_err() {
                break;
            }
            k += 1;
            sent += 1;
            std::thread::sleep(Duration::from_millis(500));
        }
    }
}

fn time_now() -> f64 {
    ascent::live::feed::wall_s()
}

#[test]
fn a_tcp_receiver_that_restarts_is_reconnected_and_tracked() {
    let listener = TcpListener::bind("127.0.0.1:0").unwrap();
    let addr = listener.local_addr().unwrap().to_string();
    let server = std::thread::spawn(move || serve_sbs(listener, 12, Duration::from_secs(30)));
    let d = dir("tcp");
    let jsonl = d.join("out.jsonl");
    let o = ascent(
        &[
            "watch",
            "--sbs",
            &addr,
            "--backend",
            "cpu",
            "--updates",
            "16",
            "--out-jsonl",
            jsonl.to_str().unwrap(),
        ],
        Duration::from_secs(40),
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let recs = records(&jsonl);
    assert_eq!(recs.len(), 16);
    let last = &recs.last().unwrap()["status"];
    assert!(last["feed"]["reconnects"].as_u64().unwrap() >= 1, "{last}");
    let predicted = recs
        .iter()
        .filter(|r| !r["aircraft"].as_array().unwrap().is_empty())
        .count();
    assert!(
        predicted >= 2,
        "the aircraft is predicted once its history is full: {last}"
    );
    server.join().unwrap();
}

#[test]
fn a_polled_aircraft_json_survives_missing_and_half_written_files() {
    let d = dir("json");
    let file = d.join("aircraft.json");
    let path = file.clone();
    let writer = std::thread::spawn(move || {
        let start = Instant::now();
        let mut k = 0;
        while start.elapsed() < Duration::from_secs(17) {
            let now = time_now();
            let p = Projection::new(&Scene::kbtp()).to_geodetic([-2.0 + 0.05 * k as f64, 0.5, 0.8]);
            // Half-written for 3 s, so a 1 Hz poll meets it even on a loaded machine.
            let text = if (6..12).contains(&k) {
                "{\"now\": 17".to_string() // half-written
            } else {
                format!(
                    "{{\"now\":{now},\"aircraft\":[{{\"hex\":\"a0beef\",\"flight\":\"N9Z\",\"lat\":{},\"lon\":{},\"altitude\":{:.0},\"seen_pos\":0.1}}]}}",
                    p.0, p.1, p.2
                )
            };
            let tmp = path.with_extension("tmp");
            std::fs::write(&tmp, text).unwrap();
            std::fs::rename(&tmp, &path).unwrap();
            k += 1;
            std::thread::sleep(Duration::from_millis(500));
        }
    });
    // Start before the file exists: a missing file is retried.
    let jsonl = d.join("out.jsonl");
    let o = ascent(
        &[
            "watch",
            "--aircraft-json",
            file.to_str().unwrap(),
            "--backend",
            "cpu",
            "--updates",
            "15",
            "--out-jsonl",
            jsonl.to_str().unwrap(),
        ],
        Duration::from_secs(40),
    );
    writer.join().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let recs = records(&jsonl);
    let last = recs.last().unwrap();
    assert_eq!(last["aircraft"][0]["callsign"], "N9Z", "{last}");
    let feed = &last["status"]["feed"];
    assert!(feed["malformed"].as_u64().unwrap() >= 1, "{feed}");
}

#[test]
fn bad_watch_flags_are_refused() {
    for args in [
        &["watch", "--sbs-file", "x", "--every", "0"][..],
        &["watch", "--sbs-file", "x", "--speed", "-3"],
        &["watch", "--sbs-file", "x", "--sbs-timezone", "Mars"],
        &["watch", "--sbs-file", "x", "--alert-threshold", "2"],
        &["watch", "--sbs-file", "x", "--radius-km", "1e9"],
        &["watch", "--sbs-file", "/nonexistent/log.sbs"],
        // Addresses without a port, with one out of range, without a host: refused at start
        // (they used to be retried forever, past this test's time limit).
        &["watch", "--sbs", "127.0.0.1"],
        &["watch", "--sbs", "127.0.0.1:99999"],
        &["watch", "--sbs", "127.0.0.1:0"],
        &["watch", "--sbs", ":30003"],
        &["watch", "--sbs", "::1:30003"],
    ] {
        let o = ascent(args, Duration::from_secs(20));
        assert_eq!(
            o.status.code(),
            Some(1),
            "{args:?}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
    }
    let o = ascent(&["watch"], Duration::from_secs(20));
    assert_eq!(o.status.code(), Some(2), "an input is required");
}

/// Outputs never touch inputs or each other, and appear only once the run has started: an
/// `--out-jsonl` naming the log used to truncate the recording, an `--out-geojson` naming the
/// aircraft.json input replaced the receiver's file, one path for both outputs wrote to a deleted
/// inode, and an empty log left an empty `--out-jsonl` behind.
#[test]
fn outputs_that_would_touch_an_input_or_each_other_are_refused_before_anything_is_opened() {
    let d = dir("outputs");
    let log = d.join("head-on.sbs");
    std::fs::write(&log, head_on_log()).unwrap();
    let json = d.join("aircraft.json");
    std::fs::write(&json, r#"{"now": 1797360924.0, "aircraft": []}"#).unwrap();
    let (log_s, json_s) = (log.to_str().unwrap(), json.to_str().unwrap());
    // The same files by other names: through `..` and through a symlink.
    let log_dotted = format!(
        "{}/../{}/head-on.sbs",
        d.display(),
        d.file_name().unwrap().to_str().unwrap()
    );
    let link = d.join("link.json");
    std::os::unix::fs::symlink(&json, &link).unwrap();
    let x = d.join("x.out");
    let x_s = x.to_str().unwrap();
    for (args, words) in [
        (
            vec!["--sbs-file", log_s, "--out-jsonl", log_s],
            "--out-jsonl names the same file as the input --sbs-file",
        ),
        (
            vec!["--sbs-file", log_s, "--out-jsonl", &log_dotted],
            "--out-jsonl names the same file as the input --sbs-file",
        ),
        (
            vec![
                "--aircraft-json",
                json_s,
                "--out-geojson",
                link.to_str().unwrap(),
            ],
            "--out-geojson names the same file as the input --aircraft-json",
        ),
        (
            vec![
                "--sbs-file",
                log_s,
                "--out-jsonl",
                x_s,
                "--out-geojson",
                x_s,
            ],
            "--out-geojson names the same file as the output --out-jsonl",
        ),
    ] {
        let mut full = vec![
            "watch",
            "--backend",
            "cpu",
            "--speed",
            "max",
            "--updates",
            "2",
        ];
        full.extend(&args);
        let o = ascent(&full, Duration::from_secs(30));
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(1), "{args:?}: {err}");
        assert!(err.contains(words), "{args:?}: {err}");
        assert!(!x.exists(), "{args:?}: an output was created");
    }
    assert_eq!(
        std::fs::read_to_string(&log).unwrap(),
        head_on_log(),
        "the log is untouched"
    );
    assert!(std::fs::read_to_string(&json)
        .unwrap()
        .contains("1797360924"));
    // A start-up error leaves no output behind.
    let empty = d.join("empty.sbs");
    std::fs::write(&empty, "").unwrap();
    let o = ascent(
        &[
            "watch",
            "--backend",
            "cpu",
            "--sbs-file",
            empty.to_str().unwrap(),
            "--out-jsonl",
            x_s,
        ],
        Duration::from_secs(30),
    );
    assert_eq!(
        o.status.code(),
        Some(1),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    assert!(!x.exists(), "an empty log left {x_s} behind");
}

/// Live reports dated far from the update clock are counted and never tracked: an aircraft.json
/// whose `now` is three years ahead used to pin tracker slots forever, one two hours ahead (a
/// receiver on local time) filled the tracker with tracks that said "history too short" and
/// never expired. The offset of a receiver that is off as a whole is named, with the fix.
#[test]
fn live_reports_dated_far_from_the_update_clock_are_not_tracked_and_the_offset_is_named() {
    let d = dir("clock");
    for (name, ahead_s, words) in [
        ("years", 3.0 * 365.0 * 86_400.0, "h) off the update clock"),
        ("local", 7200.0, "--sbs-timezone +02:00"),
    ] {
        let file = d.join(format!("{name}.json"));
        let now = time_now() + ahead_s;
        let aircraft: Vec<String> = (0..25)
            .map(|k| {
                let p = Projection::new(&Scene::kbtp()).to_geodetic([0.2 * k as f64, 0.5, 0.8]);
                format!(
                    "{{\"hex\":\"a0{k:04x}\",\"lat\":{},\"lon\":{},\"altitude\":{:.0},\"seen_pos\":0.1}}",
                    p.0, p.1, p.2
                )
            })
            .collect();
        std::fs::write(
            &file,
            format!("{{\"now\":{now},\"aircraft\":[{}]}}", aircraft.join(",")),
        )
        .unwrap();
        let jsonl = d.join(format!("{name}.jsonl"));
        let o = ascent(
            &[
                "watch",
                "--aircraft-json",
                file.to_str().unwrap(),
                "--backend",
                "cpu",
                "--updates",
                "2",
                "--every",
                "0.5",
                "--out-jsonl",
                jsonl.to_str().unwrap(),
            ],
            Duration::from_secs(40),
        );
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(o.status.success(), "{name}: {err}");
        assert!(err.contains(words), "{name}: {err}");
        let last = records(&jsonl).pop().unwrap();
        let st = &last["status"];
        assert_eq!(st["tracked"], 0, "{name}: {st}");
        assert!(st["clock"]["ahead"].as_u64().unwrap() >= 25, "{name}: {st}");
        let off = st["clock"]["receiver_offset_s"].as_f64().unwrap();
        assert!((off - ahead_s).abs() < 30.0, "{name}: {st}");
    }
}

/// A replayed log whose clock jumps (a line dated 2199 after 30 s of 2026, a second recording an
/// hour earlier joined on) is re-anchored at the jump, said on stderr and counted in the status:
/// it used to step one update a second towards 2199 (75,000 empty updates a second until the
/// disk filled), or swallow the earlier hour in one update without a word.
#[test]
fn a_replay_whose_clock_jumps_re_anchors_and_says_so() {
    let d = dir("jumps");
    let t2199 = 7_258_118_400.0; // 2200/01/01 00:00:00 UTC less a day: within the parser's range
    let earlier = head_on_log()
        .lines()
        .map(|l| {
            // The same 30 s, an hour earlier: rewrite the two date-time pairs of each MSG line.
            let f: Vec<&str> = l.split(',').collect();
            if f.len() < 10 || f[0] != "MSG" {
                return format!("{l}\n");
            }
            let t = time::parse(f[6], f[7], 0.0).unwrap() - 3600.0;
            let (dd, hh) = time::format(t);
            let mut g: Vec<String> = f.iter().map(|s| s.to_string()).collect();
            (g[6], g[7], g[8], g[9]) = (dd.clone(), hh.clone(), dd, hh);
            g.join(",") + "\n"
        })
        .collect::<String>();
    let cases = [
        (
            "future",
            head_on_log() + &msg3("A00009", t2199 - 86_400.0, [0.0, 0.0, 1.0]),
            2,
        ),
        ("joined", head_on_log() + &earlier, 2),
    ];
    for (name, text, min_parts) in cases {
        let log = d.join(format!("{name}.sbs"));
        std::fs::write(&log, &text).unwrap();
        let jsonl = d.join(format!("{name}.jsonl"));
        let o = replay(&log, &jsonl);
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(o.status.success(), "{name}: {err}");
        assert!(
            err.contains("jumps") && err.contains("re-anchors"),
            "{name}: {err}"
        );
        let recs = records(&jsonl);
        // Thirty updates of the first part, then the rest from the jump on: never the gap.
        assert!(recs.len() < 70, "{name}: {} updates", recs.len());
        let last = recs.last().unwrap();
        assert_eq!(
            last["status"]["feed"]["jumps"], 1,
            "{name}: {}",
            last["status"]
        );
        let times: Vec<f64> = recs.iter().map(|r| r["time_s"].as_f64().unwrap()).collect();
        let parts = 1 + times
            .windows(2)
            .filter(|w| (w[1] - w[0]).abs() > 600.0)
            .count();
        assert!(parts >= min_parts, "{name}: {times:?}");
    }
}

/// A replay speed or an update count out of bounds is a usage error, never a panic: `--speed
/// 1e-20` once reached a seconds-to-Duration conversion that panicked, `--updates 0` ran one.
#[test]
fn a_speed_or_update_count_out_of_bounds_is_refused_not_a_panic() {
    let d = dir("bounds");
    let log = d.join("head-on.sbs");
    std::fs::write(&log, head_on_log()).unwrap();
    let log = log.to_str().unwrap();
    for speed in ["1e-20", "0.001", "1e7", "nan", "inf", "0"] {
        let o = ascent(
            &[
                "watch",
                "--sbs-file",
                log,
                "--speed",
                speed,
                "--updates",
                "3",
                "--backend",
                "cpu",
            ],
            Duration::from_secs(30),
        );
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(1), "--speed {speed}: {err}");
        assert!(
            err.contains("--speed") && err.contains("0.01") && !err.contains("panicked"),
            "--speed {speed}: {err}"
        );
    }
    let o = ascent(
        &["watch", "--sbs-file", log, "--updates", "0"],
        Duration::from_secs(20),
    );
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "--updates 0: {err}");
    assert!(err.contains("--updates"), "{err}");
}

/// The shared track reader: `predict`, `convert` and `eval` take the same SBS-1 log that `watch`
/// replays, and an aircraft.json converts.
#[test]
fn predict_convert_and_eval_read_sbs_logs_and_aircraft_json() {
    let d = dir("reader");
    let log = d.join("head-on.sbs");
    std::fs::write(&log, head_on_log()).unwrap();
    let o = ascent(
        &["predict", "--backend", "cpu", log.to_str().unwrap()],
        Duration::from_secs(30),
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["aircraft"].as_array().unwrap().len(), 3, "{v}");
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("3 malformed lines left out"), "{err}");
    let o = ascent(&["convert", log.to_str().unwrap()], Duration::from_secs(30));
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(text.lines().count() >= 3 * 29, "{text}");
    assert!(text.lines().all(|l| l.split_whitespace().count() == 7));
    let o = ascent(
        &[
            "eval",
            "--baseline",
            "cv",
            "--fut-len",
            "1",
            "--fut-step",
            "5",
            "--json",
            log.to_str().unwrap(),
        ],
        Duration::from_secs(30),
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    // Straight flights: constant velocity is right to the resampling's rounding.
    assert!(v["min_fde_km"].as_f64().unwrap() < 0.01, "{v}");
    let json = d.join("aircraft.json");
    std::fs::write(&json, r#"{"now":1797360000,"aircraft":[{"hex":"a1b2c3","lat":40.78,"lon":-79.95,"altitude":2500,"seen_pos":0}]}"#).unwrap();
    let o = ascent(
        &["convert", json.to_str().unwrap()],
        Duration::from_secs(30),
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(String::from_utf8_lossy(&o.stdout).contains(" a1b2c3 "));
}

/// A log whose last line has no newline loses nothing: its last report is read too.
#[test]
fn a_last_line_without_its_newline_is_read() {
    let d = dir("no-newline");
    let mut counts = Vec::new();
    for (name, text) in [
        ("with.sbs", head_on_log()),
        ("without.sbs", head_on_log().trim_end().to_string()),
    ] {
        let log = d.join(name);
        std::fs::write(&log, text).unwrap();
        let jsonl = d.join(format!("{name}.jsonl"));
        let o = replay(&log, &jsonl);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let last = records(&jsonl).pop().unwrap();
        counts.push((
            last["status"]["feed"]["messages"].clone(),
            last["status"]["tracker"]["reports"].clone(),
        ));
    }
    assert_eq!(counts[0], counts[1]);
}

/// Peak resident memory of a running process, kB (`VmHWM`), or 0 once it is gone.
fn peak_kb(pid: u32) -> u64 {
    std::fs::read_to_string(format!("/proc/{pid}/status"))
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with("VmHWM:"))
                .and_then(|l| l.split_whitespace().nth(1)?.parse().ok())
        })
        .unwrap_or(0)
}

#[test]
fn a_receiver_flooding_the_socket_costs_time_not_memory() {
    // 100 aircraft, the same lines over and over as fast as loopback takes them, for 5 s
    // updates: the reports used to be buffered for the whole update (about a million of them, a
    // few hundred MB); they are tracked as they are read.
    let listener = TcpListener::bind("127.0.0.1:0").unwrap();
    let addr = listener.local_addr().unwrap().to_string();
    let stop = Duration::from_secs(25);
    let server = std::thread::spawn(move || {
        listener.set_nonblocking(true).unwrap();
        let start = Instant::now();
        let mut sent = 0u64;
        while start.elapsed() < stop {
            let Ok((mut conn, _)) = listener.accept() else {
                std::thread::sleep(Duration::from_millis(20));
                continue;
            };
            conn.set_nonblocking(false).unwrap();
            let mut chunk = String::new();
            let now = time_now();
            for i in 0..100 {
                let hex = format!("B{i:05X}");
                chunk += &msg3(&hex, now, [0.1 * i as f64, 1.0, 0.9]);
            }
            let chunk = chunk.repeat(100);
            while start.elapsed() < stop && conn.write_all(chunk.as_bytes()).is_ok() {
                sent += chunk.len() as u64;
            }
        }
        sent
    });
    let mut child = Command::new(env!("CARGO_BIN_EXE_ascent"))
        .args([
            "watch",
            "--sbs",
            &addr,
            "--backend",
            "cpu",
            "--every",
            "5",
            "--updates",
            "3",
        ])
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let (start, mut peak) = (Instant::now(), 0);
    while child.try_wait().unwrap().is_none() {
        assert!(
            start.elapsed() < Duration::from_secs(40),
            "watch ran over 40 s"
        );
        peak = peak.max(peak_kb(child.id()));
        std::thread::sleep(Duration::from_millis(50));
    }
    let o = child.wait_with_output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let sent = server.join().unwrap();
    let stderr = String::from_utf8_lossy(&o.stderr);
    let messages: u64 = stderr
        .lines()
        .find_map(|l| {
            l.strip_prefix("watch: 3 updates, ")?
                .split(' ')
                .next()?
                .parse()
                .ok()
        })
        .unwrap_or_else(|| panic!("no summary in {stderr}"));
    eprintln!("flood: {messages} lines read, {sent} bytes sent, peak {peak} kB");
    assert!(
        messages > 500_000,
        "the flood must be heavy to mean anything: {messages} lines read, {sent} bytes sent"
    );
    assert!(
        peak > 0 && peak < 150_000,
        "peak resident memory {peak} kB while reading {messages} lines"
    );
}

/// Two aircraft on one address (a duplicated transponder code, or a spoofer copying a real
/// one): one flies head-on at a00011, the other 9 km away, each reporting once a second.
/// Tracked as one aircraft its history would zigzag between them and its forecast point
/// anywhere; it is never forecast or alerted, is counted, and is named in the status.
#[test]
fn an_address_reporting_two_places_at_once_is_neither_forecast_nor_alerted() {
    let d = dir("two-places");
    let log = d.join("two-places.sbs");
    let mut s = String::new();
    for k in 0..40 {
        let t = T0 + k as f64 + 0.2;
        let x = -2.5 + 0.05 * k as f64;
        s += &msg3("A0DEAD", t, [x, 1.0, 0.9]);
        s += &msg3("A00011", t + 0.1, [2.5 - 0.05 * k as f64, 1.0, 0.9]);
        s += &msg3("A0DEAD", t + 0.5, [x + 9.0, -3.0, 0.9]);
        // A real pair elsewhere still alerts.
        s += &msg3("A00021", t + 0.3, [-2.5 + 0.05 * k as f64, -8.0, 1.2]);
        s += &msg3("A00022", t + 0.4, [2.5 - 0.05 * k as f64, -8.0, 1.2]);
    }
    std::fs::write(&log, s).unwrap();
    let jsonl = d.join("out.jsonl");
    let o = replay(&log, &jsonl);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let recs = records(&jsonl);
    let mut real_alerts = 0;
    for r in &recs {
        for a in r["aircraft"].as_array().unwrap() {
            assert_ne!(a["id"], "a0dead", "forecast at t = {}", r["time_s"]);
        }
        for al in r["alerts"].as_array().unwrap() {
            assert!(
                !al["ids"].as_array().unwrap().contains(&"a0dead".into()),
                "{al}"
            );
            real_alerts += 1;
        }
    }
    assert!(real_alerts > 0, "the real pair alerts");
    let last = recs.last().unwrap();
    assert_eq!(last["status"]["two_places"], serde_json::json!(["a0dead"]));
    assert_eq!(
        last["status"]["tracker"]["two_places"], 1,
        "{}",
        last["status"]
    );
    let why = last["skipped"]
        .as_array()
        .unwrap()
        .iter()
        .find(|s| s["id"] == "a0dead")
        .expect("a0dead listed among the skipped");
    assert!(
        why["reason"]
            .as_str()
            .unwrap()
            .contains("two places at once"),
        "{why}"
    );
    // The other aircraft of the head-on pair is forecast as usual.
    assert!(last["aircraft"]
        .as_array()
        .unwrap()
        .iter()
        .any(|a| a["id"] == "a00011"));
}

#[test]
fn pairs_inside_the_volume_say_so_and_those_together_on_purpose_are_advisories() {
    let d = dir("formation");
    let log = d.join("formation.sbs");
    let mut s = String::new();
    // A0F001 and its wingman A0F002 fly in formation from the first report, 120 m behind and
    // 30 m above, east at 60 m/s: inside the volume (1,500 ft, 450 ft) all along. 4 km south,
    // A0F004 closes on A0F003 from 1.5 km behind at 15 m/s (29 kt) until it is 120 m behind,
    // then holds there: it flies into the volume.
    for k in 0..170 {
        let t = T0 + k as f64 + 0.3;
        let x = -5.0 + 0.06 * k as f64;
        s += &msg3("A0F001", t, [x, 2.0, 0.9]);
        s += &msg3("A0F002", t + 0.1, [x - 0.12, 2.0, 0.93]);
        let gap = (1.5 - 0.015 * k as f64).max(0.12);
        s += &msg3("A0F003", t + 0.2, [x, -2.0, 1.2]);
        s += &msg3("A0F004", t + 0.3, [x - gap, -2.0, 1.2]);
    }
    std::fs::write(&log, s).unwrap();
    let jsonl = d.join("out.jsonl");
    let o = replay(&log, &jsonl);
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{stderr}");
    let (mut formation, mut join_warned, mut join_together) = (0, 0, 0);
    let mut first_inside = None;
    for r in records(&jsonl) {
        let t = r["time_s"].as_f64().unwrap();
        for al in r["alerts"].as_array().unwrap() {
            let ids = al["ids"].as_array().unwrap();
            let tier = al["tier"].as_str().unwrap();
            if ids.contains(&"a0f001".into()) {
                // Together from the start: inside, told once, never alarmed.
                assert_eq!(al["inside_now"], true, "t = {t}: {al}");
                assert_eq!(al["first_loss_s"], 0.0, "{al}");
                assert!(tier == "none" || tier == "advisory", "t = {t}: {al}");
                formation += 1;
            } else if al["inside_now"] == true {
                let since = *first_inside.get_or_insert(t);
                if t - since >= 30.0 {
                    assert_eq!(tier, "advisory", "t = {t}, inside since {since}: {al}");
                    join_together += 1;
                } else if tier == "warning" {
                    join_warned += 1;
                }
            }
        }
    }
    assert!(formation > 100, "{formation} formation updates");
    assert!(
        join_warned > 0,
        "flying into the volume: a warning, as any loss is"
    );
    assert!(
        join_together > 20,
        "{join_together} updates together after 30 s inside"
    );
    assert!(stderr
        .contains("a0f001 and a0f002: inside the volume now, together on purpose, tier advisory"));
    assert!(stderr.contains("a0f003 and a0f004: inside the volume now, tier warning"));
    assert!(stderr
        .contains("a0f003 and a0f004: inside the volume now, together on purpose, tier advisory"));
    assert!(!stderr.contains("first loss in 0 s"), "{stderr}");
}
