// layer_norm_subgroup.wgsl: LayerNorm's sums with subgroup operations. One subgroup per row:
// its lanes stride over the d channels, subgroupAdd gives every lane the row's sum, and the same
// lanes normalize the channels they read. No workgroup memory and no barrier inside the op (the
// plan's barrier after each op stays). Rows go to subgroups by subgroup_id, so the result does not
// depend on how the driver lays subgroups over the workgroup, nor on the subgroup size (a lane
// past d adds 0). Needs the `subgroups` feature (src/gpu/variant.rs); `sg` is set by lanes_begin
// (lanes_subgroup.wgsl). The scratch argument is not used.

// Tint's uniformity analysis reads `sg` (a private variable) as varying within a subgroup and
// would reject subgroupAdd in the row loop. The loop is subgroup-uniform by construction: it
// starts at subgroup_id, steps by num_subgroups and ends at a plan argument, all the same for
// every lane of a subgroup; the lane loops in it end before each subgroupAdd. Hence the
// diagnostic is off for this function only (naga accepts the attribute too).
@diagnostic(off, subgroup_uniformity)
fn op_layer_norm(s: Stage, lid: u32) {
    let args = layer_norm_args(s);
    let d = args.d;
    let inv_d = 1.0 / f32(d);
    for (var r = sg.subgroup; r < args.rows; r += sg.subgroups) {
        let x = args.x_off + r * d;
        var sum = 0.0;
        for (var c = sg.lane; c < d; c += sg.width) {
            sum += act_ld(x + c);
        }
        let mean = subgroupAdd(sum) * inv_d;
        var sq = 0.0;
        for (var c = sg.lane; c < d; c += sg.width) {
            let v = act_ld(x + c) - mean;
            sq += v * v;
        }
        let inv = inverseSqrt(subgroupAdd(sq) * inv_d + args.eps);
        let y = args.y_off + r * d;
        for (var c = sg.lane; c < d; c += sg.width) {
            act_st(y + c, (act_ld(x + c) - mean) * inv * wt(args.w_off + c) + wt(args.b_off + c));
        }
    }
}
