//! Spec step 7: the mode embeddings E_m = A + Q_m.

/// `a` is the aircraft feature (d), `q` the K×d mode queries; returns `k × d`.
pub fn modes(a: &[f64], q: &[f32]) -> Vec<f64> {
    let d = a.len();
    q.iter()
        .enumerate()
        .map(|(i, &qv)| a[i % d] + qv as f64)
        .collect()
}
