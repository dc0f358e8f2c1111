//! The uniform `Params`, mirrored in `shaders/common.wgsl` (`tests/shaders.rs` checks that the
//! layouts agree), and the constants the planner shares with the shaders. The plan entry and the
//! op arguments are in [`stage`](super::stage).

use bytemuck::{Pod, Zeroable};

use crate::config::Config;

/// Per-call constants of the forward pass (WGSL `Params`).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct Params {
    pub batch: u32,
    pub tile: u32,
    pub n_wg: u32,
    pub wg_per_row: u32,
    pub hist_len: u32,
    pub modes: u32,
    pub fut_len: u32,
    pub act_words: u32,
    pub prob_off: u32,
    pub taps: u32,
    pub tap_words: u32,
    pub n_stages: u32,
    pub speed_scale: f32,
    pub fut_dt: f32,
    pub stage: u32,
    pub _pad: u32,
}

impl Params {
    /// The fields that come from the model config (shapes, scales); the rest, which depend on
    /// the call, are zero for the caller to set.
    pub fn for_config(c: &Config) -> Params {
        Params {
            hist_len: c.hist_len as u32,
            modes: c.modes as u32,
            fut_len: c.fut_len as u32,
            speed_scale: c.speed_scale_km_s as f32,
            fut_dt: c.fut_dt_s as f32,
            ..Params::default()
        }
    }
}

/// Words of per-aircraft auxiliary data written by the normalize op.
pub const AUX_WORDS: usize = 16;
/// Lanes per row in the layer-norm sums.
pub const LN_LANES: usize = 8;
