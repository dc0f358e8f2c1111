//! Spec step 5: max over the history tokens, per channel.

/// `x` is `rows × d`; returns the `d` channel maxima.
pub fn max_pool(x: &[f64], rows: usize) -> Vec<f64> {
    let d = x.len() / rows;
    (0..d)
        .map(|c| {
            (0..rows)
                .map(|r| x[r * d + c])
                .fold(f64::NEG_INFINITY, f64::max)
        })
        .collect()
}
