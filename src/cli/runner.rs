//! Where a command's forward passes run: the WGSL engine (built once, reused for every batch) or
//! the CPU reference, chosen by `--backend`.

use ascent::gpu::{Engine, EngineOptions};
use ascent::{History, Predictions, Weights};

/// Which implementation runs the forward pass.
#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum Backend {
    /// The WGSL engine on a GPU adapter (Mesa's lavapipe/llvmpipe count).
    Gpu,
    /// The f64 CPU reference.
    Cpu,
    /// The GPU when an adapter exists, else the CPU reference (said on stderr).
    Auto,
}

/// A forward-pass runner for one set of weights.
pub enum Runner {
    Cpu(Weights),
    Gpu(Box<Engine>),
}

impl Runner {
    /// Builds the runner; `auto` falls back to the CPU reference when the engine cannot be built,
    /// and says why on stderr.
    pub fn new(weights: &Weights, backend: Backend) -> anyhow::Result<Runner> {
        match backend {
            Backend::Cpu => Ok(Runner::Cpu(weights.clone())),
            Backend::Gpu => Ok(Runner::Gpu(Box::new(Engine::new(
                weights,
                &EngineOptions::default(),
            )?))),
            Backend::Auto => match Engine::new(weights, &EngineOptions::default()) {
                Ok(e) => Ok(Runner::Gpu(Box::new(e))),
                Err(e) => {
                    eprintln!("no usable GPU ({e}); running the CPU reference");
                    Ok(Runner::Cpu(weights.clone()))
                }
            },
        }
    }

    /// Forecasts for a batch.
    pub fn forward(&mut self, histories: &[History]) -> anyhow::Result<Predictions> {
        Ok(match self {
            Runner::Cpu(w) => ascent::cpu::forward(w, histories)?,
            Runner::Gpu(e) => e.predict(histories)?,
        })
    }

    /// What runs, for messages and JSON: `cpu` or `gpu: ADAPTER (BACKEND), PATH`.
    pub fn name(&self) -> String {
        match self {
            Runner::Cpu(_) => "cpu".to_string(),
            Runner::Gpu(e) => {
                let i = e.adapter_info();
                format!("gpu: {} ({:?}), {} path", i.name, i.backend, short_path(e))
            }
        }
    }
}

fn short_path(e: &Engine) -> &'static str {
    match e.path() {
        ascent::gpu::ExecPath::Fused => "fused",
        ascent::gpu::ExecPath::Staged => "staged",
    }
}
