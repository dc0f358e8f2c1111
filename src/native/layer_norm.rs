//! LayerNorm over rows of D channels (spec steps 4-5), two-pass mean and variance in f32 with
//! eight partial sums (so the compiler vectorizes them), compiled for AVX-512 and AVX2 and picked
//! at run time.

use multiversion::multiversion;

use super::packed::Norm;

/// `y[r] = (x[r] − μ)/sqrt(v + ε) · weight + bias` for `rows` rows of `d` values.
#[multiversion(targets("x86_64+avx512f+avx512vl", "x86_64+avx2+fma"))]
pub fn layer_norm(x: &[f32], rows: usize, d: usize, n: &Norm, eps: f32, y: &mut [f32]) {
    for r in 0..rows {
        let xr = &x[r * d..(r + 1) * d];
        let mean = sum8(xr, |v| v) / d as f32;
        let var = sum8(xr, |v| (v - mean) * (v - mean)) / d as f32;
        let inv = 1.0 / (var + eps).sqrt();
        let yr = &mut y[r * d..(r + 1) * d];
        for c in 0..d {
            yr[c] = (xr[c] - mean) * inv * n.weight[c] + n.bias[c];
        }
    }
}

/// Σ f(v) with eight interleaved partial sums, in a fixed order.
#[inline(always)]
pub fn sum8(x: &[f32], f: impl Fn(f32) -> f32) -> f32 {
    let mut acc = [0.0f32; 8];
    let chunks = x.chunks_exact(8);
    let rest = chunks.remainder();
    for ch in chunks {
        for l in 0..8 {
            acc[l] += f(ch[l]);
        }
    }
    let mut s = ((acc[0] + acc[4]) + (acc[1] + acc[5])) + ((acc[2] + acc[6]) + (acc[3] + acc[7]));
    for &v in rest {
        s += f(v);
    }
    s
}
