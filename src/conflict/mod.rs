//! The conflict probe: from K forecasts per aircraft, the probability that two aircraft lose
//! separation within the forecast horizon, and an alert when it passes a threshold.
//!
//! For a pair (a, b) and a mode pair (k, l), the two forecast paths (from the current positions
//! through every step, linearly interpolated between steps, see [`segment`]) lose separation when
//! at some time both the horizontal distance is below H and the vertical one below V. The modes of
//! different aircraft are taken as independent, so the pair's probability is the sum of
//! p_a(k)·p_b(l) over the mode pairs that lose separation. That independence is an assumption:
//! pilots react to each other, and the model forecasts each aircraft on its own history.
//! Pairs whose reachable boxes (every forecast point, widened by H and V) do not touch are never
//! examined, so hundreds of aircraft cost little.

pub mod probe;
pub mod segment;
pub mod surface;
pub mod tier;

pub use probe::{probe, probe_bounded, Alert, ConflictOptions, ModePair, Probe, ProbeLimits};
