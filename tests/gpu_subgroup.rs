//! Subgroup reductions (`Reductions::Subgroup`: LayerNorm's sums with `subgroupAdd`,
//! shaders/layer_norm_subgroup.wgsl). Where the device has the `subgroups` feature (lavapipe,
//! subgroups of 8 lanes): the forward pass in both kernel families, f32 and f16 weights, fused
//! and staged, several sizes, against the f64 reference within the f32 tolerances (1e-4 km,
//! 1e-5; f16 against its rounded weights), outputs poisoned, and the engine reports the
//! reductions it ran. Where it does not (llvmpipe's GL): forcing them is an error that names the
//! feature. A Vulkan adapter without the feature fails the test under ASCENT_REQUIRE_GPU=1, so
//! CI cannot silently stop testing this path. The parity matrix under subgroups is paid for once,
//! by `scripts/test.sh`: it runs every op against its CPU twin (`gpu_ops`) and one forward per
//! shape class stage by stage (`gpu_forward`'s `shape_class_*`) with `ASCENT_REDUCTIONS=subgroup`
//! in both kernel families on lavapipe. Here: one multi-tile batch per family and f16 weights,
//! which those runs do not reach, and the refusal.

mod common;

use ascent::gpu::{
    Engine, EngineOptions, ExecPath, KernelChoice, Kernels, Reductions, WeightFormat,
};
use ascent::{Config, Weights};
use common::{gpu_engine, linear_weights_rounded_to_f16, random_tracks, seed};

fn opts(kernels: Kernels, weights: WeightFormat) -> EngineOptions {
    EngineOptions {
        kernels: KernelChoice::Force(kernels),
        weights: Some(weights),
        reductions: Some(Reductions::Subgroup),
        poison_outputs: true,
        ..EngineOptions::default()
    }
}

/// Whether the default adapter's device has subgroups; `None` without an adapter (skipped).
fn has_subgroups() -> Option<bool> {
    let w = Weights::random(&Config::small(), 1).unwrap();
    let plain = EngineOptions {
        reductions: Some(Reductions::Workgroup),
        ..EngineOptions::default()
    };
    let e = gpu_engine(&w, &plain)?;
    let has = e.device_features().contains(wgpu::Features::SUBGROUP);
    let require = std::env::var("ASCENT_REQUIRE_GPU").is_ok_and(|v| v == "1");
    if !has && require && e.adapter_info().backend == wgpu::Backend::Vulkan {
        panic!(
            "the Vulkan adapter `{}` offers no subgroups: the subgroup path would go untested (lavapipe offers them)",
            e.adapter_info().name
        );
    }
    Some(has)
}

fn run_case(name: &str, cfg: &Config, batch: usize, o: EngineOptions, want: Option<ExecPath>) {
    let s = seed(name, 11 + batch as u64);
    let w = Weights::random(cfg, s).unwrap();
    let mut engine = Engine::new(&w, &o).unwrap_or_else(|e| panic!("{name}: {e}"));
    assert_eq!(engine.reductions(), Reductions::Subgroup, "{name}");
    if let Some(p) = want {
        assert_eq!(engine.path(), p, "{name}: path");
    }
    let hs = random_tracks(cfg, batch, s + 1);
    let got = engine.predict(&hs).unwrap();
    assert_eq!(engine.stats().reductions, Reductions::Subgroup, "{name}");
    let held = match engine.weight_format() {
        WeightFormat::F32 => w.clone(),
        WeightFormat::F16 => linear_weights_rounded_to_f16(&w),
    };
    let check: Vec<usize> = (0..batch).collect();
    common::check_against_reference(&held, &hs, &got, &check);
    eprintln!("{name}: matches the f64 reference");
}

#[test]
fn subgroup_reductions_match_the_reference_where_the_device_has_subgroups() {
    let Some(true) = has_subgroups() else {
        eprintln!("no subgroups on this adapter: the refusal is tested instead");
        return;
    };
    let cfg = Config::default();
    for kernels in [Kernels::Cpu, Kernels::Gpu] {
        run_case(
            &format!("{kernels} default B=64"),
            &cfg,
            64,
            opts(kernels, WeightFormat::F32),
            Some(ExecPath::Fused),
        );
    }
    run_case(
        "gpu f16 B=64",
        &cfg,
        64,
        opts(Kernels::Gpu, WeightFormat::F16),
        Some(ExecPath::Fused),
    );
}

#[test]
fn subgroup_reductions_are_refused_where_the_device_has_none() {
    let Some(false) = has_subgroups() else {
        eprintln!("this adapter has subgroups: the parity test covers it");
        return;
    };
    let w = Weights::random(&Config::small(), 2).unwrap();
    match Engine::new(&w, &opts(Kernels::Gpu, WeightFormat::F32)) {
        Ok(_) => panic!("subgroup reductions were built on a device without subgroups"),
        Err(e) => {
            let msg = e.to_string();
            assert!(
                msg.contains("SUBGROUP") && msg.contains("workgroup reductions"),
                "{msg}"
            );
        }
    }
}
