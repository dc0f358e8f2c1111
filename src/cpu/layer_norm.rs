//! LayerNorm over the channels of each row: two-pass mean and biased variance.

use crate::weights::Tensor;

/// `x` is `rows × d`; returns the normalized rows scaled by `weight` and shifted by `bias`.
pub fn layer_norm(x: &[f64], rows: usize, weight: &Tensor, bias: &Tensor, eps: f64) -> Vec<f64> {
    let d = weight.data.len();
    assert_eq!(x.len(), rows * d, "layer_norm: input is not rows × d");
    let mut y = vec![0.0; x.len()];
    for r in 0..rows {
        let xr = &x[r * d..(r + 1) * d];
        let mean = xr.iter().sum::<f64>() / d as f64;
        let var = xr.iter().map(|v| (v - mean) * (v - mean)).sum::<f64>() / d as f64;
        let inv = 1.0 / (var + eps).sqrt();
        for c in 0..d {
            y[r * d + c] = (xr[c] - mean) * inv * weight.data[c] as f64 + bias.data[c] as f64;
        }
    }
    y
}
