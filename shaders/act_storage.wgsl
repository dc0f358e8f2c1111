// act_storage.wgsl: activation memory in a storage buffer, one region per workgroup (the staged
// path, for configs whose activations do not fit workgroup storage).

@group(0) @binding(6) var<storage, read_write> scratch: array<vec4<f32>>;

// This workgroup's region, in words (a multiple of 4). A private variable reads as non-uniform,
// which is harmless here: it only forms addresses, never a condition that a barrier depends on.
var<private> act_base: u32;

fn act_ld(i: u32) -> f32 {
    let j = act_base + i;
    return scratch[j >> 2u][j & 3u];
}

fn act_ld4(i: u32) -> vec4<f32> {
    return scratch[(act_base + i) >> 2u];
}

fn act_st(i: u32, v: f32) {
    let j = act_base + i;
    scratch[j >> 2u][j & 3u] = v;
}

fn sync() {
    storageBarrier();
}

fn act_begin(wg: u32) {
    act_base = wg * params.act_words;
}
