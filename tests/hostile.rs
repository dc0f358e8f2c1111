//! Hostile input against the CLI, one test per class of issue 12: every case ends, within a time
//! and an address-space bound, in a clear error (exit 1, the limit named) or a correct result.
//! Bounds: 60 s and 3 GB of address space per command (`ulimit -v`), so a runaway loop or
//! allocation fails the test instead of the machine. CPU paths only (the GPU needs more address
//! space than the bound allows; its big-batch split is tested in `gpu_split.rs`).

use std::io::Read;
use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

/// Exit code, stdout and stderr of a bounded run.
struct Run {
    code: Option<i32>,
    stdout: String,
    stderr: String,
}

fn ascent(args: &[&str]) -> Run {
    run(args, "ulimit -v 3000000")
}

/// `limit` is a shell command run before ascent (the address-space bound, or `true`).
fn run(args: &[&str], limit: &str) -> Run {
    let mut child = Command::new("sh")
        .arg("-c")
        .arg(format!("{limit} && exec \"$0\" \"$@\""))
        .arg(env!("CARGO_BIN_EXE_ascent"))
        .args(args)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("run ascent");
    let (mut out, mut err) = (child.stdout.take().unwrap(), child.stderr.take().unwrap());
    let reader = std::thread::spawn(move || {
        let mut s = String::new();
        let _ = out.read_to_string(&mut s);
        s
    });
    let mut stderr = String::new();
    let start = Instant::now();
    let status = loop {
        if let Some(s) = child.try_wait().unwrap() {
            break s;
        }
        if start.elapsed() > Duration::from_secs(60) {
            let _ = child.kill();
            panic!("ascent {args:?} ran for over 60 s");
        }
        std::thread::sleep(Duration::from_millis(20));
    };
    let _ = err.read_to_string(&mut stderr);
    Run {
        code: status.code(),
        stdout: reader.join().unwrap(),
        stderr,
    }
}

mod common;

fn dir(name: &str) -> common::Scratch {
    common::Scratch::new(&format!("hostile-{name}"))
}

fn write(d: &Path, name: &str, text: &str) -> String {
    let p = d.join(name);
    std::fs::write(&p, text).unwrap();
    p.to_str().unwrap().to_string()
}

/// Asserts a clear refusal: exit 1 and every one of `words` in the message.
fn refused(r: &Run, words: &[&str]) {
    assert_eq!(r.code, Some(1), "stderr: {}", r.stderr);
    for w in words {
        assert!(r.stderr.contains(w), "`{w}` not in: {}", r.stderr);
    }
}

/// A straight, level flight of `frames` 1 Hz samples from `start`, as scene rows.
fn straight(id: &str, start: i64, frames: i64, x0: f64) -> String {
    (0..frames)
        .map(|k| {
            format!(
                "{} {id} {:.4} {:.4} 0.6\n",
                start + k,
                x0 + 0.05 * k as f64,
                0.02 * k as f64
            )
        })
        .collect()
}

/// Numbers that drive loops or allocations: each is refused before anything runs away.
#[test]
fn unbounded_numbers_are_refused_before_they_drive_a_loop_or_an_allocation() {
    let d = dir("numbers");
    let csv = write(
        &d,
        "t.csv",
        "time_s,id,lat,lon,alt_ft\n1e16,H,40.77,-79.96,2000\n",
    );
    refused(
        &ascent(&["convert", &csv]),
        &["t.csv:2", "time", "LIMITS.md"],
    );
    let frame = write(&d, "f.txt", "1e16 A 0 0 0.5\n");
    refused(
        &ascent(&["predict", "--backend", "cpu", &frame]),
        &["f.txt:1", "outside", "LIMITS.md"],
    );
    let sim = d.join("sim");
    for (flag, value) in [
        ("--hours", "1e9"),
        ("--test-hours", "1e9"),
        ("--hours", "inf"),
        ("--max-aircraft", "0"),
        ("--max-aircraft", "100000"),
        ("--fields", "0"),
        ("--fields", "100000"),
    ] {
        let r = ascent(&["simulate", "--out", sim.to_str().unwrap(), flag, value]);
        refused(&r, &["LIMITS.md"]);
    }
    assert!(!sim.exists(), "a refused simulation wrote nothing");
    let r = ascent(&["bench", "--backend", "cpu", "--batch", "1000000000"]);
    assert_ne!(r.code, Some(0), "{}", r.stderr);
}

/// Frames are sparse: a file whose frames span 10^15 costs what its samples cost, and the windows
/// at both ends of the range are all found.
#[test]
fn frames_are_sparse_not_a_dense_array_over_their_range() {
    let d = dir("sparse");
    let lone = write(&d, "lone.txt", "0 A 0 0 0.5\n1000000000000000 B 0 0 0.5\n");
    refused(
        &ascent(&["eval", "--baseline", "cv", &lone]),
        &["no window of 131 frames"],
    );
    let far = 1_000_000_000_000_000 - 200;
    let both = write(
        &d,
        "both.txt",
        &(straight("A", 0, 140, 1.0) + &straight("B", far, 140, -1.0)),
    );
    let r = ascent(&["eval", "--baseline", "cv", "--json", &both]);
    assert_eq!(r.code, Some(0), "{}", r.stderr);
    let v: serde_json::Value = serde_json::from_str(&r.stdout).unwrap();
    // 140 − 131 + 1 = 10 windows per flight; constant velocity is exact on straight flights (up
    // to the file's 0.1 m rounding).
    assert_eq!(v["windows"], 20, "{v}");
    assert!(v["min_fde_km"].as_f64().unwrap() < 1e-4, "{v}");
    let r = ascent(&[
        "predict",
        "--backend",
        "reference",
        "--frame",
        &(far + 139).to_string(),
        &both,
    ]);
    assert_eq!(r.code, Some(0), "{}", r.stderr);
    assert!(r.stdout.contains("\"B\""), "{}", r.stdout);
}

/// Positions, altitudes and speeds outside the plausibility envelope are skipped with the reason
/// and the line; the others are forecast; the flags move the bounds, within their own limits.
#[test]
fn histories_outside_the_envelope_are_skipped_with_reason_and_line() {
    let d = dir("envelope");
    let mut rows = String::new();
    for f in 0..20 {
        rows += &format!("{f} ok {:.3} 2 0.6\n", 1.0 + 0.05 * f as f64);
        rows += &format!("{f} far 1e20 0 0.5\n");
        rows += &format!("{f} high 1 1 40\n");
        rows += &format!("{f} fast 3 {} 0.6\n", f);
        rows += &format!("{f} huge 3e38 0 0.5\n");
    }
    let scene = write(&d, "scene.txt", &rows);
    for backend in ["cpu", "reference"] {
        let r = ascent(&["predict", "--backend", backend, &scene]);
        assert_eq!(r.code, Some(0), "{}", r.stderr);
        assert!(!r.stdout.contains("null"), "{}", r.stdout);
        let v: serde_json::Value = serde_json::from_str(&r.stdout).unwrap();
        let ids: Vec<&str> = v["aircraft"]
            .as_array()
            .unwrap()
            .iter()
            .map(|a| a["id"].as_str().unwrap())
            .collect();
        assert_eq!(ids, ["ok"], "{backend}");
        let skipped = v["skipped"].as_array().unwrap();
        assert_eq!(skipped.len(), 4, "{skipped:?}");
        for (id, why) in [
            ("far", "from the scene origin"),
            ("high", "altitude"),
            ("fast", "kt"),
            ("huge", "from the scene origin"),
        ] {
            let s = skipped.iter().find(|s| s["id"] == id).unwrap();
            assert!(s["reason"].as_str().unwrap().contains(why), "{s}");
            let line = s["line"].as_u64().unwrap() as usize;
            assert!(
                rows.lines().nth(line - 1).unwrap().contains(id),
                "line {line} is {id}'s"
            );
            assert!(
                r.stderr.contains(&format!("scene.txt:{line}")),
                "{}",
                r.stderr
            );
        }
    }
    // A tighter radius skips the one aircraft that was kept; a looser speed keeps `fast`.
    let r = ascent(&["predict", "--backend", "cpu", "--radius-km", "0.5", &scene]);
    let v: serde_json::Value = serde_json::from_str(&r.stdout).unwrap();
    assert_eq!(v["aircraft"].as_array().unwrap().len(), 0, "{v}");
    let r = ascent(&[
        "predict",
        "--backend",
        "cpu",
        "--max-speed-kt",
        "3000",
        &scene,
    ]);
    let v: serde_json::Value = serde_json::from_str(&r.stdout).unwrap();
    assert_eq!(v["aircraft"].as_array().unwrap().len(), 2, "{v}");
    for (flag, value) in [
        ("--radius-km", "1e9"),
        ("--radius-km", "0"),
        ("--radius-km", "nan"),
        ("--ceiling-ft", "-5000"),
        ("--floor-ft", "-1e9"),
        ("--max-speed-kt", "1e9"),
    ] {
        refused(
            &ascent(&["predict", "--backend", "cpu", flag, value, &scene]),
            &["envelope", flag],
        );
    }
    // eval leaves such windows out and says how many; its metrics stay finite.
    let r = ascent(&[
        "eval",
        "--baseline",
        "cv",
        "--json",
        "--fut-len",
        "2",
        "--fut-step",
        "1",
        &scene,
    ]);
    assert_eq!(r.code, Some(0), "{}", r.stderr);
    let v: serde_json::Value = serde_json::from_str(&r.stdout).unwrap();
    assert!(v["min_fde_km"].as_f64().unwrap().is_finite(), "{v}");
    assert!(v["outside_envelope"].as_u64().unwrap() > 0, "{v}");
    assert!(r.stderr.contains("outside the plausibility envelope"));
}

/// Geodetic input that the flat scene frame cannot hold is refused with its line: the other side
/// of the Earth no longer lands a few tens of km from the field.
#[test]
fn geodetic_points_far_from_the_scene_are_refused() {
    let d = dir("geodetic");
    for (lat, lon) in [(-40.774548, 100.040763), (40.77, -70.0), (89.0, 0.0)] {
        let csv = write(
            &d,
            "far.csv",
            &format!("time_s,id,lat,lon,alt_ft\n0,N1,40.77,-79.96,2000\n1,N1,{lat},{lon},2000\n"),
        );
        refused(
            &ascent(&["convert", &csv]),
            &["far.csv:3", "km from the scene origin", "LIMITS.md"],
        );
    }
    let csv = write(
        &d,
        "alt.csv",
        "time_s,id,lat,lon,alt_ft\n0,N1,40.77,-79.96,1e300\n",
    );
    refused(&ascent(&["convert", &csv]), &["alt.csv:2", "alt_ft"]);
}

/// CSV is read and written by a CSV library: a quoted id with a comma or a quote keeps its
/// column both ways.
#[test]
fn csv_ids_with_commas_and_quotes_keep_their_columns() {
    let d = dir("quoting");
    let mut csv = String::from("time_s,id,lat,lon,alt_ft\n");
    for t in 0..12 {
        let lat = 40.77 + 0.0004 * t as f64;
        csv += &format!("{t},\"N1,2\",{lat:.6},-79.96,2000\n");
        csv += &format!(
            "{t},\"Q\"\"9\",40.76,{:.6},2500\n",
            -79.95 + 0.0004 * t as f64
        );
    }
    let input = write(&d, "q.csv", &csv);
    let r = ascent(&["predict", "--backend", "cpu", "--format", "csv", &input]);
    assert_eq!(r.code, Some(0), "{}", r.stderr);
    let mut reader = csv::Reader::from_reader(r.stdout.as_bytes());
    assert_eq!(reader.headers().unwrap().len(), 9);
    let mut ids = std::collections::BTreeSet::new();
    for rec in reader.records() {
        let rec = rec.unwrap();
        assert_eq!(rec.len(), 9, "{rec:?}");
        ids.insert(rec[0].to_string());
        let p: f64 = rec[3].parse().unwrap();
        assert!((0.0..=1.0).contains(&p), "{rec:?}");
    }
    let want: std::collections::BTreeSet<String> =
        ["N1,2", "Q\"9"].iter().map(|s| s.to_string()).collect();
    assert_eq!(ids, want);
}

/// Messages that misled before: each now says what is wrong.
#[test]
fn messages_say_what_is_wrong() {
    let d = dir("messages");
    let header_only = write(&d, "h.csv", "time_s,id,lat,lon,alt_ft\n");
    let out = d.join("out.txt");
    let r = ascent(&["convert", "--out", out.to_str().unwrap(), &header_only]);
    refused(&r, &["h.csv", "no samples"]);
    assert!(!r.stderr.contains("inf"), "{}", r.stderr);
    assert!(!out.exists());
    let twice = write(&d, "twice.csv", "time_s,id,lat,lon,alt_ft,id\n");
    refused(&ascent(&["convert", &twice]), &["`id` twice"]);
    // Negative frames are frames: `--frame -1` is a value, not an unknown flag.
    let neg = write(&d, "neg.txt", &straight("A", -20, 20, 1.0));
    let r = ascent(&["predict", "--backend", "cpu", "--frame", "-1", &neg]);
    assert_eq!(r.code, Some(0), "{}", r.stderr);
    assert!(r.stdout.contains("\"frame\": -1"), "{}", r.stdout);
    let r = ascent(&["predict", "--backend", "cpu", "--frame", "-100", &neg]);
    refused(&r, &["frame -100 is not in the file", "from -20 to -1"]);
    // A gap names the aircraft and its line, not a batch index.
    let mut gap = straight("A", 0, 20, 1.0);
    gap += &straight("G", 0, 15, 2.0);
    gap += &straight("G", 17, 3, 2.5);
    let file = write(&d, "gap.txt", &gap);
    let r = ascent(&["predict", "--backend", "cpu", &file]);
    assert_eq!(r.code, Some(0), "{}", r.stderr);
    assert!(
        r.stderr.contains("skipped aircraft G (") && r.stderr.contains("gap.txt:"),
        "{}",
        r.stderr
    );
}

/// `ascent info` prints the limits it promises, for every adapter it lists.
#[test]
fn info_prints_the_adapter_limits() {
    // Unbounded: a GPU driver reserves more address space than the bound allows.
    let r = run(&["info"], "true");
    if r.stdout.starts_with("no GPU adapter") {
        let required = std::env::var("ASCENT_REQUIRE_GPU").is_ok_and(|v| v == "1");
        assert!(!required, "no adapter: {}", r.stdout);
        eprintln!("SKIPPED: no adapter");
        return;
    }
    assert_eq!(r.code, Some(0), "{}", r.stderr);
    let engines = r.stdout.matches("  engine: ").count();
    assert!(engines > 0, "{}", r.stdout);
    assert_eq!(
        r.stdout.matches("  limits: storage binding").count(),
        engines
    );
}
