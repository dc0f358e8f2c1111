// act_workgroup.wgsl: activation memory in workgroup storage (the fused path). The op functions
// reach activations only through act_ld/act_st/sync, so the same ops run on either backing.

// Held as vec4s so that a row of activations can be read 4 words at a time (act_ld4).
override SMEM_VEC4S: u32 = 1024u;
var<workgroup> smem: array<vec4<f32>, SMEM_VEC4S>;

fn act_ld(i: u32) -> f32 {
    return smem[i >> 2u][i & 3u];
}

fn act_ld4(i: u32) -> vec4<f32> {
    return smem[i >> 2u];
}

fn act_st(i: u32, v: f32) {
    smem[i >> 2u][i & 3u] = v;
}

fn sync() {
    workgroupBarrier();
}

fn act_begin(wg: u32) {}
