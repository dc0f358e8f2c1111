//! Each WGSL op alone against its CPU twin (`src/cpu/<op>.rs`): one plan entry runs on one
//! workgroup whose activation memory starts as random realistic values; every word the op should
//! write is compared, and the rest of memory must be unchanged. Sizes include 1 and 7 rows (not
//! a multiple of the 4-row blocks) and a default-width and a small model.
//!
//! Tolerance: relative 1e-4 with an absolute floor of 1e-5 (Tolerance::STAGE).

mod common;

use ascent::cpu;
use ascent::gpu::packed::PackedWeights;
use ascent::gpu::stage::{
    AttentionArgs, IntegrateArgs, LayerNormArgs, LinearArgs, MaxPoolArgs, ModesArgs, SoftmaxArgs,
    Stage, LINEAR_ACCUMULATE, LINEAR_RELU, NONE,
};
use ascent::gpu::{Engine, EngineOptions};
use ascent::rng::Rng;
use ascent::{Config, Weights};
use common::{gpu_engine, seed, small_config, Tolerance};

struct Bench {
    w: Weights,
    packed: PackedWeights,
    engine: Engine,
    rng: Rng,
}

fn bench(cfg: &Config, name: &str) -> Option<Bench> {
    let s = seed(name, 41 + cfg.d_model as u64);
    let w = Weights::random(cfg, s).unwrap();
    // The kernel family is the engine's (ASCENT_KERNELS forces one), and so is the layout of the
    // weights the hand-built stages address.
    let engine = gpu_engine(&w, &EngineOptions::default())?;
    Some(Bench {
        packed: engine.packed_offsets(&w),
        w,
        engine,
        rng: Rng::new(s + 1),
    })
}

impl Bench {
    fn random(&mut self, n: usize, scale: f64) -> Vec<f32> {
        (0..n).map(|_| (self.rng.normal() * scale) as f32).collect()
    }

    /// Runs `stage` on `mem`, checks region [at, at+want.len()) against `want` and that every
    /// other word is unchanged. Returns the output buffer.
    fn run(
        &self,
        what: &str,
        stage: Stage,
        mem: &[f32],
        at: usize,
        want: &[f64],
        out_words: usize,
    ) -> Vec<f32> {
        let (after, out) = self.engine.run_plan(&[stage], mem, out_words).unwrap();
        let got: Vec<f64> = after[at..at + want.len()]
            .iter()
            .map(|&v| v as f64)
            .collect();
        Tolerance::STAGE.check(what, &got, want);
        for (i, (a, b)) in after.iter().zip(mem).enumerate() {
            if i < at || i >= at + want.len() {
                assert!(
                    a.to_bits() == b.to_bits(),
                    "{what}: word {i} outside the output changed: {b} -> {a}"
                );
            }
        }
        out
    }

    fn at(&self, name: &str) -> u32 {
        self.packed.at(name)
    }

    fn stride(&self, name: &str) -> u32 {
        self.packed.stride(name)
    }
}

fn f64s(v: &[f32]) -> Vec<f64> {
    v.iter().map(|&x| x as f64).collect()
}

fn configs() -> Vec<Config> {
    vec![small_config(), Config::default()]
}

#[test]
fn linear_matches_cpu_linear() {
    for cfg in configs() {
        let Some(mut b) = bench(&cfg, "linear") else {
            return;
        };
        let (d, f) = (cfg.d_model, cfg.ffn_dim);
        let rows_list: &[usize] = if d > 64 { &[1, 7] } else { &[1, 7, 64] };
        for &rows in rows_list {
            for (relu, acc) in [(false, false), (true, false), (false, true)] {
                let name = "encoder.layers.0.ffn.linear1";
                let x = b.random(rows * d, 1.0);
                let y0 = b.random(rows * f, 1.0);
                let mem: Vec<f32> = x.iter().chain(&y0).copied().collect();
                let flags =
                    if relu { LINEAR_RELU } else { 0 } | if acc { LINEAR_ACCUMULATE } else { 0 };
                let st = Stage::new(LinearArgs {
                    rows: rows as u32,
                    in_dim: d as u32,
                    out_dim: f as u32,
                    x_off: 0,
                    x_stride: d as u32,
                    y_off: (rows * d) as u32,
                    y_stride: f as u32,
                    w_off: b.at(&format!("{name}.weight")),
                    w_stride: b.stride(&format!("{name}.weight")),
                    b_off: b.at(&format!("{name}.bias")),
                    flags,
                });
                let mut want = cpu::linear::linear(
                    &f64s(&x),
                    rows,
                    b.w.get(&format!("{name}.weight")),
                    b.w.get(&format!("{name}.bias")),
                    relu,
                );
                if acc {
                    want.iter_mut().zip(&y0).for_each(|(w, &y)| *w += y as f64);
                }
                b.run(
                    &format!("linear D={d} rows={rows} relu={relu} acc={acc}"),
                    st,
                    &mem,
                    rows * d,
                    &want,
                    4,
                );
            }
        }
        // An input chunk without bias: columns c0..c1 of linear2's weight rows, added to y.
        let name = "encoder.layers.0.ffn.linear2";
        let rows = 7;
        let (c0, c1) = (f / 4, f / 2);
        let x = b.random(rows * (c1 - c0), 1.0);
        let mem: Vec<f32> = x
            .iter()
            .copied()
            .chain(std::iter::repeat_n(0.5, rows * d))
            .collect();
        let w_off = b.packed.element(&format!("{name}.weight"), 0, c0) as u32;
        let st = Stage::new(LinearArgs {
            rows: rows as u32,
            in_dim: (c1 - c0) as u32,
            out_dim: d as u32,
            x_off: 0,
            x_stride: (c1 - c0) as u32,
            y_off: x.len() as u32,
            y_stride: d as u32,
            w_off,
            w_stride: b.stride(&format!("{name}.weight")),
            b_off: NONE,
            flags: LINEAR_ACCUMULATE,
        });
        let wt = b.w.get(&format!("{name}.weight"));
        let want: Vec<f64> = (0..rows * d)
            .map(|i| {
                let (r, o) = (i / d, i % d);
                0.5 + (c0..c1)
                    .map(|j| x[r * (c1 - c0) + j - c0] as f64 * wt.data[o * f + j] as f64)
                    .sum::<f64>()
            })
            .collect();
        b.run(&format!("linear chunk D={d}"), st, &mem, x.len(), &want, 4);
    }
}

#[test]
fn layer_norm_matches_cpu_layer_norm() {
    for cfg in configs() {
        let Some(mut b) = bench(&cfg, "layer_norm") else {
            return;
        };
        let d = cfg.d_model;
        for rows in [1usize, 7, 11] {
            let x: Vec<f32> = b.random(rows * d, 3.0).iter().map(|v| v + 1.5).collect();
            let scratch = rows * 10;
            let mem: Vec<f32> = x
                .iter()
                .copied()
                .chain(std::iter::repeat_n(7.0, rows * d + scratch))
                .collect();
            let name = "encoder.layers.0.norm2";
            let y = rows * d;
            let st = Stage::new(LayerNormArgs {
                rows: rows as u32,
                d: d as u32,
                x_off: 0,
                y_off: y as u32,
                w_off: b.at(&format!("{name}.weight")),
                b_off: b.at(&format!("{name}.bias")),
                eps: cfg.ln_eps as f32,
                part: (2 * y) as u32,
            });
            let want = cpu::layer_norm::layer_norm(
                &f64s(&x),
                rows,
                b.w.get(&format!("{name}.weight")),
                b.w.get(&format!("{name}.bias")),
                cfg.ln_eps,
            );
            let (after, _) = b.engine.run_plan(&[st], &mem, 4).unwrap();
            Tolerance::STAGE.check(
                &format!("layer_norm D={d} rows={rows}"),
                &f64s(&after[y..2 * y]),
                &want,
            );
            assert_eq!(&after[..y], &x[..], "input untouched");
        }
    }
}

#[test]
fn attention_matches_cpu_attention_for_every_head_grouping() {
    for cfg in configs() {
        let Some(mut b) = bench(&cfg, "attention") else {
            return;
        };
        let (t, d, h, dh) = (cfg.hist_len, cfg.d_model, cfg.n_heads, cfg.head_dim());
        for hp in [1, h / 2, h] {
            let y = b.random(t * d, 1.0);
            let x = b.random(t * d, 1.0);
            let scratch = hp * 4 * t * dh + (hp * t * t).div_ceil(4) * 4;
            let mem: Vec<f32> = y
                .iter()
                .chain(&x)
                .copied()
                .chain(std::iter::repeat_n(0.0, scratch))
                .collect();
            let p = "encoder.layers.1.attn";
            let st = Stage::new(AttentionArgs {
                t: t as u32,
                d: d as u32,
                ap: 1,
                dh: dh as u32,
                x_off: 0,
                y_off: (t * d) as u32,
                in_w: b.at(&format!("{p}.in_proj.weight")),
                in_b: b.at(&format!("{p}.in_proj.bias")),
                out_w: b.at(&format!("{p}.out_proj.weight")),
                out_b: b.at(&format!("{p}.out_proj.bias")),
                sc: (2 * t * d) as u32,
                hp: hp as u32,
            });
            let g = |n: &str| b.w.get(&format!("{p}.{n}"));
            let aw = cpu::attention::AttentionWeights {
                in_w: g("in_proj.weight"),
                in_b: g("in_proj.bias"),
                out_w: g("out_proj.weight"),
                out_b: g("out_proj.bias"),
            };
            let att = cpu::attention::attention(&f64s(&y), t, h, &aw);
            let want: Vec<f64> = att.iter().zip(&x).map(|(a, &x)| a + x as f64).collect();
            // All heads at once does not fit every device's workgroup memory (the planner would
            // not choose it there either).
            let (after, _) = match b.engine.run_plan(&[st], &mem, 4) {
                Ok(r) => r,
                Err(e) if e.to_string().contains("exceeds") => {
                    eprintln!("attention D={d} heads/group={hp}: skipped, {e}");
                    continue;
                }
                Err(e) => panic!("{e}"),
            };
            Tolerance::STAGE.check(
                &format!("attention D={d} heads/group={hp}"),
                &f64s(&after[t * d..2 * t * d]),
                &want,
            );
            assert_eq!(&after[..t * d], &y[..], "input untouched");
        }
    }
}

#[test]
fn max_pool_and_modes_match_their_twins() {
    for cfg in configs() {
        let Some(mut b) = bench(&cfg, "max_pool") else {
            return;
        };
        let (t, d, k) = (cfg.hist_len, cfg.d_model, cfg.modes);
        let x = b.random(t * d, 1.0);
        let mem: Vec<f32> = x
            .iter()
            .copied()
            .chain(std::iter::repeat_n(-9.0, d))
            .collect();
        let st = Stage::new(MaxPoolArgs {
            t: t as u32,
            d: d as u32,
            x_off: 0,
            y_off: (t * d) as u32,
        });
        b.run(
            &format!("max_pool D={d}"),
            st,
            &mem,
            t * d,
            &cpu::max_pool::max_pool(&f64s(&x), t),
            4,
        );

        let a = b.random(d, 1.0);
        let mem: Vec<f32> = a
            .iter()
            .copied()
            .chain(std::iter::repeat_n(3.0, k * d))
            .collect();
        let st = Stage::new(ModesArgs {
            d: d as u32,
            k: k as u32,
            x_off: 0,
            q: b.at("decoder.mode_queries"),
            y_off: d as u32,
            relu: 0,
        });
        let want = cpu::modes::modes(&f64s(&a), &b.w.get("decoder.mode_queries").data);
        b.run(&format!("modes D={d}"), st, &mem, d, &want, 4);

        // As the plan runs it: the heads' first layer with the queries folded in, x = W₁·A
        // (any row here), q = W₁·Q_m + b₁ as packed, then ReLU. The per-mode rows are
        // recomputed here from the weights as the device holds them, which checks the packing.
        let g = cfg.head_hidden;
        let x = b.random(g, 1.0);
        let mem: Vec<f32> = x
            .iter()
            .copied()
            .chain(std::iter::repeat_n(3.0, k * g))
            .collect();
        for head in ascent::weights::HEADS {
            let w1 = format!("decoder.{head}.linear1.weight");
            let q = &b.w.get("decoder.mode_queries").data;
            let b1 = &b.w.get(&format!("decoder.{head}.linear1.bias")).data;
            let bias: Vec<f32> = (0..k * g)
                .map(|j| {
                    let (m, o) = (j / g, j % g);
                    let dot: f64 = (0..d)
                        .map(|i| b.packed.value(&w1, o, i) as f64 * q[m * d + i] as f64)
                        .sum();
                    (dot + b1[o] as f64) as f32
                })
                .collect();
            let st = Stage::new(ModesArgs {
                d: g as u32,
                k: k as u32,
                x_off: 0,
                q: b.at(&format!("decoder.{head}.mode_bias")),
                y_off: g as u32,
                relu: 1,
            });
            let want = cpu::modes::modes_relu(&f64s(&x), &bias);
            assert!(want.contains(&0.0) && want.iter().any(|&v| v > 0.0));
            b.run(
                &format!("folded {head} head input D={d}"),
                st,
                &mem,
                g,
                &want,
                4,
            );
        }
    }
}

#[test]
fn integrate_and_softmax_match_their_twins() {
    for cfg in configs() {
        let Some(mut b) = bench(&cfg, "integrate") else {
            return;
        };
        let (k, tf) = (cfg.modes, cfg.fut_len);
        // aux: a climbing, turning aircraft's frame and position.
        let (cg, sg) = (0.6f32, -0.8f32);
        let (ct, st) = (0.995f32, 0.0998f32);
        let p = [2.5f32, -1.25, 0.9];
        let mut mem = vec![cg, sg, ct, st, p[0], p[1], p[2], 0.0];
        mem.resize(16, 0.0);
        let speed: Vec<f32> = b.random(k * tf, 0.2).iter().map(|v| v + 0.5).collect();
        let yaw = b.random(k * 2 * tf, 1.0);
        let pitch: Vec<f32> = b
            .random(k * 2 * tf, 0.1)
            .iter()
            .enumerate()
            .map(|(i, v)| if i % 2 == 1 { v + 1.0 } else { *v })
            .collect();
        let score = b.random(k, 2.0);
        let (s_at, y_at, p_at) = (16, 16 + k * tf, 16 + 3 * k * tf);
        let sc_at = 16 + 5 * k * tf;
        mem.extend(&speed);
        mem.extend(&yaw);
        mem.extend(&pitch);
        mem.extend(&score);
        let out_words = k * tf * 3 + k;
        let integ = Stage::new(IntegrateArgs {
            k: k as u32,
            fut_len: tf as u32,
            aux: 0,
            speed: s_at as u32,
            yaw: y_at as u32,
            pitch: p_at as u32,
        });
        let soft = Stage::new(SoftmaxArgs {
            k: k as u32,
            score: sc_at as u32,
        });
        let (_, out) = b.engine.run_plan(&[integ, soft], &mem, out_words).unwrap();
        let frame = cpu::normalize::Frame {
            cg: cg as f64,
            sg: sg as f64,
            ct: ct as f64,
            st: st as f64,
        };
        let p64 = [p[0] as f64, p[1] as f64, p[2] as f64];
        let mut want = Vec::new();
        for m in 0..k {
            let q = cpu::integrate::integrate(
                &f64s(&speed[m * tf..(m + 1) * tf]),
                &f64s(&yaw[m * 2 * tf..(m + 1) * 2 * tf]),
                &f64s(&pitch[m * 2 * tf..(m + 1) * 2 * tf]),
                cfg.speed_scale_km_s,
                cfg.fut_dt_s,
            );
            want.extend(
                q.iter()
                    .flat_map(|&q| cpu::integrate::to_scene(p64, frame, q)),
            );
        }
        Tolerance::POSITION_KM.check(
            &format!("integrate K={k}"),
            &f64s(&out[..k * tf * 3]),
            &want,
        );
        let probs = cpu::softmax::softmax(&f64s(&score));
        Tolerance {
            rel: 0.0,
            abs: 1e-6,
        }
        .check(&format!("softmax K={k}"), &f64s(&out[k * tf * 3..]), &probs);
    }
}
