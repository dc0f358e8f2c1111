//! The plan: the forward pass of `docs/MODEL.md` as a table of op entries with their offsets in
//! activation memory and in the packed weights. The fused path runs the whole table in one
//! dispatch with activations in workgroup memory; the staged path runs one dispatch per entry
//! with activations in a storage buffer. The memory layout is chosen here, from a word budget.
//!
//! Activation memory of one workgroup (tile of A aircraft, T tokens, D channels):
//! - encoder phase: `aux` (A·16), `x` residual stream (A·T·D), `y` normalized tokens (A·T·D),
//!   `s` scratch (attention groups, FFN chunks, layer-norm sums);
//! - decoder phase, reusing the space from `x` on once the final norm has been pooled: `m` (A·D),
//!   `p1` pose hidden (A·D), `e` a head's first layer per aircraft (A·G), `h1`, `h2` head
//!   hiddens (A·K·G), and the four head outputs.
//!
//! The heads' first layer runs once per aircraft, not once per mode: the plan has no mode
//! embedding stage. `W₁·E_m + b₁ = W₁·A + (W₁·Q_m + b₁)`, so a linear computes `W₁·A` into `e`
//! and the modes op adds the packed per-mode bias (`decoder.<head>.mode_bias`,
//! [`PackedWeights`]) with the ReLU into `h1`: K times fewer rows through that layer (10.5 %
//! of the default model's multiply-adds, as in the native backend).

use super::kernels::Kernels;
use super::packed::{align4, PackedWeights};
use super::params::{AUX_WORDS, LN_LANES};
use super::stage::{
    AttentionArgs, IntegrateArgs, LayerNormArgs, LinearArgs, MaxPoolArgs, ModesArgs, NormalizeArgs,
    SoftmaxArgs, Stage, LINEAR_ACCUMULATE, LINEAR_RELU, NONE,
};
use crate::config::Config;
use crate::weights::{head_out, HEADS};

/// A stage output copied out in taps mode, for the first aircraft of each workgroup.
#[derive(Clone, Debug, PartialEq)]
pub struct Tap {
    /// What it holds, named after the CPU reference's `Stages` field (`blocks.0.norm1`, ...).
    pub name: String,
    /// Offset in the workgroup's tap block.
    pub offset: usize,
    pub len: usize,
}

/// A built plan.
#[derive(Clone, Debug)]
pub struct Plan {
    pub stages: Vec<Stage>,
    pub taps: Vec<Tap>,
    /// Tap words per workgroup.
    pub tap_words: usize,
    /// Activation words per workgroup.
    pub act_words: usize,
    /// Aircraft per workgroup.
    pub tile: usize,
    /// Attention heads per group.
    pub heads_per_group: usize,
    /// Aircraft whose attention projections run together (1 in the CPU family).
    pub attention_aircraft: usize,
    /// FFN hidden units per chunk.
    pub ffn_chunk: usize,
}

/// Offsets of the regions of activation memory.
struct Regions {
    aux: usize,
    x: usize,
    y: usize,
    s: usize,
    m: usize,
    p1: usize,
    e: usize,
    h1: usize,
    h2: usize,
    heads: [usize; 4],
    end: usize,
}

/// Scratch words of attention with `hp` heads per group and `ap` aircraft per pass: q, k, v
/// and o (ap·t × hp·dh each) and the scores (ap × hp × t × t).
fn attention_scratch(c: &Config, hp: usize, ap: usize) -> usize {
    let (t, dh) = (c.hist_len, c.head_dim());
    ap * hp * 4 * t * dh + align4(ap * hp * t * t)
}

/// Why the GPU kernels cannot run `c`, if they cannot: they read rows 4 words at a time. Weight
/// rows are padded to 4 words when packed, activation rows are not: each activation row a
/// linear layer reads (d_model wide, a head's dh, head_hidden, and an FFN hidden chunk, ffn_dim
/// wide when it fits in one) must start at a multiple of 4, or `act_ld4` would read the aligned
/// vec4 around it, silently.
pub fn unsupported(c: &Config) -> Option<String> {
    for (name, v) in [
        ("d_model", c.d_model),
        ("d_model / n_heads", c.head_dim()),
        ("head_hidden", c.head_hidden),
        ("ffn_dim", c.ffn_dim),
    ] {
        if v % 4 != 0 {
            return Some(format!(
                "the GPU engine needs {name} to be a multiple of 4, it is {v}"
            ));
        }
    }
    None
}

impl Plan {
    /// The plan for `tile` aircraft per workgroup within `budget` words of activation memory,
    /// or `None` if it does not fit, in the kernel family `w` is packed for. Attention groups
    /// and FFN chunks are as large as fit; in the GPU family attention first takes as many of
    /// the tile's aircraft per pass as fit (weight reuse), then as many heads. `c` must be a
    /// config [`unsupported`] accepts ([`select`](super::path::select) checks).
    pub fn build(c: &Config, w: &PackedWeights, tile: usize, budget: usize) -> Option<Plan> {
        debug_assert!(unsupported(c).is_none(), "{:?}", unsupported(c));
        let (a, t, d, k, g, f) = (
            tile,
            c.hist_len,
            c.d_model,
            c.modes,
            c.head_hidden,
            c.ffn_dim,
        );
        let aux = 0;
        let x = aux + a * AUX_WORDS;
        let y = x + a * t * d;
        let s = y + a * t * d;
        let avail = budget.checked_sub(s)?;
        let ln = a * t * (LN_LANES + 2);
        let max_ap = match w.kernels() {
            Kernels::Cpu => 1,
            Kernels::Gpu => a,
        };
        let (ap, hp) = (1..=max_ap).rev().find_map(|ap| {
            (1..=c.n_heads)
                .rev()
                .find(|&hp| c.n_heads.is_multiple_of(hp) && attention_scratch(c, hp, ap) <= avail)
                .map(|hp| (ap, hp))
        })?;
        // FFN chunks are read 4 words at a time by the second layer.
        let chunk = align4(f).min(avail / (a * t) / 4 * 4);
        if chunk == 0 || ln > avail {
            return None;
        }
        let s_len = ln.max(attention_scratch(c, hp, ap)).max(a * t * chunk);
        let m = x;
        let p1 = m + a * d;
        let e = p1 + a * d;
        let h1 = e + align4(a * g);
        let h2 = h1 + a * k * g;
        let mut heads = [0; 4];
        let mut at = h2 + a * k * g;
        for (i, h) in HEADS.iter().enumerate() {
            heads[i] = at;
            at += align4(a * k * head_out(c, h));
        }
        let end = align4((s + s_len).max(at));
        if end > budget {
            return None;
        }
        let r = Regions {
            aux,
            x,
            y,
            s,
            m,
            p1,
            e,
            h1,
            h2,
            heads,
            end,
        };
        Some(Builder::new(c, w, a).finish(&r, hp, ap, chunk))
    }
}

struct Builder<'a> {
    c: &'a Config,
    w: &'a PackedWeights,
    a: usize,
    stages: Vec<Stage>,
    taps: Vec<Tap>,
    tap_words: usize,
}

fn u(v: usize) -> u32 {
    u32::try_from(v).expect("plan offset exceeds u32")
}

impl<'a> Builder<'a> {
    fn new(c: &'a Config, w: &'a PackedWeights, a: usize) -> Self {
        Builder {
            c,
            w,
            a,
            stages: Vec::new(),
            taps: Vec::new(),
            tap_words: 0,
        }
    }

    fn push(&mut self, mut st: Stage, tap: Option<(&str, usize, usize)>) {
        if let Some((name, src, len)) = tap {
            st.tap_src = u(src);
            st.tap_len = u(len);
            st.tap_dst = u(self.tap_words);
            self.taps.push(Tap {
                name: name.to_string(),
                offset: self.tap_words,
                len,
            });
            self.tap_words += len;
        }
        self.stages.push(st);
    }

    fn wt(&self, name: &str) -> usize {
        self.w.at(name) as usize
    }

    /// A linear layer `name` (PyTorch layout, rows padded to 4) from region `x` (stride `xs`) to
    /// `y` (stride `ys`) over `rows` rows, over inputs `in_range` and outputs `cols` of the weight.
    #[allow(clippy::too_many_arguments)]
    fn linear(
        &mut self,
        name: &str,
        rows: usize,
        (x, xs): (usize, usize),
        (y, ys): (usize, usize),
        in_range: (usize, usize),
        cols: (usize, usize),
        bias: bool,
        flags: u32,
        tap: Option<(&str, usize, usize)>,
    ) {
        let weight = format!("{name}.weight");
        let stride = self.w.stride(&weight) as usize;
        let (i0, i1) = in_range;
        let (c0, c1) = cols;
        // The linear kernel of the family reads the layout the weights were packed in.
        debug_assert_eq!(
            self.w.transposed(&weight),
            self.w.kernels() == Kernels::Gpu,
            "{weight}"
        );
        // The GPU family reads 4 columns (and their bias) at a time from c0.
        debug_assert!(
            c0 % 4 == 0 && i0 % 4 == 0,
            "{weight}: block at ({c0}, {i0})"
        );
        let w_off = self.w.element(&weight, c0, i0);
        let b_off = if bias {
            u(self.wt(&format!("{name}.bias")) + c0)
        } else {
            NONE
        };
        // Inputs are read 4 at a time; a short last group reads zero weights (the pose's 7
        // features are followed by a zero word in `aux`).
        let args = LinearArgs {
            rows: u(rows),
            in_dim: u(align4(i1 - i0)),
            out_dim: u(c1 - c0),
            x_off: u(x),
            x_stride: u(xs),
            y_off: u(y),
            y_stride: u(ys),
            w_off: u(w_off),
            w_stride: u(stride),
            b_off,
            flags,
        };
        self.push(Stage::new(args), tap);
    }

    /// LayerNorm `prefix` of the residual stream `x` into `y`, over every token of the tile.
    fn layer_norm(&mut self, prefix: &str, r: &Regions, tap: &str) {
        let c = self.c;
        let args = LayerNormArgs {
            rows: u(self.a * c.hist_len),
            d: u(c.d_model),
            x_off: u(r.x),
            y_off: u(r.y),
            w_off: u(self.wt(&format!("{prefix}.weight"))),
            b_off: u(self.wt(&format!("{prefix}.bias"))),
            eps: c.ln_eps as f32,
            part: u(r.s),
        };
        self.push(Stage::new(args), Some((tap, r.y, c.hist_len * c.d_model)));
    }

    fn finish(mut self, r: &Regions, hp: usize, ap: usize, chunk: usize) -> Plan {
        let c = self.c;
        let (a, t, d, k, g, f) = (
            self.a,
            c.hist_len,
            c.d_model,
            c.modes,
            c.head_hidden,
            c.ffn_dim,
        );
        let td = t * d;
        let args = NormalizeArgs {
            d: u(d),
            x_off: u(r.x),
            aux: u(r.aux),
            w_in: u(self.wt("encoder.input.weight")),
            b_in: u(self.wt("encoder.input.bias")),
            w_t: u(self.wt("encoder.time.weight")),
            b_t: u(self.wt("encoder.time.bias")),
        };
        self.push(Stage::new(args), Some(("tokens", r.x, td)));
        self.push(Stage::tap_only(), Some(("aux", r.aux, AUX_WORDS)));
        for l in 0..c.n_layers {
            let p = format!("encoder.layers.{l}");
            self.layer_norm(&format!("{p}.norm1"), r, &format!("blocks.{l}.norm1"));
            let args = AttentionArgs {
                t: u(t),
                d: u(d),
                ap: u(ap),
                dh: u(c.head_dim()),
                x_off: u(r.y),
                y_off: u(r.x),
                in_w: u(self.wt(&format!("{p}.attn.in_proj.weight"))),
                in_b: u(self.wt(&format!("{p}.attn.in_proj.bias"))),
                out_w: u(self.wt(&format!("{p}.attn.out_proj.weight"))),
                out_b: u(self.wt(&format!("{p}.attn.out_proj.bias"))),
                sc: u(r.s),
                hp: u(hp),
            };
            self.push(
                Stage::new(args),
                Some((&format!("blocks.{l}.resid"), r.x, td)),
            );
            self.layer_norm(&format!("{p}.norm2"), r, &format!("blocks.{l}.norm2"));
            let mut c0 = 0;
            while c0 < f {
                let c1 = (c0 + chunk).min(f);
                let n = c1 - c0;
                self.linear(
                    &format!("{p}.ffn.linear1"),
                    a * t,
                    (r.y, d),
                    (r.s, n),
                    (0, d),
                    (c0, c1),
                    true,
                    LINEAR_RELU,
                    None,
                );
                let tap_name = format!("blocks.{l}.out");
                let tap = (c1 == f).then_some((tap_name.as_str(), r.x, td));
                self.linear(
                    &format!("{p}.ffn.linear2"),
                    a * t,
                    (r.s, n),
                    (r.x, d),
                    (c0, c1),
                    (0, d),
                    c0 == 0,
                    LINEAR_ACCUMULATE,
                    tap,
                );
                c0 = c1;
            }
        }
        self.layer_norm("encoder.norm", r, "final_norm");
        let pool = MaxPoolArgs {
            t: u(t),
            d: u(d),
            x_off: u(r.y),
            y_off: u(r.m),
        };
        self.push(Stage::new(pool), Some(("pooled", r.m, d)));
        self.linear(
            "pose.linear1",
            a,
            (r.aux + 8, AUX_WORDS),
            (r.p1, d),
            (0, 7),
            (0, d),
            true,
            LINEAR_RELU,
            None,
        );
        self.linear(
            "pose.linear2",
            a,
            (r.p1, d),
            (r.m, d),
            (0, d),
            (0, d),
            true,
            LINEAR_ACCUMULATE,
            Some(("pooled_plus_pose", r.m, d)),
        );
        for (i, h) in HEADS.iter().enumerate() {
            let p = format!("decoder.{h}");
            let out = head_out(c, h);
            // W₁·A, once per aircraft (the bias is in the per-mode rows).
            self.linear(
                &format!("{p}.linear1"),
                a,
                (r.m, d),
                (r.e, g),
                (0, d),
                (0, g),
                false,
                0,
                None,
            );
            let modes = ModesArgs {
                d: u(g),
                k: u(k),
                x_off: u(r.e),
                q: u(self.wt(&format!("{p}.mode_bias"))),
                y_off: u(r.h1),
                relu: 1,
            };
            self.push(Stage::new(modes), None);
            self.linear(
                &format!("{p}.linear2"),
                a * k,
                (r.h1, g),
                (r.h2, g),
                (0, g),
                (0, g),
                true,
                LINEAR_RELU,
                None,
            );
            self.linear(
                &format!("{p}.linear3"),
                a * k,
                (r.h2, g),
                (r.heads[i], out),
                (0, g),
                (0, out),
                true,
                0,
                Some((h, r.heads[i], k * out)),
            );
        }
        let integrate = IntegrateArgs {
            k: u(k),
            fut_len: u(c.fut_len),
            aux: u(r.aux),
            speed: u(r.heads[0]),
            yaw: u(r.heads[1]),
            pitch: u(r.heads[2]),
        };
        self.push(Stage::new(integrate), None);
        let softmax = SoftmaxArgs {
            k: u(k),
            score: u(r.heads[3]),
        };
        self.push(Stage::new(softmax), None);
        Plan {
            stages: self.stages,
            taps: self.taps,
            tap_words: self.tap_words,
            act_words: r.end,
            tile: a,
            heads_per_group: hp,
            attention_aircraft: ap,
            ffn_chunk: chunk,
        }
    }
}
