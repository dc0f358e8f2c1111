// common.wgsl: the binding convention and the structs shared by every op (mirrored in
// src/gpu/params.rs; a test checks the layout). Inputs, weights, plan, params, outputs, taps.

struct Params {
    batch: u32,        // aircraft in this call
    tile: u32,         // aircraft per workgroup
    n_wg: u32,         // workgroups that do work
    wg_per_row: u32,   // workgroups along x of the dispatch grid
    hist_len: u32,
    modes: u32,
    fut_len: u32,
    act_words: u32,    // activation words per workgroup
    prob_off: u32,     // where the probabilities start in `out`
    taps: u32,         // 1: copy each stage's output for the first aircraft of each workgroup
    tap_words: u32,    // tap words per workgroup
    n_stages: u32,
    speed_scale: f32,  // km/s per unit of the speed head
    fut_dt: f32,       // seconds per predicted step
    stage: u32,        // staged path: the plan entry this dispatch runs
    _pad: u32,
}

// One entry of the plan: an op code, where its result is tapped from, and 12 op arguments
// (offsets into activation memory or the weights buffer, sizes, flags).
struct Stage {
    op: u32,
    tap_src: u32,
    tap_len: u32,
    tap_dst: u32,
    a: array<u32, 12>,
}

@group(0) @binding(0) var<storage, read> history: array<f32>;   // batch × hist_len × 3
@group(0) @binding(1) var<storage, read> weights: array<f32>;   // every tensor, 2D ones as in × out
@group(0) @binding(2) var<storage, read> plan: array<Stage>;
@group(0) @binding(3) var<uniform> params: Params;
@group(0) @binding(4) var<storage, read_write> out: array<f32>; // positions, then probabilities
@group(0) @binding(5) var<storage, read_write> taps: array<f32>;

override WG: u32 = 128u;

const NONE: u32 = 0xffffffffu;

// The workgroup being run, across a 2D grid (more than 65535 workgroups).
var<private> wg_index: u32;

fn set_wg_index(wid: vec3<u32>) {
    wg_index = wid.y * params.wg_per_row + wid.x;
}

// Aircraft `a` of this workgroup's tile; a tile that runs past the batch repeats the last aircraft
// (its results are not written), so every invocation reaches every barrier.
fn aircraft(a: u32) -> u32 {
    return min(wg_index * params.tile + a, params.batch - 1u);
}

fn aircraft_valid(a: u32) -> bool {
    return wg_index * params.tile + a < params.batch;
}
