//! Multi-head self-attention of each aircraft's T tokens (spec step 4, between the in- and
//! out-projections, which are batched products in `forward`). Per aircraft and head, the keys
//! are transposed into a small scratch so that both the scores and the weighted sum of values are
//! loops over contiguous lanes, which the compiler vectorizes; compiled for AVX-512 and AVX2 and
//! picked at run time.

use multiversion::multiversion;

/// Per-worker scratch of [`attention`].
#[derive(Default, Debug)]
pub struct AttnScratch {
    kt: Vec<f32>,
    scores: Vec<f32>,
}

/// `o = concat_h softmax(q_h·k_hᵀ / sqrt(d_h)) · v_h` for `n` aircraft. `qkv` holds `n · t` rows of
/// `3d` values (q, then k, then v); `o` gets `n · t` rows of `d`.
#[multiversion(targets("x86_64+avx512f+avx512vl", "x86_64+avx2+fma"))]
pub fn attention(
    qkv: &[f32],
    n: usize,
    t: usize,
    d: usize,
    heads: usize,
    o: &mut [f32],
    s: &mut AttnScratch,
) {
    let dh = d / heads;
    let scale = 1.0 / (dh as f32).sqrt();
    s.kt.resize(dh * t, 0.0);
    s.scores.resize(t, 0.0);
    let w = 3 * d;
    for a in 0..n {
        let rows = &qkv[a * t * w..(a + 1) * t * w];
        for h in 0..heads {
            // kt[c][j] = k_j[h·dh + c]
            for j in 0..t {
                let k = &rows[j * w + d + h * dh..j * w + d + (h + 1) * dh];
                for (c, &kc) in k.iter().enumerate() {
                    s.kt[c * t + j] = kc;
                }
            }
            for i in 0..t {
                let q = &rows[i * w + h * dh..i * w + (h + 1) * dh];
                let sc = &mut s.scores[..t];
                sc.fill(0.0);
                for (&qc, kc) in q.iter().zip(s.kt.chunks_exact(t)) {
                    let qc = qc * scale;
                    sc.iter_mut().zip(kc).for_each(|(s, &k)| *s += qc * k);
                }
                let max = sc.iter().copied().fold(f32::NEG_INFINITY, f32::max);
                let mut sum = 0.0;
                for v in sc.iter_mut() {
                    *v = (*v - max).exp();
                    sum += *v;
                }
                let inv = 1.0 / sum;
                let out = &mut o[(a * t + i) * d + h * dh..(a * t + i) * d + (h + 1) * dh];
                out.fill(0.0);
                for (j, &sj) in sc.iter().enumerate() {
                    let p = sj * inv;
                    let v = &rows[j * w + 2 * d + h * dh..j * w + 2 * d + (h + 1) * dh];
                    out.iter_mut().zip(v).for_each(|(o, &v)| *o += p * v);
                }
            }
        }
    }
}
