//! Writes every WGSL module and compute pipeline the engine can build, for a second WGSL
//! compiler: `cargo run --example dump_wgsl -- DIR`. DIR gets `<module>.wgsl` per module (the text
//! the engine compiles) and `pipelines.json`: each pipeline's module, entry point, override
//! constants, bind group layout and the workgroup memory it declares. `tests/browser/` compiles
//! them all with Chromium's WebGPU (`scripts/check-wgsl-chromium.sh`).
//!
//! Every pipeline means: for each variant ([`Variant::ALL`]: kernel family, weight format,
//! reductions), each config below and each workgroup-memory budget in
//! [`BUDGETS_BYTES`], the path and plan `Engine::new` chooses (`gpu::path::select`, auto and
//! forced staged), at each workgroup size in [`WORKGROUP_SIZES`]; plus the op-test pipeline,
//! sized to the whole budget as `Engine::run_plan` sizes it. The WGSL text does not depend on
//! the config (shapes are plan arguments), only the override values do. The text is written for
//! a browser ([`Compiler::Browser`]: subgroup modules start with `enable subgroups;`), and each
//! pipeline lists the WebGPU features its device needs.
//!
//! `WG` and `SMEM_VEC4S` only size loops and the workgroup array: pipelines that differ in
//! nothing else compile the same code, and only the limits they meet differ. So `pipelines.json`
//! lists, per module, entry point and `BLOCK_ROWS` (which picks code), the smallest and the
//! largest of them (by workgroup size, then workgroup memory: the first to meet an override
//! expression's lower bounds, the first to meet WebGPU's limits); `coveredBy` names the
//! compiled pipeline each other one shares its code with. `--all` lists every pipeline instead.

use std::collections::{BTreeMap, BTreeSet};
use std::path::PathBuf;

use ascent::gpu::kernels::{BlockRows, Kernels};
use ascent::gpu::packed::PackedWeights;
use ascent::gpu::path::{select, PathChoice};
use ascent::gpu::pipeline::{bindings, storage_buffers, BindingKind, Entry, PipelineSpec};
use ascent::gpu::shaders::Module;
use ascent::gpu::variant::{Compiler, Reductions, Variant};
use ascent::{Config, Weights};
use serde_json::{json, Value};

/// Workgroup memory a device offers: WebGPU's guaranteed minimum (and many mobile GPUs), and
/// what desktop GPUs and Mesa's CPU adapters offer.
const BUDGETS_BYTES: [u32; 2] = [16384, 32768];

/// The sizes `default_workgroup_size` picks (16 on CPU adapters, 128 on GPUs) and 256, the most
/// invocations every WebGPU device allows.
const WORKGROUP_SIZES: [u32; 3] = [16, 128, 256];

/// The default config, the tests' small one, and the ones that fall back to the staged path on
/// small devices (T_h = 40, K = 20).
fn configs() -> Vec<Config> {
    let d = Config::default();
    vec![
        d.clone(),
        Config::small(),
        Config {
            hist_len: 40,
            ..d.clone()
        },
        Config {
            modes: 20,
            ..d.clone()
        },
    ]
}

fn every_pipeline() -> ascent::Result<BTreeSet<PipelineSpec>> {
    let mut specs = BTreeSet::new();
    for config in configs() {
        let weights = Weights::random(&config, 0)?;
        for variant in Variant::ALL {
            let packed = PackedWeights::build(&weights, variant.kernels, variant.weights)?;
            for budget in BUDGETS_BYTES {
                let words = (budget / 4) as usize;
                for wg in WORKGROUP_SIZES {
                    for choice in [PathChoice::Auto, PathChoice::Staged] {
                        let (path, plan) = select(&config, &packed, choice, None, words)?;
                        let entry = Entry::forward(path);
                        let spec = PipelineSpec::new(entry, variant, wg, plan.act_words);
                        // The 4-row register blocks, an override value only: checked for the
                        // GPU family's default variant at its default workgroup size.
                        if variant == Variant::family(Kernels::Gpu) && wg == 256 {
                            specs.insert(spec.with_block_rows(BlockRows::Four));
                        }
                        specs.insert(spec);
                    }
                    specs.insert(PipelineSpec::new(Entry::RunPlan, variant, wg, words));
                }
            }
        }
    }
    Ok(specs)
}

/// The pipelines that share code: same module, entry point and block height.
type CodeKey = (String, &'static str, Option<u32>);

fn code_key(s: &PipelineSpec) -> CodeKey {
    (s.module_label(), s.entry.name(), s.block_rows)
}

/// Per [`CodeKey`], the smallest and the largest pipeline by (workgroup size, workgroup memory),
/// and for every other pipeline the one of the two it shares its code with (the larger).
type Covering = (BTreeSet<PipelineSpec>, Vec<(PipelineSpec, PipelineSpec)>);

fn covering(all: &BTreeSet<PipelineSpec>) -> Covering {
    let size = |s: &PipelineSpec| (s.workgroup_size, s.smem_vec4s);
    let mut groups: BTreeMap<CodeKey, Vec<PipelineSpec>> = BTreeMap::new();
    for s in all {
        groups.entry(code_key(s)).or_default().push(*s);
    }
    let mut kept = BTreeSet::new();
    let mut covered = Vec::new();
    for specs in groups.values() {
        let lo = *specs
            .iter()
            .min_by_key(|s| size(s))
            .expect("a group is never empty");
        let hi = *specs
            .iter()
            .max_by_key(|s| size(s))
            .expect("a group is never empty");
        kept.insert(lo);
        kept.insert(hi);
        covered.extend(
            specs
                .iter()
                .filter(|s| **s != lo && **s != hi)
                .map(|s| (*s, hi)),
        );
    }
    (kept, covered)
}

fn pipeline_name(s: &PipelineSpec) -> String {
    let smem = s
        .smem_vec4s
        .map_or(String::new(), |n| format!(" SMEM_VEC4S={n}"));
    let smem = match s.block_rows {
        Some(4) => format!("{smem} BLOCK_ROWS=4"),
        _ => smem,
    };
    format!(
        "{}/{} WG={}{smem}",
        s.module_label(),
        s.entry.name(),
        s.workgroup_size
    )
}

fn binding_json(module: Module) -> Value {
    let entries: Vec<Value> = bindings(module)
        .iter()
        .map(|b| match b.kind {
            BindingKind::ReadOnlyStorage => {
                json!({"binding": b.binding, "type": "read-only-storage"})
            }
            BindingKind::Storage => json!({"binding": b.binding, "type": "storage"}),
            BindingKind::Uniform {
                min_size,
                dynamic_offset,
            } => json!({
                "binding": b.binding,
                "type": "uniform",
                "hasDynamicOffset": dynamic_offset,
                "minBindingSize": min_size,
            }),
        })
        .collect();
    Value::Array(entries)
}

/// The WebGPU names of the features a variant's device needs.
fn features_json(v: Variant) -> Value {
    match v.reductions {
        Reductions::Workgroup => json!([]),
        Reductions::Subgroup => json!(["subgroups"]),
    }
}

fn pipeline_json(s: &PipelineSpec) -> Value {
    let constants: serde_json::Map<String, Value> = s
        .constants()
        .into_iter()
        .map(|(k, v)| (k.to_string(), json!(v)))
        .collect();
    json!({
        "name": pipeline_name(s),
        "module": s.module_label(),
        "entryPoint": s.entry.name(),
        "constants": constants,
        "bindings": binding_json(s.module()),
        "features": features_json(s.variant),
        "needs": {
            "maxComputeWorkgroupStorageSize": s.workgroup_storage_bytes(),
            "maxComputeInvocationsPerWorkgroup": s.workgroup_size,
            "maxComputeWorkgroupSizeX": s.workgroup_size,
            "maxStorageBuffersPerShaderStage": storage_buffers(s.module()),
        },
    })
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let usage = "usage: cargo run --example dump_wgsl -- DIR [--all]";
    let mut dir: Option<PathBuf> = None;
    let mut all = false;
    for a in std::env::args_os().skip(1) {
        match a.to_str() {
            Some("--all") => all = true,
            _ if dir.is_none() => dir = Some(a.into()),
            _ => return Err(format!("unexpected argument {a:?}; {usage}").into()),
        }
    }
    let dir = dir.ok_or(usage)?;
    std::fs::create_dir_all(&dir)?;
    let every = every_pipeline()?;
    let (specs, covered) = if all {
        (every.clone(), Vec::new())
    } else {
        covering(&every)
    };
    // One module per (module, variant) that some pipeline uses, named as the pipelines name it.
    let modules: BTreeSet<(String, Module, Variant)> = specs
        .iter()
        .map(|s| (s.module_label(), s.module(), s.variant))
        .collect();
    for (label, m, v) in &modules {
        std::fs::write(
            dir.join(format!("{label}.wgsl")),
            m.source(*v, Compiler::Browser),
        )?;
    }
    let doc = json!({
        "modules": modules.iter().map(|(label, _, _)| json!({
            "name": label,
            "file": format!("{label}.wgsl"),
        })).collect::<Vec<_>>(),
        "pipelines": specs.iter().map(pipeline_json).collect::<Vec<_>>(),
        "coveredBy": covered.iter().map(|(s, by)| json!({
            "name": pipeline_name(s),
            "sharesCodeWith": pipeline_name(by),
        })).collect::<Vec<_>>(),
    });
    let path = dir.join("pipelines.json");
    std::fs::write(&path, serde_json::to_string_pretty(&doc)?)?;
    println!(
        "wrote {} modules and {} of the {} pipelines the engine can build to {} (the others \
         differ from a listed one only in loop and array sizes; --all lists them too)",
        modules.len(),
        specs.len(),
        every.len(),
        dir.display()
    );
    Ok(())
}
