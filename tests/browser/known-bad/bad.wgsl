// The check's own test: a barrier after a return that depends on a var<private>, the pattern the
// engine's shaders had before the workgroup index became a parameter. naga accepts it; Tint must
// reject it ("'workgroupBarrier' must only be called from uniform control flow"), and
// scripts/check-wgsl-chromium.sh fails unless the check reports that.
var<private> wg_index: u32;

@compute @workgroup_size(16)
fn main(@builtin(workgroup_id) wid: vec3<u32>) {
    wg_index = wid.x;
    if (wg_index >= 4u) {
        return;
    }
    workgroupBarrier();
}
