// plan.wgsl: runs one entry of the plan (the op table built by src/gpu/plan.rs) and, in taps
// mode, copies its result for the first aircraft of workgroup `wg` into `taps`.

const OP_NORMALIZE: u32 = 1u;
const OP_LAYER_NORM: u32 = 2u;
const OP_ATTENTION: u32 = 3u;
const OP_LINEAR: u32 = 4u;
const OP_MAX_POOL: u32 = 5u;
const OP_MODES: u32 = 6u;
const OP_INTEGRATE: u32 = 7u;
const OP_SOFTMAX: u32 = 8u;

fn run_stage(i: u32, lid: u32, wg: u32) {
    let s = plan[i];
    switch s.op {
        case OP_NORMALIZE: { op_normalize(s, lid, wg); }
        case OP_LAYER_NORM: { op_layer_norm(s, lid); }
        case OP_ATTENTION: { op_attention(s, lid); }
        case OP_LINEAR: { op_linear(s, lid); }
        case OP_MAX_POOL: { op_max_pool(s, lid); }
        case OP_MODES: { op_modes(s, lid); }
        case OP_INTEGRATE: { op_integrate(s, lid, wg); }
        case OP_SOFTMAX: { op_softmax(s, lid, wg); }
        default: {}
    }
    sync();
    if (params.taps != 0u && s.tap_len > 0u) {
        for (var j = lid; j < s.tap_len; j += WG) {
            taps[wg * params.tap_words + s.tap_dst + j] = act_ld(s.tap_src + j);
        }
        sync();
    }
}
