//! [`Predictor`]: the one type behind which the backends are interchangeable for an embedding
//! app. The same histories go in and the same [`Predictions`] come out whichever runs: the WGSL
//! engine on a GPU, the native f32 CPU backend, or the f64 reference.

use std::time::{Duration, Instant};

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
    /// The faster of a hardware GPU adapter (when one exists and the engine builds on it) and
    /// [`Backend::Cpu`], timed on a forward pass at start-up ([`Predictor::choose`]); the CPU
    /// backend when there is no such adapter.
    #[default]
    Auto,
}

/// Options of [`Predictor::new`], per backend.
#[derive(Clone, Debug, Default)]
pub struct PredictorOptions {
    pub gpu: EngineOptions,
    pub cpu: CpuOptions,
    pub auto: AutoOptions,
}

/// How [`Backend::Auto`] measures its candidates.
#[derive(Clone, Debug)]
pub struct AutoOptions {
    /// Aircraft of the forward pass each candidate is timed on: the batch the caller will run
    /// (an integrated GPU can lose at 10 aircraft and win at 1000).
    pub batch: usize,
    /// Wall time each candidate is timed for at most, beyond one untimed pass (the best of up
    /// to [`AUTO_TIMED_PASSES`] passes is kept; a pass slower than this is timed once).
    pub budget: Duration,
    /// Also measure a software adapter (llvmpipe, lavapipe, SwiftShader) when there is no
    /// hardware one. Off by default: it is the CPU again through a rasterizer, and building the
    /// GPU engine on it takes seconds; the tests turn it on (a candidate that must lose), as
    /// `ASCENT_AUTO_SOFTWARE=1` does on the command line.
    pub software: bool,
}

/// The most timed passes per candidate of [`Backend::Auto`].
pub const AUTO_TIMED_PASSES: usize = 5;

impl Default for AutoOptions {
    fn default() -> Self {
        AutoOptions {
            // A busy field's traffic; `predict` and `bench` pass their own batch.
            batch: 32,
            // Two candidates at most 0.2 s each, plus one untimed pass each: about half a second
            // at start-up.
            budget: Duration::from_millis(200),
            software: false,
        }
    }
}

/// What [`Predictor::choose`] found.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct AutoReport {
    /// Why the GPU was not used when it was not: no adapter, the engine failed on it, or it was
    /// the slower when measured.
    pub passed_over: Option<String>,
    /// The timing, when there was a GPU to time against the CPU.
    pub measured: Option<Measured>,
}

/// Both candidates of [`Backend::Auto`] timed on the same batch.
#[derive(Clone, Debug, PartialEq)]
pub struct Measured {
    /// The adapter's name and wgpu backend (`llvmpipe (LLVM 15.0.6, 256 bits) (Vulkan)`).
    pub gpu: String,
    /// The fastest pass on the GPU, ms.
    pub gpu_ms: f64,
    /// What the CPU backend runs (`native f32, 4 threads, Neon`).
    pub cpu: String,
    /// The fastest pass on the CPU, ms.
    pub cpu_ms: f64,
    pub batch: usize,
    /// The backend kept: [`Backend::Gpu`] or [`Backend::Cpu`].
    pub chose: Backend,
}

impl std::fmt::Display for Measured {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "measured a forward pass of {} aircraft: gpu `{}` {:.2} ms, cpu ({}) {:.2} ms; kept the {}",
            self.batch,
            self.gpu,
            self.gpu_ms,
            self.cpu,
            self.cpu_ms,
            if self.chose == Backend::Gpu { "GPU" } else { "CPU" }
        )
    }
}

impl AutoReport {
    /// One line for stderr and `watch`'s status: the measurement, else why the GPU was passed
    /// over; `None` when nothing was in doubt.
    pub fn line(&self) -> Option<String> {
        match (&self.measured, &self.passed_over) {
            (Some(m), _) => Some(m.to_string()),
            (None, Some(why)) => Some(why.clone()),
            (None, None) => None,
        }
    }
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

    /// [`Backend::Auto`], with the reason the GPU was passed over when it was
    /// ([`Predictor::choose`] gives the measurement too).
    pub fn auto(weights: &Weights, opts: &PredictorOptions) -> Result<(Predictor, Option<String>)> {
        let (p, report) = Self::choose(weights, opts)?;
        Ok((p, report.passed_over))
    }

    /// [`Backend::Auto`]: the first hardware GPU adapter (or, with [`AutoOptions::software`], a
    /// software one when there is no hardware one) against the native CPU backend, each timed on
    /// a forward pass of [`AutoOptions::batch`] straight-line tracks; the faster is kept. Without
    /// an adapter, or when the engine fails on it, the CPU backend, and the report says why.
    pub fn choose(weights: &Weights, opts: &PredictorOptions) -> Result<(Predictor, AutoReport)> {
        let cpu = || -> Result<Predictor> {
            Ok(Predictor::Cpu(Box::new(CpuEngine::new(
                weights, &opts.cpu,
            )?)))
        };
        let adapter = hardware_adapter().or_else(|| {
            opts.auto
                .software
                .then(|| {
                    gpu::list_adapters(None)
                        .into_iter()
                        .find(is_software_adapter)
                })
                .flatten()
        });
        let Some(info) = adapter else {
            let why = "no hardware GPU adapter (software adapters run only with --backend gpu)";
            return Ok((
                cpu()?,
                AutoReport {
                    passed_over: Some(why.to_string()),
                    measured: None,
                },
            ));
        };
        let mut o = opts.gpu.clone();
        o.adapter.backends = Some(info.backend.into());
        o.adapter.name = Some(info.name.clone());
        let gpu_failed = |e: Error| AutoReport {
            passed_over: Some(format!("the GPU engine failed on `{}`: {e}", info.name)),
            measured: None,
        };
        let mut g = match Engine::new(weights, &o) {
            Ok(e) => Predictor::Gpu(Box::new(e)),
            Err(e) => return Ok((cpu()?, gpu_failed(e))),
        };
        let batch = measurement_batch(weights, opts.auto.batch.max(1));
        let gpu_ms = match fastest_pass(&mut g, &batch, opts.auto.budget) {
            Ok(ms) => ms,
            Err(e) => return Ok((cpu()?, gpu_failed(e))),
        };
        let mut c = cpu()?;
        let cpu_ms = fastest_pass(&mut c, &batch, opts.auto.budget)?;
        let chose = if gpu_ms < cpu_ms {
            Backend::Gpu
        } else {
            Backend::Cpu
        };
        let measured = Measured {
            gpu: format!("{} ({:?})", info.name, info.backend),
            gpu_ms,
            cpu: c.describe().trim_start_matches("cpu: ").to_string(),
            cpu_ms,
            batch: batch.len(),
            chose,
        };
        let passed_over =
            (chose == Backend::Cpu).then(|| format!("the GPU was the slower ({measured})"));
        let report = AutoReport {
            passed_over,
            measured: Some(measured),
        };
        Ok((if chose == Backend::Gpu { g } else { c }, report))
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

/// `n` straight, level tracks at the model's history length (what a steady pattern looks like),
/// the inputs [`Predictor::choose`] times each candidate on.
fn measurement_batch(weights: &Weights, n: usize) -> Vec<History> {
    let c = &weights.config;
    (0..n)
        .map(|a| {
            let (x0, y0) = (
                (a % 16) as f32 * 0.4 - 3.0,
                (a / 16 % 16) as f32 * 0.4 - 3.0,
            );
            History::new(
                (0..c.hist_len)
                    .map(|i| [x0 + 0.05 * i as f32, y0 + 0.02 * i as f32, 0.6])
                    .collect(),
            )
        })
        .collect()
}

/// The fastest of up to [`AUTO_TIMED_PASSES`] forward passes of `batch` after an untimed one (the
/// first call sizes buffers and warms caches), ms; passes stop once `budget` is spent, and a first
/// pass slower than `budget` is the measurement itself.
fn fastest_pass(p: &mut Predictor, batch: &[History], budget: Duration) -> Result<f64> {
    let t = Instant::now();
    p.predict(batch)?;
    let first = t.elapsed();
    if first >= budget {
        return Ok(first.as_secs_f64() * 1e3);
    }
    let start = Instant::now();
    let mut best = Duration::MAX;
    for _ in 0..AUTO_TIMED_PASSES {
        let t = Instant::now();
        p.predict(batch)?;
        best = best.min(t.elapsed());
        if start.elapsed() >= budget {
            break;
        }
    }
    Ok(best.as_secs_f64() * 1e3)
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
