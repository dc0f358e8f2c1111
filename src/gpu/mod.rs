//! The WGSL engine: every tracked aircraft's forward pass in one dispatch.
//!
//! [`Engine`] is built once from [`Weights`](crate::Weights) and reused; `predict` uploads the
//! histories, runs the plan (see [`plan`]) and reads the forecasts back in one submission. A
//! host app that renders with wgpu builds it on its own device ([`Engine::from_device`]) and
//! records the forward pass into its own encoder ([`Engine::encode`]), keeping the forecasts on
//! the GPU ([`OutputView`]).

mod buffers;
pub mod capacity;
mod compile;
mod context;
mod engine;
mod env_choice;
#[cfg(not(target_arch = "wasm32"))]
mod harness;
pub mod kernels;
mod options;
mod output;
pub mod packed;
pub mod params;
pub mod path;
pub mod pipeline;
pub mod plan;
mod readback;
mod record;
pub mod roofline;
pub mod shaders;
mod split;
pub mod stage;
mod tracked;
pub mod variant;

pub use capacity::MAX_BATCH;
#[cfg(not(target_arch = "wasm32"))]
pub use context::{list_adapters, quiet_headless_vulkan};
pub use context::{AdapterChoice, OPTIONAL_FEATURES};
pub use engine::{Engine, Stats};
pub use kernels::{BlockRows, KernelChoice, Kernels, BLOCK_ROWS_ENV, KERNELS_ENV};
pub use options::{
    default_workgroup_size, EngineOptions, DEFAULT_READBACK_TIMEOUT, DEFAULT_WORKGROUP_SIZE,
};
pub use output::{OutputLayout, OutputView, POSITION_BYTES};
pub use packed::{WeightFormat, WEIGHTS_ENV};
pub use path::{ExecPath, PathChoice, DEFAULT_TILE};
pub use pipeline::MAX_STAGES;
pub use tracked::{AircraftId, Failure, TrackedForecast};
pub use variant::{Compiler, Reductions, Variant, REDUCTIONS_ENV};
