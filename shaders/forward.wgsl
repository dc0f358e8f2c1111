// forward.wgsl: the fused forward pass. One dispatch; each workgroup takes a tile of aircraft,
// keeps every activation in workgroup memory, runs the whole plan and writes K trajectories and
// probabilities per aircraft.

@compute @workgroup_size(WG)
fn forward(@builtin(workgroup_id) wid: vec3<u32>, lanes: Lanes) {
    let lid = lanes.index;
    lanes_begin(lanes);
    let wg = workgroup_index(wid);
    if (wg >= params.n_wg) {
        return;
    }
    act_begin(wg);
    for (var i = 0u; i < params.n_stages; i++) {
        run_stage(i, lid, wg);
    }
}

// Op tests: activation memory starts as `history[0 .. act_words]`, the plan runs, and the whole
// memory is copied to `taps`. One workgroup; lets a single op be checked against its CPU twin.
@compute @workgroup_size(WG)
fn run_plan(@builtin(workgroup_id) wid: vec3<u32>, lanes: Lanes) {
    let lid = lanes.index;
    lanes_begin(lanes);
    let wg = workgroup_index(wid);
    act_begin(wg);
    for (var j = lid; j < params.act_words; j += WG) {
        act_st(j, history[j]);
    }
    sync();
    for (var i = 0u; i < params.n_stages; i++) {
        run_stage(i, lid, wg);
    }
    for (var j = lid; j < params.act_words; j += WG) {
        taps[j] = act_ld(j);
    }
}
