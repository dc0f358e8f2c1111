//! Benchmark helpers shared by `ascent bench` and `benches/predict.rs`: simulated inputs
//! ([`tracks`]), the FLOP count of one forward pass ([`flops`]), the GEMM crate's ceiling ([`ceiling`]), the time-bounded repetition loop
//! ([`timer`]) and the order statistics of its samples ([`stats`]).
//!
//! What is timed is one end-to-end `predict` call: upload, forward and readback, waited for, so
//! the numbers are finished work, not queued work.

pub mod ceiling;
pub mod dump;
pub mod flops;
pub mod stats;
pub mod timer;
pub mod tracks;

pub use flops::flops_per_aircraft;
pub use stats::{percentile, Summary};
pub use timer::{measure, RepPolicy};
pub use tracks::{random_track, random_tracks};
