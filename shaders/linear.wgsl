// linear.wgsl: y = x·Wᵀ + b over rows of activation memory, optional ReLU, optionally added to y.
// Weights are stored transposed (in × out, row stride w_stride) so that neighbouring invocations,
// which compute neighbouring outputs, read neighbouring weights.
//
// The row loop is the outer, uniform loop: every invocation of the workgroup works on the same
// block of rows, so the x reads are the same address for all of them (a broadcast from
// workgroup memory, a single scalar load on a CPU SIMD backend), and each weight read serves a
// whole block of 12 rows (4 rows for a short tail), kept in three vec4 accumulators.
//
// a: rows, in_dim, out_dim, x_off, x_stride, y_off, y_stride, w_off, w_stride, b_off, flags
// flags: 1 = ReLU, 2 = accumulate into y.

const LINEAR_RELU: u32 = 1u;
const LINEAR_ACCUMULATE: u32 = 2u;

fn linear_store(y_off: u32, y_stride: u32, r: u32, rows: u32, o: u32, v0: f32, flags: u32) {
    if (r < rows) {
        var v = v0;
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

fn linear_store4(y_off: u32, y_stride: u32, r0: u32, rows: u32, o: u32, v: vec4<f32>, flags: u32) {
    linear_store(y_off, y_stride, r0, rows, o, v.x, flags);
    linear_store(y_off, y_stride, r0 + 1u, rows, o, v.y, flags);
    linear_store(y_off, y_stride, r0 + 2u, rows, o, v.z, flags);
    linear_store(y_off, y_stride, r0 + 3u, rows, o, v.w, flags);
}

// Offsets of rows r0 .. r0+3 of x, clamped to the last row (their results are not stored).
fn linear_rows4(x_off: u32, x_stride: u32, r0: u32, last: u32) -> vec4<u32> {
    return x_off + x_stride * min(vec4<u32>(r0, r0 + 1u, r0 + 2u, r0 + 3u), vec4<u32>(last));
}

fn linear_x4(x: vec4<u32>, i: u32) -> vec4<f32> {
    return vec4<f32>(act_ld(x.x + i), act_ld(x.y + i), act_ld(x.z + i), act_ld(x.w + i));
}

fn linear_rows(rows: u32, in_dim: u32, out_dim: u32, x_off: u32, x_stride: u32, y_off: u32,
               y_stride: u32, w_off: u32, w_stride: u32, b_off: u32, flags: u32, lid: u32) {
    let last = rows - 1u;
    for (var r0 = 0u; r0 < rows; r0 += 12u) {
        let xa = linear_rows4(x_off, x_stride, r0, last);
        let xb = linear_rows4(x_off, x_stride, r0 + 4u, last);
        let xc = linear_rows4(x_off, x_stride, r0 + 8u, last);
        let short = rows - r0 <= 4u;
        for (var o = lid; o < out_dim; o += WG) {
            var bias = 0.0;
            if (b_off != NONE) {
                bias = weights[b_off + o];
            }
            var a0 = vec4<f32>(bias);
            var a1 = vec4<f32>(bias);
            var a2 = vec4<f32>(bias);
            // The input loop goes 4 at a time: fewer loop iterations (llvmpipe ends a shader's
            // loops after 65535 iterations in all, counted across one outermost loop).
            let in4 = in_dim & ~3u;
            if (short) {
                for (var i = 0u; i < in4; i += 4u) {
                    let w = w_off + i * w_stride + o;
                    a0 += weights[w] * linear_x4(xa, i) + weights[w + w_stride] * linear_x4(xa, i + 1u)
                        + weights[w + 2u * w_stride] * linear_x4(xa, i + 2u)
                        + weights[w + 3u * w_stride] * linear_x4(xa, i + 3u);
                }
                for (var i = in4; i < in_dim; i++) {
                    a0 += weights[w_off + i * w_stride + o] * linear_x4(xa, i);
                }
            } else {
                for (var i = 0u; i < in4; i += 4u) {
                    let w = w_off + i * w_stride + o;
                    let w0 = weights[w];
                    let w1 = weights[w + w_stride];
                    let w2 = weights[w + 2u * w_stride];
                    let w3 = weights[w + 3u * w_stride];
                    a0 += w0 * linear_x4(xa, i) + w1 * linear_x4(xa, i + 1u)
                        + w2 * linear_x4(xa, i + 2u) + w3 * linear_x4(xa, i + 3u);
                    a1 += w0 * linear_x4(xb, i) + w1 * linear_x4(xb, i + 1u)
                        + w2 * linear_x4(xb, i + 2u) + w3 * linear_x4(xb, i + 3u);
                    a2 += w0 * linear_x4(xc, i) + w1 * linear_x4(xc, i + 1u)
                        + w2 * linear_x4(xc, i + 2u) + w3 * linear_x4(xc, i + 3u);
                }
                for (var i = in4; i < in_dim; i++) {
                    let w = weights[w_off + i * w_stride + o];
                    a0 += w * linear_x4(xa, i);
                    a1 += w * linear_x4(xb, i);
                    a2 += w * linear_x4(xc, i);
                }
            }
            linear_store4(y_off, y_stride, r0, rows, o, a0, flags);
            if (!short) {
                linear_store4(y_off, y_stride, r0 + 4u, rows, o, a1, flags);
                linear_store4(y_off, y_stride, r0 + 8u, rows, o, a2, flags);
            }
        }
    }
}

fn op_linear(s: Stage, lid: u32) {
    linear_rows(s.a[0], s.a[1], s.a[2], s.a[3], s.a[4], s.a[5], s.a[6], s.a[7], s.a[8], s.a[9],
                s.a[10], lid);
}
