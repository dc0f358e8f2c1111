//! [`Predictor`]: the one type behind which the backends are interchangeable for an embedding
//! app. The same histories go in and the same [`Predictions`] come out whichever runs: the WGSL
//! engine on a GPU, the native f32 CPU backend, or the f64 reference.

use crate::error::{Error, Result};
use crate::forecast::{History, Predictions};
use crate::gpu::{self, Engine, EngineOptions};
use crate::native::{CpuEngine, CpuOptions};
use crate::weights::Weights;

/// Which implementation to run.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Backend {
    /// The WGSL engine on a GPU adapter; software adapters (llvmpipe, lavapipe, SwiftShader)
    /// count when asked for by name this way.
    Gpu,
    /// The native f32 CPU backend ([`CpuEngine`]).
    Cpu,
    /// The f64 CPU reference ([`crate::cpu`]): slow, the numerical oracle.
    Reference,
    /// A real (hardware) GPU adapter when one exists, otherwise [`Backend::Cpu`].
    #[default]
    Auto,
}

/// Options of [`Predictor::new`], per backend.
#[derive(Clone, Debug, Default)]
pub struct PredictorOptions {
    pub gpu: EngineOptions,
    pub cpu: CpuOptions,
}

/// A forward pass for one set of weights, on the backend chosen when it was built.
pub enum Predictor {
    Gpu(Box<Engine>),
    Cpu(Box<CpuEngine>),
    Reference(Box<Weights>),
}

/// Whether an adapter is a software rasterizer running on the CPU.
pub fn is_software_adapter(info: &wgpu::AdapterInfo) -> bool {
    info.device_type == wgpu::DeviceType::Cpu
}

/// The first hardware GPU adapter wgpu finds (`WGPU_BACKEND` narrows the search), if any.
pub fn hardware_adapter() -> Option<wgpu::AdapterInfo> {
    let mut found = gpu::list_adapters(None);
    found.retain(|a| !is_software_adapter(a) && a.device_type != wgpu::DeviceType::Other);
    // Discrete before integrated before virtual.
    found.sort_by_key(|a| match a.device_type {
        wgpu::DeviceType::DiscreteGpu => 0,
        wgpu::DeviceType::IntegratedGpu => 1,
        _ => 2,
    });
    found.into_iter().next()
}

impl Predictor {
    /// Builds the chosen backend. [`Backend::Auto`] takes a hardware GPU adapter when there is one
    /// and the engine builds on it, and otherwise the native CPU backend; [`Predictor::describe`]
    /// says which ran and [`Predictor::auto`] why the GPU was not used.
    pub fn new(weights: &Weights, backend: Backend, opts: &PredictorOptions) -> Result<Predictor> {
        match backend {
            Backend::Gpu => Ok(Predictor::Gpu(Box::new(Engine::new(weights, &opts.gpu)?))),
            Backend::Cpu => Ok(Predictor::Cpu(Box::new(CpuEngine::new(
                weights, &opts.cpu,
            )?))),
            Backend::Reference => Ok(Predictor::Reference(Box::new(weights.clone()))),
            Backend::Auto => Ok(Self::auto(weights, opts)?.0),
        }
    }

    /// [`Backend::Auto`], with the reason the GPU was passed over when it was.
    pub fn auto(weights: &Weights, opts: &PredictorOptions) -> Result<(Predictor, Option<String>)> {
        let why = match hardware_adapter() {
            None => "no hardware GPU adapter (software adapters run only with --backend gpu)"
                .to_string(),
            Some(info) => {
                let mut o = opts.gpu.clone();
                o.adapter.backends = Some(info.backend.into());
                o.adapter.name = Some(info.name.clone());
                match Engine::new(weights, &o) {
                    Ok(e) => return Ok((Predictor::Gpu(Box::new(e)), None)),
                    Err(e) => format!("the GPU engine failed on `{}`: {e}", info.name),
                }
            }
        };
        Ok((
            Predictor::Cpu(Box::new(CpuEngine::new(weights, &opts.cpu)?)),
            Some(why),
        ))
    }

    /// Forecasts for a batch; an invalid history is an error naming its index. On the GPU a
    /// batch above [`gpu::MAX_BATCH`] runs as several calls of the engine (each split further
    /// to the device's limits by the engine itself).
    pub fn predict(&mut self, histories: &[History]) -> Result<Predictions> {
        match self {
            Predictor::Gpu(e) if histories.len() > gpu::MAX_BATCH => {
                let mut all = Predictions::empty(e.config());
                for (i, calls) in histories.chunks(gpu::MAX_BATCH).enumerate() {
                    let p = e.predict(calls).map_err(|err| match err {
                        // Indices relative to the whole batch, not the call.
                        Error::Input { index, msg } => Error::Input {
                            index: index + i * gpu::MAX_BATCH,
                            msg,
                        },
                        other => other,
                    })?;
                    all.append(&p);
                }
                Ok(all)
            }
            Predictor::Gpu(e) => e.predict(histories),
            Predictor::Cpu(e) => e.predict(histories),
            Predictor::Reference(w) => crate::cpu::forward(w, histories),
        }
    }

    /// [`Predictor::predict`] for a predictor that [`Backend::Auto`] chose: when the GPU engine
    /// fails on this batch (a device limit, memory the device refused, a hung or lost device),
    /// the predictor becomes the native CPU backend (`opts.cpu`) and forecasts the batch there,
    /// and the second value says why. An invalid history fails as in `predict`, on any backend.
    pub fn predict_or_fall_back(
        &mut self,
        weights: &Weights,
        opts: &PredictorOptions,
        histories: &[History],
    ) -> Result<(Predictions, Option<String>)> {
        match self.predict(histories) {
            Err(Error::Gpu(e)) if self.backend() == Backend::Gpu => {
                let why = format!(
                    "the GPU engine failed on a batch of {} aircraft: {e}",
                    histories.len()
                );
                *self = Predictor::Cpu(Box::new(CpuEngine::new(weights, &opts.cpu)?));
                Ok((self.predict(histories)?, Some(why)))
            }
            r => Ok((r?, None)),
        }
    }

    /// Which backend this is.
    pub fn backend(&self) -> Backend {
        match self {
            Predictor::Gpu(_) => Backend::Gpu,
            Predictor::Cpu(_) => Backend::Cpu,
            Predictor::Reference(_) => Backend::Reference,
        }
    }

    /// What runs, for messages and JSON: `gpu: ADAPTER (BACKEND), PATH path`, `cpu: native f32,
    /// N threads, SIMD` or `reference: f64`.
    pub fn describe(&self) -> String {
        match self {
            Predictor::Gpu(e) => {
                let i = e.adapter_info();
                let path = match e.path() {
                    gpu::ExecPath::Fused => "fused",
                    gpu::ExecPath::Staged => "staged",
                };
                // Everything that decides which code ran, as `ascent info` prints it.
                format!(
                    "gpu: {} ({:?}), {} kernels, {} weights, {} reductions, {path} path",
                    i.name,
                    i.backend,
                    e.kernels(),
                    e.weight_format(),
                    e.reductions()
                )
            }
            Predictor::Cpu(e) => format!("cpu: native f32, {} threads, {:?}", e.threads(), e.isa()),
            Predictor::Reference(_) => "reference: f64".to_string(),
        }
    }
}

impl std::str::FromStr for Backend {
    type Err = Error;
    fn from_str(s: &str) -> Result<Backend> {
        match s {
            "gpu" => Ok(Backend::Gpu),
            "cpu" => Ok(Backend::Cpu),
            "reference" => Ok(Backend::Reference),
            "auto" => Ok(Backend::Auto),
            _ => Err(Error::Config(format!(
                "unknown backend `{s}`: use gpu, cpu, reference or auto"
            ))),
        }
    }
}
