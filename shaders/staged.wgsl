// staged.wgsl: the multi-dispatch path. Each dispatch runs one plan entry (params.stage) for every
// workgroup, with activations in a storage buffer; all dispatches go in one compute pass and one
// submission.

@compute @workgroup_size(WG)
fn forward_stage(@builtin(workgroup_id) wid: vec3<u32>, lanes: Lanes) {
    let lid = lanes.index;
    lanes_begin(lanes);
    let wg = workgroup_index(wid);
    if (wg >= params.n_wg) {
        return;
    }
    act_begin(wg);
    run_stage(params.stage, lid, wg);
}
