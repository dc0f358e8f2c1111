//! Multi-head self-attention of each aircraft's T tokens (spec step 4, between the in- and
//! out-projections, which are batched products in `forward`).
//!
//! Everything runs on 16-lane blocks (`[f32; 16]`, one AVX-512 register or two AVX2 ones) that
//! the compiler vectorizes: per aircraft and head, the keys are transposed into blocks of 16 key
//! positions, so a query's scores are 16 at a time (`Σ_c q_c · K[c][j..j+16]`); the softmax masks
//! the padding lanes and uses a vectorized `exp`; the weighted sum of values runs over blocks of
//! 16 channels. Compiled for AVX-512 and AVX2 and picked at run time; any T and head width work
//! (the blocks are padded with zeros). The default model's shape (head width 16, T ≤ 16) takes a
//! path where every block is one AVX-512 register (or two AVX2 ones, or four NEON ones on
//! aarch64), written with intrinsics: the keys transposed by one masked gather per channel (NEON
//! has no gather: through a 16×16 array on the stack), a vectorized `exp`. On x86 it measured 4×
//! faster than what the compiler made of the portable version (BENCHMARKS.md). aarch64 has no
//! `multiversion` clone: NEON is its baseline, so the portable loops are already compiled for it.

use multiversion::multiversion;

use super::simd::{exp16, Isa, Resolved, L};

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
    isa: Isa,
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
    if dh == L && t <= L {
        let resolved = isa.resolve();
        for a in 0..n {
            let rows = &qkv[a * t * w..(a + 1) * t * w];
            let out = &mut o[a * t * d..(a + 1) * t * d];
            for h in 0..heads {
                // SAFETY (each arm): the instruction set was detected (resolve); rows holds t rows
                // of 3d values and out t rows of d, and head h's 16 channels lie inside each.
                match resolved {
                    #[cfg(target_arch = "x86_64")]
                    Resolved::Avx512 => unsafe { avx512::head(rows, t, d, h, scale, out) },
                    #[cfg(target_arch = "x86_64")]
                    Resolved::Avx2 => unsafe { avx2::head(rows, t, d, h, scale, out) },
                    #[cfg(target_arch = "aarch64")]
                    Resolved::Neon => unsafe { neon::head(rows, t, d, h, scale, out) },
                    _ => one_block_head(rows, t, d, h, scale, out),
                }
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

/// The AVX2 version of [`one_block_head`]: each 16-lane block is two ymm registers.
#[cfg(target_arch = "x86_64")]
mod avx2 {
    use std::arch::x86_64::*;

    use super::super::simd::{EXP_MIN, EXP_POLY, LN2_HI, LN2_LO};
    use super::L;

    /// Two halves of a 16-lane block.
    #[derive(Clone, Copy)]
    struct V([__m256; 2]);

    #[inline(always)]
    unsafe fn splat(x: f32) -> V {
        V([_mm256_set1_ps(x); 2])
    }

    #[inline(always)]
    unsafe fn fma(a: V, b: V, c: V) -> V {
        V([
            _mm256_fmadd_ps(a.0[0], b.0[0], c.0[0]),
            _mm256_fmadd_ps(a.0[1], b.0[1], c.0[1]),
        ])
    }

    #[inline(always)]
    unsafe fn hsum(v: __m256) -> f32 {
        let s = _mm_add_ps(_mm256_castps256_ps128(v), _mm256_extractf128_ps::<1>(v));
        let s = _mm_add_ps(s, _mm_movehl_ps(s, s));
        _mm_cvtss_f32(_mm_add_ss(s, _mm_shuffle_ps::<1>(s, s)))
    }

    #[inline(always)]
    unsafe fn hmax(v: __m256) -> f32 {
        let s = _mm_max_ps(_mm256_castps256_ps128(v), _mm256_extractf128_ps::<1>(v));
        let s = _mm_max_ps(s, _mm_movehl_ps(s, s));
        _mm_cvtss_f32(_mm_max_ss(s, _mm_shuffle_ps::<1>(s, s)))
    }

    /// `e^x` for x ≤ 0: the polynomial of [`super::super::simd::exp16`], 2ⁿ through the exponent
    /// bits.
    #[inline(always)]
    unsafe fn exp(x: __m256) -> __m256 {
        let x = _mm256_max_ps(x, _mm256_set1_ps(EXP_MIN));
        let n = _mm256_floor_ps(_mm256_fmadd_ps(
            x,
            _mm256_set1_ps(std::f32::consts::LOG2_E),
            _mm256_set1_ps(0.5),
        ));
        let r = _mm256_fnmadd_ps(n, _mm256_set1_ps(LN2_HI), x);
        let r = _mm256_fnmadd_ps(n, _mm256_set1_ps(LN2_LO), r);
        let mut p = _mm256_set1_ps(EXP_POLY[0]);
        for &c in &EXP_POLY[1..] {
            p = _mm256_fmadd_ps(p, r, _mm256_set1_ps(c));
        }
        let y = _mm256_fmadd_ps(
            _mm256_mul_ps(p, r),
            r,
            _mm256_add_ps(r, _mm256_set1_ps(1.0)),
        );
        let bits = _mm256_slli_epi32::<23>(_mm256_add_epi32(
            _mm256_cvtps_epi32(n),
            _mm256_set1_epi32(127),
        ));
        _mm256_mul_ps(y, _mm256_castsi256_ps(bits))
    }

    /// Head `h` of one aircraft, as [`super::avx512::head`].
    ///
    /// # Safety
    /// AVX2 and FMA must be available; `t ≤ 16`, the head width is 16 and `16·(h+1) ≤ d`.
    #[target_feature(enable = "avx2,fma")]
    pub unsafe fn head(rows: &[f32], t: usize, d: usize, h: usize, scale: f32, o: &mut [f32]) {
        let w = 3 * d;
        assert!(t <= L && L * (h + 1) <= d && rows.len() >= t * w && o.len() >= t * d);
        let lane = |l: i32| if l < t as i32 { -1 } else { 0 };
        let mask = [
            _mm256_setr_epi32(
                lane(0),
                lane(1),
                lane(2),
                lane(3),
                lane(4),
                lane(5),
                lane(6),
                lane(7),
            ),
            _mm256_setr_epi32(
                lane(8),
                lane(9),
                lane(10),
                lane(11),
                lane(12),
                lane(13),
                lane(14),
                lane(15),
            ),
        ];
        let w32 = w as i32;
        let index = [
            _mm256_setr_epi32(0, w32, 2 * w32, 3 * w32, 4 * w32, 5 * w32, 6 * w32, 7 * w32),
            _mm256_setr_epi32(
                8 * w32,
                9 * w32,
                10 * w32,
                11 * w32,
                12 * w32,
                13 * w32,
                14 * w32,
                15 * w32,
            ),
        ];
        let base = rows.as_ptr();
        let k = base.add(d + h * L);
        let zero = _mm256_setzero_ps();
        let mut kt = [V([zero; 2]); L];
        for (c, ktc) in kt.iter_mut().enumerate() {
            for ((v, ix), m) in ktc.0.iter_mut().zip(&index).zip(&mask) {
                *v = _mm256_mask_i32gather_ps::<4>(zero, k.add(c), *ix, _mm256_castsi256_ps(*m));
            }
        }
        let mut e = [0.0f32; L];
        for i in 0..t {
            let q = base.add(i * w + h * L);
            let mut sc = V([zero; 2]);
            for (c, ktc) in kt.iter().enumerate() {
                sc = fma(splat(*q.add(c) * scale), *ktc, sc);
            }
            let ninf = _mm256_set1_ps(f32::NEG_INFINITY);
            for (v, m) in sc.0.iter_mut().zip(&mask) {
                *v = _mm256_blendv_ps(ninf, *v, _mm256_castsi256_ps(*m));
            }
            let max = _mm256_set1_ps(hmax(_mm256_max_ps(sc.0[0], sc.0[1])));
            let mut ex = [zero; 2];
            for ((x, v), m) in ex.iter_mut().zip(&sc.0).zip(&mask) {
                *x = _mm256_and_ps(exp(_mm256_sub_ps(*v, max)), _mm256_castsi256_ps(*m));
            }
            let inv = 1.0 / hsum(_mm256_add_ps(ex[0], ex[1]));
            _mm256_storeu_ps(e.as_mut_ptr(), ex[0]);
            _mm256_storeu_ps(e.as_mut_ptr().add(8), ex[1]);
            let mut acc = V([zero; 2]);
            for (j, &ej) in e.iter().enumerate().take(t) {
                let v = base.add(j * w + 2 * d + h * L);
                acc = fma(
                    splat(ej * inv),
                    V([_mm256_loadu_ps(v), _mm256_loadu_ps(v.add(8))]),
                    acc,
                );
            }
            let out = o.as_mut_ptr().add(i * d + h * L);
            _mm256_storeu_ps(out, acc.0[0]);
            _mm256_storeu_ps(out.add(8), acc.0[1]);
        }
    }
}

/// The NEON version of [`one_block_head`]: each 16-lane block is four 128-bit registers.
#[cfg(target_arch = "aarch64")]
mod neon {
    use std::arch::aarch64::*;

    use super::super::simd::{EXP_MIN, EXP_POLY, LN2_HI, LN2_LO};
    use super::L;

    /// A 16-lane block.
    type V = [float32x4_t; 4];

    #[inline(always)]
    unsafe fn splat(x: f32) -> V {
        [vdupq_n_f32(x); 4]
    }

    #[inline(always)]
    unsafe fn load(p: *const f32) -> V {
        [
            vld1q_f32(p),
            vld1q_f32(p.add(4)),
            vld1q_f32(p.add(8)),
            vld1q_f32(p.add(12)),
        ]
    }

    #[inline(always)]
    unsafe fn store(p: *mut f32, v: V) {
        for (q, vq) in v.iter().enumerate() {
            vst1q_f32(p.add(4 * q), *vq);
        }
    }

    /// `c + a·b`, one rounding per lane.
    #[inline(always)]
    unsafe fn fma(a: V, b: V, c: V) -> V {
        let mut out = c;
        for q in 0..4 {
            out[q] = vfmaq_f32(c[q], a[q], b[q]);
        }
        out
    }

    /// `e^x` for x ≤ 0: the polynomial of [`super::super::simd::exp16`], 2ⁿ through the exponent
    /// bits.
    #[inline(always)]
    unsafe fn exp(x: float32x4_t) -> float32x4_t {
        let x = vmaxq_f32(x, vdupq_n_f32(EXP_MIN));
        let n = vrndmq_f32(vfmaq_f32(
            vdupq_n_f32(0.5),
            x,
            vdupq_n_f32(std::f32::consts::LOG2_E),
        ));
        let r = vfmsq_f32(x, n, vdupq_n_f32(LN2_HI));
        let r = vfmsq_f32(r, n, vdupq_n_f32(LN2_LO));
        let mut p = vdupq_n_f32(EXP_POLY[0]);
        for &c in &EXP_POLY[1..] {
            p = vfmaq_f32(vdupq_n_f32(c), p, r);
        }
        let y = vfmaq_f32(vaddq_f32(r, vdupq_n_f32(1.0)), vmulq_f32(p, r), r);
        // n is integral and in [−126, 128]: the conversion is exact.
        let bits = vshlq_n_s32::<23>(vaddq_s32(vcvtq_s32_f32(n), vdupq_n_s32(127)));
        vmulq_f32(y, vreinterpretq_f32_s32(bits))
    }

    /// Head `h` of one aircraft, as [`super::avx512::head`] does on x86.
    ///
    /// # Safety
    /// NEON must be available; `t ≤ 16`, the head width is 16 and `16·(h+1) ≤ d`.
    #[target_feature(enable = "neon")]
    pub unsafe fn head(rows: &[f32], t: usize, d: usize, h: usize, scale: f32, o: &mut [f32]) {
        let w = 3 * d;
        assert!(t <= L && L * (h + 1) <= d && rows.len() >= t * w && o.len() >= t * d);
        const LANES: [u32; L] = [0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15];
        let limit = vdupq_n_u32(t as u32);
        let mut mask = [vdupq_n_u32(0); 4];
        for (q, m) in mask.iter_mut().enumerate() {
            *m = vcltq_u32(vld1q_u32(LANES.as_ptr().add(4 * q)), limit);
        }
        // kt[c] lane j = k_j[c]; lanes j ≥ t stay 0.
        let mut km = [[0.0f32; L]; L];
        for j in 0..t {
            let k = &rows[j * w + d + h * L..j * w + d + (h + 1) * L];
            for (c, &kc) in k.iter().enumerate() {
                km[c][j] = kc;
            }
        }
        let mut kt = [splat(0.0); L];
        for (ktc, kmc) in kt.iter_mut().zip(&km) {
            *ktc = load(kmc.as_ptr());
        }
        let base = rows.as_ptr();
        let (zero, ninf) = (vdupq_n_f32(0.0), vdupq_n_f32(f32::NEG_INFINITY));
        let mut e = [0.0f32; L];
        for i in 0..t {
            let q = base.add(i * w + h * L);
            let mut sc = splat(0.0);
            for (c, ktc) in kt.iter().enumerate() {
                sc = fma(splat(*q.add(c) * scale), *ktc, sc);
            }
            for (v, m) in sc.iter_mut().zip(&mask) {
                *v = vbslq_f32(*m, *v, ninf);
            }
            let max = vdupq_n_f32(vmaxvq_f32(vmaxq_f32(
                vmaxq_f32(sc[0], sc[1]),
                vmaxq_f32(sc[2], sc[3]),
            )));
            let mut ex = splat(0.0);
            for ((x, v), m) in ex.iter_mut().zip(&sc).zip(&mask) {
                *x = vbslq_f32(*m, exp(vsubq_f32(*v, max)), zero);
            }
            let inv = 1.0 / vaddvq_f32(vaddq_f32(vaddq_f32(ex[0], ex[1]), vaddq_f32(ex[2], ex[3])));
            store(e.as_mut_ptr(), ex);
            let mut acc = splat(0.0);
            for (j, &ej) in e.iter().enumerate().take(t) {
                acc = fma(splat(ej * inv), load(base.add(j * w + 2 * d + h * L)), acc);
            }
            store(o.as_mut_ptr().add(i * d + h * L), acc);
        }
    }
}
