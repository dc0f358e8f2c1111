//! Alert evaluation (`ascent eval --alerts`): a recording replayed through the same live
//! session as `watch`, every alert checked against what the recorded aircraft did next, beside
//! the alerts of a straight-line and a constant-turn forecast from the same histories
//! (docs/EVAL.md, "Alerts").

pub mod kinematic;
#[cfg(not(target_arch = "wasm32"))]
pub mod recording;
pub mod reliability;
#[cfg(not(target_arch = "wasm32"))]
pub mod replay;
pub mod score;
pub mod truth;
