//! `ascent predict` end to end: output formats, skipped aircraft, and clear errors with exit 1.

use std::process::{Command, Output};

mod common;
use common::Scratch;

const WEIGHTS: &str = "tests/fixtures/random-small.safetensors";
const SAMPLE: &str = "examples/kbtp-sample.txt";

fn ascent(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_ascent"))
        .args(args)
        .output()
        .expect("run ascent")
}

#[test]
fn json_lists_every_aircraft_predicted_or_skipped() {
    let o = ascent(&["predict", "--backend", "cpu", "--weights", WEIGHTS, SAMPLE]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let cfg = &v["config"];
    let (k, tf) = (
        cfg["modes"].as_u64().unwrap() as usize,
        cfg["fut_len"].as_u64().unwrap() as usize,
    );
    let predicted = v["aircraft"].as_array().unwrap();
    let skipped = v["skipped"].as_array().unwrap();
    let ids = std::fs::read_to_string(SAMPLE)
        .unwrap()
        .lines()
        .filter_map(|l| l.split_whitespace().nth(1).map(str::to_string))
        .collect::<std::collections::BTreeSet<_>>();
    assert_eq!(
        predicted.len() + skipped.len(),
        ids.len(),
        "every aircraft is accounted for"
    );
    assert!(!predicted.is_empty() && !skipped.is_empty());
    for s in skipped {
        assert!(!s["reason"].as_str().unwrap().is_empty());
    }
    for a in predicted {
        let modes = a["modes"].as_array().unwrap();
        assert_eq!(modes.len(), k);
        let probs: Vec<f64> = modes
            .iter()
            .map(|m| m["probability"].as_f64().unwrap())
            .collect();
        assert!(
            probs.windows(2).all(|w| w[0] >= w[1]),
            "modes sorted by probability: {probs:?}"
        );
        assert!((probs.iter().sum::<f64>() - 1.0).abs() < 1e-5);
        let pts = modes[0]["points"].as_array().unwrap();
        assert_eq!(pts.len(), tf);
        assert_eq!(
            pts[0][0].as_f64().unwrap(),
            cfg["fut_dt_s"].as_f64().unwrap()
        );
    }
}

#[test]
fn csv_has_one_row_per_aircraft_mode_and_step() {
    let d = Scratch::new("predict-csv");
    let out = d.join("out.csv");
    let o = ascent(&[
        "predict",
        "--backend",
        "cpu",
        "--weights",
        WEIGHTS,
        "--format",
        "csv",
        "--out",
        out.to_str().unwrap(),
        SAMPLE,
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = std::fs::read_to_string(&out).unwrap();
    let mut lines = text.lines();
    assert_eq!(
        lines.next().unwrap(),
        "id,rank,mode,probability,step,t_s,x_km,y_km,z_km"
    );
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    let aircraft: std::collections::BTreeSet<&str> = rows.iter().map(|r| r[0]).collect();
    assert_eq!(
        rows.len(),
        aircraft.len() * 3 * 12,
        "small fixture: K = 3, T_f = 12"
    );
    assert!(rows
        .iter()
        .all(|r| r.len() == 9 && r[8].parse::<f64>().unwrap().is_finite()));
}

#[test]
fn earlier_frame_and_unknown_frame() {
    let o = ascent(&[
        "predict",
        "--weights",
        WEIGHTS,
        "--backend",
        "cpu",
        "--frame",
        "20",
        SAMPLE,
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["frame"], 20);
    let o = ascent(&["predict", "--weights", WEIGHTS, "--frame", "99999", SAMPLE]);
    assert_eq!(o.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&o.stderr).contains("frame 99999 is not in the file"));
}

/// A frame inside the file's range where no aircraft reported (a quiet second) is not "not in
/// the file": the message says no aircraft has a position there and names the nearest frames
/// that have, before and after, so the user can pick one.
#[test]
fn a_quiet_frame_inside_the_file_names_the_nearest_frames_with_positions() {
    let d = Scratch::new("predict-quiet-frame");
    let file = d.join("quiet.txt");
    let mut text = String::new();
    for frame in (0..=20).chain(40..=60) {
        text.push_str(&format!(
            "{frame} 1 {:.3} 0.5 0.6 2 1\n",
            0.05 * frame as f64
        ));
    }
    std::fs::write(&file, text).unwrap();
    let path = file.to_str().unwrap();
    let o = ascent(&["predict", "--weights", WEIGHTS, "--frame", "30", path]);
    assert_eq!(o.status.code(), Some(1));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("no aircraft has a position at frame 30")
            && err.contains("20 (before) and 40 (after)")
            && err.contains("quiet.txt"),
        "{err}"
    );
    assert!(!err.contains("is not in the file"), "{err}");
    // Outside the range the message stays what it was.
    let o = ascent(&["predict", "--weights", WEIGHTS, "--frame", "61", path]);
    assert_eq!(o.status.code(), Some(1));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("frame 61 is not in the file (its frames run from 0 to 60)"),
        "{err}"
    );
}

#[test]
fn malformed_input_names_file_and_line_and_writes_nothing() {
    let d = Scratch::new("predict-malformed");
    let bad = d.join("bad.txt");
    std::fs::write(&bad, "0 1 0.1 0.2 0.6 2 1\n1 1 0.1 nan 0.6 2 1\n").unwrap();
    let out = d.join("never.json");
    let o = ascent(&[
        "predict",
        "--weights",
        WEIGHTS,
        "--out",
        out.to_str().unwrap(),
        bad.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(1));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("bad.txt:2") && err.contains("not finite"),
        "{err}"
    );
    assert!(!out.exists(), "no partial output file");

    std::fs::write(&bad, "0 1 0.1 0.2\n").unwrap();
    let o = ascent(&["predict", "--weights", WEIGHTS, bad.to_str().unwrap()]);
    assert!(String::from_utf8_lossy(&o.stderr).contains("bad.txt:1: expected 5 or 7 fields"));
}

#[test]
fn weights_that_do_not_fit_name_the_tensor() {
    let d = Scratch::new("predict-weights");
    let bad = d.join("bad.safetensors");
    std::fs::write(&bad, b"not a weights file at all").unwrap();
    let o = ascent(&["predict", "--weights", bad.to_str().unwrap(), SAMPLE]);
    assert_eq!(o.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&o.stderr).contains("bad.safetensors"));
    let o = ascent(&["predict", "--weights", "/nonexistent.safetensors", SAMPLE]);
    assert_eq!(o.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&o.stderr).contains("/nonexistent.safetensors"));
}

/// Largest |Δ| between the points of two `predict --format json` outputs, mode by mode.
fn max_point_diff(g: &serde_json::Value, c: &serde_json::Value) -> f64 {
    let (ga, ca) = (
        g["aircraft"].as_array().unwrap(),
        c["aircraft"].as_array().unwrap(),
    );
    assert_eq!(ga.len(), ca.len());
    let mut worst = 0.0f64;
    for (a, b) in ga.iter().zip(ca) {
        let by_mode = |v: &serde_json::Value| {
            let mut m: Vec<serde_json::Value> = v["modes"].as_array().unwrap().clone();
            m.sort_by_key(|x| x["mode"].as_u64());
            m
        };
        for (ma, mb) in by_mode(a).iter().zip(by_mode(b).iter()) {
            for (pa, pb) in ma["points"]
                .as_array()
                .unwrap()
                .iter()
                .zip(mb["points"].as_array().unwrap())
            {
                for i in 1..4 {
                    worst = worst.max((pa[i].as_f64().unwrap() - pb[i].as_f64().unwrap()).abs());
                }
            }
        }
    }
    worst
}

fn json_of(o: &Output) -> serde_json::Value {
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    serde_json::from_slice(&o.stdout).unwrap()
}

/// The JSON of a `--backend gpu` run, or `None` (and SKIPPED on stderr) when it found no
/// adapter; a failure unless `ASCENT_REQUIRE_GPU=1` allows none.
fn gpu_json(o: &Output, what: &str) -> Option<serde_json::Value> {
    if o.status.success() {
        return Some(json_of(o));
    }
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        std::env::var("ASCENT_REQUIRE_GPU").map_or(true, |v| v != "1"),
        "{what}: GPU run failed: {err}"
    );
    eprintln!("SKIPPED: {what} on the GPU: no adapter: {err}");
    None
}

/// `--backend cpu` (native f32) agrees with `--backend reference` (f64) to 1e-4 km on the example
/// with the embedded model, and says on stderr which ran.
#[test]
fn native_cpu_and_reference_backends_agree_on_the_example() {
    let run = |backend: &str| ascent(&["predict", "--backend", backend, SAMPLE]);
    let (cpu, reference) = (run("cpu"), run("reference"));
    let (c, r) = (json_of(&cpu), json_of(&reference));
    assert!(
        c["backend"]
            .as_str()
            .unwrap()
            .starts_with("cpu: native f32"),
        "{}",
        c["backend"]
    );
    assert_eq!(r["backend"], "reference: f64");
    assert!(String::from_utf8_lossy(&cpu.stderr).contains("backend: cpu: native f32"));
    let worst = max_point_diff(&c, &r);
    assert!(
        worst <= 1e-4,
        "native CPU and reference differ by {worst} km"
    );
}

/// `--backend auto` never picks a software adapter: on a machine without a hardware GPU (CI) it
/// runs the native CPU backend and says why on stderr.
#[test]
fn auto_backend_takes_a_hardware_gpu_or_the_native_cpu_backend() {
    let o = ascent(&["predict", "--backend", "auto", SAMPLE]);
    let v = json_of(&o);
    let backend = v["backend"].as_str().unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    if backend.starts_with("gpu") {
        let lower = backend.to_lowercase();
        for soft in ["llvmpipe", "lavapipe", "swiftshader"] {
            assert!(
                !lower.contains(soft),
                "auto took a software adapter: {backend}"
            );
        }
    } else {
        assert!(backend.starts_with("cpu: native f32"), "{backend}");
        assert!(err.contains("backend auto:"), "stderr says why: {err}");
    }
}

#[test]
fn unknown_backend_is_refused() {
    let o = ascent(&["predict", "--backend", "fastest", SAMPLE]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("reference"));
}

/// `--backend gpu` (software adapters included) and `--backend reference` agree to 1e-4 km on the
/// example file with the embedded model. Skips loudly without an adapter unless
/// `ASCENT_REQUIRE_GPU=1`.
#[test]
fn gpu_and_reference_backends_agree_on_the_example_with_the_embedded_model() {
    let run = |backend: &str| ascent(&["predict", "--backend", backend, SAMPLE]);
    let Some(g) = gpu_json(&run("gpu"), "the embedded model") else {
        return;
    };
    let r = json_of(&run("reference"));
    // It names the adapter and everything that chose the code that ran, as `ascent info` does.
    let backend = g["backend"].as_str().unwrap();
    assert!(backend.starts_with("gpu: "), "{backend}");
    for part in [" kernels, ", " weights, ", " reductions, ", " path"] {
        assert!(backend.contains(part), "`{backend}` lacks `{part}`");
    }
    let worst = max_point_diff(&g, &r);
    assert!(worst <= 1e-4, "GPU and reference differ by {worst} km");
}

/// `--model` runs each embedded model: its K modes of its fut_len steps per aircraft, the same
/// on the GPU (software adapters included), the native CPU backend and the f64 reference to
/// 1e-4 km. Without an adapter the GPU leg skips loudly unless `ASCENT_REQUIRE_GPU=1`.
#[test]
fn every_embedded_model_predicts_alike_on_every_backend() {
    for (model, k, steps) in [
        ("h11-k5", 5, 12),
        ("h16-k5", 5, 24),
        ("h40-k20", 20, 12),
        ("kbtp-h11-k5", 5, 12),
        ("kbtp-h16-k5", 5, 24),
        ("kbtp-h40-k20", 20, 12),
    ] {
        let run =
            |backend: &str| ascent(&["predict", "--model", model, "--backend", backend, SAMPLE]);
        let (c, r) = (json_of(&run("cpu")), json_of(&run("reference")));
        let aircraft = c["aircraft"].as_array().unwrap();
        assert!(!aircraft.is_empty(), "{model}: nothing predicted");
        for a in aircraft {
            let modes = a["modes"].as_array().unwrap();
            assert_eq!(modes.len(), k, "{model}");
            assert_eq!(
                modes[0]["points"].as_array().unwrap().len(),
                steps,
                "{model}"
            );
        }
        let worst = max_point_diff(&c, &r);
        assert!(
            worst <= 1e-4,
            "{model}: native CPU and reference differ by {worst} km"
        );
        let Some(g) = gpu_json(&run("gpu"), model) else {
            continue;
        };
        let worst = max_point_diff(&g, &r);
        assert!(
            worst <= 1e-4,
            "{model}: GPU and reference differ by {worst} km"
        );
    }
    let o = ascent(&[
        "predict",
        "--model",
        "h11-k5",
        "--weights",
        "w.safetensors",
        SAMPLE,
    ]);
    assert_eq!(
        o.status.code(),
        Some(2),
        "--model and --weights together are refused"
    );
}

/// `ascent bench --batch` beyond its limit is refused before anything is allocated or timed.
#[test]
fn bench_refuses_a_batch_beyond_its_limit() {
    let o = ascent(&["bench", "--backend", "cpu", "--batch", "1,1000000000"]);
    assert_eq!(o.status.code(), Some(1));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("1000000000") && err.contains("65536"), "{err}");
    assert!(o.stdout.is_empty(), "nothing was timed");
}

/// An input that never ends (`/dev/zero`) is refused as the device it is, and a file larger
/// than its limit by its size before a byte is read (a sparse file here), for track files and
/// weights alike; the cause is said once. A FIFO with no writer reads as empty instead of
/// blocking `open` forever.
#[test]
fn endless_and_oversized_inputs_are_refused_before_they_are_read() {
    let d = Scratch::new("predict-large");
    let big = |name: &str, len: u64| {
        let p = d.join(name);
        std::fs::File::create(&p).unwrap().set_len(len).unwrap();
        p.to_str().unwrap().to_string()
    };
    let (tracks, weights) = (
        big("tracks.txt", (1 << 30) + 1),
        big("w.safetensors", (512 << 20) + 1),
    );
    for (args, path, words) in [
        (
            vec!["predict", "/dev/zero"],
            "/dev/zero",
            "is a device, not a file",
        ),
        (
            vec!["predict", "--weights", "/dev/zero", SAMPLE],
            "/dev/zero",
            "is a device, not a file",
        ),
        (
            vec!["predict", &tracks],
            &tracks,
            "1024 MiB limit of a track file",
        ),
        (
            vec!["predict", "--weights", &weights, SAMPLE],
            &weights,
            "512 MiB limit of a weights file",
        ),
        (vec!["predict", "/tmp"], "/tmp", "is a folder, not a file"),
    ] {
        let t0 = std::time::Instant::now();
        let o = ascent(&args);
        assert_eq!(o.status.code(), Some(1), "{args:?}");
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(err.contains(path) && err.contains(words), "{args:?}: {err}");
        assert_eq!(
            err.matches(words).count(),
            1,
            "the cause is printed once: {err}"
        );
        assert!(
            t0.elapsed().as_secs() < 20,
            "{args:?}: refused after {:?}",
            t0.elapsed()
        );
    }
    #[cfg(unix)]
    {
        let fifo = d.join("no-writer.fifo");
        let c = std::ffi::CString::new(fifo.to_str().unwrap()).unwrap();
        // SAFETY: mkfifo on a NUL-terminated path this test owns.
        assert_eq!(unsafe { libc::mkfifo(c.as_ptr(), 0o600) }, 0);
        let t0 = std::time::Instant::now();
        let o = ascent(&["predict", fifo.to_str().unwrap()]);
        assert_eq!(o.status.code(), Some(1));
        assert!(
            t0.elapsed().as_secs() < 20,
            "a FIFO without a writer hung for {:?}",
            t0.elapsed()
        );
    }
}

/// Histories far outside the model's range (x = 1e30 and 3e38 km) never reach the output as
/// NaN or infinity (JSON `null`): such an aircraft is listed as skipped with the reason and its
/// line (the plausibility envelope refuses it first; the non-finite guard behind it is tested in
/// `forecast.rs`), and every aircraft is accounted for, on every backend that runs here.
#[test]
fn forecasts_that_overflow_are_skipped_with_a_reason_not_printed_as_null() {
    let mut rows = String::new();
    for t in 0..11 {
        rows += &format!("{t} 1 {:.4} 0.1 0.5\n", 0.05 * t as f64);
        rows += &format!("{t} 2 {:e} 0 0.5\n", 1e30 + 1e29 * t as f64);
        rows += &format!("{t} 3 3e38 {:.3} 0.5\n", 0.01 * t as f64);
    }
    let d = Scratch::new("predict-far");
    let scene = d.join("far.txt");
    std::fs::write(&scene, rows).unwrap();
    for backend in ["cpu", "reference", "gpu"] {
        let o = ascent(&["predict", "--backend", backend, scene.to_str().unwrap()]);
        if backend == "gpu" && !o.status.success() {
            let required = std::env::var("ASCENT_REQUIRE_GPU").is_ok_and(|v| v == "1");
            assert!(
                !required,
                "GPU run failed: {}",
                String::from_utf8_lossy(&o.stderr)
            );
            eprintln!("SKIPPED gpu: no adapter");
            continue;
        }
        assert!(
            o.status.success(),
            "{backend}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
        let text = String::from_utf8_lossy(&o.stdout);
        assert!(
            !text.contains("null"),
            "{backend}: a non-finite value reached the output"
        );
        let v: serde_json::Value = serde_json::from_str(&text).unwrap();
        let n = v["aircraft"].as_array().unwrap().len() + v["skipped"].as_array().unwrap().len();
        assert_eq!(n, 3, "{backend}: every aircraft is predicted or skipped");
        let skipped = v["skipped"].as_array().unwrap();
        assert_eq!(skipped.len(), 2, "{backend}: {skipped:?}");
        for s in skipped {
            assert!(
                s["reason"].as_str().unwrap().contains("envelope"),
                "{backend}: {s}"
            );
            assert!(s["line"].as_u64().is_some(), "{backend}: {s}");
        }
    }
}

/// `ascent eval`'s window and batch flags are bounded: a value that wrapped or aborted before is
/// a clear error naming the flag and the limit.
#[test]
fn eval_refuses_window_flags_beyond_their_limits() {
    for (flag, value, what) in [
        ("--fut-step", "18446744073709551615", "fut_step"),
        ("--fut-len", "1000000000000", "fut_len"),
        ("--hist-len", "5000", "hist_len"),
        ("--stride", "100000000000", "stride"),
        ("--batch", "100000000", "--batch"),
    ] {
        let o = ascent(&["eval", "--baseline", "cv", flag, value, SAMPLE]);
        assert_eq!(o.status.code(), Some(1), "{flag} {value}");
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(
            err.contains(what) && err.contains("LIMITS.md"),
            "{flag}: {err}"
        );
    }
}

/// On a server without a desktop session (no `XDG_RUNTIME_DIR`), the README's first command
/// prints its forecast and nothing that reads as an error: Mesa's Vulkan device-select layer
/// used to print `error: XDG_RUNTIME_DIR is invalid ...` twice from the `auto` adapter probe.
#[test]
fn no_session_environment_prints_no_error_lines() {
    let o = Command::new(env!("CARGO_BIN_EXE_ascent"))
        .args(["predict", SAMPLE])
        .env_remove("XDG_RUNTIME_DIR")
        .env_remove("NODEVICE_SELECT")
        .output()
        .expect("run ascent");
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{err}");
    assert!(
        !err.lines().any(|l| l.starts_with("error")),
        "stderr has error lines:\n{err}"
    );
}

#[test]
fn a_scene_warns_only_where_the_model_never_trained() {
    // LFBO is one of the generalist's 19 real fields (its weights' `ascent.fields`); Francazal,
    // 9 km south of it, is not; the KBTP-only model trained in KBTP's frame alone.
    let d = Scratch::new("scene-warnings");
    let csv = d.join("lfbo.csv");
    let rows: String = (0..20)
        .map(|t| format!("{t},A1,{:.6},1.3500,2500\n", 43.60 + 0.001 * t as f64))
        .collect();
    std::fs::write(&csv, format!("time_s,id,lat,lon,alt_ft\n{rows}")).unwrap();
    let csv = csv.to_str().unwrap();
    let scenes = concat!(env!("CARGO_MANIFEST_DIR"), "/scenes");
    let kbtp_only = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/weights/ascent-kbtp-h11-k5.safetensors"
    );
    let warnings = |args: &[&str]| {
        let o = ascent(args);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        String::from_utf8_lossy(&o.stderr)
            .lines()
            .filter(|l| l.starts_with("warning:"))
            .map(str::to_string)
            .collect::<Vec<_>>()
    };
    let lfbo = format!("{scenes}/lfbo.json");
    let lfbf = d.join("lfbf.json");
    std::fs::write(
        &lfbf,
        r#"{"name": "LFBF", "origin_lat_deg": 43.5456, "origin_lon_deg": 1.3678, "x_bearing_deg": 146.0}"#,
    )
    .unwrap();
    let lfbf = lfbf.to_str().unwrap();
    assert_eq!(
        warnings(&["convert", "--scene", &lfbo, csv]),
        Vec::<String>::new()
    );
    let w = warnings(&["convert", "--scene", lfbf, csv]);
    assert!(
        w.len() == 1 && w[0].contains("19 real fields") && w[0].contains("`LFBF`"),
        "{w:?}"
    );
    let w = warnings(&["convert", "--weights", kbtp_only, "--scene", &lfbo, csv]);
    assert!(
        w.len() == 1 && w[0].contains("untested") && w[0].contains("`KBTP`"),
        "{w:?}"
    );
}

#[test]
fn model_describes_where_a_model_trained() {
    // The same facts the warnings above rest on, asked for directly.
    let o = ascent(&["model", "--model", "h16-k5", "--json"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let j: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(j["config"]["hist_len"], 4);
    assert_eq!(j["config"]["fut_dt_s"], 5.0);
    let fields: Vec<&str> = j["fields"]
        .as_array()
        .unwrap()
        .iter()
        .map(|f| f["name"].as_str().unwrap())
        .collect();
    assert_eq!(fields.len(), 19, "{fields:?}");
    assert!(
        fields.contains(&"LFBO") && fields.contains(&"YSSY"),
        "{fields:?}"
    );
    assert!(
        j["metadata"]["ascent.calibration.temperature"].is_string(),
        "{j}"
    );
    assert!(j["metadata"].get("ascent.config").is_none(), "{j}");

    let o = ascent(&["model", "--model", "kbtp-h11-k5"]);
    assert!(o.status.success());
    let t = String::from_utf8_lossy(&o.stdout);
    assert!(t.contains("real fields: none listed"), "{t}");
    assert!(t.contains("K = 5 modes") && t.contains("KBTP"), "{t}");

    let o = ascent(&["model", "--weights", "/nonexistent/w.safetensors"]);
    assert!(!o.status.success());
    assert!(
        String::from_utf8_lossy(&o.stderr).contains("/nonexistent/w.safetensors"),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
}

#[test]
fn an_aircraft_without_one_whole_second_is_skipped_with_the_reason() {
    // BBB's one sample and CCC's two lie between whole seconds: the 1 Hz resampling gives them
    // no row, so they are in no scene; they must still be listed, not vanish.
    let d = Scratch::new("unrowed");
    let mut csv = String::from("time_s,id,lat,lon,alt_ft\n");
    for t in 0..30 {
        csv += &format!("{t},AAA,{:.5},1.36,2500\n", 43.62 + 0.0005 * f64::from(t));
    }
    csv += "10.5,BBB,43.63,1.37,2600\n29.2,CCC,43.64,1.37,2600\n29.6,CCC,43.641,1.37,2600\n";
    let path = d.join("frac.csv");
    std::fs::write(&path, csv).unwrap();
    let scene = concat!(env!("CARGO_MANIFEST_DIR"), "/scenes/lfbo.json");
    let o = ascent(&[
        "predict",
        "--backend",
        "cpu",
        "--scene",
        scene,
        path.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let skipped: Vec<(&str, u64)> = v["skipped"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|s| s["reason"].as_str().unwrap().contains("no 1 Hz track"))
        .map(|s| (s["id"].as_str().unwrap(), s["line"].as_u64().unwrap()))
        .collect();
    assert_eq!(skipped, [("BBB", 32), ("CCC", 34)]);
    assert_eq!(v["aircraft"].as_array().unwrap().len(), 1);
}
