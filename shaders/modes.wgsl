// modes.wgsl: spec step 7, E_m = A + Q_m for every mode of every aircraft of the tile.
//
// a: d, k, x_off (A, tile × d), q (weights, k × d), y_off (E, tile·k × d)

fn op_modes(s: Stage, lid: u32) {
    let d = s.a[0].x;
    let k = s.a[0].y;
    let x_off = s.a[0].z;
    let q = s.a[0].w;
    let y_off = s.a[1].x;
    for (var idx = lid; idx < params.tile * k * d; idx += WG) {
        let c = idx % d;
        let m = (idx / d) % k;
        let a = idx / (d * k);
        act_st(y_off + idx, act_ld(x_off + a * d + c) + wt(q + m * d + c));
    }
}
