//! `--backend auto` chooses by measurement: a GPU adapter and the native CPU backend are each timed
//! on a forward pass at start-up and the faster is kept, said on stderr and in `watch`'s status.
//! Here the adapter is Mesa's software one (lavapipe or llvmpipe, asked for with
//! `AutoOptions::software` / `ASCENT_AUTO_SOFTWARE=1`): the CPU through a rasterizer, which must
//! lose to the CPU backend. The tests assert the choice and the report, not a timing. On a machine
//! with a hardware GPU, auto measures that one instead, and only the report's consistency is checked.

use std::process::Command;

use ascent::predictor::{hardware_adapter, AutoOptions};
use ascent::{Backend, Config, Predictor, PredictorOptions, Weights};

mod common;
use common::Scratch;

/// Whether a GPU engine builds here (a loud skip without one, a failure with
/// `ASCENT_REQUIRE_GPU=1`).
fn adapter_here(w: &Weights) -> bool {
    common::gpu_engine(w, &Default::default()).is_some()
}

#[test]
fn a_software_adapter_is_measured_against_the_cpu_backend_and_loses() {
    let w = Weights::random(&Config::default(), 3).unwrap();
    if !adapter_here(&w) {
        return;
    }
    let opts = PredictorOptions {
        auto: AutoOptions {
            batch: 24,
            software: true,
            ..Default::default()
        },
        ..Default::default()
    };
    let started = std::time::Instant::now();
    let (p, report) = Predictor::choose(&w, &opts).unwrap();
    let m = report
        .measured
        .clone()
        .expect("a GPU adapter was there: both were timed");
    eprintln!("{m} (choose took {:.2} s)", started.elapsed().as_secs_f64());
    assert_eq!(m.batch, 24);
    assert!(m.gpu_ms > 0.0 && m.cpu_ms > 0.0);
    assert_eq!(
        p.backend(),
        m.chose,
        "the kept backend is the one the report names"
    );
    let line = report.line().unwrap();
    assert!(
        line.contains("measured a forward pass of 24 aircraft"),
        "{line}"
    );
    if hardware_adapter().is_some() {
        assert_eq!(m.chose == Backend::Gpu, m.gpu_ms < m.cpu_ms, "{m}");
        return;
    }
    assert_eq!(m.chose, Backend::Cpu, "the software adapter won: {m}");
    assert!(line.ends_with("kept the CPU"), "{line}");
    assert!(report
        .passed_over
        .unwrap()
        .contains("the GPU was the slower"));
    assert!(
        p.describe().starts_with("cpu: native f32"),
        "{}",
        p.describe()
    );
}

#[test]
fn without_software_adapters_auto_says_why_the_gpu_was_passed_over() {
    if hardware_adapter().is_some() {
        eprintln!("SKIPPED: a hardware GPU adapter is here; auto measures it instead");
        return;
    }
    let w = Weights::random(&common::small_config(), 4).unwrap();
    let (p, report) = Predictor::choose(&w, &PredictorOptions::default()).unwrap();
    assert_eq!(p.backend(), Backend::Cpu);
    assert_eq!(report.measured, None, "nothing was timed");
    assert!(report.line().unwrap().contains("no hardware GPU adapter"));
}

#[test]
fn watch_reports_auto_s_measurement_on_stderr_and_in_its_status() {
    let w = Weights::random(&Config::default(), 3).unwrap();
    if !adapter_here(&w) {
        return;
    }
    let dir = Scratch::new("auto-watch");
    let sbs = dir.path().join("replay.sbs");
    let jsonl = dir.path().join("watch.jsonl");
    let bin = env!("CARGO_BIN_EXE_ascent");
    let sim = Command::new(bin)
        .args([
            "simulate",
            "--sbs",
            sbs.to_str().unwrap(),
            "--hours",
            "0.02",
        ])
        .args(["--max-aircraft", "3", "--seed", "5"])
        .output()
        .unwrap();
    assert!(
        sim.status.success(),
        "{}",
        String::from_utf8_lossy(&sim.stderr)
    );
    let o = Command::new(bin)
        .args([
            "watch",
            "--sbs-file",
            sbs.to_str().unwrap(),
            "--speed",
            "max",
        ])
        .args(["--backend", "auto", "--out-jsonl", jsonl.to_str().unwrap()])
        .env("ASCENT_AUTO_SOFTWARE", "1")
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{err}");
    let said = err
        .lines()
        .find(|l| l.starts_with("backend auto: measured a forward pass of 32 aircraft: gpu `"))
        .unwrap_or_else(|| panic!("no measurement on stderr:\n{err}"));
    let last: serde_json::Value = serde_json::from_str(
        std::fs::read_to_string(&jsonl)
            .unwrap()
            .lines()
            .last()
            .expect("at least one update"),
    )
    .unwrap();
    let status = &last["status"];
    assert_eq!(
        status["backend_auto"].as_str(),
        Some(said.trim_start_matches("backend auto: ")),
        "the status says what stderr said"
    );
    if hardware_adapter().is_none() {
        assert!(said.ends_with("kept the CPU"), "{said}");
        assert!(status["backend"]
            .as_str()
            .unwrap()
            .starts_with("cpu: native f32"));
    }
}
