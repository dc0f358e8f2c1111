// max_pool.wgsl: spec step 5, the maximum over each aircraft's tokens, per channel.
//
// a: t, d, x_off (tile·t × d), y_off (tile × d)

// The arguments of this op (src/gpu/stage.rs `MaxPoolArgs`, same fields in the same order).
struct MaxPoolArgs {
    t: u32,
    d: u32,
    x_off: u32,
    y_off: u32,
}

fn max_pool_args(s: Stage) -> MaxPoolArgs {
    return MaxPoolArgs(
        arg(s, 0u), arg(s, 1u), arg(s, 2u), arg(s, 3u)
    );
}

fn op_max_pool(s: Stage, lid: u32) {
    let args = max_pool_args(s);
    let t = args.t;
    let d = args.d;
    let x_off = args.x_off;
    let y_off = args.y_off;
    for (var idx = lid; idx < params.tile * d; idx += WG) {
        let a = idx / d;
        let c = idx % d;
        var m = act_ld(x_off + a * t * d + c);
        for (var i = 1u; i < t; i++) {
            m = max(m, act_ld(x_off + (a * t + i) * d + c));
        }
        act_st(y_off + idx, m);
    }
}
