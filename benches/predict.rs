//! End-to-end `predict` latency (upload, forward, readback) for the named batch sizes, on the GPU
//! engine (whatever adapter is present; pick one with `WGPU_BACKEND`), the native CPU backend, and
//! the f64 CPU reference.
//! Run: `cargo bench --bench predict`. Random weights with the default config (the trained
//! model's shapes and cost) and simulated tracks.
//!
//! divan rather than criterion: a fraction of the dependencies (no plotting or rayon stack) on a
//! small shared build machine, and `args` gives the batch-size table directly. The `ascent bench`
//! subcommand is the tool for reports and peers; this target is for quick A/B runs of a change.

use std::sync::Mutex;

use ascent::bench::random_tracks;
use ascent::gpu::{Engine, EngineOptions};
use ascent::{Config, Weights};
use divan::Bencher;

const BATCHES: [usize; 6] = [1, 8, 32, 256, 1024, 4096];

fn main() {
    divan::main();
}

fn weights() -> Weights {
    Weights::random(&Config::default(), 0).expect("default config is valid")
}

/// One engine for every batch size, built on first use (pipeline compilation is not timed).
fn engine() -> &'static Mutex<Option<Engine>> {
    static ENGINE: std::sync::OnceLock<Mutex<Option<Engine>>> = std::sync::OnceLock::new();
    ENGINE.get_or_init(|| {
        let e = Engine::new(&weights(), &EngineOptions::default());
        if let Err(err) = &e {
            eprintln!("SKIPPED gpu benches: {err}");
        }
        Mutex::new(e.ok())
    })
}

#[divan::bench(args = BATCHES, sample_count = 20)]
fn gpu(bencher: Bencher, batch: usize) {
    let mut guard = engine().lock().unwrap_or_else(|p| p.into_inner());
    let Some(engine) = guard.as_mut() else {
        return;
    };
    let hs = random_tracks(engine.config(), batch, 1);
    engine.predict(&hs).expect("warm-up predict");
    bencher
        .counter(divan::counter::ItemsCount::new(batch))
        .bench_local(|| engine.predict(&hs).expect("predict"));
}

#[divan::bench(args = BATCHES, sample_count = 20)]
fn cpu_native(bencher: Bencher, batch: usize) {
    let w = weights();
    let mut engine = ascent::native::CpuEngine::new(&w, &Default::default()).expect("CPU engine");
    let hs = random_tracks(&w.config, batch, 1);
    let mut out = ascent::Predictions::empty(&w.config);
    engine.predict_into(&hs, &mut out).expect("warm-up predict");
    bencher
        .counter(divan::counter::ItemsCount::new(batch))
        .bench_local(|| engine.predict_into(&hs, &mut out).expect("predict"));
}

#[divan::bench(args = BATCHES, sample_count = 5, sample_size = 1)]
fn cpu_reference(bencher: Bencher, batch: usize) {
    let w = weights();
    let hs = random_tracks(&w.config, batch, 1);
    bencher
        .counter(divan::counter::ItemsCount::new(batch))
        .bench_local(|| ascent::cpu::forward(&w, &hs).expect("forward"));
}
