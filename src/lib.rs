//! `ascent`: inference for ASCENT, a transformer that forecasts where general-aviation aircraft
//! will fly over the next two minutes near non-towered airports.
//!
//! The math is specified in `docs/MODEL.md`. [`gpu::Engine`] runs the whole forward pass of every
//! tracked aircraft in one WGSL dispatch; [`cpu`] is the f64 reference forward pass that checks it
//! stage by stage; [`weights`] loads and writes the safetensors weights (and embeds the shipped
//! model); [`data`] reads TrajAir scene files and picks each aircraft's history; [`sim`] simulates
//! KBTP traffic; [`metrics`] scores forecasts. `ARCHITECTURE.md` shows how they fit.

pub mod baseline;
pub mod bench;
pub mod config;
pub mod cpu;
pub mod data;
pub mod error;
pub mod forecast;
pub mod geo;
pub mod gpu;
pub mod metrics;
pub mod output;
pub mod rng;
pub mod sim;
pub mod weights;

pub use config::{Config, Scene};
pub use error::{Error, Result};
pub use forecast::{History, Predictions};
pub use weights::Weights;
