//! The WGSL engine: every tracked aircraft's forward pass in one dispatch.
//!
//! [`Engine`] is built once from [`Weights`](crate::Weights) and reused; `predict` uploads the
//! histories, runs the plan (see [`plan`]) and reads the forecasts back in one submission.

mod context;
mod engine;
pub mod packed;
pub mod params;
pub mod path;
pub mod pipeline;
pub mod plan;
pub mod shaders;
pub mod stage;

pub use context::{list_adapters, AdapterChoice};
pub use engine::{
    default_workgroup_size, Engine, EngineOptions, Stats, DEFAULT_READBACK_TIMEOUT,
    DEFAULT_WORKGROUP_SIZE,
};
pub use path::{ExecPath, PathChoice, DEFAULT_TILE};
pub use pipeline::MAX_STAGES;
