// max_pool.wgsl: spec step 5, the maximum over each aircraft's tokens, per channel.
//
// a: t, d, x_off (tile·t × d), y_off (tile × d)

fn op_max_pool(s: Stage, lid: u32) {
    let t = s.a[0].x;
    let d = s.a[0].y;
    let x_off = s.a[0].z;
    let y_off = s.a[0].w;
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
