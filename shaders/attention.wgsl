// attention.wgsl: multi-head self-attention over each aircraft's history tokens, with the stacked
// in-projection (rows q, k, v) and the out-projection added straight into the residual stream.
// Heads are taken `hp` at a time so the q, k, v, scores and outputs of one group fit the scratch
// space; the out-projection is linear, so each group adds its share of W_o·o into y.
//
// a: t (tokens per aircraft), d, n_heads, dh, x_off (LN1 output), y_off (residual stream, added
//    to), in_w, in_b, out_w, out_b, scratch_off, hp (heads per group)
// scratch: q, k, v (t × hp·dh each), scores (hp × t × t, padded to 4), o (t × hp·dh)
// The in- and out-projection are linear_rows over row and column ranges of the PyTorch-layout
// matrices; d and dh are multiples of 4.

// The arguments of this op (src/gpu/stage.rs `AttentionArgs`, same fields in the same order).
struct AttentionArgs {
    t: u32,
    d: u32,
    n_heads: u32,
    dh: u32,
    x_off: u32,
    y_off: u32,
    in_w: u32,
    in_b: u32,
    out_w: u32,
    out_b: u32,
    sc: u32,
    hp: u32,
}

fn attention_args(s: Stage) -> AttentionArgs {
    return AttentionArgs(
        arg(s, 0u), arg(s, 1u), arg(s, 2u), arg(s, 3u), arg(s, 4u), arg(s, 5u), arg(s, 6u),
        arg(s, 7u), arg(s, 8u), arg(s, 9u), arg(s, 10u), arg(s, 11u)
    );
}

fn op_attention(s: Stage, lid: u32) {
    let args = attention_args(s);
    let t = args.t;
    let d = args.d;
    let n_heads = args.n_heads;
    let dh = args.dh;
    let x_off = args.x_off;
    let y_off = args.y_off;
    let in_w = args.in_w;
    let in_b = args.in_b;
    let out_w = args.out_w;
    let out_b = args.out_b;
    let sc = args.sc;
    let hp = args.hp;
    let gw = hp * dh;              // channels per group
    let q_at = sc;
    let k_at = q_at + t * gw;
    let v_at = k_at + t * gw;
    let s_at = v_at + t * gw;
    let o_at = s_at + ((hp * t * t + 3u) & ~3u);   // o is read 4 words at a time
    let scale = inverseSqrt(f32(dh));
    for (var a = 0u; a < params.tile; a++) {
        let row0 = a * t;
        for (var h0 = 0u; h0 < n_heads; h0 += hp) {
            // q, k, v of heads h0 .. h0+hp−1 for every token: three column ranges of the
            // stacked in-projection.
            for (var which = 0u; which < 3u; which++) {
                let col = which * d + h0 * dh;
                linear_rows(t, d, gw, x_off + row0 * d, d, q_at + which * t * gw, gw, in_w + col * d,
                            d, in_b + col, 0u, lid);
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
            linear_rows(t, gw, d, o_at, gw, y_off + row0 * d, d, out_w + h0 * dh, d, bias,
                        LINEAR_ACCUMULATE, lid);
            sync();
        }
    }
}
