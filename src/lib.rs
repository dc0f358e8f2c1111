//! `ascent`: inference for ASCENT, a transformer that forecasts where general-aviation aircraft
//! will fly over the next two minutes near non-towered airports.
//!
//! The math is specified in `docs/MODEL.md`. [`cpu`] is the f64 reference forward pass;
//! [`weights`] loads and writes the safetensors weights; [`data`] reads TrajAir scene files and
//! picks each aircraft's history.

pub mod baseline;
pub mod config;
pub mod cpu;
pub mod data;
pub mod error;
pub mod forecast;
pub mod geo;
pub mod metrics;
pub mod output;
pub mod rng;
pub mod sim;
pub mod weights;

pub use config::{Config, Scene};
pub use error::{Error, Result};
pub use forecast::{History, Predictions};
pub use weights::Weights;
