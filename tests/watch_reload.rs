//! `ascent watch --weights F` picks up new weights while it runs (docs/LIVE.md, "New weights,
//! live"): F replaced by an atomic rename is read again between two updates and runs from the
//! next one, tracks and tiers kept; a file that does not load keeps the running model; SIGHUP
//! asks for a reload. Bounded in time; the watch is stopped by its process id.

use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

mod common;

fn lines(path: &Path) -> Vec<serde_json::Value> {
    std::fs::read_to_string(path)
        .unwrap_or_default()
        .lines()
        .filter_map(|l| serde_json::from_str(l).ok())
        .collect()
}

/// Copies `from` to `dir/tmp` and renames it onto `to`: how a trainer should deliver weights.
fn deliver(from: &Path, to: &Path, dir: &Path) {
    let tmp = dir.join("incoming.tmp");
    std::fs::copy(from, &tmp).unwrap();
    std::fs::rename(&tmp, to).unwrap();
}

/// Waits until the JSONL has more than `n` lines (at most 60 s).
fn wait_lines(path: &Path, n: usize) -> usize {
    let t0 = Instant::now();
    loop {
        let k = lines(path).len();
        if k > n {
            return k;
        }
        assert!(
            t0.elapsed() < Duration::from_secs(60),
            "{k} lines after 60 s"
        );
        std::thread::sleep(Duration::from_millis(50));
    }
}

#[test]
fn replaced_weights_run_from_the_next_update_and_a_bad_file_keeps_the_running_model() {
    let d = common::Scratch::new("watch-reload");
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let (general, kbtp) = (
        root.join("weights/ascent-general-h11-k5.safetensors"),
        root.join("weights/ascent-kbtp-h11-k5.safetensors"),
    );
    let sbs = d.join("sim.sbs");
    let o = Command::new(env!("CARGO_BIN_EXE_ascent"))
        .args([
            "simulate",
            "--sbs",
            sbs.to_str().unwrap(),
            "--hours",
            "0.05",
        ])
        .args(["--seed", "3"])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let weights = d.join("model.safetensors");
    deliver(&general, &weights, d.path());
    let (jsonl, err) = (d.join("out.jsonl"), d.join("stderr.txt"));
    // 180 s of log at 8× (23 s of wall-clock time), looking at the file every 0.1 s.
    let mut child = Command::new(env!("CARGO_BIN_EXE_ascent"))
        .args(["watch", "--sbs-file", sbs.to_str().unwrap(), "--speed", "8"])
        .args(["--backend", "cpu", "--weights", weights.to_str().unwrap()])
        .args([
            "--weights-poll-s",
            "0.1",
            "--out-jsonl",
            jsonl.to_str().unwrap(),
        ])
        .stdout(Stdio::null())
        .stderr(std::fs::File::create(&err).unwrap())
        .spawn()
        .unwrap();
    let pid = child.id().to_string();
    let n = wait_lines(&jsonl, 30);
    deliver(&kbtp, &weights, d.path());
    let n = wait_lines(&jsonl, n + 20);
    // Half a file: the running model stays.
    let bytes = std::fs::read(&general).unwrap();
    let half = d.join("half.tmp");
    std::fs::write(&half, &bytes[..bytes.len() / 2]).unwrap();
    std::fs::rename(&half, &weights).unwrap();
    let n = wait_lines(&jsonl, n + 20);
    // SIGHUP reads it again: still bad, still kept.
    let hup = Command::new("kill").args(["-HUP", &pid]).status().unwrap();
    assert!(hup.success());
    let n = wait_lines(&jsonl, n + 10);
    deliver(&general, &weights, d.path());
    wait_lines(&jsonl, n + 10);
    let t0 = Instant::now();
    let status = loop {
        if let Some(s) = child.try_wait().unwrap() {
            break s;
        }
        if t0.elapsed() > Duration::from_secs(90) {
            let _ = Command::new("kill").arg(&pid).status();
            panic!("watch did not end");
        }
        std::thread::sleep(Duration::from_millis(100));
    };
    let stderr = std::fs::read_to_string(&err).unwrap();
    assert!(status.success(), "{stderr}");
    let recs = lines(&jsonl);
    let sha = |r: &serde_json::Value| r["status"]["model"]["sha256"].as_str().unwrap().to_string();
    // Every update ran, one a second; the model changed twice, each time between updates.
    let mut shas = vec![sha(&recs[0])];
    let predicted = |r: &serde_json::Value| r["status"]["predicted"].as_u64().unwrap();
    for (k, w) in recs.windows(2).enumerate() {
        let dt = w[1]["time_s"].as_f64().unwrap() - w[0]["time_s"].as_f64().unwrap();
        assert_eq!(dt, 1.0, "update {k}: a gap of {dt} s");
        if sha(&w[1]) != *shas.last().unwrap() {
            shas.push(sha(&w[1]));
            // Tracks are kept: the update after a reload forecasts the aircraft the one before
            // did (a lost track would need its history again first).
            // One aircraft may land or leave at that very second.
            assert!(
                predicted(&w[0]) > 0 && predicted(&w[1]) + 1 >= predicted(&w[0]),
                "update {k}: {} forecast before the reload, {} after",
                predicted(&w[0]),
                predicted(&w[1])
            );
        }
    }
    assert_eq!(shas.len(), 3, "general, kbtp, general: {shas:?}");
    assert_eq!(shas[0], shas[2]);
    let last = &recs.last().unwrap()["status"]["model"];
    assert_eq!(last["reloads"], 2, "{last}");
    assert_eq!(
        last["refused"], 2,
        "the half file, then SIGHUP on it: {last}"
    );
    assert!(
        last["last_refused"]
            .as_str()
            .unwrap()
            .contains("model.safetensors"),
        "{last}"
    );
    assert_eq!(last["name"], weights.to_str().unwrap());
    assert!(!last["fields"].as_array().unwrap().is_empty(), "{last}");
    assert_eq!(stderr.matches("model: reloaded").count(), 2, "{stderr}");
    assert_eq!(
        stderr.matches("warning: model not reloaded").count(),
        2,
        "{stderr}"
    );
}
