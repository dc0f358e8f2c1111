// lanes.wgsl: where an invocation sits in its workgroup, as the entry points take it
// (`lanes: Lanes`). With workgroup reductions only the index is needed; lanes_subgroup.wgsl
// replaces this file when the reductions use subgroups.

struct Lanes {
    @builtin(local_invocation_index) index: u32,
}

fn lanes_begin(l: Lanes) {}
