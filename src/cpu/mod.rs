//! The CPU reference forward pass: plain Rust, f64 accumulation, one function per stage of
//! `docs/MODEL.md`. It is the numerical reference for the GPU engine and the `--backend cpu`
//! fallback. [`stages`] keeps every intermediate result of one aircraft so tests can compare any
//! stage; [`forward`] runs a batch.

pub mod attention;
pub mod heads;
pub mod integrate;
pub mod layer_norm;
pub mod linear;
pub mod max_pool;
pub mod modes;
pub mod normalize;
pub mod pose;
pub mod softmax;
pub mod tokens;

use attention::{attention, AttentionWeights};
use layer_norm::layer_norm;
use linear::linear;
use normalize::Frame;

use crate::error::Result;
use crate::forecast::{validate_histories, History, Predictions};
use crate::weights::Weights;

/// The intermediate results of one encoder block, each `t × d` unless noted.
#[derive(Clone, Debug)]
pub struct BlockStages {
    pub norm1: Vec<f64>,
    /// Attention output after the out-projection (before the residual).
    pub attn: Vec<f64>,
    /// X + MHA(LN1(X)).
    pub resid: Vec<f64>,
    pub norm2: Vec<f64>,
    /// ReLU(W1·LN2 + b1), `t × ffn_dim`.
    pub ffn_hidden: Vec<f64>,
    /// The block's output.
    pub out: Vec<f64>,
}

/// Every stage of the forward pass for one aircraft (shapes from the config).
#[derive(Clone, Debug)]
pub struct Stages {
    /// The current position p (the last history point).
    pub position: [f64; 3],
    pub frame: Frame,
    /// Local history, `t × 3`.
    pub local: Vec<[f64; 3]>,
    /// Tokens, `t × d`.
    pub tokens: Vec<f64>,
    pub blocks: Vec<BlockStages>,
    /// Final LayerNorm, `t × d`.
    pub final_norm: Vec<f64>,
    /// Max-pooled motion feature M, `d`.
    pub pooled: Vec<f64>,
    /// Pose embedding P, `d`.
    pub pose: Vec<f64>,
    /// Mode embeddings E = A + Q, `k × d`.
    pub modes: Vec<f64>,
    /// Head outputs, `k × fut_len`, `k × 2·fut_len`, `k × 2·fut_len`, `k`.
    pub speed: Vec<f64>,
    pub yaw: Vec<f64>,
    pub pitch: Vec<f64>,
    pub score: Vec<f64>,
    /// Local trajectories, `k × fut_len` points.
    pub local_traj: Vec<[f64; 3]>,
    /// Scene trajectories, `k × fut_len` points.
    pub scene_traj: Vec<[f64; 3]>,
    /// Mode probabilities, `k`.
    pub probabilities: Vec<f64>,
}

/// One encoder block (spec step 4) on `x` (`t × d`).
pub fn encoder_block(x: &[f64], t: usize, w: &Weights, l: usize) -> BlockStages {
    let c = &w.config;
    let g = |n: &str| w.get(&format!("encoder.layers.{l}.{n}"));
    let norm1 = layer_norm(x, t, g("norm1.weight"), g("norm1.bias"), c.ln_eps);
    let aw = AttentionWeights {
        in_w: g("attn.in_proj.weight"),
        in_b: g("attn.in_proj.bias"),
        out_w: g("attn.out_proj.weight"),
        out_b: g("attn.out_proj.bias"),
    };
    let attn = attention(&norm1, t, c.n_heads, &aw);
    let resid: Vec<f64> = x.iter().zip(&attn).map(|(a, b)| a + b).collect();
    let norm2 = layer_norm(&resid, t, g("norm2.weight"), g("norm2.bias"), c.ln_eps);
    let ffn_hidden = linear(
        &norm2,
        t,
        g("ffn.linear1.weight"),
        g("ffn.linear1.bias"),
        true,
    );
    let ffn = linear(
        &ffn_hidden,
        t,
        g("ffn.linear2.weight"),
        g("ffn.linear2.bias"),
        false,
    );
    let out = resid.iter().zip(&ffn).map(|(a, b)| a + b).collect();
    BlockStages {
        norm1,
        attn,
        resid,
        norm2,
        ffn_hidden,
        out,
    }
}

/// The whole forward pass of one aircraft, keeping every stage. `history` must have `hist_len`
/// finite points (see [`forward`] for the checked entry point).
pub fn stages(w: &Weights, history: &History) -> Stages {
    let c = &w.config;
    let (t, k, tf) = (c.hist_len, c.modes, c.fut_len);
    let hist: Vec<[f64; 3]> = history
        .points
        .iter()
        .map(|p| [p[0] as f64, p[1] as f64, p[2] as f64])
        .collect();
    let p = hist[t - 1];
    let frame = normalize::heading_frame(&hist);
    let local = normalize::to_local(&hist, frame);
    let tokens = tokens::tokens(&local, w);
    let mut x = tokens.clone();
    let mut blocks = Vec::with_capacity(c.n_layers);
    for l in 0..c.n_layers {
        let b = encoder_block(&x, t, w, l);
        x = b.out.clone();
        blocks.push(b);
    }
    let final_norm = layer_norm(
        &x,
        t,
        w.get("encoder.norm.weight"),
        w.get("encoder.norm.bias"),
        c.ln_eps,
    );
    let pooled = max_pool::max_pool(&final_norm, t);
    let pose = pose::pose(p, frame, w);
    let a: Vec<f64> = pooled.iter().zip(&pose).map(|(m, p)| m + p).collect();
    let modes = modes::modes(&a, &w.get("decoder.mode_queries").data);
    let speed = heads::head(&modes, k, w, "speed");
    let yaw = heads::head(&modes, k, w, "yaw");
    let pitch = heads::head(&modes, k, w, "pitch");
    let score = heads::head(&modes, k, w, "score");
    let mut local_traj = Vec::with_capacity(k * tf);
    for m in 0..k {
        local_traj.extend(integrate::integrate(
            &speed[m * tf..(m + 1) * tf],
            &yaw[m * 2 * tf..(m + 1) * 2 * tf],
            &pitch[m * 2 * tf..(m + 1) * 2 * tf],
            c.speed_scale_km_s,
            c.fut_dt_s,
        ));
    }
    let scene_traj = local_traj
        .iter()
        .map(|&q| integrate::to_scene(p, frame, q))
        .collect();
    let probabilities = softmax::softmax(&score);
    Stages {
        position: p,
        frame,
        local,
        tokens,
        blocks,
        final_norm,
        pooled,
        pose,
        modes,
        speed,
        yaw,
        pitch,
        score,
        local_traj,
        scene_traj,
        probabilities,
    }
}

/// The CPU reference over a batch, spread over the available cores. Histories are validated first;
/// an invalid one is an error naming its index.
pub fn forward(w: &Weights, histories: &[History]) -> Result<Predictions> {
    validate_histories(&w.config, histories)?;
    let per: Vec<(Vec<[f32; 3]>, Vec<f32>)> = parallel_map(histories, |h| {
        let s = stages(w, h);
        (
            s.scene_traj
                .iter()
                .map(|p| [p[0] as f32, p[1] as f32, p[2] as f32])
                .collect(),
            s.probabilities.iter().map(|&v| v as f32).collect(),
        )
    });
    let mut out = Predictions::empty(&w.config);
    for (pos, prob) in per {
        out.positions.extend(pos);
        out.probabilities.extend(prob);
    }
    Ok(out)
}

fn parallel_map<T: Sync, R: Send>(items: &[T], f: impl Fn(&T) -> R + Sync) -> Vec<R> {
    let threads = std::thread::available_parallelism()
        .map(|n| n.get())
        .unwrap_or(1)
        .min(items.len().max(1));
    if threads <= 1 {
        return items.iter().map(&f).collect();
    }
    let chunk = items.len().div_ceil(threads);
    std::thread::scope(|s| {
        let handles: Vec<_> = items
            .chunks(chunk)
            .map(|c| s.spawn(|| c.iter().map(&f).collect::<Vec<R>>()))
            .collect();
        handles
            .into_iter()
            .flat_map(|h| h.join().expect("CPU worker panicked"))
            .collect()
    })
}
