//! The GPU engine: built once from weights (pipelines, bind group layout, weights and plan
//! uploaded), then run many times. Each run writes the histories and params and records the
//! forward pass (one dispatch on the fused path, one per plan entry on the staged path; a batch
//! larger than one dispatch takes on the device runs in parts, see [`record`](super::record)).
//! [`Engine::predict`] submits it itself and reads the results back with one wait;
//! [`Engine::encode`] records it into a host app's encoder instead and hands back the output
//! buffer. Buffers grow with the batch, never past the device's limits, and are reused.

use std::time::Duration;

use web_time::Instant;

use super::buffers::{init_buffer, plan_bytes, Grown, Io};
use super::capacity::{Capacity, DeviceBounds, DispatchShape};
use super::compile::build_pipeline;
use super::context::{Context, DeviceCaps};
use super::kernels::{BlockRows, Kernels, BLOCK_ROWS_ENV};
use super::options::{default_workgroup_size, EngineOptions};
use super::output::{OutputLayout, OutputView};
use super::packed::{PackedWeights, WeightFormat, WEIGHTS_ENV};
use super::path::{select, ExecPath};
use super::pipeline::{storage_buffers, Entry, PipelineSpec, PARAMS_SIZE};
use super::plan::Plan;
#[cfg(not(target_arch = "wasm32"))]
use super::readback::read_back_all;
use super::readback::ReadAsync;
#[cfg(not(target_arch = "wasm32"))]
use super::tracked::{AircraftId, Failure, TrackedForecast};
use super::variant::{Reductions, Variant, REDUCTIONS_ENV};
use crate::config::Config;
use crate::error::{Error, Result};
#[cfg(not(target_arch = "wasm32"))]
use crate::forecast::validate_history;
use crate::forecast::{validate_histories, History, Predictions};
use crate::weights::Weights;

/// What the last [`Engine::predict`] or [`Engine::encode`] did.
#[derive(Clone, Debug, PartialEq)]
pub struct Stats {
    pub aircraft: usize,
    /// Dispatches over all parts.
    pub dispatches: u32,
    /// Parts the batch ran in: 1 up to [`Engine::max_batch_per_dispatch`] aircraft, more above.
    pub parts: u32,
    /// Submissions the engine made: 1 for `predict`, 0 for `encode` (the host submits).
    pub submissions: u32,
    /// Buffers the engine mapped to read the results back, all after one wait: 1 for `predict`
    /// (more only when the results exceed the device's `max_buffer_size`), 0 for `encode`.
    pub readbacks: u32,
    pub workgroups: u32,
    pub path: ExecPath,
    /// The kernel family that ran.
    pub kernels: Kernels,
    /// The format of the linear weights.
    pub weights: WeightFormat,
    /// How LayerNorm's sums ran.
    pub reductions: Reductions,
    /// The GPU family's register block height (`None`: the CPU family, which has none).
    pub block_rows: Option<BlockRows>,
    pub tile: usize,
    pub adapter: String,
    pub backend: String,
    /// Wall time of the call: upload, forward, readback (`encode`: upload and recording).
    pub elapsed_ms: f64,
}

/// The WGSL forward pass of ASCENT on one GPU adapter.
///
/// `Engine` is `Send` and `Sync`; `predict` takes `&mut self` because it reuses its buffers, so an
/// app that predicts from several threads shares it as `Mutex<Engine>` (one forward at a time per
/// device is also what the GPU does best), or builds one engine per thread.
pub struct Engine {
    pub(super) ctx: Context,
    pub(super) config: Config,
    pub(super) plan: Plan,
    pub(super) path: ExecPath,
    pub(super) wg: u32,
    pub(super) pipeline: wgpu::ComputePipeline,
    pub(super) layout: wgpu::BindGroupLayout,
    pub(super) weights: wgpu::Buffer,
    pub(super) plan_buf: wgpu::Buffer,
    pub(super) params: wgpu::Buffer,
    pub(super) params_stride: u64,
    /// Params per set: one per plan entry on the staged path, 1 fused.
    pub(super) params_per_part: usize,
    /// How many aircraft one dispatch takes.
    pub(super) capacity: Capacity,
    /// The per-dispatch buffers and their bind group.
    pub(super) io: Option<(Io, wgpu::BindGroup)>,
    /// A split batch's histories, copied into the per-dispatch buffers part by part.
    pub(super) hist_in: Grown,
    /// A split batch's output for a host ([`Engine::encode`]), in the documented layout.
    pub(super) view_out: Grown,
    pub(super) readback: Grown,
    pub(super) taps_readback: Grown,
    pub(super) host_in: Vec<f32>,
    /// The params of every dispatch, reused across calls.
    pub(super) params_host: Vec<u8>,
    taps_host: Vec<f32>,
    pub(super) taps: bool,
    pub(super) poison: bool,
    pub(super) readback_timeout: Duration,
    pub(super) n_stages: usize,
    pub(super) stats: Stats,
    /// The `run_plan` pipeline of op tests, built on first use.
    #[cfg_attr(target_arch = "wasm32", allow(dead_code))]
    pub(super) test_pipeline: std::sync::OnceLock<(wgpu::ComputePipeline, wgpu::BindGroupLayout)>,
}

impl Engine {
    /// Opens the adapter, plans the forward pass for its limits, uploads the weights and builds
    /// the pipeline. Fails with [`Error::Gpu`] (never a panic) when there is no adapter or the
    /// device rejects something. Native only (it blocks); in the browser open the device with
    /// `await` and use [`Engine::from_device`].
    #[cfg(not(target_arch = "wasm32"))]
    pub fn new(weights: &Weights, opts: &EngineOptions) -> Result<Engine> {
        let ctx = Context::new(&opts.adapter, &caps(opts))?;
        Engine::build(ctx, weights, opts)
    }

    /// Builds the engine on a device a host app already uses (to render, say), so that the
    /// forecasts stay on that GPU for the host's own passes (see [`Engine::encode`]). Opens no
    /// instance or device of its own and sets no device-lost or uncaptured-error handler (the
    /// host's stay in place): the engine catches its own errors with error scopes, and a lost
    /// device is the host's to notice. `opts.adapter` is ignored.
    ///
    /// The engine plans for the limits the host requested (`device.limits()`), not the
    /// adapter's: a host that wants the fused path on the largest configs asks for the
    /// adapter's `max_compute_workgroup_storage_size` when it opens the device. It needs 4
    /// storage buffers per shader stage (the staged path 5), which every WebGPU default meets.
    pub fn from_device(
        device: wgpu::Device,
        queue: wgpu::Queue,
        weights: &Weights,
        opts: &EngineOptions,
    ) -> Result<Engine> {
        Engine::build(
            Context::from_device(device, queue, &caps(opts)),
            weights,
            opts,
        )
    }

    fn build(ctx: Context, weights: &Weights, opts: &EngineOptions) -> Result<Engine> {
        let config = weights.config.clone();
        let lim = &ctx.limits;
        let kernels = opts.kernels.resolve_env(&ctx.info)?;
        let wg = opts
            .workgroup_size
            .unwrap_or_else(|| default_workgroup_size(&ctx.info, kernels, lim));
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
        let env = std::env::var(WEIGHTS_ENV).ok();
        let format = WeightFormat::resolve(opts.weights, env.as_deref())?;
        let packed = PackedWeights::build(weights, kernels, format)?;
        if format == WeightFormat::F16
            && ctx
                .downlevel
                .is_some_and(|f| !f.contains(wgpu::DownlevelFlags::SHADER_F16_IN_F32))
        {
            return Err(Error::Gpu(format!(
                "f16 weights need unpack2x16float (wgpu's downlevel flag SHADER_F16_IN_F32), which adapter `{}` lacks; use f32 weights",
                ctx.info.name
            )));
        }
        let env = std::env::var(BLOCK_ROWS_ENV).ok();
        let block_rows = BlockRows::resolve(opts.block_rows, env.as_deref(), &ctx.info)?;
        let env = std::env::var(REDUCTIONS_ENV).ok();
        let reductions = Reductions::resolve(opts.reductions, env.as_deref())?;
        let variant = Variant::new(kernels, format, reductions);
        let missing = variant.features() - ctx.device.features();
        if !missing.is_empty() {
            return Err(Error::Gpu(format!(
                "{reductions} reductions need the device feature {missing:?}, which the {} `{}` lacks (Vulkan adapters such as lavapipe have it, GL ones do not); use workgroup reductions",
                if ctx.hosted() { "host's device on" } else { "adapter" },
                ctx.info.name
            )));
        }
        let wg_bytes = opts
            .workgroup_memory_limit
            .map_or(lim.max_compute_workgroup_storage_size, |l| {
                l.min(lim.max_compute_workgroup_storage_size)
            });
        let budget = (wg_bytes / 4) as usize;
        let (path, plan) = select(&config, &packed, opts.path, opts.tile, budget)?;
        // Checked for the path taken: the fused path binds fewer buffers than the staged one, so a
        // device with too few for the staged path still runs every config that fits it fused.
        let entry = Entry::forward(path);
        let needed = storage_buffers(entry.module());
        let offered = lim.max_storage_buffers_per_shader_stage;
        if offered < needed {
            return Err(Error::Gpu(format!(
                "the {path} path needs {needed} storage buffers per shader stage, the {} `{}` offers {offered}{}",
                if ctx.hosted() { "host's device on" } else { "adapter" },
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
            let spec =
                PipelineSpec::new(entry, variant, wg, plan.act_words).with_block_rows(block_rows);
            build_pipeline(dev, &spec)
        })?;
        let plan_init = plan_bytes(&plan.stages)?;
        let (weights_buf, plan_buf) = ctx.checked("uploading the weights", || {
            (
                init_buffer(
                    dev,
                    "weights (all tensors, in the kernel family's layout)",
                    bytemuck::cast_slice(&packed.data),
                    wgpu::BufferUsages::STORAGE,
                ),
                init_buffer(dev, "plan", &plan_init, wgpu::BufferUsages::UNIFORM),
            )
        })?;
        let capacity = Capacity::new(
            DispatchShape::new(&config, &plan, path, opts.taps),
            DeviceBounds::new(lim),
            opts.max_batch_per_dispatch,
        )?;
        let align = lim.min_uniform_buffer_offset_alignment as u64;
        let params_stride = PARAMS_SIZE.div_ceil(align) * align;
        let params_per_part = if path == ExecPath::Staged {
            plan.stages.len()
        } else {
            1
        };
        // Two sets: a full part's and the last part's (see `record`).
        let params = dev.create_buffer(&wgpu::BufferDescriptor {
            label: Some("params"),
            size: params_stride * params_per_part as u64 * 2,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let n_stages = opts
            .max_stages
            .map_or(plan.stages.len(), |n| n.min(plan.stages.len()));
        let stats = Stats {
            aircraft: 0,
            dispatches: 0,
            parts: 0,
            submissions: 0,
            readbacks: 0,
            workgroups: 0,
            path,
            kernels,
            weights: format,
            reductions,
            block_rows: (kernels == Kernels::Gpu).then_some(block_rows),
            tile: plan.tile,
            adapter: ctx.info.name.clone(),
            backend: format!("{:?}", ctx.info.backend),
            elapsed_ms: 0.0,
        };
        use wgpu::BufferUsages as U;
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
            params_per_part,
            capacity,
            io: None,
            hist_in: Grown::new("histories (split batch)", U::COPY_DST | U::COPY_SRC),
            view_out: Grown::new(
                "trajectories and probabilities (split batch)",
                U::STORAGE | U::VERTEX | U::COPY_SRC | U::COPY_DST,
            ),
            readback: Grown::new("readback", U::MAP_READ | U::COPY_DST),
            taps_readback: Grown::new("taps readback", U::MAP_READ | U::COPY_DST),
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

    /// The kernel family in use (see [`kernels`](super::kernels)).
    pub fn kernels(&self) -> Kernels {
        self.stats.kernels
    }

    /// The format the linear weights are stored in on the device.
    pub fn weight_format(&self) -> WeightFormat {
        self.stats.weights
    }

    /// How LayerNorm's sums run (see [`variant`](super::variant)).
    pub fn reductions(&self) -> Reductions {
        self.stats.reductions
    }

    /// The shader variant built: family, weight format, reductions.
    pub fn variant(&self) -> Variant {
        Variant::new(
            self.stats.kernels,
            self.stats.weights,
            self.stats.reductions,
        )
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

    /// The features of the device the engine runs on (those of [`OPTIONAL_FEATURES`](super::OPTIONAL_FEATURES)
    /// the adapter offers, on a device the engine opened).
    pub fn device_features(&self) -> wgpu::Features {
        self.ctx.device.features()
    }

    /// The device limits the engine planned for (the adapter's own, lowered by the caps).
    pub fn limits(&self) -> &wgpu::Limits {
        &self.ctx.limits
    }

    /// In taps mode, tap `name` of the last call for workgroup `wg` (its first aircraft is
    /// `wg · tile`); `None` if taps are off or there is no such tap.
    pub fn taps(&self, name: &str, wg: usize) -> Option<&[f32]> {
        let tap = self.plan.taps.iter().find(|t| t.name == name)?;
        let start = wg * self.plan.tap_words + tap.offset;
        self.taps_host.get(start..start + tap.len)
    }

    /// Where a batch of `aircraft` leaves its results in the output buffer.
    pub fn output_layout(&self, aircraft: usize) -> OutputLayout {
        let c = &self.capacity;
        c.shape.output(aircraft, c.bounds.align)
    }

    /// The most aircraft one dispatch takes on this device (what fits every binding and the
    /// dispatch grid, at most [`MAX_BATCH`](super::MAX_BATCH), lowered by
    /// [`EngineOptions::max_batch_per_dispatch`]); a larger batch runs in parts of this size, in
    /// the same submission.
    pub fn max_batch_per_dispatch(&self) -> usize {
        self.capacity.part
    }

    /// The arithmetic behind [`Engine::max_batch_per_dispatch`]: the plan's bindings and the
    /// device's bounds.
    pub fn capacity(&self) -> &Capacity {
        &self.capacity
    }

    /// Records the forward pass over `histories` into a host app's encoder, for the host to
    /// submit with its own work; the results are then in the returned view's buffer (layout:
    /// [`OutputLayout`]), ready for the host's later passes in the same submission, with no
    /// readback. The inputs are written with `queue.write_buffer`, which wgpu orders before the
    /// next submission.
    ///
    /// One `encode` per submission: a second call before the host submits overwrites the inputs
    /// of the first. Validation is as strict as [`Engine::predict`]'s. Errors in the recorded
    /// commands that wgpu only reports when the encoder is finished go to the host's error
    /// handling.
    ///
    /// A batch above [`Engine::max_batch_per_dispatch`] runs in parts whose results are copied,
    /// in the same encoder, into one buffer in the same layout; that buffer must fit the
    /// device's `max_buffer_size`, so a batch whose results do not is an error naming the most
    /// aircraft one view holds (`predict` has no such bound: it reads the parts back directly).
    ///
    /// ```no_run
    /// # fn demo(device: wgpu::Device, queue: wgpu::Queue, w: &ascent::Weights, tracks: &[ascent::History]) -> ascent::Result<()> {
    /// use ascent::gpu::{Engine, EngineOptions};
    /// let mut engine = Engine::from_device(device.clone(), queue.clone(), w, &EngineOptions::default())?;
    /// let mut enc = device.create_command_encoder(&Default::default());
    /// let out = engine.encode(&mut enc, tracks)?;
    /// // ... the host's own passes bind `out.buffer` (STORAGE) or draw from it (VERTEX) ...
    /// engine.encode_readback(&mut enc, &out); // only if the host wants the numbers on the CPU
    /// queue.submit([enc.finish()]);
    /// let forecasts = engine.read_output(&out); // a future; completes as the device is polled
    /// device.poll(wgpu::PollType::wait_indefinitely()).ok();
    /// let forecasts = pollster::block_on(forecasts)?;
    /// # Ok(()) }
    /// ```
    pub fn encode(
        &mut self,
        encoder: &mut wgpu::CommandEncoder,
        histories: &[History],
    ) -> Result<OutputView> {
        let start = Instant::now();
        validate_histories(&self.config, histories)?;
        let refs: Vec<&History> = histories.iter().collect();
        let view = self.record_view(encoder, &refs)?;
        self.stats.elapsed_ms = start.elapsed().as_secs_f64() * 1e3;
        Ok(view)
    }

    /// Records a copy of `view`'s results into the engine's readback buffer, for a later
    /// [`Engine::read_output`]. `view` must come from this engine's last `encode`.
    pub fn encode_readback(&self, encoder: &mut wgpu::CommandEncoder, view: &OutputView) {
        if let Some(readback) = self.readback.get(0) {
            let bytes = view.layout.total_bytes().min(readback.size());
            if bytes > 0 {
                encoder.copy_buffer_to_buffer(&view.buffer, 0, readback, 0, bytes);
            }
        }
    }

    /// The forecasts of `view`, read from the copy [`Engine::encode_readback`] recorded, once the
    /// submission holding it has run. The future maps the readback buffer and completes when
    /// wgpu runs the mapping callback, which happens while the host polls the device (its frame
    /// loop, or `device.poll(wgpu::PollType::wait_indefinitely())`); it never polls or blocks
    /// itself. Await it before the engine's next call, which reuses the buffer.
    pub fn read_output(
        &self,
        view: &OutputView,
    ) -> impl std::future::Future<Output = Result<Predictions>> + wgpu::WasmNotSend + 'static {
        let layout = view.layout;
        let fut_dt_s = self.config.fut_dt_s;
        let words = (layout.total_bytes() / 4) as usize;
        // The mapping is requested now, not when the future is first polled, so that the host's
        // next device poll already completes it.
        let pending = match (self.readback.get(0), words) {
            (_, 0) => None,
            (Some(readback), _) => Some(Ok(ReadAsync::start(readback.clone(), words))),
            (None, _) => Some(Err(Error::Gpu(
                "read_output: nothing was encoded on this engine yet".into(),
            ))),
        };
        async move {
            let out = match pending {
                None => Vec::new(),
                Some(p) => p?.finish().await?,
            };
            Ok(layout.predictions(&out, fut_dt_s))
        }
    }

    /// [`Engine::predict`] without blocking, for the browser (`src/web.rs`) and async hosts: the
    /// forward pass (in parts above [`Engine::max_batch_per_dispatch`]), one submission, and an
    /// awaited readback. In the browser the mapping completes by itself; on native something
    /// must poll the device meanwhile (a host's frame loop), which the blocking `predict` does
    /// for you, with a time limit.
    pub async fn predict_async(&mut self, histories: &[History]) -> Result<Predictions> {
        if histories.is_empty() {
            return Ok(Predictions::empty(&self.config));
        }
        let start = Instant::now();
        validate_histories(&self.config, histories)?;
        let refs: Vec<&History> = histories.iter().collect();
        let mut enc = self
            .ctx
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("ascent predict_async"),
            });
        let pending = self.record_read(&mut enc, &refs)?;
        let ctx = &self.ctx;
        ctx.checked("the forward pass", || ctx.queue.submit([enc.finish()]))?;
        // Every mapping is requested before the first is awaited: one poll completes them all.
        let reads: Vec<ReadAsync> = (0..pending.words.len())
            .map(|i| self.readback_of(&pending, i))
            .collect();
        let mut words = Vec::with_capacity(reads.len());
        for r in reads {
            words.push(r.finish().await?);
        }
        self.stats.submissions = 1;
        self.stats.readbacks = words.len() as u32;
        self.stats.elapsed_ms = start.elapsed().as_secs_f64() * 1e3;
        Ok(self.assemble_read(&pending, &words))
    }

    /// Forecasts for every history (each `hist_len` finite points), in one submission. Fails
    /// for the whole batch if any history is invalid (see [`Engine::predict_tracked`] to
    /// forecast the others).
    #[cfg(not(target_arch = "wasm32"))]
    pub fn predict(&mut self, histories: &[History]) -> Result<Predictions> {
        validate_histories(&self.config, histories)?;
        let refs: Vec<&History> = histories.iter().collect();
        self.run(&refs)
    }

    /// Forecasts for every aircraft whose history is valid, keyed by the caller's ids; an
    /// invalid history (wrong length, a non-finite point) or a repeated id is listed in
    /// [`TrackedForecast::failures`] with the reason, and the other aircraft are still
    /// forecast. Fails as a whole only for what is no aircraft's fault (the GPU).
    #[cfg(not(target_arch = "wasm32"))]
    pub fn predict_tracked(&mut self, tracks: &[(AircraftId, History)]) -> Result<TrackedForecast> {
        let mut ids = Vec::with_capacity(tracks.len());
        let mut good = Vec::with_capacity(tracks.len());
        let mut failures = Vec::new();
        let mut seen = std::collections::HashSet::with_capacity(tracks.len());
        for (id, h) in tracks {
            let verdict = if seen.insert(*id) {
                validate_history(&self.config, h)
            } else {
                Err(format!(
                    "aircraft {id} was given more than once in this batch"
                ))
            };
            match verdict {
                Ok(()) => {
                    ids.push(*id);
                    good.push(h);
                }
                Err(reason) => failures.push(Failure { id: *id, reason }),
            }
        }
        let predictions = self.run(&good)?;
        Ok(TrackedForecast {
            ids,
            predictions,
            failures,
        })
    }

    /// Records, submits and reads back the forward pass over valid `histories`.
    #[cfg(not(target_arch = "wasm32"))]
    fn run(&mut self, histories: &[&History]) -> Result<Predictions> {
        let start = Instant::now();
        if histories.is_empty() {
            self.stats = Stats {
                aircraft: 0,
                dispatches: 0,
                parts: 0,
                submissions: 0,
                readbacks: 0,
                workgroups: 0,
                elapsed_ms: 0.0,
                ..self.stats.clone()
            };
            return Ok(Predictions::empty(&self.config));
        }
        let mut enc = self
            .ctx
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("ascent predict"),
            });
        let pending = self.record_read(&mut enc, histories)?;
        let tap_words = self.stats.workgroups as usize * self.plan.tap_words;
        let ctx = &self.ctx;
        ctx.checked("the forward pass", || ctx.queue.submit([enc.finish()]))?;
        let mut reads: Vec<(&wgpu::Buffer, usize)> = pending
            .words
            .iter()
            .enumerate()
            .map(|(i, &w)| (self.readback.get(i).expect("allocated by record"), w))
            .collect();
        if self.taps {
            let taps = self.taps_readback.get(0).expect("allocated by record");
            reads.push((taps, tap_words));
        }
        let mut words = match read_back_all(ctx, &reads, self.readback_timeout) {
            Ok(w) => w,
            Err(e) => {
                // A buffer whose mapping never completed cannot be mapped again: the next call
                // allocates fresh ones.
                self.io = None;
                self.readback.clear();
                self.taps_readback.clear();
                return Err(e);
            }
        };
        if self.taps {
            self.taps_host = words.pop().expect("the taps were read");
        }
        self.stats.submissions = 1;
        self.stats.readbacks = pending.words.len() as u32;
        self.stats.elapsed_ms = start.elapsed().as_secs_f64() * 1e3;
        Ok(self.assemble_read(&pending, &words))
    }

    /// Why the GPU device was lost, if it was (a driver reset, a removed GPU). A lost device
    /// never comes back: every later call fails saying so, and the engine must be rebuilt with
    /// [`Engine::new`]. Always `None` on a host's device ([`Engine::from_device`]), whose loss
    /// the host's own callback reports.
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
}

fn caps(opts: &EngineOptions) -> DeviceCaps {
    DeviceCaps {
        max_storage_buffers_per_shader_stage: opts.storage_buffer_limit,
    }
}
