// linear.wgsl: y = x·Wᵀ + b over rows of activation memory, optional ReLU, optionally added to y.
// W is in PyTorch layout (out × in) with rows padded to 4 words (row stride w_stride), so each
// invocation reads its weight row, and every invocation the same x row, 4 words at a time.
//
// The row loop is the outer, uniform loop: all invocations work on the same block of 12 rows (4
// for a short tail), so the x reads are one address for the whole workgroup (a broadcast from
// workgroup memory), and each weight vec4 serves 12 rows. Each invocation owns output columns
// lid, lid + WG, ...
//
// a: rows, in_dim (a multiple of 4; padding words of x must be finite), out_dim, x_off,
//    x_stride, y_off, y_stride, w_off, w_stride, b_off, flags (all offsets multiples of 4)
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

// w · x for the 4 rows at offsets `x` (+ i).
fn linear_dot4(w: vec4<f32>, x: vec4<u32>, i: u32) -> vec4<f32> {
    return vec4<f32>(dot(w, act_ld4(x.x + i)), dot(w, act_ld4(x.y + i)), dot(w, act_ld4(x.z + i)),
                     dot(w, act_ld4(x.w + i)));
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
                bias = wt(b_off + o);
            }
            var a0 = vec4<f32>(bias);
            var a1 = vec4<f32>(bias);
            var a2 = vec4<f32>(bias);
            let w_row = w_off + o * w_stride;
            if (short) {
                for (var i = 0u; i < in_dim; i += 4u) {
                    a0 += linear_dot4(wt4(w_row + i), xa, i);
                }
            } else {
                for (var i = 0u; i < in_dim; i += 4u) {
                    let w = wt4(w_row + i);
                    a0 += linear_dot4(w, xa, i);
                    a1 += linear_dot4(w, xb, i);
                    a2 += linear_dot4(w, xc, i);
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

// The arguments of this op (src/gpu/stage.rs `LinearArgs`, same fields in the same order).
struct LinearArgs {
    rows: u32,
    in_dim: u32,
    out_dim: u32,
    x_off: u32,
    x_stride: u32,
    y_off: u32,
    y_stride: u32,
    w_off: u32,
    w_stride: u32,
    b_off: u32,
    flags: u32,
}

fn linear_args(s: Stage) -> LinearArgs {
    return LinearArgs(
        arg(s, 0u), arg(s, 1u), arg(s, 2u), arg(s, 3u), arg(s, 4u), arg(s, 5u), arg(s, 6u),
        arg(s, 7u), arg(s, 8u), arg(s, 9u), arg(s, 10u)
    );
}

fn op_linear(s: Stage, lid: u32) {
    let a = linear_args(s);
    linear_rows(a.rows, a.in_dim, a.out_dim, a.x_off, a.x_stride, a.y_off, a.y_stride, a.w_off,
                a.w_stride, a.b_off, a.flags, lid);
}
