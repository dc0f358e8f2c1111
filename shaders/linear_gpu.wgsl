// linear_gpu.wgsl: the GPU family's linear (src/gpu/kernels.rs, docs/GPU.md). W is stored
// transposed at load (in × out, both padded to 4 with zeros; row stride w_stride), so the
// invocations of a workgroup, which own neighbouring groups of 4 output columns, read
// neighbouring vec4s of one weight row: one coalesced read per row for the whole workgroup.
//
// Each invocation owns a register block of 8 rows × 4 columns (32 accumulators): per 4 inputs
// it reads 4 weight vec4s from global memory and 8 activation vec4s from workgroup memory and
// does 128 multiply-adds, so each weight read serves 8 rows. The rows are taken 8 at a time and
// a remainder of 1 to 4 rows takes a 4 × 4 block, so no more rows are computed than with 4-row
// blocks (rows rounded up to 4). BLOCK_ROWS = 4 (a pipeline override: `BlockRows`,
// src/gpu/kernels.rs) takes every block 4 × 4, for comparison on devices where 32 accumulators
// cost more than the weight reads they save (Mesa's CPU drivers). Blocks are numbered column-group fastest, so a warp's
// invocations share their activation rows (a broadcast) and read consecutive weight words.
// Rows past `rows` are clamped to the last row and columns past `out_dim` are read (zero
// padding or the next columns of a wider matrix) but never stored. The weights are read
// through `linear_w4`, which the weight format's file defines (linear_gpu_f32.wgsl or
// linear_gpu_f16.wgsl).

override BLOCK_ROWS: u32 = 8u;

// Element (o, i) (output o, input i) of a matrix stored transposed at `w`.
fn linear_w_at(w: u32, stride: u32, o: u32, i: u32) -> u32 {
    return w + i * stride + o;
}

// Row stride of a stored (transposed) out_total × in_total matrix (both multiples of 4).
fn linear_w_stride(out_total: u32, in_total: u32) -> u32 {
    return out_total;
}

fn linear_store_row(y_off: u32, y_stride: u32, r: u32, rows: u32, o: u32, out_dim: u32,
                    v: vec4<f32>, flags: u32) {
    for (var c = 0u; c < 4u; c++) {
        if (o + c < out_dim) {
            linear_store(y_off, y_stride, r, rows, o + c, v[c], flags);
        }
    }
}

// acc + x.x·w0 + x.y·w1 + x.z·w2 + x.w·w3: one activation row times 4 rows of Wᵀ.
fn linear_fma4(acc: vec4<f32>, x: vec4<f32>, w0: vec4<f32>, w1: vec4<f32>, w2: vec4<f32>,
               w3: vec4<f32>) -> vec4<f32> {
    return fma(vec4<f32>(x.w), w3, fma(vec4<f32>(x.z), w2, fma(vec4<f32>(x.y), w1,
               fma(vec4<f32>(x.x), w0, acc))));
}

// Rows r0 .. r0+3 of the block at `x` times the 4 columns from w_row, plus `bias`: a 4 × 4 block.
fn linear_block4(x: vec4<u32>, in_dim: u32, w_row0: u32, w_stride: u32,
                 bias: vec4<f32>) -> array<vec4<f32>, 4> {
    var a0 = bias;
    var a1 = bias;
    var a2 = bias;
    var a3 = bias;
    var w_row = w_row0;
    for (var i = 0u; i < in_dim; i += 4u) {
        let w0 = linear_w4(w_row);
        let w1 = linear_w4(w_row + w_stride);
        let w2 = linear_w4(w_row + 2u * w_stride);
        let w3 = linear_w4(w_row + 3u * w_stride);
        a0 = linear_fma4(a0, act_ld4(x.x + i), w0, w1, w2, w3);
        a1 = linear_fma4(a1, act_ld4(x.y + i), w0, w1, w2, w3);
        a2 = linear_fma4(a2, act_ld4(x.z + i), w0, w1, w2, w3);
        a3 = linear_fma4(a3, act_ld4(x.w + i), w0, w1, w2, w3);
        w_row += 4u * w_stride;
    }
    return array<vec4<f32>, 4>(a0, a1, a2, a3);
}

// The same for 8 rows (x: rows r0 .. r0+3, z: r0+4 .. r0+7): an 8 × 4 block, one weight read
// for all 8.
fn linear_block8(x: vec4<u32>, z: vec4<u32>, in_dim: u32, w_row0: u32, w_stride: u32,
                 bias: vec4<f32>) -> array<vec4<f32>, 8> {
    var a0 = bias;
    var a1 = bias;
    var a2 = bias;
    var a3 = bias;
    var a4 = bias;
    var a5 = bias;
    var a6 = bias;
    var a7 = bias;
    var w_row = w_row0;
    for (var i = 0u; i < in_dim; i += 4u) {
        let w0 = linear_w4(w_row);
        let w1 = linear_w4(w_row + w_stride);
        let w2 = linear_w4(w_row + 2u * w_stride);
        let w3 = linear_w4(w_row + 3u * w_stride);
        a0 = linear_fma4(a0, act_ld4(x.x + i), w0, w1, w2, w3);
        a1 = linear_fma4(a1, act_ld4(x.y + i), w0, w1, w2, w3);
        a2 = linear_fma4(a2, act_ld4(x.z + i), w0, w1, w2, w3);
        a3 = linear_fma4(a3, act_ld4(x.w + i), w0, w1, w2, w3);
        a4 = linear_fma4(a4, act_ld4(z.x + i), w0, w1, w2, w3);
        a5 = linear_fma4(a5, act_ld4(z.y + i), w0, w1, w2, w3);
        a6 = linear_fma4(a6, act_ld4(z.z + i), w0, w1, w2, w3);
        a7 = linear_fma4(a7, act_ld4(z.w + i), w0, w1, w2, w3);
        w_row += 4u * w_stride;
    }
    return array<vec4<f32>, 8>(a0, a1, a2, a3, a4, a5, a6, a7);
}

fn linear_rows(rows: u32, in_dim: u32, out_dim: u32, x_off: u32, x_stride: u32, y_off: u32,
               y_stride: u32, w_off: u32, w_stride: u32, b_off: u32, flags: u32, lid: u32) {
    let last = rows - 1u;
    let n_cg = (out_dim + 3u) / 4u;
    let quads = (rows + 3u) / 4u;     // rows in groups of 4
    var tall = 0u;                    // 8-row blocks, then 4-row ones
    if (BLOCK_ROWS == 8u) {
        tall = quads / 2u;
    }
    let blocks = n_cg * (quads - tall);
    for (var blk = lid; blk < blocks; blk += WG) {
        let o = (blk % n_cg) * 4u;
        let rb = blk / n_cg;
        let r0 = select(8u * tall + 4u * (rb - tall), rb * 8u, rb < tall);
        var bias = vec4<f32>(0.0);
        if (b_off != NONE) {
            bias = wt4(b_off + o);
        }
        let x = linear_rows4(x_off, x_stride, r0, last);
        if (rb < tall) {
            let z = linear_rows4(x_off, x_stride, r0 + 4u, last);
            let a = linear_block8(x, z, in_dim, w_off + o, w_stride, bias);
            linear_store_row(y_off, y_stride, r0, rows, o, out_dim, a[0], flags);
            linear_store_row(y_off, y_stride, r0 + 1u, rows, o, out_dim, a[1], flags);
            linear_store_row(y_off, y_stride, r0 + 2u, rows, o, out_dim, a[2], flags);
            linear_store_row(y_off, y_stride, r0 + 3u, rows, o, out_dim, a[3], flags);
            linear_store_row(y_off, y_stride, r0 + 4u, rows, o, out_dim, a[4], flags);
            linear_store_row(y_off, y_stride, r0 + 5u, rows, o, out_dim, a[5], flags);
            linear_store_row(y_off, y_stride, r0 + 6u, rows, o, out_dim, a[6], flags);
            linear_store_row(y_off, y_stride, r0 + 7u, rows, o, out_dim, a[7], flags);
        } else {
            let a = linear_block4(x, in_dim, w_off + o, w_stride, bias);
            linear_store_row(y_off, y_stride, r0, rows, o, out_dim, a[0], flags);
            linear_store_row(y_off, y_stride, r0 + 1u, rows, o, out_dim, a[1], flags);
            linear_store_row(y_off, y_stride, r0 + 2u, rows, o, out_dim, a[2], flags);
            linear_store_row(y_off, y_stride, r0 + 3u, rows, o, out_dim, a[3], flags);
        }
    }
}
