// attention.wgsl: multi-head self-attention over each aircraft's history tokens, with the stacked
// in-projection (rows q, k, v) and the out-projection added straight into the residual stream.
// Heads are taken `hp` at a time so the q, k, v, scores and outputs of one group fit the scratch
// space; the out-projection is linear, so each group adds its share of W_o·o into y.
//
// a: t (tokens per aircraft), d, n_heads, dh, x_off (LN1 output), y_off (residual stream, added
//    to), in_w, in_b, out_w, out_b, scratch_off, hp (heads per group)
// scratch: q, k, v (t × hp·dh each), scores (hp × t × t), o (t × hp·dh)

fn op_attention(s: Stage, lid: u32) {
    let t = s.a[0];
    let d = s.a[1];
    let n_heads = s.a[2];
    let dh = s.a[3];
    let x_off = s.a[4];
    let y_off = s.a[5];
    let in_w = s.a[6];
    let in_b = s.a[7];
    let out_w = s.a[8];
    let out_b = s.a[9];
    let sc = s.a[10];
    let hp = s.a[11];
    let gw = hp * dh;              // channels per group
    let q_at = sc;
    let k_at = q_at + t * gw;
    let v_at = k_at + t * gw;
    let s_at = v_at + t * gw;
    let o_at = s_at + hp * t * t;
    let scale = inverseSqrt(f32(dh));
    for (var a = 0u; a < params.tile; a++) {
        let row0 = a * t;
        for (var h0 = 0u; h0 < n_heads; h0 += hp) {
            // q, k, v of heads h0 .. h0+hp−1 for every token: three column ranges of W_qkv.
            for (var which = 0u; which < 3u; which++) {
                let col = which * d + h0 * dh;
                linear_rows(t, d, gw, x_off + row0 * d, d, q_at + which * t * gw, gw,
                            in_w + col, 3u * d, in_b + col, 0u, lid);
            }
            sync();
            for (var idx = lid; idx < hp * t * t; idx += WG) {
                let hh = idx / (t * t);
                let i = (idx / t) % t;
                let j = idx % t;
                var acc = 0.0;
                for (var c = 0u; c < dh; c++) {
                    acc += act_ld(q_at + i * gw + hh * dh + c) * act_ld(k_at + j * gw + hh * dh + c);
                }
                act_st(s_at + idx, acc * scale);
            }
            sync();
            for (var r = lid; r < hp * t; r += WG) {
                let row = s_at + r * t;
                var m = act_ld(row);
                for (var j = 1u; j < t; j++) {
                    m = max(m, act_ld(row + j));
                }
                var sum = 0.0;
                for (var j = 0u; j < t; j++) {
                    let e = exp(act_ld(row + j) - m);
                    act_st(row + j, e);
                    sum += e;
                }
                let inv = 1.0 / sum;
                for (var j = 0u; j < t; j++) {
                    act_st(row + j, act_ld(row + j) * inv);
                }
            }
            sync();
            for (var idx = lid; idx < t * gw; idx += WG) {
                let tok = idx / gw;
                let hc = idx % gw;
                let hh = hc / dh;
                var acc = 0.0;
                for (var j = 0u; j < t; j++) {
                    acc += act_ld(s_at + (hh * t + tok) * t + j) * act_ld(v_at + j * gw + hc);
                }
                act_st(o_at + idx, acc);
            }
            sync();
            // y += o · W_o[:, group]ᵀ (+ b_o once, with the first group).
            var bias = NONE;
            if (h0 == 0u) {
                bias = out_b;
            }
            linear_rows(t, gw, d, o_at, gw, y_off + row0 * d, d, out_w + h0 * dh * d, d, bias,
                        LINEAR_ACCUMULATE, lid);
            sync();
        }
    }
}
