// lanes_subgroup.wgsl: where an invocation sits in its workgroup and in its subgroup, for the
// subgroup reductions (layer_norm_subgroup.wgsl). The entry points hand it to lanes_begin, which
// keeps it in `sg` for the ops. Subgroup values are not workgroup-uniform, so nothing that a
// workgroup barrier depends on may be derived from them (none is: the ops loop over them only
// between barriers).

struct Lanes {
    @builtin(local_invocation_index) index: u32,
    @builtin(subgroup_id) subgroup: u32,
    @builtin(num_subgroups) subgroups: u32,
    @builtin(subgroup_invocation_id) lane: u32,
    @builtin(subgroup_size) width: u32,
}

var<private> sg: Lanes;

fn lanes_begin(l: Lanes) {
    sg = l;
}
