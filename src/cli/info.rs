//! `ascent info`: the GPU adapters wgpu finds, and what the engine would do on each.

use ascent::gpu::{list_adapters, AdapterChoice, Engine, EngineOptions};

#[derive(clap::Args, Debug)]
pub struct Args {
    /// Weights whose plan to show (default: the embedded h11-k5 model, else the default config).
    #[command(flatten)]
    model: super::ModelArgs,
}

pub fn run(a: Args) -> anyhow::Result<()> {
    let adapters = list_adapters(None);
    if adapters.is_empty() {
        println!(
            "no GPU adapter found (WGPU_BACKEND={}); `--backend cpu` runs the native CPU backend",
            std::env::var("WGPU_BACKEND").unwrap_or_else(|_| "unset".into())
        );
        return Ok(());
    }
    let weights = match a.model.load() {
        Ok(w) => w,
        Err(_) if a.model.is_default() => ascent::Weights::random(&ascent::Config::default(), 0)?,
        Err(e) => return Err(e),
    };
    for info in adapters {
        println!(
            "{} ({:?}, {:?}, driver {} {})",
            info.name, info.backend, info.device_type, info.driver, info.driver_info
        );
        let opts = EngineOptions {
            adapter: AdapterChoice {
                backends: Some(info.backend.into()),
                name: Some(info.name.clone()),
            },
            ..EngineOptions::default()
        };
        match Engine::new(&weights, &opts) {
            Ok(e) => {
                let p = e.plan();
                println!(
                    "  engine: {} kernels (ASCENT_KERNELS=cpu|gpu forces), {} weights, {} reductions, {} path, tile {}, {} plan entries, {} KiB activations per workgroup, {} heads per attention group, FFN chunk {}, at most {} aircraft per dispatch (larger batches run in parts)",
                    e.kernels(),
                    e.weight_format(),
                    e.reductions(),
                    match e.path() { ascent::gpu::ExecPath::Fused => "fused", ascent::gpu::ExecPath::Staged => "staged" },
                    p.tile, p.stages.len(), p.act_words * 4 / 1024, p.heads_per_group, p.ffn_chunk,
                    e.max_batch_per_dispatch()
                );
                let sub = e.device_features().contains(wgpu::Features::SUBGROUP);
                println!(
                    "  optional features: subgroups {} (ASCENT_REDUCTIONS=subgroup uses them)",
                    if sub {
                        let i = e.adapter_info();
                        format!(
                            "yes, {} to {} lanes",
                            i.subgroup_min_size, i.subgroup_max_size
                        )
                    } else {
                        "no".to_string()
                    }
                );
                let l = e.limits();
                println!(
                    "  limits: storage binding {} MiB, buffer {} MiB, {} storage buffers per stage, workgroup memory {} KiB, {} invocations per workgroup, {} workgroups per dimension",
                    l.max_storage_buffer_binding_size >> 20,
                    l.max_buffer_size >> 20,
                    l.max_storage_buffers_per_shader_stage,
                    l.max_compute_workgroup_storage_size / 1024,
                    l.max_compute_invocations_per_workgroup,
                    l.max_compute_workgroups_per_dimension
                );
            }
            Err(e) => println!("  engine: unavailable: {e}"),
        }
    }
    Ok(())
}
