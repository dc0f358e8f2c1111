//! Multi-head self-attention over one aircraft's history tokens (spec step 4), including the
//! stacked in-projection and the out-projection.

use super::linear::linear;
use super::softmax::softmax;
use crate::weights::Tensor;

/// Weights of one attention layer.
pub struct AttentionWeights<'a> {
    pub in_w: &'a Tensor,
    pub in_b: &'a Tensor,
    pub out_w: &'a Tensor,
    pub out_b: &'a Tensor,
}

/// `x` is `t × d`; returns `t × d`, the out-projection of the concatenated heads.
pub fn attention(x: &[f64], t: usize, n_heads: usize, w: &AttentionWeights) -> Vec<f64> {
    let d = w.out_w.shape[0];
    let dh = d / n_heads;
    let qkv = linear(x, t, w.in_w, w.in_b, false);
    let scale = 1.0 / (dh as f64).sqrt();
    let mut heads = vec![0.0; t * d];
    for h in 0..n_heads {
        let q = |i: usize, c: usize| qkv[i * 3 * d + h * dh + c];
        let k = |j: usize, c: usize| qkv[j * 3 * d + d + h * dh + c];
        let v = |j: usize, c: usize| qkv[j * 3 * d + 2 * d + h * dh + c];
        for i in 0..t {
            let scores: Vec<f64> = (0..t)
                .map(|j| (0..dh).map(|c| q(i, c) * k(j, c)).sum::<f64>() * scale)
                .collect();
            let a = softmax(&scores);
            for c in 0..dh {
                heads[i * d + h * dh + c] = (0..t).map(|j| a[j] * v(j, c)).sum();
            }
        }
    }
    linear(&heads, t, w.out_w, w.out_b, false)
}
