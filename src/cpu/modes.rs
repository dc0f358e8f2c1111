//! Spec step 7: the mode embeddings E_m = A + Q_m; and the same op with a ReLU, which the WGSL
//! plan uses for the heads' first layer with the mode queries folded in (src/gpu/packed.rs).

/// `a` is the aircraft feature (d), `q` the K×d mode queries; returns `k × d`.
pub fn modes(a: &[f64], q: &[f32]) -> Vec<f64> {
    let d = a.len();
    q.iter()
        .enumerate()
        .map(|(i, &qv)| a[i % d] + qv as f64)
        .collect()
}

/// `relu(x + c_m)` for each of the K rows `c_m` of `c` (K × d): the twin of `shaders/modes.wgsl`
/// with its ReLU flag set, as the WGSL plan runs the heads' first layer, `x = W₁·A` and
/// `c_m = W₁·Q_m + b₁`.
pub fn modes_relu(x: &[f64], c: &[f32]) -> Vec<f64> {
    modes(x, c).into_iter().map(|v| v.max(0.0)).collect()
}
