//! The WGSL forward pass against the CPU reference: end to end for several batch sizes and
//! configs, and stage by stage through the taps of the fused (and staged) path.

mod common;

use ascent::cpu;
use ascent::gpu::{EngineOptions, ExecPath};
use ascent::{Config, Weights};
use common::{gpu_engine, random_tracks, seed, Tolerance};

fn positions_f64(p: &ascent::Predictions) -> Vec<f64> {
    p.positions.iter().flatten().map(|&v| v as f64).collect()
}

/// Runs `cfg` with `batch` aircraft on the GPU and checks positions (1e-4 km) and probabilities
/// against the f64 reference.
fn check_end_to_end(cfg: &Config, batch: usize, opts: &EngineOptions, want_path: Option<ExecPath>) {
    let s = seed(
        &format!(
            "end_to_end B={batch} T={} K={} D={}",
            cfg.hist_len, cfg.modes, cfg.d_model
        ),
        1000 + batch as u64,
    );
    let w = Weights::random(cfg, s).unwrap();
    let Some(mut engine) = gpu_engine(&w, opts) else {
        return;
    };
    if let Some(p) = want_path {
        assert_eq!(engine.path(), p);
    }
    let hs = random_tracks(cfg, batch, s + 1);
    let gpu = engine.predict(&hs).unwrap();
    let refp: Vec<cpu::Stages> = hs.iter().map(|h| cpu::stages(&w, h)).collect();
    let want_pos: Vec<f64> = refp
        .iter()
        .flat_map(|s| s.scene_traj.iter().flatten().copied())
        .collect();
    let want_prob: Vec<f64> = refp
        .iter()
        .flat_map(|s| s.probabilities.iter().copied())
        .collect();
    Tolerance::POSITION_KM.check("positions (km)", &positions_f64(&gpu), &want_pos);
    let prob: Vec<f64> = gpu.probabilities.iter().map(|&v| v as f64).collect();
    Tolerance {
        rel: 0.0,
        abs: 1e-5,
    }
    .check("probabilities", &prob, &want_prob);
    let st = engine.stats();
    assert_eq!(st.aircraft, batch);
    assert_eq!(st.submissions, 1);
    if engine.path() == ExecPath::Fused {
        assert_eq!(st.dispatches, 1);
    }
}

#[test]
fn fused_default_config_matches_reference_for_several_batch_sizes() {
    let cfg = Config::default();
    for b in [1, 7, 64, 1000] {
        check_end_to_end(&cfg, b, &EngineOptions::default(), Some(ExecPath::Fused));
    }
}
