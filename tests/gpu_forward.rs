//! The WGSL forward pass against the f64 CPU reference: end to end for several batch sizes and
//! configs, and stage by stage through the taps of both paths. Outputs are poisoned with NaN
//! before every run, so an element a kernel fails to write fails the test.
//!
//! Tolerances: final positions within 1e-4 km, probabilities within 1e-5, every stage within a
//! relative 1e-4 (absolute floor 1e-5) of the reference.
//!
//! The tests named `shape_class_*` run one forward, taps on, for each shape the planner treats
//! differently (fused default, T = 4, D = 64, the 16 KiB split layout, staged T = 40 and K = 20,
//! staged forced). `scripts/test.sh` runs them, with `gpu_ops`, for every variant beyond the
//! first (driver, kernel family, block height, reductions); the whole file runs once.

mod common;

use ascent::cpu::{self, Stages};
use ascent::gpu::{Engine, EngineOptions, ExecPath, PathChoice};
use ascent::{Config, Weights};
use common::{gpu_engine, random_tracks, seed, Tolerance};

fn opts() -> EngineOptions {
    EngineOptions {
        poison_outputs: true,
        ..EngineOptions::default()
    }
}

fn f64s(v: &[f32]) -> Vec<f64> {
    v.iter().map(|&x| x as f64).collect()
}

/// Every tap of workgroup `wg` (first aircraft `b`) against the reference stages, in plan order,
/// so a failure names the first stage where GPU and CPU part.
fn check_taps(engine: &Engine, s: &Stages, wg: usize) {
    for tap in &engine.plan().taps {
        let got = f64s(engine.taps(&tap.name, wg).expect("tap present"));
        let want: Vec<f64> = match tap.name.as_str() {
            "tokens" => s.tokens.clone(),
            "aux" => {
                let (f, p) = (s.frame, s.position);
                vec![
                    f.cg, f.sg, f.ct, f.st, p[0], p[1], p[2], 0.0, p[0], p[1], p[2], f.sg, f.cg,
                    f.st, f.ct, 0.0,
                ]
            }
            "final_norm" => s.final_norm.clone(),
            "pooled" => s.pooled.clone(),
            "pooled_plus_pose" => s.pooled.iter().zip(&s.pose).map(|(a, b)| a + b).collect(),
            "modes" => s.modes.clone(),
            "speed" => s.speed.clone(),
            "yaw" => s.yaw.clone(),
            "pitch" => s.pitch.clone(),
            "score" => s.score.clone(),
            name => {
                let mut parts = name.split('.');
                let (_, l, what) = (parts.next(), parts.next().unwrap(), parts.next().unwrap());
                let b = &s.blocks[l.parse::<usize>().unwrap()];
                match what {
                    "norm1" => b.norm1.clone(),
                    "resid" => b.resid.clone(),
                    "norm2" => b.norm2.clone(),
                    "out" => b.out.clone(),
                    _ => panic!("unknown tap {name}"),
                }
            }
        };
        assert_eq!(got.len(), want.len(), "tap {} length", tap.name);
        Tolerance::STAGE.check(
            &format!("workgroup {wg}, stage `{}`", tap.name),
            &got,
            &want,
        );
    }
}

/// Runs `cfg` with `batch` random aircraft: end to end (subset for large batches) and, with
/// taps, stage by stage for the first and last workgroups.
fn run_case(
    name: &str,
    cfg: &Config,
    batch: usize,
    o: EngineOptions,
    want: Option<ExecPath>,
) -> Option<Engine> {
    let s = seed(
        name,
        7 + batch as u64 + cfg.hist_len as u64 * 31 + cfg.modes as u64 * 131,
    );
    let w = Weights::random(cfg, s).unwrap();
    let mut engine = gpu_engine(&w, &o)?;
    if let Some(p) = want {
        assert_eq!(engine.path(), p, "{name}: path");
    }
    let hs = random_tracks(cfg, batch, s + 1);
    let gpu = engine.predict(&hs).unwrap();
    assert_eq!(gpu.len(), batch);
    if o.taps {
        let tile = engine.plan().tile;
        let last = (batch - 1) / tile;
        for wg in [0, last] {
            check_taps(&engine, &cpu::stages(&w, &hs[wg * tile]), wg);
        }
    }
    let check: Vec<usize> = if batch <= 64 {
        (0..batch).collect()
    } else {
        (0..batch).step_by(97).chain([batch - 1]).collect()
    };
    common::check_against_reference(&w, &hs, &gpu, &check);
    let st = engine.stats().clone();
    assert_eq!(
        (st.aircraft, st.parts, st.submissions, st.readbacks),
        (batch, 1, 1, 1),
        "{name}: stats"
    );
    let expect_dispatches = if engine.path() == ExecPath::Fused {
        1
    } else {
        engine.plan().stages.len() as u32
    };
    assert_eq!(st.dispatches, expect_dispatches, "{name}: dispatches");
    Some(engine)
}

#[test]
fn fused_default_config_for_batches_of_1_7_64_1000() {
    let cfg = Config::default();
    for b in [1, 7, 64, 1000] {
        run_case(
            &format!("default B={b}"),
            &cfg,
            b,
            opts(),
            Some(ExecPath::Fused),
        );
    }
}

#[test]
fn shape_class_fused_default_taps_match_every_stage() {
    let o = EngineOptions {
        taps: true,
        ..opts()
    };
    run_case(
        "taps default B=7",
        &Config::default(),
        7,
        o,
        Some(ExecPath::Fused),
    );
}

#[test]
fn shape_class_sixteen_kib_layout_splits_heads_and_ffn() {
    // On a 16 KiB device the planner takes one attention head at a time and FFN chunks.
    let o = EngineOptions {
        taps: true,
        workgroup_memory_limit: Some(16384),
        ..opts()
    };
    if let Some(e) = run_case(
        "16 KiB default B=7",
        &Config::default(),
        7,
        o,
        Some(ExecPath::Fused),
    ) {
        let p = e.plan();
        assert!(
            p.heads_per_group < 8 && p.ffn_chunk < 256,
            "heads {} chunk {}",
            p.heads_per_group,
            p.ffn_chunk
        );
        assert!(p.act_words * 4 <= 16384);
    }
}

#[test]
fn shape_class_short_history_and_narrow_model() {
    let t4 = common::short_history_config();
    run_case(
        "T=4 B=7",
        &t4,
        7,
        EngineOptions {
            taps: true,
            ..opts()
        },
        None,
    );
    let d64 = common::narrow_config();
    run_case(
        "D=64 B=64",
        &d64,
        64,
        EngineOptions {
            taps: true,
            ..opts()
        },
        None,
    );
}

fn sixteen_kib_taps() -> EngineOptions {
    EngineOptions {
        taps: true,
        workgroup_memory_limit: Some(16384),
        ..opts()
    }
}

#[test]
fn shape_class_long_history_and_many_modes_run_the_staged_path_when_they_do_not_fit() {
    let t40 = Config {
        hist_len: 40,
        ..Config::default()
    };
    run_case(
        "T=40 B=7",
        &t40,
        7,
        sixteen_kib_taps(),
        Some(ExecPath::Staged),
    );
    let k20 = Config {
        hist_len: 40,
        modes: 20,
        ..Config::default()
    };
    run_case(
        "T=40 K=20 B=7",
        &k20,
        7,
        sixteen_kib_taps(),
        Some(ExecPath::Staged),
    );
}

#[test]
fn many_modes_on_the_staged_path_for_a_batch_of_64() {
    let k20 = Config {
        modes: 20,
        ..Config::default()
    };
    run_case(
        "K=20 B=64",
        &k20,
        64,
        sixteen_kib_taps(),
        Some(ExecPath::Staged),
    );
}

#[test]
fn shape_class_staged_path_can_be_forced_and_agrees() {
    let o = EngineOptions {
        path: PathChoice::Staged,
        taps: true,
        ..opts()
    };
    run_case(
        "staged default B=7",
        &Config::default(),
        7,
        o,
        Some(ExecPath::Staged),
    );
}

#[test]
fn tiles_of_several_aircraft_with_a_ragged_last_tile() {
    let cfg = Config {
        d_model: 64,
        n_heads: 4,
        head_hidden: 128,
        ffn_dim: 128,
        ..Config::default()
    };
    let o = EngineOptions {
        tile: Some(2),
        taps: true,
        ..opts()
    };
    if let Some(e) = run_case("tile 2 B=7", &cfg, 7, o, Some(ExecPath::Fused)) {
        assert_eq!(e.plan().tile, 2);
        assert_eq!(e.stats().workgroups, 4);
    }
}

#[test]
fn buffers_are_reused_and_results_do_not_depend_on_the_batch() {
    let cfg = Config {
        d_model: 64,
        n_heads: 4,
        head_hidden: 128,
        ffn_dim: 128,
        ..Config::default()
    };
    let w = Weights::random(&cfg, seed("reuse", 3)).unwrap();
    let Some(mut e) = gpu_engine(&w, &opts()) else {
        return;
    };
    let hs = random_tracks(&cfg, 40, 4);
    let big = e.predict(&hs).unwrap();
    let small = e.predict(&hs[..5]).unwrap();
    assert_eq!(
        &big.positions[..small.positions.len()],
        &small.positions[..]
    );
    assert!(e.predict(&[]).unwrap().is_empty());
    assert_eq!(e.stats().dispatches, 0);
    let again = e.predict(&hs).unwrap();
    assert_eq!(again, big);
    let mut bad = hs.clone();
    bad[3].points.truncate(5);
    let err = e.predict(&bad).unwrap_err().to_string();
    assert!(err.contains("aircraft at batch index 3"), "{err}");
}

#[test]
fn forcing_the_fused_path_on_a_config_that_cannot_fit_is_a_clear_error() {
    let cfg = Config {
        hist_len: 40,
        ..Config::default()
    };
    let w = Weights::random(&cfg, 1).unwrap();
    let o = EngineOptions {
        path: PathChoice::Fused,
        workgroup_memory_limit: Some(16384),
        ..opts()
    };
    if ascent::gpu::list_adapters(None).is_empty() {
        return;
    }
    let err = Engine::new(&w, &o).err().expect("must fail").to_string();
    assert!(
        err.contains("fused path does not fit") && err.contains("--backend cpu"),
        "{err}"
    );
}

#[test]
fn both_register_block_heights_of_the_gpu_family_match_the_reference() {
    use ascent::gpu::kernels::BlockRows;
    use ascent::gpu::{KernelChoice, Kernels};
    // A tile of 2 (what 32 KiB holds) at T = 11 is 22 token rows: three 8-row blocks, the last
    // two rows clamped; the heads' 10 rows one 8-row block and a 4-row remainder. B = 7 leaves
    // a ragged last tile. Each height alone, taps on.
    for rows in [BlockRows::Four, BlockRows::Eight] {
        let o = EngineOptions {
            kernels: KernelChoice::Force(Kernels::Gpu),
            block_rows: Some(rows),
            tile: Some(2),
            taps: true,
            ..opts()
        };
        let name = format!("{}-row blocks B=7", rows.rows());
        if let Some(e) = run_case(&name, &Config::default(), 7, o, Some(ExecPath::Fused)) {
            assert_eq!(e.stats().block_rows, Some(rows), "{name}");
        }
    }
    // The CPU family has no block height to report.
    let o = EngineOptions {
        kernels: KernelChoice::Force(Kernels::Cpu),
        ..opts()
    };
    if let Some(e) = run_case("cpu family B=2", &Config::small(), 2, o, None) {
        assert_eq!(e.stats().block_rows, None);
    }
}
