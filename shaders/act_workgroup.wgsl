// act_workgroup.wgsl: activation memory in workgroup storage (the fused path). The op functions
// reach activations only through act_ld/act_st/sync, so the same ops run on either backing.

override SMEM_WORDS: u32 = 4096u;
var<workgroup> smem: array<f32, SMEM_WORDS>;

fn act_ld(i: u32) -> f32 {
    return smem[i];
}

fn act_st(i: u32, v: f32) {
    smem[i] = v;
}

fn sync() {
    workgroupBarrier();
}

fn act_begin() {}
