//! The decoder (spec steps 7-8) for a chunk of aircraft: the heads' first layers as one product
//! per aircraft with the mode queries folded into a per-mode bias (see [`super::packed`]), then
//! each head's second and third layers as products over all `n · K` mode rows.

use super::matmul::{Epilogue, Rows, Team};
use super::packed::Packed;

/// Per-worker buffers of [`heads`].
#[derive(Default, Debug)]
pub struct HeadScratch {
    /// `n × 4G`: `W₁·A` of each aircraft.
    first: Vec<f32>,
    /// `n · K × 4G`: the heads' first hidden layer.
    h1: Vec<f32>,
    /// `n · K × 4G`: the second hidden layer.
    h2: Vec<f32>,
}

/// Head outputs of `n` aircraft from their `A = M + P` rows (`n × D`): `n · K` rows of
/// `p.head_width` values, each head at its column in `p.head_cols`.
pub fn heads(p: &Packed, a: &[f32], n: usize, out: &mut [f32], s: &mut HeadScratch, team: Team) {
    let c = &p.config;
    let (d, g, k) = (c.d_model, c.head_hidden, c.modes);
    let wide = p.heads1.out;
    s.first.resize(n * wide, 0.0);
    s.h1.resize(n * k * wide, 0.0);
    s.h2.resize(n * k * wide, 0.0);
    p.heads1.apply(
        a,
        Rows { rows: n, stride: d },
        &mut s.first,
        wide,
        Epilogue::NoBias,
        team,
    );
    for ac in 0..n {
        let y = &s.first[ac * wide..(ac + 1) * wide];
        for m in 0..k {
            let bias = &p.mode_bias[m * wide..(m + 1) * wide];
            let row = &mut s.h1[(ac * k + m) * wide..(ac * k + m + 1) * wide];
            for ((r, y), b) in row.iter_mut().zip(y).zip(bias) {
                *r = (y + b).max(0.0);
            }
        }
    }
    let rows = Rows {
        rows: n * k,
        stride: wide,
    };
    for (h, (l2, l3)) in p.heads2.iter().zip(&p.heads3).enumerate() {
        l2.apply(
            &s.h1[h * g..],
            rows,
            &mut s.h2[h * g..],
            wide,
            Epilogue::BiasRelu,
            team,
        );
        l3.apply(
            &s.h2[h * g..],
            rows,
            &mut out[p.head_cols[h]..],
            p.head_width,
            Epilogue::Bias,
            team,
        );
    }
}
