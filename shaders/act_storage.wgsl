// act_storage.wgsl: activation memory in a storage buffer, one region per workgroup (the staged
// path, for configs whose activations do not fit workgroup storage).

@group(0) @binding(6) var<storage, read_write> scratch: array<f32>;

var<private> act_base: u32;

fn act_ld(i: u32) -> f32 {
    return scratch[act_base + i];
}

fn act_st(i: u32, v: f32) {
    scratch[act_base + i] = v;
}

fn sync() {
    storageBarrier();
}

fn act_begin() {
    act_base = wg_index * params.act_words;
}
