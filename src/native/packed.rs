//! The weights as the native kernels read them, built once from validated [`Weights`]: every
//! linear repacked for [`Linear::apply`], the four decoder heads' first layers stacked into one
//! product, and the mode queries folded into that product's bias.
//!
//! The fold is exact algebra: the heads' first layer sees `E_m = A + Q_m`, so
//! `W₁·E_m + b₁ = W₁·A + (W₁·Q_m + b₁)`. `W₁·A` is computed once per aircraft instead of K times,
//! and `W₁·Q_m + b₁` (accumulated in f64 here) is a per-mode bias. That removes (K−1)/K of the
//! heads' first-layer work: 10.5 % of the default model's multiply-adds
//! (`bench::flops::flops_per_aircraft_folded`).

use super::matmul::Linear;
use crate::config::Config;
use crate::weights::{head_out, Weights, HEADS};

/// One encoder block's weights.
#[derive(Clone, Debug)]
pub struct Block {
    pub norm1: Norm,
    pub qkv: Linear,
    pub out: Linear,
    pub norm2: Norm,
    pub ffn1: Linear,
    pub ffn2: Linear,
}

/// LayerNorm's affine part.
#[derive(Clone, Debug)]
pub struct Norm {
    pub weight: Vec<f32>,
    pub bias: Vec<f32>,
}

/// Every weight of the network in the native layout.
#[derive(Clone, Debug)]
pub struct Packed {
    pub config: Config,
    /// `encoder.input` (D × 3) as `w_in[c] = (w_x, w_y, w_z)`.
    pub w_in: Vec<[f32; 3]>,
    /// `encoder.time.weight`, D.
    pub w_time: Vec<f32>,
    /// `encoder.input.bias + encoder.time.bias`, D.
    pub b_tokens: Vec<f32>,
    pub blocks: Vec<Block>,
    pub final_norm: Norm,
    pub pose1: Linear,
    pub pose2: Linear,
    /// The four heads' first layers side by side (D → 4G) with a zero bias: the bias is
    /// [`Packed::mode_bias`].
    pub heads1: Linear,
    /// `K × 4G`: `W₁·Q_m + b₁` of each head, in the column order of `heads1`.
    pub mode_bias: Vec<f32>,
    /// Each head's second layer (G → G), in [`HEADS`] order.
    pub heads2: Vec<Linear>,
    /// Each head's third layer (G → out), in [`HEADS`] order.
    pub heads3: Vec<Linear>,
    /// Column of each head's output in a row of all heads' outputs (`speed`, `yaw`, `pitch`,
    /// `score`), and the row width.
    pub head_cols: [usize; 4],
    pub head_width: usize,
}

impl Packed {
    /// Repacks `w` (already validated by its loader).
    pub fn new(w: &Weights) -> Packed {
        let c = w.config.clone();
        let get = |n: &str| w.get(n);
        let lin =
            |n: &str| Linear::from_torch(get(&format!("{n}.weight")), get(&format!("{n}.bias")));
        let norm = |n: &str| Norm {
            weight: get(&format!("{n}.weight")).data.clone(),
            bias: get(&format!("{n}.bias")).data.clone(),
        };
        let d = c.d_model;
        let w_in_t = get("encoder.input.weight");
        let w_in = (0..d)
            .map(|i| {
                [
                    w_in_t.data[3 * i],
                    w_in_t.data[3 * i + 1],
                    w_in_t.data[3 * i + 2],
                ]
            })
            .collect();
        let b_tokens = get("encoder.input.bias")
            .data
            .iter()
            .zip(&get("encoder.time.bias").data)
            .map(|(a, b)| a + b)
            .collect();
        let blocks = (0..c.n_layers)
            .map(|l| {
                let p = format!("encoder.layers.{l}");
                Block {
                    norm1: norm(&format!("{p}.norm1")),
                    qkv: lin(&format!("{p}.attn.in_proj")),
                    out: lin(&format!("{p}.attn.out_proj")),
                    norm2: norm(&format!("{p}.norm2")),
                    ffn1: lin(&format!("{p}.ffn.linear1")),
                    ffn2: lin(&format!("{p}.ffn.linear2")),
                }
            })
            .collect();
        let first: Vec<Linear> = HEADS
            .iter()
            .map(|h| {
                let mut l = lin(&format!("decoder.{h}.linear1"));
                l.b.iter_mut().for_each(|b| *b = 0.0);
                l
            })
            .collect();
        let heads1 = Linear::concat(&first);
        let mode_bias = mode_bias(w, &c);
        let heads2 = HEADS
            .iter()
            .map(|h| lin(&format!("decoder.{h}.linear2")))
            .collect();
        let heads3 = HEADS
            .iter()
            .map(|h| lin(&format!("decoder.{h}.linear3")))
            .collect();
        let mut head_cols = [0; 4];
        let mut col = 0;
        for (i, h) in HEADS.iter().enumerate() {
            head_cols[i] = col;
            col += head_out(&c, h);
        }
        Packed {
            w_in,
            w_time: get("encoder.time.weight").data.clone(),
            b_tokens,
            blocks,
            final_norm: norm("encoder.norm"),
            pose1: lin("pose.linear1"),
            pose2: lin("pose.linear2"),
            heads1,
            mode_bias,
            heads2,
            heads3,
            head_cols,
            head_width: col,
            config: c,
        }
    }
}

/// `W₁·Q_m + b₁` for every mode m and head, accumulated in f64: `K × 4G`.
fn mode_bias(w: &Weights, c: &Config) -> Vec<f32> {
    let (d, g, k) = (c.d_model, c.head_hidden, c.modes);
    let q = &w.get("decoder.mode_queries").data;
    let mut out = vec![0.0; k * HEADS.len() * g];
    for (h, name) in HEADS.iter().enumerate() {
        let wt = &w.get(&format!("decoder.{name}.linear1.weight")).data;
        let b = &w.get(&format!("decoder.{name}.linear1.bias")).data;
        for m in 0..k {
            for o in 0..g {
                let dot: f64 = (0..d)
                    .map(|i| wt[o * d + i] as f64 * q[m * d + i] as f64)
                    .sum();
                out[m * HEADS.len() * g + h * g + o] = (dot + b[o] as f64) as f32;
            }
        }
    }
    out
}
