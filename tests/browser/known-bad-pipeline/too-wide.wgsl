// A module that compiles, whose pipeline must fail: pipelines.json sets WG past WebGPU's limit
// of invocations per workgroup, an error that only pipeline creation reports. The check must
// catch it (scripts/check-wgsl-chromium.sh runs it with --expect-fail).
override WG: u32 = 64u;

@group(0) @binding(0) var<storage, read_write> out: array<f32>;

@compute @workgroup_size(WG)
fn main(@builtin(global_invocation_id) id: vec3<u32>) {
  out[id.x] = f32(id.x);
}
