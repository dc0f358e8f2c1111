//! LayerNorm over rows of D channels (spec steps 4-5), two-pass mean and variance in f32. With
//! D a multiple of 16, one AVX-512 register per 16 channels, one AVX2 register per 8, or four
//! NEON registers per 16 (intrinsics: the compiler's own vectorization of the portable loop used
//! 128-bit registers, BENCHMARKS.md); otherwise a portable loop with eight partial sums.

use super::packed::Norm;
use super::simd::{Isa, Resolved};

/// `y[r] = (x[r] − μ)/sqrt(v + ε) · weight + bias` for `rows` rows of `d` values.
pub fn layer_norm(x: &[f32], rows: usize, d: usize, n: &Norm, eps: f32, y: &mut [f32], isa: Isa) {
    assert!(x.len() >= rows * d && y.len() >= rows * d && n.weight.len() == d);
    let simd = d.is_multiple_of(16);
    // SAFETY (each arm): the instruction set was detected and the sizes are checked above.
    match isa.resolve() {
        #[cfg(target_arch = "x86_64")]
        Resolved::Avx512 if simd => unsafe { avx512(x, rows, d, n, eps, y) },
        #[cfg(target_arch = "x86_64")]
        Resolved::Avx2 if simd => unsafe { avx2(x, rows, d, n, eps, y) },
        #[cfg(target_arch = "aarch64")]
        Resolved::Neon if simd => unsafe { neon(x, rows, d, n, eps, y) },
        _ => portable(x, rows, d, n, eps, y),
    }
}

fn portable(x: &[f32], rows: usize, d: usize, n: &Norm, eps: f32, y: &mut [f32]) {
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
fn sum8(x: &[f32], f: impl Fn(f32) -> f32) -> f32 {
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

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f")]
unsafe fn avx512(x: &[f32], rows: usize, d: usize, n: &Norm, eps: f32, y: &mut [f32]) {
    use std::arch::x86_64::*;
    let (xp, yp) = (x.as_ptr(), y.as_mut_ptr());
    let (wp, bp) = (n.weight.as_ptr(), n.bias.as_ptr());
    for r in 0..rows {
        let row = xp.add(r * d);
        let mut s = _mm512_setzero_ps();
        for c in (0..d).step_by(16) {
            s = _mm512_add_ps(s, _mm512_loadu_ps(row.add(c)));
        }
        let mean = _mm512_set1_ps(_mm512_reduce_add_ps(s) / d as f32);
        let mut v = _mm512_setzero_ps();
        for c in (0..d).step_by(16) {
            let dev = _mm512_sub_ps(_mm512_loadu_ps(row.add(c)), mean);
            v = _mm512_fmadd_ps(dev, dev, v);
        }
        let inv = _mm512_set1_ps(1.0 / (_mm512_reduce_add_ps(v) / d as f32 + eps).sqrt());
        for c in (0..d).step_by(16) {
            let dev = _mm512_sub_ps(_mm512_loadu_ps(row.add(c)), mean);
            let scaled = _mm512_mul_ps(_mm512_mul_ps(dev, inv), _mm512_loadu_ps(wp.add(c)));
            _mm512_storeu_ps(
                yp.add(r * d + c),
                _mm512_add_ps(scaled, _mm512_loadu_ps(bp.add(c))),
            );
        }
    }
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
unsafe fn avx2(x: &[f32], rows: usize, d: usize, n: &Norm, eps: f32, y: &mut [f32]) {
    use std::arch::x86_64::*;
    #[inline(always)]
    unsafe fn hsum(v: __m256) -> f32 {
        let s = _mm_add_ps(_mm256_castps256_ps128(v), _mm256_extractf128_ps::<1>(v));
        let s = _mm_add_ps(s, _mm_movehl_ps(s, s));
        _mm_cvtss_f32(_mm_add_ss(s, _mm_shuffle_ps::<1>(s, s)))
    }
    let (xp, yp) = (x.as_ptr(), y.as_mut_ptr());
    let (wp, bp) = (n.weight.as_ptr(), n.bias.as_ptr());
    for r in 0..rows {
        let row = xp.add(r * d);
        let mut s = _mm256_setzero_ps();
        for c in (0..d).step_by(8) {
            s = _mm256_add_ps(s, _mm256_loadu_ps(row.add(c)));
        }
        let mean = _mm256_set1_ps(hsum(s) / d as f32);
        let mut v = _mm256_setzero_ps();
        for c in (0..d).step_by(8) {
            let dev = _mm256_sub_ps(_mm256_loadu_ps(row.add(c)), mean);
            v = _mm256_fmadd_ps(dev, dev, v);
        }
        let inv = _mm256_set1_ps(1.0 / (hsum(v) / d as f32 + eps).sqrt());
        for c in (0..d).step_by(8) {
            let dev = _mm256_sub_ps(_mm256_loadu_ps(row.add(c)), mean);
            let scaled = _mm256_mul_ps(_mm256_mul_ps(dev, inv), _mm256_loadu_ps(wp.add(c)));
            _mm256_storeu_ps(
                yp.add(r * d + c),
                _mm256_add_ps(scaled, _mm256_loadu_ps(bp.add(c))),
            );
        }
    }
}

/// Sixteen channels per step in four registers, so the sums add in the order of the AVX-512 path's
/// sixteen lanes (then a pairwise reduction).
#[cfg(target_arch = "aarch64")]
#[target_feature(enable = "neon")]
unsafe fn neon(x: &[f32], rows: usize, d: usize, n: &Norm, eps: f32, y: &mut [f32]) {
    use std::arch::aarch64::*;
    #[inline(always)]
    unsafe fn hsum(v: [float32x4_t; 4]) -> f32 {
        vaddvq_f32(vaddq_f32(vaddq_f32(v[0], v[1]), vaddq_f32(v[2], v[3])))
    }
    let (xp, yp) = (x.as_ptr(), y.as_mut_ptr());
    let (wp, bp) = (n.weight.as_ptr(), n.bias.as_ptr());
    for r in 0..rows {
        let row = xp.add(r * d);
        let mut s = [vdupq_n_f32(0.0); 4];
        for c in (0..d).step_by(16) {
            for (q, sq) in s.iter_mut().enumerate() {
                *sq = vaddq_f32(*sq, vld1q_f32(row.add(c + 4 * q)));
            }
        }
        let mean = vdupq_n_f32(hsum(s) / d as f32);
        let mut v = [vdupq_n_f32(0.0); 4];
        for c in (0..d).step_by(16) {
            for (q, vq) in v.iter_mut().enumerate() {
                let dev = vsubq_f32(vld1q_f32(row.add(c + 4 * q)), mean);
                *vq = vfmaq_f32(*vq, dev, dev);
            }
        }
        let inv = vdupq_n_f32(1.0 / (hsum(v) / d as f32 + eps).sqrt());
        for c in (0..d).step_by(4) {
            let dev = vsubq_f32(vld1q_f32(row.add(c)), mean);
            let scaled = vmulq_f32(vmulq_f32(dev, inv), vld1q_f32(wp.add(c)));
            vst1q_f32(yp.add(r * d + c), vaddq_f32(scaled, vld1q_f32(bp.add(c))));
        }
    }
}
