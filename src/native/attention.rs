//! Multi-head self-attention of each aircraft's T tokens (spec step 4, between the in- and
//! out-projections, which are batched products in `forward`).
//!
//! Everything runs on 16-lane blocks (`[f32; 16]`, one AVX-512 register or two AVX2 ones) that
//! the compiler vectorizes: per aircraft and head, the keys are transposed into blocks of 16 key
//! positions, so a query's scores are 16 at a time (`Σ_c q_c · K[c][j..j+16]`); the softmax masks
//! the padding lanes and uses a vectorized `exp`; the weighted sum of values runs over blocks of
//! 16 channels. Compiled for AVX-512 and AVX2 and picked at run time; any T and head width work
//! (the blocks are padded with zeros). The default model's shape (head width 16, T ≤ 16) takes a
//! path where every block is one register: with AVX-512 written with intrinsics (the keys
//! transposed by one masked gather per channel, `exp` by `scalef`), which measured 4× faster than
//! what the compiler made of the portable version (BENCHMARKS.md), else fixed-size portable blocks.

use multiversion::multiversion;

use super::simd::{exp16, L};

/// Per-worker scratch of [`attention`].
#[derive(Default, Debug)]
pub struct AttnScratch {
    /// `d_h × ⌈t/16⌉` blocks: `kt[c·jb + b][l] = k_{16b + l}[c]`.
    kt: Vec<[f32; L]>,
    /// `t × ⌈d_h/16⌉` blocks of the head's values, zero-padded.
    vb: Vec<[f32; L]>,
    /// One query's scores, `⌈t/16⌉` blocks.
    scores: Vec<[f32; L]>,
}

/// Which code computes [`attention`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Path {
    /// The fastest this processor has (the AVX-512 intrinsics when they apply).
    Best,
    /// The portable blocks only (tests compare the two on any processor).
    Portable,
}

/// `o = concat_h softmax(q_h·k_hᵀ / sqrt(d_h)) · v_h` for `n` aircraft. `qkv` holds `n · t` rows of
/// `3d` values (q, then k, then v); `o` gets `n · t` rows of `d`.
#[allow(clippy::too_many_arguments)]
#[multiversion(targets("x86_64+avx512f+avx512vl", "x86_64+avx2+fma"))]
pub fn attention(
    qkv: &[f32],
    n: usize,
    t: usize,
    d: usize,
    heads: usize,
    o: &mut [f32],
    s: &mut AttnScratch,
    path: Path,
) {
    let dh = d / heads;
    let scale = 1.0 / (dh as f32).sqrt();
    let (jb, cb) = (t.div_ceil(L), dh.div_ceil(L));
    s.kt.clear();
    s.kt.resize(dh * jb, [0.0; L]);
    s.vb.clear();
    s.vb.resize(t * cb, [0.0; L]);
    s.scores.resize(jb, [0.0; L]);
    let w = 3 * d;
    #[cfg(target_arch = "x86_64")]
    if path == Path::Best && dh == L && t <= L && avx512::available() {
        for a in 0..n {
            let rows = &qkv[a * t * w..(a + 1) * t * w];
            let out = &mut o[a * t * d..(a + 1) * t * d];
            for h in 0..heads {
                // SAFETY: AVX-512F is present (checked above); rows holds t rows of 3d values and
                // out t rows of d, and head h's 16 channels lie inside each (h < heads, dh = 16).
                unsafe { avx512::head(rows, t, d, h, scale, out) };
            }
        }
        return;
    }
    if dh == L && t <= L {
        for a in 0..n {
            let rows = &qkv[a * t * w..(a + 1) * t * w];
            let out = &mut o[a * t * d..(a + 1) * t * d];
            for h in 0..heads {
                one_block_head(rows, t, d, h, scale, out);
            }
        }
        return;
    }
    for a in 0..n {
        let rows = &qkv[a * t * w..(a + 1) * t * w];
        for h in 0..heads {
            for j in 0..t {
                let k = &rows[j * w + d + h * dh..j * w + d + (h + 1) * dh];
                for (c, &kc) in k.iter().enumerate() {
                    s.kt[c * jb + j / L][j % L] = kc;
                }
                let v = &rows[j * w + 2 * d + h * dh..j * w + 2 * d + (h + 1) * dh];
                for (c, &vc) in v.iter().enumerate() {
                    s.vb[j * cb + c / L][c % L] = vc;
                }
            }
            for i in 0..t {
                let q = &rows[i * w + h * dh..i * w + (h + 1) * dh];
                for (b, sc) in s.scores.iter_mut().enumerate() {
                    let mut acc = [0.0f32; L];
                    for (c, &qc) in q.iter().enumerate() {
                        let qc = qc * scale;
                        let kt = &s.kt[c * jb + b];
                        for l in 0..L {
                            acc[l] += qc * kt[l];
                        }
                    }
                    // Padding lanes (key positions ≥ t) must get no weight.
                    for (l, v) in acc.iter_mut().enumerate() {
                        if b * L + l >= t {
                            *v = f32::NEG_INFINITY;
                        }
                    }
                    *sc = acc;
                }
                let mut max = [f32::NEG_INFINITY; L];
                for sc in &s.scores {
                    for l in 0..L {
                        max[l] = max[l].max(sc[l]);
                    }
                }
                let max = max.iter().copied().fold(f32::NEG_INFINITY, f32::max);
                let mut sum = [0.0f32; L];
                for sc in s.scores.iter_mut() {
                    let mut x = *sc;
                    for v in x.iter_mut() {
                        *v -= max;
                    }
                    *sc = exp16(x);
                    for l in 0..L {
                        sum[l] += sc[l];
                    }
                }
                let inv = 1.0 / sum.iter().sum::<f32>();
                let out = &mut o[(a * t + i) * d + h * dh..(a * t + i) * d + (h + 1) * dh];
                for (b, chunk) in out.chunks_mut(L).enumerate() {
                    let mut acc = [0.0f32; L];
                    for j in 0..t {
                        let p = s.scores[j / L][j % L] * inv;
                        let v = &s.vb[j * cb + b];
                        for l in 0..L {
                            acc[l] += p * v[l];
                        }
                    }
                    chunk.copy_from_slice(&acc[..chunk.len()]);
                }
            }
        }
    }
}

/// One head of one aircraft when the head width is 16 and T ≤ 16: every block is one register.
#[inline(always)]
fn one_block_head(rows: &[f32], t: usize, d: usize, h: usize, scale: f32, o: &mut [f32]) {
    let w = 3 * d;
    let row = |j: usize, part: usize| -> &[f32; L] {
        let at = j * w + part * d + h * L;
        rows[at..at + L].try_into().expect("16 values")
    };
    let mut k = [[0.0f32; L]; L];
    for (j, kj) in k.iter_mut().enumerate().take(t) {
        *kj = *row(j, 1);
    }
    let kt = transpose(&k);
    for i in 0..t {
        let q = row(i, 0);
        let mut sc = [0.0f32; L];
        for c in 0..L {
            let qc = q[c] * scale;
            for l in 0..L {
                sc[l] += qc * kt[c][l];
            }
        }
        for (l, v) in sc.iter_mut().enumerate() {
            if l >= t {
                *v = f32::NEG_INFINITY;
            }
        }
        let max = sc.iter().copied().fold(f32::NEG_INFINITY, f32::max);
        for v in sc.iter_mut() {
            *v -= max;
        }
        let e = exp16(sc);
        let inv = 1.0 / e.iter().sum::<f32>();
        let mut acc = [0.0f32; L];
        for (j, &ej) in e.iter().enumerate().take(t) {
            let p = ej * inv;
            let v = row(j, 2);
            for l in 0..L {
                acc[l] += p * v[l];
            }
        }
        o[i * d + h * L..i * d + (h + 1) * L].copy_from_slice(&acc);
    }
}

#[inline(always)]
fn transpose(m: &[[f32; L]; L]) -> [[f32; L]; L] {
    let mut t = [[0.0f32; L]; L];
    for (r, row) in m.iter().enumerate() {
        for (c, &v) in row.iter().enumerate() {
            t[c][r] = v;
        }
    }
    t
}

/// The AVX-512 version of [`one_block_head`].
#[cfg(target_arch = "x86_64")]
mod avx512 {
    use std::arch::x86_64::*;

    use super::L;

    /// Whether this processor runs [`head`].
    pub fn available() -> bool {
        is_x86_feature_detected!("avx512f")
    }

    /// `e^x` for x ≤ 0 lane by lane: the polynomial of [`super::exp16`], 2ⁿ by `scalef`.
    #[inline(always)]
    unsafe fn exp(x: __m512) -> __m512 {
        use super::super::simd::{EXP_MIN, EXP_POLY, LN2_HI, LN2_LO};
        let x = _mm512_max_ps(x, _mm512_set1_ps(EXP_MIN));
        let n =
            _mm512_roundscale_ps::<{ _MM_FROUND_TO_NEG_INF | _MM_FROUND_NO_EXC }>(_mm512_fmadd_ps(
                x,
                _mm512_set1_ps(std::f32::consts::LOG2_E),
                _mm512_set1_ps(0.5),
            ));
        let r = _mm512_fnmadd_ps(n, _mm512_set1_ps(LN2_HI), x);
        let r = _mm512_fnmadd_ps(n, _mm512_set1_ps(LN2_LO), r);
        let mut p = _mm512_set1_ps(EXP_POLY[0]);
        for &c in &EXP_POLY[1..] {
            p = _mm512_fmadd_ps(p, r, _mm512_set1_ps(c));
        }
        let y = _mm512_fmadd_ps(
            _mm512_mul_ps(p, r),
            r,
            _mm512_add_ps(r, _mm512_set1_ps(1.0)),
        );
        _mm512_scalef_ps(y, n)
    }

    /// Head `h` of one aircraft (`rows`: t rows of q | k | v, each d wide) into `o` (t rows of d).
    ///
    /// # Safety
    /// AVX-512F must be available; `t ≤ 16`, the head width is 16 and `16·(h+1) ≤ d`.
    #[target_feature(enable = "avx512f")]
    pub unsafe fn head(rows: &[f32], t: usize, d: usize, h: usize, scale: f32, o: &mut [f32]) {
        let w = 3 * d;
        assert!(t <= L && L * (h + 1) <= d && rows.len() >= t * w && o.len() >= t * d);
        let mask: __mmask16 = ((1u32 << t) - 1) as __mmask16;
        let lanes = _mm512_set_epi32(15, 14, 13, 12, 11, 10, 9, 8, 7, 6, 5, 4, 3, 2, 1, 0);
        let index = _mm512_mullo_epi32(lanes, _mm512_set1_epi32(w as i32));
        let base = rows.as_ptr();
        let k = base.add(d + h * L);
        // kt[c] lane j = k_j[c]; lanes j ≥ t stay 0 (masked).
        let mut kt = [_mm512_setzero_ps(); L];
        for (c, ktc) in kt.iter_mut().enumerate() {
            *ktc = _mm512_mask_i32gather_ps::<4>(_mm512_setzero_ps(), mask, index, k.add(c));
        }
        let mut e = [0.0f32; L];
        for i in 0..t {
            let q = base.add(i * w + h * L);
            let mut sc = _mm512_setzero_ps();
            for (c, ktc) in kt.iter().enumerate() {
                sc = _mm512_fmadd_ps(_mm512_set1_ps(*q.add(c) * scale), *ktc, sc);
            }
            let sc = _mm512_mask_blend_ps(mask, _mm512_set1_ps(f32::NEG_INFINITY), sc);
            let max = _mm512_reduce_max_ps(sc);
            let ex = _mm512_maskz_mov_ps(mask, exp(_mm512_sub_ps(sc, _mm512_set1_ps(max))));
            let inv = 1.0 / _mm512_reduce_add_ps(ex);
            _mm512_storeu_ps(e.as_mut_ptr(), ex);
            let mut acc = _mm512_setzero_ps();
            for (j, &ej) in e.iter().enumerate().take(t) {
                let v = _mm512_loadu_ps(base.add(j * w + 2 * d + h * L));
                acc = _mm512_fmadd_ps(_mm512_set1_ps(ej * inv), v, acc);
            }
            _mm512_storeu_ps(o.as_mut_ptr().add(i * d + h * L), acc);
        }
    }
}
