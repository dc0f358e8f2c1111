//! The whole forward pass of one chunk of aircraft on one worker: tokens, the encoder blocks as
//! products over all `n · T` token rows, attention per aircraft, final norm and max-pool, the pose
//! MLP over `n` rows, the decoder over `n · K` mode rows, integration. Every buffer lives in a
//! [`Scratch`] that grows to the largest chunk once and is reused.

use super::attention::{attention, AttnScratch};
use super::heads::{heads, HeadScratch};
use super::integrate::integrate;
use super::layer_norm::layer_norm;
use super::matmul::{Epilogue, Rows, Team};
use super::normalize::{tokens, Pose};
use super::packed::Packed;
use super::simd::Isa;
use crate::forecast::History;

/// One worker's buffers.
#[derive(Default, Debug)]
pub struct Scratch {
    /// Residual stream, `n · T × D`.
    x: Vec<f32>,
    /// Normalized rows, then the attention output, `n · T × D`.
    xn: Vec<f32>,
    /// In-projection, `n · T × 3D`.
    qkv: Vec<f32>,
    /// FFN hidden layer, `n · T × F`.
    ffn: Vec<f32>,
    poses: Vec<Pose>,
    /// Pose features, `n × 7`.
    features: Vec<f32>,
    /// Pose hidden layer, then A = M + P, `n × D`.
    pose_h: Vec<f32>,
    a: Vec<f32>,
    /// Max-pooled features M of one aircraft, `D`.
    pooled: Vec<f32>,
    /// Head outputs, `n · K × head_width`.
    head_out: Vec<f32>,
    hist: Vec<[f64; 3]>,
    attn: AttnScratch,
    heads: HeadScratch,
}

const IDENTITY_POSE: Pose = Pose {
    position: [0.0; 3],
    frame: crate::cpu::normalize::Frame::IDENTITY,
};

/// Forecasts of `hs` into `positions` (`hs.len() · K · T_f`) and `probabilities`
/// (`hs.len() · K`). The histories are already validated. `isa` picks the attention and layer-norm
/// kernels (the products' are `gemm`'s own run-time choice).
pub fn forward_chunk(
    p: &Packed,
    hs: &[History],
    positions: &mut [[f32; 3]],
    probabilities: &mut [f32],
    s: &mut Scratch,
    team: Team,
    isa: Isa,
) {
    let c = &p.config;
    let (n, t, d, k) = (hs.len(), c.hist_len, c.d_model, c.modes);
    let rows = n * t;
    let eps = c.ln_eps as f32;
    s.x.resize(rows * d, 0.0);
    s.xn.resize(rows * d, 0.0);
    s.qkv.resize(rows * 3 * d, 0.0);
    s.ffn.resize(rows * c.ffn_dim, 0.0);
    s.poses.resize(n, IDENTITY_POSE);
    s.features.resize(n * 7, 0.0);
    s.pose_h.resize(n * d, 0.0);
    s.a.resize(n * d, 0.0);
    s.pooled.resize(d, 0.0);
    s.head_out.resize(n * k * p.head_width, 0.0);

    tokens(p, hs, &mut s.x, &mut s.poses, &mut s.features, &mut s.hist);
    let tok = Rows { rows, stride: d };
    for b in &p.blocks {
        layer_norm(&s.x, rows, d, &b.norm1, eps, &mut s.xn, isa);
        b.qkv
            .apply(&s.xn, tok, &mut s.qkv, 3 * d, Epilogue::Bias, team);
        attention(&s.qkv, n, t, d, c.n_heads, &mut s.xn, &mut s.attn, isa);
        b.out
            .apply(&s.xn, tok, &mut s.x, d, Epilogue::AccumulateBias, team);
        layer_norm(&s.x, rows, d, &b.norm2, eps, &mut s.xn, isa);
        b.ffn1
            .apply(&s.xn, tok, &mut s.ffn, c.ffn_dim, Epilogue::BiasRelu, team);
        b.ffn2.apply(
            &s.ffn,
            Rows {
                rows,
                stride: c.ffn_dim,
            },
            &mut s.x,
            d,
            Epilogue::AccumulateBias,
            team,
        );
    }
    layer_norm(&s.x, rows, d, &p.final_norm, eps, &mut s.xn, isa);
    // A = M + P: the pose MLP writes P, the max over each aircraft's tokens is added to it.
    p.pose1.apply(
        &s.features,
        Rows { rows: n, stride: 7 },
        &mut s.pose_h,
        d,
        Epilogue::BiasRelu,
        team,
    );
    p.pose2.apply(
        &s.pose_h,
        Rows { rows: n, stride: d },
        &mut s.a,
        d,
        Epilogue::Bias,
        team,
    );
    for a in 0..n {
        let pooled = &mut s.pooled[..d];
        pooled.copy_from_slice(&s.xn[a * t * d..a * t * d + d]);
        for i in 1..t {
            let row = &s.xn[(a * t + i) * d..(a * t + i + 1) * d];
            pooled.iter_mut().zip(row).for_each(|(m, v)| *m = m.max(*v));
        }
        s.a[a * d..(a + 1) * d]
            .iter_mut()
            .zip(pooled.iter())
            .for_each(|(a, m)| *a += m);
    }
    heads(p, &s.a, n, &mut s.head_out, &mut s.heads, team);
    integrate(p, &s.head_out, &s.poses, positions, probabilities);
}
