// layer_norm.wgsl: LayerNorm over the d channels of each row, two-pass mean and biased variance:
// the arguments. The reductions are in layer_norm_workgroup.wgsl (partial sums in workgroup
// memory) or layer_norm_subgroup.wgsl (subgroupAdd), one of them per module (src/gpu/variant.rs).
//
// a: rows, d, x_off, y_off, w_off, b_off, eps (f32 bits), scratch_off

// The arguments of this op (src/gpu/stage.rs `LayerNormArgs`, same fields in the same order).
struct LayerNormArgs {
    rows: u32,
    d: u32,
    x_off: u32,
    y_off: u32,
    w_off: u32,
    b_off: u32,
    eps: f32,
    part: u32,
}

fn layer_norm_args(s: Stage) -> LayerNormArgs {
    return LayerNormArgs(
        arg(s, 0u), arg(s, 1u), arg(s, 2u), arg(s, 3u), arg(s, 4u),
        arg(s, 5u), bitcast<f32>(arg(s, 6u)), arg(s, 7u)
    );
}
