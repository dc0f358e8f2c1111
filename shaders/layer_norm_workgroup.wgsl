// layer_norm_workgroup.wgsl: LayerNorm's sums across invocations in workgroup memory. Each row is
// split over LN_LANES invocations for the sums, then normalized by all of them.
//
// scratch: rows·LN_LANES partial sums, then rows means and rows inverse deviations.

const LN_LANES: u32 = 8u;

fn op_layer_norm(s: Stage, lid: u32) {
    let args = layer_norm_args(s);
    let rows = args.rows;
    let d = args.d;
    let x_off = args.x_off;
    let y_off = args.y_off;
    let w_off = args.w_off;
    let b_off = args.b_off;
    let eps = args.eps;
    let part = args.part;
    let mean_at = part + rows * LN_LANES;
    let inv_at = mean_at + rows;
    for (var idx = lid; idx < rows * LN_LANES; idx += WG) {
        let r = idx / LN_LANES;
        var sum = 0.0;
        for (var c = idx % LN_LANES; c < d; c += LN_LANES) {
            sum += act_ld(x_off + r * d + c);
        }
        act_st(part + idx, sum);
    }
    sync();
    for (var r = lid; r < rows; r += WG) {
        var sum = 0.0;
        for (var l = 0u; l < LN_LANES; l++) {
            sum += act_ld(part + r * LN_LANES + l);
        }
        act_st(mean_at + r, sum / f32(d));
    }
    sync();
    for (var idx = lid; idx < rows * LN_LANES; idx += WG) {
        let r = idx / LN_LANES;
        let mean = act_ld(mean_at + r);
        var sum = 0.0;
        for (var c = idx % LN_LANES; c < d; c += LN_LANES) {
            let v = act_ld(x_off + r * d + c) - mean;
            sum += v * v;
        }
        act_st(part + idx, sum);
    }
    sync();
    for (var r = lid; r < rows; r += WG) {
        var sum = 0.0;
        for (var l = 0u; l < LN_LANES; l++) {
            sum += act_ld(part + r * LN_LANES + l);
        }
        act_st(inv_at + r, inverseSqrt(sum / f32(d) + eps));
    }
    sync();
    for (var idx = lid; idx < rows * d; idx += WG) {
        let r = idx / d;
        let c = idx % d;
        let v = (act_ld(x_off + idx) - act_ld(mean_at + r)) * act_ld(inv_at + r);
        act_st(y_off + idx, v * wt(w_off + c) + wt(b_off + c));
    }
}
