// linear.wgsl: y = x·Wᵀ + b over rows of activation memory, optional ReLU, optionally added to y.
// Weights are stored transposed (in × out, row stride w_stride) so that neighbouring invocations,
// which compute neighbouring outputs, read neighbouring weights. Each invocation keeps 4 rows in a
// vec4 so every weight read serves 4 rows.
//
// a: rows, in_dim, out_dim, x_off, x_stride, y_off, y_stride, w_off, w_stride, b_off, flags
// flags: 1 = ReLU, 2 = accumulate into y.

const LINEAR_RELU: u32 = 1u;
const LINEAR_ACCUMULATE: u32 = 2u;

fn linear_rows(rows: u32, in_dim: u32, out_dim: u32, x_off: u32, x_stride: u32, y_off: u32,
               y_stride: u32, w_off: u32, w_stride: u32, b_off: u32, flags: u32, lid: u32) {
    let blocks = (rows + 3u) / 4u;
    for (var idx = lid; idx < blocks * out_dim; idx += WG) {
        let o = idx % out_dim;
        let r0 = (idx / out_dim) * 4u;
        let last = rows - 1u;
        let x0 = x_off + min(r0, last) * x_stride;
        let x1 = x_off + min(r0 + 1u, last) * x_stride;
        let x2 = x_off + min(r0 + 2u, last) * x_stride;
        let x3 = x_off + min(r0 + 3u, last) * x_stride;
        var acc = vec4<f32>(0.0);
        for (var i = 0u; i < in_dim; i++) {
            let w = weights[w_off + i * w_stride + o];
            acc += w * vec4<f32>(act_ld(x0 + i), act_ld(x1 + i), act_ld(x2 + i), act_ld(x3 + i));
        }
        if (b_off != NONE) {
            acc += vec4<f32>(weights[b_off + o]);
        }
        for (var j = 0u; j < 4u; j++) {
            let r = r0 + j;
            if (r < rows) {
                var v = acc[j];
                if ((flags & LINEAR_RELU) != 0u) {
                    v = max(v, 0.0);
                }
                let at = y_off + r * y_stride + o;
                if ((flags & LINEAR_ACCUMULATE) != 0u) {
                    v += act_ld(at);
                }
                act_st(at, v);
            }
        }
    }
}

fn op_linear(s: Stage, lid: u32) {
    linear_rows(s.a[0], s.a[1], s.a[2], s.a[3], s.a[4], s.a[5], s.a[6], s.a[7], s.a[8], s.a[9],
                s.a[10], lid);
}
