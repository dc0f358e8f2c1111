//! The uniform `Params` and the plan entry `Stage`, mirrored in `shaders/common.wgsl`
//! (`tests/shaders.rs` checks that the layouts agree).

use bytemuck::{Pod, Zeroable};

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

/// Op codes of `shaders/plan.wgsl`.
#[repr(u32)]
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Op {
    /// No work; used for a tap of memory an earlier op wrote.
    Tap = 0,
    Normalize = 1,
    LayerNorm = 2,
    Attention = 3,
    Linear = 4,
    MaxPool = 5,
    Modes = 6,
    Integrate = 7,
    Softmax = 8,
}

/// One entry of the plan (WGSL `Stage`): the op, its tap, and 12 arguments.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct Stage {
    pub op: u32,
    pub tap_src: u32,
    pub tap_len: u32,
    pub tap_dst: u32,
    pub a: [u32; 12],
}

/// "No offset" (no bias) in a plan argument.
pub const NONE: u32 = u32::MAX;

/// Linear flag: ReLU on the output.
pub const LINEAR_RELU: u32 = 1;
/// Linear flag: add to the output instead of overwriting it.
pub const LINEAR_ACCUMULATE: u32 = 2;

/// Words of per-aircraft auxiliary data written by the normalize op.
pub const AUX_WORDS: usize = 16;
/// Lanes per row in the layer-norm sums.
pub const LN_LANES: usize = 8;
