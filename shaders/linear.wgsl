// linear.wgsl: y = x·Wᵀ + b over rows of activation memory, optional ReLU, optionally added to y.
// Weights are stored transposed (in × out, row stride w_stride) so that neighbouring invocations,
// which compute neighbouring outputs, read neighbouring weights. Each invocation computes a block
// of 4 rows × 4 output columns, so every weight read serves 4 rows and every activation read 4
// columns: 8 loads per 16 multiply-adds. Loads, not arithmetic, bound this loop on a SIMD CPU
// (llvmpipe gathers each lane's load separately; see BENCHMARKS.md).
//
// a: rows, in_dim, out_dim, x_off, x_stride, y_off, y_stride, w_off, w_stride, b_off, flags
// flags: 1 = ReLU, 2 = accumulate into y.

const LINEAR_RELU: u32 = 1u;
const LINEAR_ACCUMULATE: u32 = 2u;

fn linear_rows(rows: u32, in_dim: u32, out_dim: u32, x_off: u32, x_stride: u32, y_off: u32,
               y_stride: u32, w_off: u32, w_stride: u32, b_off: u32, flags: u32, lid: u32) {
    let blocks = (rows + 3u) / 4u;
    let col_blocks = (out_dim + 3u) / 4u;
    let last = rows - 1u;
    let last_col = out_dim - 1u;
    for (var idx = lid; idx < blocks * col_blocks; idx += WG) {
        let o0 = (idx % col_blocks) * 4u;
        let r0 = (idx / col_blocks) * 4u;
        let x0 = x_off + min(r0, last) * x_stride;
        let x1 = x_off + min(r0 + 1u, last) * x_stride;
        let x2 = x_off + min(r0 + 2u, last) * x_stride;
        let x3 = x_off + min(r0 + 3u, last) * x_stride;
        // Columns past the end repeat the last one (never written), so the loop has no branch.
        let c1 = min(o0 + 1u, last_col);
        let c2 = min(o0 + 2u, last_col);
        let c3 = min(o0 + 3u, last_col);
        // acc[c][j]: output column o0 + c of row r0 + j.
        var acc = mat4x4<f32>();
        for (var i = 0u; i < in_dim; i++) {
            let xv = vec4<f32>(act_ld(x0 + i), act_ld(x1 + i), act_ld(x2 + i), act_ld(x3 + i));
            let wr = w_off + i * w_stride;
            acc[0] += weights[wr + o0] * xv;
            acc[1] += weights[wr + c1] * xv;
            acc[2] += weights[wr + c2] * xv;
            acc[3] += weights[wr + c3] * xv;
        }
        for (var c = 0u; c < 4u; c++) {
            let o = o0 + c;
            if (o >= out_dim) {
                break;
            }
            var col = acc[c];
            if (b_off != NONE) {
                col += vec4<f32>(weights[b_off + o]);
            }
            for (var j = 0u; j < 4u; j++) {
                let r = r0 + j;
                if (r < rows) {
                    var v = col[j];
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
}

fn op_linear(s: Stage, lid: u32) {
    linear_rows(s.a[0], s.a[1], s.a[2], s.a[3], s.a[4], s.a[5], s.a[6], s.a[7], s.a[8], s.a[9],
                s.a[10], lid);
}
