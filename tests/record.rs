//! `ascent watch --record`: the geodetic CSV a field collects for `scripts/new-airport.sh`, by
//! UTC day and by size, bounded in disk use, whole rows after a kill, a torn row repaired.

use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

use ascent::data::time;
use ascent::Scene;

fn dir(name: &str) -> common::Scratch {
    common::Scratch::new(&format!("record-{name}"))
}

mod common;

fn ascent(args: &[&str]) -> Output {
    common::ascent_bounded(args, Duration::from_secs(120))
}

/// `n` aircraft flying east 1 to 20 km from KBTP for `secs` seconds from `t0`, one position a
/// second each, plus a callsign line, a far one and one on the ground now and then.
fn log(t0: f64, n: usize, secs: usize) -> String {
    let s = Scene::kbtp();
    let mut out = String::new();
    for k in 0..secs {
        for i in 0..n {
            let t = t0 + k as f64 + i as f64 * 1e-3;
            let (d, h) = time::format(t);
            let lat = s.origin_lat_deg + 0.01 + 0.001 * i as f64;
            let lon = s.origin_lon_deg - 0.1 + 0.0008 * k as f64;
            out += &format!(
                "MSG,3,1,1,{:06X},1,{d},{h},{d},{h},,{},,,{lat:.6},{lon:.6},,,0,0,0,0\n",
                0xA00000 + i,
                2000 + 10 * i
            );
            if k % 30 == 0 {
                out += &format!(
                    "MSG,1,1,1,{:06X},1,{d},{h},{d},{h},N{i}X,,,,,,,,,,,0\n",
                    0xA00000 + i
                );
                out += &format!("MSG,3,1,1,F00001,1,{d},{h},{d},{h},,3000,,,45.0,10.0,,,0,0,0,0\n");
                out += &format!(
                    "MSG,2,1,1,F00002,1,{d},{h},{d},{h},,0,0,0,{:.6},{:.6},,,0,0,0,-1\n",
                    s.origin_lat_deg, s.origin_lon_deg
                );
            }
        }
    }
    out
}

fn csvs(d: &Path) -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(d)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "csv"))
        .collect();
    v.sort();
    v
}

/// Every line of a recording: the header, then whole rows of five fields.
fn check_whole(path: &Path) -> usize {
    let text = std::fs::read_to_string(path).unwrap();
    assert!(text.starts_with("time_s,id,lat,lon,alt_ft\n"), "{path:?}");
    assert!(text.ends_with('\n'), "{path:?} ends in a torn row");
    let rows: Vec<&str> = text.lines().skip(1).collect();
    for r in &rows {
        let f: Vec<&str> = r.split(',').collect();
        assert_eq!(f.len(), 5, "{path:?}: `{r}`");
        for v in [f[0], f[2], f[3], f[4]] {
            assert!(v.parse::<f64>().is_ok_and(f64::is_finite), "`{r}`");
        }
        assert!(
            f[1].len() == 6 && u32::from_str_radix(f[1], 16).is_ok(),
            "`{r}`"
        );
    }
    rows.len()
}

const T0: f64 = 1_797_360_000.0; // 2026-12-15 18:40 UTC

/// `watch --sbs-file SBS --speed max --backend cpu --record BASE` and `extra`.
fn watch_args<'a>(sbs: &'a Path, base: &'a Path, extra: &[&'a str]) -> Vec<&'a str> {
    let mut args = vec![
        "watch",
        "--sbs-file",
        sbs.to_str().unwrap(),
        "--speed",
        "max",
        "--backend",
        "cpu",
        "--record",
        base.to_str().unwrap(),
    ];
    args.extend(extra);
    args
}

/// `ascent` with [`watch_args`].
fn record(sbs: &Path, base: &Path, extra: &[&str]) -> Output {
    ascent(&watch_args(sbs, base, extra))
}

#[test]
fn a_replay_records_the_airborne_tracks_that_convert_reads() {
    let d = dir("replay");
    let sbs = d.join("in.sbs");
    std::fs::write(&sbs, log(T0, 5, 60)).unwrap();
    let base = d.join("kbtp.csv");
    let o = record(&sbs, &base, &["--every", "5"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let files = csvs(&d);
    let day = d.join("kbtp-2026-12-15.csv");
    assert_eq!(files, std::slice::from_ref(&day));
    // One row per aircraft and second; the far aircraft and the one on the ground are not there.
    assert_eq!(check_whole(&day), 5 * 60);
    let text = std::fs::read_to_string(&day).unwrap();
    assert!(!text.contains("f00001") && !text.contains("f00002"));
    // What new-airport.sh does with it: convert onto the field's frame.
    let scene_file = d.join("tracks.txt");
    let o = ascent(&[
        "convert",
        day.to_str().unwrap(),
        "--scene",
        "scenes/kbtp.json",
        "--out",
        scene_file.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let rows = std::fs::read_to_string(&scene_file)
        .unwrap()
        .lines()
        .count();
    assert!(rows >= 5 * 55, "{rows} rows in the converted scene file");
}

#[test]
fn files_rotate_by_day_and_size_and_stay_within_the_disk_bound() {
    let d = dir("rotate");
    // 200 aircraft for 330 s across midnight UTC: about 3.3 MB of rows.
    let midnight = 1_797_379_200.0; // 2026-12-16 00:00:00 UTC
    let sbs = d.join("in.sbs");
    std::fs::write(&sbs, log(midnight - 30.0, 200, 330)).unwrap();
    let base = d.join("field.csv");
    // A file that is not a recording but matches no part's name is left alone.
    std::fs::write(d.join("field-notes.csv"), "x\n").unwrap();
    let o = record(
        &sbs,
        &base,
        &[
            "--every",
            "30",
            "--record-file-mb",
            "1",
            "--record-total-mb",
            "2",
        ],
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let files: Vec<String> = csvs(&d)
        .iter()
        .map(|p| p.file_name().unwrap().to_string_lossy().into_owned())
        .collect();
    assert!(
        files.iter().any(|f| f.starts_with("field-2026-12-16.")),
        "{files:?}"
    );
    assert!(files.contains(&"field-notes.csv".to_string()));
    let mut total = 0;
    for f in csvs(&d).iter().filter(|p| !p.ends_with("field-notes.csv")) {
        let size = std::fs::metadata(f).unwrap().len();
        assert!(size <= 1_000_000, "{f:?}: {size} bytes");
        total += size;
        check_whole(f);
    }
    assert!(total <= 2_000_000, "{total} bytes in {files:?}");
    assert!(
        total > 1_000_000,
        "{total} bytes: the bound is reached, not undershot"
    );
    // The oldest went: the first day's 30 s are gone, the latest rows are kept.
    assert!(
        !files.contains(&"field-2026-12-15.csv".to_string()),
        "{files:?}"
    );
    let latest = csvs(&d)
        .iter()
        .filter(|p| !p.ends_with("field-notes.csv"))
        .flat_map(|p| {
            let text = std::fs::read_to_string(p).unwrap();
            let times: Vec<f64> = text
                .lines()
                .skip(1)
                .map(|r| r.split(',').next().unwrap().parse().unwrap())
                .collect();
            times
        })
        .fold(f64::NEG_INFINITY, f64::max);
    assert!(latest > midnight + 295.0, "latest row at {latest}");
    // Bounds checked before anything runs.
    let o = ascent(&[
        "watch",
        "--sbs-file",
        sbs.to_str().unwrap(),
        "--record",
        base.to_str().unwrap(),
        "--record-file-mb",
        "10",
        "--record-total-mb",
        "15",
    ]);
    assert_eq!(o.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&o.stderr).contains("--record-total-mb 15"));
    let o = ascent(&[
        "watch",
        "--sbs-file",
        sbs.to_str().unwrap(),
        "--record",
        d.join("x.txt").to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&o.stderr).contains("ending in .csv"));
}

#[test]
fn a_killed_recorder_leaves_whole_rows_and_a_torn_one_is_repaired() {
    let d = dir("kill");
    let sbs = d.join("in.sbs");
    std::fs::write(&sbs, log(T0, 50, 600)).unwrap();
    let base = d.join("f.csv");
    let mut child = Command::new(env!("CARGO_BIN_EXE_ascent"))
        .args([
            "watch",
            "--sbs-file",
            sbs.to_str().unwrap(),
            "--speed",
            "200",
            "--backend",
            "cpu",
            "--record",
            base.to_str().unwrap(),
        ])
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let day = d.join("f-2026-12-15.csv");
    let start = Instant::now();
    while std::fs::metadata(&day).map_or(0, |m| m.len()) < 20_000 {
        assert!(
            start.elapsed() < Duration::from_secs(60),
            "nothing recorded"
        );
        std::thread::sleep(Duration::from_millis(10));
    }
    child.kill().unwrap(); // SIGKILL, mid-run
    child.wait().unwrap();
    let rows = check_whole(&day);
    assert!(rows > 0 && rows < 50 * 600, "{rows}");
    // A crash mid-write (or a full disk) leaves a torn row: the next run cuts it off.
    let mut f = std::fs::OpenOptions::new().append(true).open(&day).unwrap();
    std::io::Write::write_all(&mut f, b"1797360123.000,a0").unwrap();
    drop(f);
    let o = record(&sbs, &base, &["--every", "10", "--updates", "3"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(String::from_utf8_lossy(&o.stderr).contains("cut off a torn last line"));
    let after = check_whole(&day);
    assert!(after > rows, "{after} rows after, {rows} before");
    // A file of that name that is not a recording is refused, not appended to; the forecasts go
    // on (a recording is never worth the alerts), its rows are counted as lost, once warned.
    std::fs::write(&day, "some,other,csv\n").unwrap();
    let o = record(&sbs, &base, &["--updates", "3", "--out-jsonl", "-"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(err.matches("is not a recording").count(), 1, "{err}");
    assert_eq!(std::fs::read_to_string(&day).unwrap(), "some,other,csv\n");
    let last = last_record_status(&o);
    assert!(last["write_errors"].as_u64().unwrap() >= 3, "{last}");
    assert!(last["rows_lost"].as_u64().unwrap() > 0, "{last}");
    assert_eq!(last["rows"], 0, "{last}");
}

/// The `record` block of the last JSONL update `watch --out-jsonl -` printed.
fn last_record_status(o: &Output) -> serde_json::Value {
    let out = String::from_utf8_lossy(&o.stdout);
    let line = out.lines().last().expect("no JSONL update");
    let v: serde_json::Value = serde_json::from_str(line).unwrap();
    find_key(&v, "rows_lost").unwrap_or_else(|| panic!("no record status in {line}"))
}

fn find_key(v: &serde_json::Value, key: &str) -> Option<serde_json::Value> {
    match v {
        serde_json::Value::Object(m) if m.contains_key(key) => Some(v.clone()),
        serde_json::Value::Object(m) => m.values().find_map(|x| find_key(x, key)),
        serde_json::Value::Array(a) => a.iter().find_map(|x| find_key(x, key)),
        _ => None,
    }
}

#[test]
fn a_torn_header_is_written_again() {
    // A crash (or a full disk) between creating a file and writing its header left it empty or
    // with part of the header: the next run makes it a recording again instead of refusing it.
    let d = dir("header");
    let sbs = d.join("in.sbs");
    std::fs::write(&sbs, log(T0, 3, 30)).unwrap();
    let base = d.join("f.csv");
    let day = d.join("f-2026-12-15.csv");
    for torn in ["", "time_s,i"] {
        std::fs::write(&day, torn).unwrap();
        let o = record(&sbs, &base, &["--every", "10"]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        assert!(String::from_utf8_lossy(&o.stderr).contains("torn header"));
        assert_eq!(check_whole(&day), 3 * 30, "after `{torn}`");
    }
}

#[test]
fn a_failing_disk_costs_rows_not_the_forecasts_and_a_rerun_converts() {
    // A file-size limit makes every write past 40 KiB fail (EFBIG, as a full disk gives ENOSPC):
    // watch goes on forecasting, warns once, counts what it lost, and leaves only whole rows.
    let d = dir("efbig");
    let sbs = d.join("in.sbs");
    std::fs::write(&sbs, log(T0, 20, 120)).unwrap();
    let base = d.join("f.csv");
    let day = d.join("f-2026-12-15.csv");
    let o = Command::new("bash")
        .args([
            "-c",
            "trap '' XFSZ; ulimit -f 40; exec \"$0\" \"$@\"",
            env!("CARGO_BIN_EXE_ascent"),
        ])
        .args(watch_args(
            &sbs,
            &base,
            &["--every", "5", "--out-jsonl", "-"],
        ))
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{err}");
    assert_eq!(err.matches("rows are lost").count(), 1, "{err}");
    let updates = String::from_utf8_lossy(&o.stdout).lines().count();
    assert!(updates >= 20, "{updates} updates: the forecasts stopped");
    let last = last_record_status(&o);
    let (rows, lost) = (
        last["rows"].as_u64().unwrap(),
        last["rows_lost"].as_u64().unwrap(),
    );
    assert!(rows > 0 && lost > 0, "{last}");
    assert_eq!(rows + lost, 20 * 120, "{last}");
    assert_eq!(check_whole(&day) as u64, rows);
    assert!(std::fs::metadata(&day).unwrap().len() <= 40 * 1024);

    // The same log replayed into the same recording again (as a restarted watch repeats what an
    // aircraft.json still reports): convert drops the repeats and says so.
    let o = record(&sbs, &base, &["--every", "5"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let out = d.join("tracks.txt");
    let files: Vec<String> = csvs(&d).iter().map(|p| p.display().to_string()).collect();
    let mut joined = String::from("time_s,id,lat,lon,alt_ft\n");
    for f in &files {
        let t = std::fs::read_to_string(f).unwrap();
        joined += t.strip_prefix("time_s,id,lat,lon,alt_ft\n").unwrap();
    }
    let all = d.join("all.csv");
    std::fs::write(&all, joined).unwrap();
    let o = ascent(&[
        "convert",
        all.to_str().unwrap(),
        "--scene",
        "scenes/kbtp.json",
        "--out",
        out.to_str().unwrap(),
    ]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{err}");
    assert!(
        err.contains(&format!("{rows} repeated samples dropped")),
        "{err}"
    );
}
