// modes.wgsl: for each mode m of each aircraft of the tile, y = x + q_m over d channels, ReLU'd
// if `relu` is 1. Spec step 7's mode embeddings E_m = A + Q_m (q: the mode queries), or, as the
// plan uses it, the heads' first layer with the mode queries folded in: x = W₁·A (one row per
// aircraft), q = W₁·Q_m + b₁ (decoder.<head>.mode_bias, src/gpu/packed.rs), then ReLU.
//
// a: d, k, x_off (tile × d), q (weights, k × d), y_off (tile·k × d), relu

// The arguments of this op (src/gpu/stage.rs `ModesArgs`, same fields in the same order).
struct ModesArgs {
    d: u32,
    k: u32,
    x_off: u32,
    q: u32,
    y_off: u32,
    relu: u32,
}

fn modes_args(s: Stage) -> ModesArgs {
    return ModesArgs(
        arg(s, 0u), arg(s, 1u), arg(s, 2u), arg(s, 3u), arg(s, 4u), arg(s, 5u)
    );
}

fn op_modes(s: Stage, lid: u32) {
    let args = modes_args(s);
    let d = args.d;
    let k = args.k;
    for (var idx = lid; idx < params.tile * k * d; idx += WG) {
        let c = idx % d;
        let m = (idx / d) % k;
        let a = idx / (d * k);
        var v = act_ld(args.x_off + a * d + c) + wt(args.q + m * d + c);
        if (args.relu != 0u) {
            v = max(v, 0.0);
        }
        act_st(args.y_off + idx, v);
    }
}
