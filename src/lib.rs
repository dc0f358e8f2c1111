//! `ascent`: inference for ASCENT, a transformer that forecasts where general-aviation aircraft
//! will fly over the next two minutes near non-towered airports.
//!
//! The math is specified in `docs/MODEL.md`. [`Predictor`] is the one type an app embeds: behind
//! it, [`gpu::Engine`] runs the whole forward pass of every tracked aircraft in one WGSL dispatch,
//! [`native::CpuEngine`] runs it as batched f32 matrix products on the CPU's cores, and [`cpu`] is
//! the f64 reference forward pass that checks both stage by stage; [`weights`] loads and writes the safetensors weights (and embeds the shipped
//! model); [`data`] reads TrajAir scene files and picks each aircraft's history; [`sim`] simulates
//! KBTP traffic; [`metrics`] scores forecasts. `ARCHITECTURE.md` shows how they fit.

pub mod alerts;
pub mod baseline;
#[cfg(not(target_arch = "wasm32"))]
pub mod bench;
pub mod calibration;
pub mod config;
pub mod conflict;
pub mod cpu;
pub mod data;
pub mod error;
pub mod files;
pub mod forecast;
pub mod geo;
pub mod gpu;
pub mod live;
pub mod metrics;
#[cfg(not(target_arch = "wasm32"))]
pub mod native;
pub mod output;
#[cfg(not(target_arch = "wasm32"))]
pub mod predictor;
pub mod region;
pub mod rng;
pub mod scoring;
#[cfg(not(target_arch = "wasm32"))]
pub mod serve;
pub mod sim;
#[cfg(target_arch = "wasm32")]
pub mod web;
pub mod weights;

pub use config::{Config, Scene};
pub use error::{Error, Result};
pub use forecast::{History, Predictions};
#[cfg(not(target_arch = "wasm32"))]
pub use predictor::{Backend, Predictor, PredictorOptions};
pub use weights::Weights;
