// modes.wgsl: spec step 7, E_m = A + Q_m for every mode of every aircraft of the tile.
//
// a: d, k, x_off (A, tile × d), q (weights, k × d), y_off (E, tile·k × d)

// The arguments of this op (src/gpu/stage.rs `ModesArgs`, same fields in the same order).
struct ModesArgs {
    d: u32,
    k: u32,
    x_off: u32,
    q: u32,
    y_off: u32,
}

fn modes_args(s: Stage) -> ModesArgs {
    return ModesArgs(
        arg(s, 0u), arg(s, 1u), arg(s, 2u), arg(s, 3u), arg(s, 4u)
    );
}

fn op_modes(s: Stage, lid: u32) {
    let args = modes_args(s);
    let d = args.d;
    let k = args.k;
    let x_off = args.x_off;
    let q = args.q;
    let y_off = args.y_off;
    for (var idx = lid; idx < params.tile * k * d; idx += WG) {
        let c = idx % d;
        let m = (idx / d) % k;
        let a = idx / (d * k);
        act_st(y_off + idx, act_ld(x_off + a * d + c) + wt(q + m * d + c));
    }
}
