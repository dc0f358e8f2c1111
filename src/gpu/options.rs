//! What an engine is built with: [`EngineOptions`] and the defaults it falls back on.

use std::time::Duration;

use super::context::AdapterChoice;
use super::kernels::{KernelChoice, Kernels, GPU_WORKGROUP_SIZE};
use super::path::PathChoice;

/// Options of [`Engine::new`](super::Engine::new) and [`Engine::from_device`](super::Engine::from_device).
#[derive(Clone, Debug)]
pub struct EngineOptions {
    /// Which adapter to open (ignored by `from_device`: the host chose it).
    pub adapter: AdapterChoice,
    pub path: PathChoice,
    /// Which kernel family runs (`Auto`: `ASCENT_KERNELS` when set, else by adapter; see
    /// [`kernels`](super::kernels)).
    pub kernels: KernelChoice,
    /// How the linear weights are stored (`None`: `ASCENT_WEIGHTS=f32|f16` when set, else f32).
    /// f16 needs the GPU kernel family; see [`WeightFormat`](super::packed::WeightFormat).
    pub weights: Option<super::packed::WeightFormat>,
    /// How LayerNorm's sums run (`None`: `ASCENT_REDUCTIONS=workgroup|subgroup` when set, else
    /// workgroup). Subgroup reductions need the device feature `subgroups`; see
    /// [`Reductions`](super::variant::Reductions).
    pub reductions: Option<super::variant::Reductions>,
    /// Register block height of the GPU family's linear (`None`: `ASCENT_BLOCK_ROWS=4|8` when
    /// set, else by adapter: 4 on CPU adapters, 8 on GPUs); see
    /// [`BlockRows`](super::kernels::BlockRows). The CPU family ignores it.
    pub block_rows: Option<super::kernels::BlockRows>,
    /// Aircraft per workgroup on the fused path (`None`: in the CPU family
    /// [`DEFAULT_TILE`](super::DEFAULT_TILE), in the GPU family the most that fit the
    /// workgroup memory, up to [`GPU_MAX_TILE`](super::kernels::GPU_MAX_TILE)).
    pub tile: Option<usize>,
    /// Invocations per workgroup (`None`: [`default_workgroup_size`](crate::gpu::default_workgroup_size) for the adapter
    /// and family).
    pub workgroup_size: Option<u32>,
    /// Copy every stage's output for the first aircraft of each workgroup (see
    /// [`Engine::taps`](super::Engine::taps)).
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
    /// adapter offers more (to test smaller devices: the fused path needs 4, the staged 5). With
    /// `from_device` it caps what the engine assumes of the host's device.
    pub storage_buffer_limit: Option<u32>,
    /// How long a call waits for the GPU to finish before it gives up with an error
    /// ([`DEFAULT_READBACK_TIMEOUT`] unless told otherwise).
    pub readback_timeout: Duration,
    /// Run at most this many aircraft per dispatch even if the device's limits allow more (to
    /// test the split of large batches on small ones; rounded down to whole tiles). `None`: the
    /// most the device's limits allow (see [`Engine::max_batch_per_dispatch`](super::Engine::max_batch_per_dispatch)).
    pub max_batch_per_dispatch: Option<usize>,
}

/// How long a call waits for its results: far above the largest batch on a CPU adapter, so that
/// reaching it means a hung or lost GPU rather than a slow one.
pub const DEFAULT_READBACK_TIMEOUT: Duration = Duration::from_secs(60);

/// Invocations per workgroup on a GPU unless told otherwise.
pub const DEFAULT_WORKGROUP_SIZE: u32 = 128;

/// Invocations per workgroup for an adapter and kernel family. The GPU family:
/// [`GPU_WORKGROUP_SIZE`] or the adapter's limit if lower. The CPU family: 128 on GPUs; on CPU
/// adapters (Mesa's llvmpipe and lavapipe) 16, two SIMD groups of 8, because there every workgroup barrier switches between the
/// workgroup's SIMD groups and costs more than the parallelism inside a workgroup gains
/// (measured: BENCHMARKS.md). Not 8: llvmpipe stops a shader's loops after 65535 iterations
/// counted across one outermost loop (the fused pass's stage loop), and with one SIMD group per
/// workgroup each lane runs twice as many iterations; tests/gpu_forward.rs catches a cut-off
/// forward pass as NaN.
pub fn default_workgroup_size(
    info: &wgpu::AdapterInfo,
    kernels: Kernels,
    limits: &wgpu::Limits,
) -> u32 {
    match (kernels, info.device_type) {
        (Kernels::Gpu, _) => GPU_WORKGROUP_SIZE
            .min(limits.max_compute_invocations_per_workgroup)
            .min(limits.max_compute_workgroup_size_x),
        (Kernels::Cpu, wgpu::DeviceType::Cpu) => 16,
        (Kernels::Cpu, _) => DEFAULT_WORKGROUP_SIZE,
    }
}

impl Default for EngineOptions {
    fn default() -> Self {
        EngineOptions {
            adapter: AdapterChoice::default(),
            path: PathChoice::Auto,
            kernels: KernelChoice::Auto,
            weights: None,
            reductions: None,
            block_rows: None,
            tile: None,
            workgroup_size: None,
            taps: false,
            workgroup_memory_limit: None,
            poison_outputs: false,
            max_stages: None,
            storage_buffer_limit: None,
            readback_timeout: DEFAULT_READBACK_TIMEOUT,
            max_batch_per_dispatch: None,
        }
    }
}
