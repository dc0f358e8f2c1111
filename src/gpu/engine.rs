//! The GPU engine: built once from weights (pipelines, bind group layout, weights and plan
//! uploaded), then `predict` many times. Each call writes the histories and params, records one
//! compute pass (one dispatch on the fused path, one per plan entry on the staged path), submits
//! once and reads back once. Buffers grow with the batch and are reused.

use std::borrow::Cow;
use std::time::{Duration, Instant};

use super::context::{AdapterChoice, Context, DeviceCaps, WaitError};
use super::packed::PackedWeights;
use super::params::Params;
use super::path::{select, ExecPath, PathChoice};
use super::pipeline::{
    bindings, storage_buffers, BindingKind, Entry, PipelineSpec, MAX_STAGES, PARAMS_SIZE,
};
use super::plan::Plan;
use super::stage::Stage;
use crate::config::Config;
use crate::error::{Error, Result};
use crate::forecast::{validate_histories, History, Predictions};
use crate::weights::Weights;

/// Options of [`Engine::new`].
#[derive(Clone, Debug)]
pub struct EngineOptions {
    pub adapter: AdapterChoice,
    pub path: PathChoice,
    /// Aircraft per workgroup on the fused path (`None`: [`DEFAULT_TILE`](super::DEFAULT_TILE), or the largest that
    /// fits below it).
    pub tile: Option<usize>,
    /// Invocations per workgroup (`None`: [`default_workgroup_size`](crate::gpu::default_workgroup_size) for the adapter).
    pub workgroup_size: Option<u32>,
    /// Copy every stage's output for the first aircraft of each workgroup (see [`Engine::taps`]).
    pub taps: bool,
    /// Plan for at most this many bytes of workgroup memory even if the adapter offers more (to
    /// test the layouts of smaller devices, e.g. 16384).
    pub workgroup_memory_limit: Option<u32>,
    /// Fill the output and tap buffers with NaN before every run, so that an element a kernel
    /// fails to write shows up (tests; costs an upload per call).
    pub poison_outputs: bool,
    /// Profiling only: run just the first N plan entries (0: an empty dispatch, which times the
    /// upload, dispatch and readback overhead). The forecasts are then meaningless.
    pub max_stages: Option<usize>,
    /// Open the device with at most this many storage buffers per shader stage even if the
    /// adapter offers more (to test smaller devices: the fused path needs 4, the staged 5).
    pub storage_buffer_limit: Option<u32>,
    /// How long a call waits for the GPU to finish before it gives up with an error
    /// ([`DEFAULT_READBACK_TIMEOUT`] unless told otherwise).
    pub readback_timeout: Duration,
}

/// How long a call waits for its results: far above the largest batch on a CPU adapter, so that
/// reaching it means a hung or lost GPU rather than a slow one.
pub const DEFAULT_READBACK_TIMEOUT: Duration = Duration::from_secs(60);

/// Invocations per workgroup on a GPU unless told otherwise.
pub const DEFAULT_WORKGROUP_SIZE: u32 = 128;

/// Invocations per workgroup for an adapter: 128 on GPUs; on CPU adapters (Mesa's llvmpipe and
/// lavapipe) 16, two SIMD groups of 8, because there every workgroup barrier switches between the
/// workgroup's SIMD groups and costs more than the parallelism inside a workgroup gains
/// (measured: BENCHMARKS.md). Not 8: llvmpipe stops a shader's loops after 65535 iterations
/// counted across one outermost loop (the fused pass's stage loop), and with one SIMD group per
/// workgroup each lane runs twice as many iterations; tests/gpu_forward.rs catches a cut-off
/// forward pass as NaN.
pub fn default_workgroup_size(info: &wgpu::AdapterInfo) -> u32 {
    match info.device_type {
        wgpu::DeviceType::Cpu => 16,
        _ => DEFAULT_WORKGROUP_SIZE,
    }
}

impl Default for EngineOptions {
    fn default() -> Self {
        EngineOptions {
            adapter: AdapterChoice::default(),
            path: PathChoice::Auto,
            tile: None,
            workgroup_size: None,
            taps: false,
            workgroup_memory_limit: None,
            poison_outputs: false,
            max_stages: None,
            storage_buffer_limit: None,
            readback_timeout: DEFAULT_READBACK_TIMEOUT,
        }
    }
}

/// What the last [`Engine::predict`] did.
#[derive(Clone, Debug, PartialEq)]
pub struct Stats {
    pub aircraft: usize,
    pub dispatches: u32,
    pub submissions: u32,
    pub workgroups: u32,
    pub path: ExecPath,
    pub tile: usize,
    pub adapter: String,
    pub backend: String,
    /// Wall time of the call: upload, forward, readback.
    pub elapsed_ms: f64,
}

struct Io {
    capacity: usize,
    history: wgpu::Buffer,
    out: wgpu::Buffer,
    readback: wgpu::Buffer,
    taps: wgpu::Buffer,
    taps_readback: wgpu::Buffer,
    bind_group: wgpu::BindGroup,
}

/// The WGSL forward pass of ASCENT on one GPU adapter.
///
/// `Engine` is `Send` and `Sync`; `predict` takes `&mut self` because it reuses its buffers, so an
/// app that predicts from several threads shares it as `Mutex<Engine>` (one forward at a time per
/// device is also what the GPU does best), or builds one engine per thread.
pub struct Engine {
    ctx: Context,
    config: Config,
    plan: Plan,
    path: ExecPath,
    wg: u32,
    pipeline: wgpu::ComputePipeline,
    layout: wgpu::BindGroupLayout,
    weights: wgpu::Buffer,
    plan_buf: wgpu::Buffer,
    params: wgpu::Buffer,
    params_stride: u64,
    scratch: Option<wgpu::Buffer>,
    io: Option<Io>,
    host_in: Vec<f32>,
    /// The params of every dispatch, reused across calls.
    params_host: Vec<u8>,
    taps_host: Vec<f32>,
    taps: bool,
    poison: bool,
    readback_timeout: Duration,
    n_stages: usize,
    stats: Stats,
    /// The `run_plan` pipeline of op tests, built on first use.
    test_pipeline: std::sync::OnceLock<(wgpu::ComputePipeline, wgpu::BindGroupLayout)>,
}

/// The plan as the fixed-size uniform array of `shaders/common.wgsl`.
fn plan_bytes(stages: &[Stage]) -> Result<Vec<u8>> {
    if stages.len() > MAX_STAGES {
        return Err(Error::Gpu(format!(
            "the plan has {} entries, the engine holds at most {MAX_STAGES}",
            stages.len()
        )));
    }
    let mut all = vec![Stage::default(); MAX_STAGES];
    all[..stages.len()].copy_from_slice(stages);
    Ok(bytemuck::cast_slice(&all).to_vec())
}

impl Engine {
    /// Opens the adapter, plans the forward pass for its limits, uploads the weights and builds
    /// the pipeline. Fails with [`Error::Gpu`] (never a panic) when there is no adapter or the
    /// device rejects something.
    pub fn new(weights: &Weights, opts: &EngineOptions) -> Result<Engine> {
        let caps = DeviceCaps {
            max_storage_buffers_per_shader_stage: opts.storage_buffer_limit,
        };
        let ctx = Context::new(&opts.adapter, &caps)?;
        let config = weights.config.clone();
        let lim = &ctx.limits;
        let wg = opts
            .workgroup_size
            .unwrap_or_else(|| default_workgroup_size(&ctx.info));
        if wg == 0
            || wg > lim.max_compute_invocations_per_workgroup
            || wg > lim.max_compute_workgroup_size_x
        {
            return Err(Error::Gpu(format!(
                "workgroup size {wg} is outside the adapter's limit of {} invocations",
                lim.max_compute_invocations_per_workgroup
                    .min(lim.max_compute_workgroup_size_x)
            )));
        }
        let packed = PackedWeights::new(weights);
        let wg_bytes = opts
            .workgroup_memory_limit
            .map_or(lim.max_compute_workgroup_storage_size, |l| {
                l.min(lim.max_compute_workgroup_storage_size)
            });
        let budget = (wg_bytes / 4) as usize;
        let (path, plan) = select(&config, &packed, opts.path, opts.tile, budget)?;
        // Checked for the path taken: the fused path binds fewer buffers than the staged one, so a
        // device with too few for the staged path still runs every config that fits it fused.
        let entry = forward_entry(path);
        let needed = storage_buffers(entry.module());
        let offered = lim.max_storage_buffers_per_shader_stage;
        if offered < needed {
            return Err(Error::Gpu(format!(
                "the {path} path needs {needed} storage buffers per shader stage, the adapter `{}` offers {offered}{}",
                ctx.info.name,
                if path == ExecPath::Staged {
                    "; only configs whose activations fit its workgroup memory (the fused path) can run on it"
                } else {
                    ""
                }
            )));
        }
        let dev = &ctx.device;
        let (pipeline, layout) = ctx.checked("building the compute pipeline", || {
            build_pipeline(dev, &PipelineSpec::new(entry, wg, plan.act_words))
        })?;
        let mk = |label: &str, bytes: &[u8], usage: wgpu::BufferUsages| {
            use wgpu::util::DeviceExt;
            dev.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some(label),
                contents: bytes,
                usage,
            })
        };
        let plan_init = plan_bytes(&plan.stages)?;
        let (weights_buf, plan_buf) = ctx.checked("uploading the weights", || {
            (
                mk(
                    "weights (all tensors, matrices transposed)",
                    bytemuck::cast_slice(&packed.data),
                    wgpu::BufferUsages::STORAGE,
                ),
                mk("plan", &plan_init, wgpu::BufferUsages::UNIFORM),
            )
        })?;
        let align = lim.min_uniform_buffer_offset_alignment as u64;
        let params_stride = PARAMS_SIZE.div_ceil(align) * align;
        let n_params = if path == ExecPath::Staged {
            plan.stages.len() as u64
        } else {
            1
        };
        let params = dev.create_buffer(&wgpu::BufferDescriptor {
            label: Some("params"),
            size: params_stride * n_params,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let n_stages = opts
            .max_stages
            .map_or(plan.stages.len(), |n| n.min(plan.stages.len()));
        let stats = Stats {
            aircraft: 0,
            dispatches: 0,
            submissions: 0,
            workgroups: 0,
            path,
            tile: plan.tile,
            adapter: ctx.info.name.clone(),
            backend: format!("{:?}", ctx.info.backend),
            elapsed_ms: 0.0,
        };
        Ok(Engine {
            ctx,
            config,
            plan,
            path,
            wg,
            pipeline,
            layout,
            weights: weights_buf,
            plan_buf,
            params,
            params_stride,
            scratch: None,
            io: None,
            host_in: Vec::new(),
            params_host: Vec::new(),
            taps_host: Vec::new(),
            taps: opts.taps,
            poison: opts.poison_outputs,
            readback_timeout: opts.readback_timeout,
            n_stages,
            stats,
            test_pipeline: std::sync::OnceLock::new(),
        })
    }

    /// The model config the engine runs.
    pub fn config(&self) -> &Config {
        &self.config
    }

    /// Invocations per workgroup.
    pub fn workgroup_size(&self) -> u32 {
        self.wg
    }

    /// The path chosen for this config and device.
    pub fn path(&self) -> ExecPath {
        self.path
    }

    /// The plan (stages, memory layout, taps).
    pub fn plan(&self) -> &Plan {
        &self.plan
    }

    /// What the last call did.
    pub fn stats(&self) -> &Stats {
        &self.stats
    }

    /// The adapter in use.
    pub fn adapter_info(&self) -> &wgpu::AdapterInfo {
        &self.ctx.info
    }

    /// In taps mode, tap `name` of the last call for workgroup `wg` (its first aircraft is
    /// `wg · tile`); `None` if taps are off or there is no such tap.
    pub fn taps(&self, name: &str, wg: usize) -> Option<&[f32]> {
        let tap = self.plan.taps.iter().find(|t| t.name == name)?;
        let start = wg * self.plan.tap_words + tap.offset;
        self.taps_host.get(start..start + tap.len)
    }

    fn ensure_io(&mut self, batch: usize) -> Result<()> {
        if self.io.as_ref().is_some_and(|io| io.capacity >= batch) {
            return Ok(());
        }
        let cap = batch.next_power_of_two();
        let c = &self.config;
        let n_wg = cap.div_ceil(self.plan.tile);
        let f = 4u64;
        let out_words = cap * c.modes * (c.fut_len * 3 + 1);
        let tap_words = if self.taps {
            n_wg * self.plan.tap_words
        } else {
            1
        };
        let max_binding = self.ctx.limits.max_storage_buffer_binding_size;
        let scratch_bytes = (n_wg * self.plan.act_words) as u64 * f;
        if self.path == ExecPath::Staged && scratch_bytes > max_binding {
            return Err(Error::Gpu(format!(
                "a batch of {batch} needs {scratch_bytes} bytes of activation memory on the staged path, over the adapter's {max_binding}; predict smaller batches"
            )));
        }
        let dev = &self.ctx.device;
        let buf = |label: &str, words: usize, usage: wgpu::BufferUsages| {
            dev.create_buffer(&wgpu::BufferDescriptor {
                label: Some(label),
                size: (words.max(4) as u64) * f,
                usage,
                mapped_at_creation: false,
            })
        };
        use wgpu::BufferUsages as U;
        let io = self.ctx.checked("allocating the per-call buffers", || {
            let history = buf("histories", cap * c.hist_len * 3, U::STORAGE | U::COPY_DST);
            let out = buf(
                "trajectories and probabilities",
                out_words,
                U::STORAGE | U::COPY_SRC | U::COPY_DST,
            );
            let readback = buf("readback", out_words, U::MAP_READ | U::COPY_DST);
            let taps = buf("taps", tap_words, U::STORAGE | U::COPY_SRC | U::COPY_DST);
            let taps_readback = buf("taps readback", tap_words, U::MAP_READ | U::COPY_DST);
            let scratch = (self.path == ExecPath::Staged).then(|| {
                buf(
                    "activations (staged path)",
                    n_wg * self.plan.act_words,
                    U::STORAGE,
                )
            });
            (history, out, readback, taps, taps_readback, scratch)
        })?;
        let (history, out, readback, taps, taps_readback, scratch) = io;
        self.scratch = scratch;
        let bind_group = self.bind_group(&history, &out, &taps)?;
        self.io = Some(Io {
            capacity: cap,
            history,
            out,
            readback,
            taps,
            taps_readback,
            bind_group,
        });
        Ok(())
    }

    fn bind_group(
        &self,
        history: &wgpu::Buffer,
        out: &wgpu::Buffer,
        taps: &wgpu::Buffer,
    ) -> Result<wgpu::BindGroup> {
        let mut entries = vec![
            whole(0, history),
            whole(1, &self.weights),
            whole(2, &self.plan_buf),
            wgpu::BindGroupEntry {
                binding: 3,
                resource: wgpu::BindingResource::Buffer(wgpu::BufferBinding {
                    buffer: &self.params,
                    offset: 0,
                    size: wgpu::BufferSize::new(PARAMS_SIZE),
                }),
            },
            whole(4, out),
            whole(5, taps),
        ];
        if let Some(s) = &self.scratch {
            entries.push(whole(6, s));
        }
        self.ctx.checked("creating the bind group", || {
            self.ctx
                .device
                .create_bind_group(&wgpu::BindGroupDescriptor {
                    label: Some("forward"),
                    layout: &self.layout,
                    entries: &entries,
                })
        })
    }

    /// Forecasts for every history (each `hist_len` finite points), in one submission.
    pub fn predict(&mut self, histories: &[History]) -> Result<Predictions> {
        let start = Instant::now();
        validate_histories(&self.config, histories)?;
        let mut pred = Predictions::empty(&self.config);
        let b = histories.len();
        if b == 0 {
            self.stats = Stats {
                aircraft: 0,
                dispatches: 0,
                submissions: 0,
                workgroups: 0,
                elapsed_ms: 0.0,
                ..self.stats.clone()
            };
            return Ok(pred);
        }
        self.ensure_io(b)?;
        let c = self.config.clone();
        self.host_in.clear();
        self.host_in.extend(
            histories
                .iter()
                .flat_map(|h| h.points.iter().flatten().copied()),
        );
        let n_wg = b.div_ceil(self.plan.tile) as u32;
        let max_x = self.ctx.limits.max_compute_workgroups_per_dimension;
        let grid_x = n_wg.min(max_x);
        let grid_y = n_wg.div_ceil(grid_x);
        let p = Params {
            batch: b as u32,
            tile: self.plan.tile as u32,
            n_wg,
            wg_per_row: grid_x,
            hist_len: c.hist_len as u32,
            modes: c.modes as u32,
            fut_len: c.fut_len as u32,
            act_words: self.plan.act_words as u32,
            prob_off: (b * c.modes * c.fut_len * 3) as u32,
            taps: self.taps as u32,
            tap_words: self.plan.tap_words as u32,
            n_stages: self.n_stages as u32,
            speed_scale: c.speed_scale_km_s as f32,
            fut_dt: c.fut_dt_s as f32,
            stage: 0,
            _pad: 0,
        };
        let n_dispatch = if self.path == ExecPath::Staged {
            self.n_stages
        } else {
            1
        };
        let mut params_bytes = std::mem::take(&mut self.params_host);
        params_bytes.clear();
        params_bytes.resize(self.params_stride as usize * n_dispatch, 0);
        for s in 0..n_dispatch {
            let ps = Params {
                stage: s as u32,
                ..p
            };
            let at = s * self.params_stride as usize;
            params_bytes[at..at + PARAMS_SIZE as usize].copy_from_slice(bytemuck::bytes_of(&ps));
        }
        let out_words = b * c.modes * (c.fut_len * 3 + 1);
        let tap_words = n_wg as usize * self.plan.tap_words;
        let io = self.io.as_ref().expect("buffers allocated");
        let (ctx, pipeline, stride, taps) =
            (&self.ctx, &self.pipeline, self.params_stride, self.taps);
        let poison = self
            .poison
            .then(|| vec![f32::NAN; out_words.max(tap_words)]);
        let params_buf = &self.params;
        let host_in = &self.host_in;
        ctx.checked("the forward pass", || {
            ctx.queue
                .write_buffer(&io.history, 0, bytemuck::cast_slice(host_in));
            ctx.queue.write_buffer(params_buf, 0, &params_bytes);
            if let Some(nan) = &poison {
                ctx.queue
                    .write_buffer(&io.out, 0, bytemuck::cast_slice(&nan[..out_words]));
                if taps {
                    ctx.queue
                        .write_buffer(&io.taps, 0, bytemuck::cast_slice(&nan[..tap_words]));
                }
            }
            let mut enc = ctx
                .device
                .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                    label: Some("forward"),
                });
            {
                let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor {
                    label: Some("forward"),
                    timestamp_writes: None,
                });
                pass.set_pipeline(pipeline);
                for s in 0..n_dispatch {
                    pass.set_bind_group(0, &io.bind_group, &[(s as u64 * stride) as u32]);
                    pass.dispatch_workgroups(grid_x, grid_y, 1);
                }
            }
            enc.copy_buffer_to_buffer(&io.out, 0, &io.readback, 0, out_words as u64 * 4);
            if taps {
                enc.copy_buffer_to_buffer(&io.taps, 0, &io.taps_readback, 0, tap_words as u64 * 4);
            }
            ctx.queue.submit([enc.finish()]);
        })?;
        self.params_host = params_bytes;
        let timeout = self.readback_timeout;
        let read = read_back(ctx, &io.readback, out_words, timeout).and_then(|out| {
            let t = taps.then(|| read_back(ctx, &io.taps_readback, tap_words, timeout));
            Ok((out, t.transpose()?))
        });
        let (out, taps_read) = match read {
            Ok(r) => r,
            Err(e) => {
                // A buffer whose mapping never completed cannot be mapped again: the next call
                // allocates fresh ones.
                self.io = None;
                self.scratch = None;
                return Err(e);
            }
        };
        if let Some(t) = taps_read {
            self.taps_host = t;
        }
        let split = b * c.modes * c.fut_len * 3;
        pred.positions = out[..split]
            .chunks_exact(3)
            .map(|p| [p[0], p[1], p[2]])
            .collect();
        pred.probabilities = out[split..].to_vec();
        self.stats = Stats {
            aircraft: b,
            dispatches: n_dispatch as u32,
            submissions: 1,
            workgroups: n_wg,
            elapsed_ms: start.elapsed().as_secs_f64() * 1e3,
            ..self.stats.clone()
        };
        Ok(pred)
    }

    /// Op tests: runs `stages` on one workgroup whose activation memory starts as `memory`, and
    /// returns the memory afterwards and the first `out_words` of the output buffer. Fused path
    /// only; slow (allocates per call), for tests.
    #[doc(hidden)]
    pub fn run_plan(
        &self,
        stages: &[Stage],
        memory: &[f32],
        out_words: usize,
    ) -> Result<(Vec<f32>, Vec<f32>)> {
        if self.path != ExecPath::Fused {
            return Err(Error::Gpu("run_plan needs the fused path".into()));
        }
        let dev = &self.ctx.device;
        let mut memory = memory.to_vec();
        memory.resize(super::packed::align4(memory.len()), 0.0);
        let words = memory.len();
        let max_words = (self.ctx.limits.max_compute_workgroup_storage_size / 4) as usize;
        if words > max_words {
            return Err(Error::Gpu(format!(
                "op test memory of {words} words exceeds the {max_words} of workgroup memory"
            )));
        }
        if self.test_pipeline.get().is_none() {
            let built = self.ctx.checked("building the op-test pipeline", || {
                build_pipeline(dev, &PipelineSpec::new(Entry::RunPlan, self.wg, max_words))
            })?;
            let _ = self.test_pipeline.set(built);
        }
        let (pipeline, layout) = self.test_pipeline.get().expect("op-test pipeline built");
        use wgpu::util::DeviceExt;
        use wgpu::BufferUsages as U;
        let init = |label: &str, bytes: &[u8], usage| {
            dev.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some(label),
                contents: bytes,
                usage,
            })
        };
        let buf = |words: usize, usage| {
            dev.create_buffer(&wgpu::BufferDescriptor {
                label: Some("op test"),
                size: words.max(4) as u64 * 4,
                usage,
                mapped_at_creation: false,
            })
        };
        let p = Params {
            batch: 1,
            tile: 1,
            n_wg: 1,
            wg_per_row: 1,
            hist_len: self.config.hist_len as u32,
            modes: self.config.modes as u32,
            fut_len: self.config.fut_len as u32,
            act_words: words as u32,
            prob_off: (self.config.modes * self.config.fut_len * 3) as u32,
            n_stages: stages.len() as u32,
            speed_scale: self.config.speed_scale_km_s as f32,
            fut_dt: self.config.fut_dt_s as f32,
            ..Params::default()
        };
        let mem_in = init("memory in", bytemuck::cast_slice(&memory), U::STORAGE);
        let plan = init("op plan", &plan_bytes(stages)?, U::UNIFORM);
        let params = init("op params", bytemuck::bytes_of(&p), U::UNIFORM);
        let out = init(
            "op out",
            bytemuck::cast_slice(&vec![f32::NAN; out_words.max(4)]),
            U::STORAGE | U::COPY_SRC,
        );
        let mem_out = buf(words, U::STORAGE | U::COPY_SRC);
        let rb_mem = buf(words, U::MAP_READ | U::COPY_DST);
        let rb_out = buf(out_words, U::MAP_READ | U::COPY_DST);
        self.ctx.checked("the op test", || {
            let bg = dev.create_bind_group(&wgpu::BindGroupDescriptor {
                label: Some("op test"),
                layout,
                entries: &[
                    whole(0, &mem_in),
                    whole(1, &self.weights),
                    whole(2, &plan),
                    wgpu::BindGroupEntry {
                        binding: 3,
                        resource: wgpu::BindingResource::Buffer(wgpu::BufferBinding {
                            buffer: &params,
                            offset: 0,
                            size: wgpu::BufferSize::new(PARAMS_SIZE),
                        }),
                    },
                    whole(4, &out),
                    whole(5, &mem_out),
                ],
            });
            let mut enc = dev.create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("op test"),
            });
            {
                let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor {
                    label: None,
                    timestamp_writes: None,
                });
                pass.set_pipeline(pipeline);
                pass.set_bind_group(0, &bg, &[0]);
                pass.dispatch_workgroups(1, 1, 1);
            }
            enc.copy_buffer_to_buffer(&mem_out, 0, &rb_mem, 0, words as u64 * 4);
            enc.copy_buffer_to_buffer(&out, 0, &rb_out, 0, out_words.max(4) as u64 * 4);
            self.ctx.queue.submit([enc.finish()]);
        })?;
        Ok((
            read_back(&self.ctx, &rb_mem, words, self.readback_timeout)?,
            read_back(&self.ctx, &rb_out, out_words, self.readback_timeout)?,
        ))
    }

    /// Why the GPU device was lost, if it was (a driver reset, a removed GPU). A lost device
    /// never comes back: every later call fails saying so, and the engine must be rebuilt with
    /// [`Engine::new`].
    pub fn device_lost(&self) -> Option<String> {
        self.ctx.lost()
    }

    /// How long a call waits for the GPU before it fails (see
    /// [`EngineOptions::readback_timeout`]).
    pub fn set_readback_timeout(&mut self, timeout: Duration) {
        self.readback_timeout = timeout;
    }

    /// Tests: destroys the device, which loses it as a driver reset would.
    #[doc(hidden)]
    pub fn destroy_device(&self) {
        self.ctx.device.destroy();
    }

    /// The packed weights' offset of tensor `name`, for op tests that build their own plan.
    #[doc(hidden)]
    pub fn packed_offsets(weights: &Weights) -> super::packed::PackedWeights {
        PackedWeights::new(weights)
    }
}

fn whole(binding: u32, b: &wgpu::Buffer) -> wgpu::BindGroupEntry<'_> {
    wgpu::BindGroupEntry {
        binding,
        resource: b.as_entire_binding(),
    }
}

/// Maps `buf` and copies its first `words` out, waiting at most `timeout` for the GPU: a hung or
/// lost device is an error, never a wait forever.
fn read_back(
    ctx: &Context,
    buf: &wgpu::Buffer,
    words: usize,
    timeout: Duration,
) -> Result<Vec<f32>> {
    let slice = buf.slice(..words as u64 * 4);
    let (tx, rx) = std::sync::mpsc::channel();
    slice.map_async(wgpu::MapMode::Read, move |r| {
        let _ = tx.send(r);
    });
    match ctx.wait(timeout) {
        Ok(()) => {}
        Err(WaitError::Timeout(t)) => {
            return Err(Error::Gpu(format!(
                "the GPU `{}` did not finish within {t:?}, so the call was abandoned (the next one starts with fresh buffers); for a very large batch on a slow adapter raise EngineOptions::readback_timeout",
                ctx.info.name
            )))
        }
        Err(WaitError::Failed(e)) => return Err(e),
    }
    // A completed wait has run the mapping callback; the grace period only covers a backend
    // that reports it from another thread.
    let mapped = rx.recv_timeout(Duration::from_secs(1));
    ctx.check_alive()?;
    match mapped {
        Ok(Ok(())) => {}
        Ok(Err(e)) => return Err(Error::Gpu(format!("reading results back failed: {e}"))),
        Err(_) => {
            return Err(Error::Gpu(format!(
                "the GPU `{}` finished but never mapped the results for reading",
                ctx.info.name
            )))
        }
    }
    let view = slice
        .get_mapped_range()
        .map_err(|e| Error::Gpu(format!("reading results back failed: {e}")))?;
    let v = bytemuck::cast_slice::<u8, f32>(&view).to_vec();
    drop(view);
    buf.unmap();
    Ok(v)
}

/// The entry point of the forward pass on `path`.
fn forward_entry(path: ExecPath) -> Entry {
    match path {
        ExecPath::Fused => Entry::Forward,
        ExecPath::Staged => Entry::ForwardStage,
    }
}

fn layout_entry(b: &super::pipeline::Binding) -> wgpu::BindGroupLayoutEntry {
    let ty = match b.kind {
        BindingKind::ReadOnlyStorage | BindingKind::Storage => wgpu::BufferBindingType::Storage {
            read_only: b.kind == BindingKind::ReadOnlyStorage,
        },
        BindingKind::Uniform { .. } => wgpu::BufferBindingType::Uniform,
    };
    let (has_dynamic_offset, min_binding_size) = match b.kind {
        BindingKind::Uniform {
            min_size,
            dynamic_offset,
        } => (dynamic_offset, wgpu::BufferSize::new(min_size)),
        _ => (false, None),
    };
    wgpu::BindGroupLayoutEntry {
        binding: b.binding,
        visibility: wgpu::ShaderStages::COMPUTE,
        ty: wgpu::BindingType::Buffer {
            ty,
            has_dynamic_offset,
            min_binding_size,
        },
        count: None,
    }
}

fn build_pipeline(
    dev: &wgpu::Device,
    spec: &PipelineSpec,
) -> (wgpu::ComputePipeline, wgpu::BindGroupLayout) {
    let module = spec.module();
    let entries: Vec<_> = bindings(module).iter().map(layout_entry).collect();
    let layout = dev.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
        label: Some("forward"),
        entries: &entries,
    });
    let pl = dev.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
        label: Some("forward"),
        bind_group_layouts: &[Some(&layout)],
        immediate_size: 0,
    });
    let desc = wgpu::ShaderModuleDescriptor {
        label: Some(module.label()),
        source: wgpu::ShaderSource::Wgsl(Cow::Owned(module.source())),
    };
    let shader = dev.create_shader_module(desc);
    let constants = spec.constants();
    let pipeline = dev.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
        label: Some(spec.entry.name()),
        layout: Some(&pl),
        module: &shader,
        entry_point: Some(spec.entry.name()),
        compilation_options: wgpu::PipelineCompilationOptions {
            constants: &constants,
            zero_initialize_workgroup_memory: false,
        },
        cache: None,
    });
    (pipeline, layout)
}
