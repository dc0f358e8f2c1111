//! The native f32 CPU backend against the f64 reference: end to end over the same matrix as the
//! GPU engine (B 1/7/64/1000, T_h 11/4/40, K 5/20, D 128/64), op by op against each CPU twin, the
//! same results whatever the thread count and chunk size, and no reallocation at a steady batch.
//!
//! Tolerances: positions within 1e-4 km, probabilities within 1e-5, each op within a relative
//! 1e-4 (absolute floor 1e-5) of the reference.

mod common;

use ascent::cpu;
use ascent::native::attention::{attention, AttnScratch};
use ascent::native::heads::{heads, HeadScratch};
use ascent::native::layer_norm::layer_norm;
use ascent::native::matmul::{Epilogue, Linear, Rows, Team};
use ascent::native::packed::{Norm, Packed};
use ascent::native::pair::Pair;
use ascent::native::simd::Isa;
use ascent::native::{CpuEngine, CpuOptions};
use ascent::{Config, History, Predictions, Weights};
use common::{random_tracks, seed, Tolerance};

fn f64s(v: &[f32]) -> Vec<f64> {
    v.iter().map(|&x| x as f64).collect()
}

fn engine(w: &Weights, threads: Option<usize>, chunk: Option<usize>) -> CpuEngine {
    CpuEngine::new(
        w,
        &CpuOptions {
            threads,
            chunk,
            ..Default::default()
        },
    )
    .unwrap()
}

/// Runs `cfg` with `batch` random aircraft into a NaN-poisoned output and checks it.
fn run_case(name: &str, cfg: &Config, batch: usize) {
    let s = seed(
        name,
        11 + batch as u64 + cfg.hist_len as u64 * 31 + cfg.modes as u64 * 131,
    );
    let w = Weights::random(cfg, s).unwrap();
    let hs = random_tracks(cfg, batch, s + 1);
    let mut e = engine(&w, None, None);
    let mut out = Predictions::empty(cfg);
    out.positions = vec![[f32::NAN; 3]; batch * cfg.modes * cfg.fut_len];
    out.probabilities = vec![f32::NAN; batch * cfg.modes];
    e.predict_into(&hs, &mut out).unwrap();
    assert_eq!(out.len(), batch, "{name}: aircraft");
    assert!(
        out.positions.iter().flatten().all(|v| v.is_finite()),
        "{name}: a position was left unwritten (NaN poison) or is not finite"
    );
    let check: Vec<usize> = if batch <= 64 {
        (0..batch).collect()
    } else {
        (0..batch).step_by(37).chain([batch - 1]).collect()
    };
    common::check_against_reference(&w, &hs, &out, &check);
}

#[test]
fn default_config_for_batches_of_1_7_64_1000() {
    for b in [1, 7, 64, 1000] {
        run_case(&format!("default B={b}"), &Config::default(), b);
    }
}

#[test]
fn short_and_long_histories_many_modes_narrow_model() {
    let cases = [
        (
            "T_h=4",
            Config {
                hist_len: 4,
                hist_dt_s: 5.0,
                ..Config::default()
            },
        ),
        (
            "T_h=40",
            Config {
                hist_len: 40,
                ..Config::default()
            },
        ),
        (
            "K=20",
            Config {
                modes: 20,
                ..Config::default()
            },
        ),
        (
            "D=64",
            Config {
                d_model: 64,
                n_heads: 4,
                ffn_dim: 128,
                head_hidden: 128,
                ..Config::default()
            },
        ),
        ("small", common::small_config()),
    ];
    for (name, cfg) in cases {
        for b in [1, 7, 64] {
            run_case(&format!("{name} B={b}"), &cfg, b);
        }
    }
}

/// Every chunk size at 1 to 4 threads gives the same bits as 1 thread, for each of `batches`.
fn same_bits_at_every_thread_count(batches: &[usize]) {
    let cfg = Config::default();
    let s = seed("threads", 5);
    let w = Weights::random(&cfg, s).unwrap();
    for &batch in batches {
        let hs = random_tracks(&cfg, batch, s + batch as u64);
        for chunk in [None, Some(1), Some(7), Some(64), Some(200)] {
            let base = engine(&w, Some(1), chunk).predict(&hs).unwrap();
            for threads in [2, 3, 4] {
                let got = engine(&w, Some(threads), chunk).predict(&hs).unwrap();
                let diff = got
                    .positions
                    .iter()
                    .flatten()
                    .zip(base.positions.iter().flatten())
                    .chain(got.probabilities.iter().zip(&base.probabilities))
                    .filter(|(a, b)| a.to_bits() != b.to_bits())
                    .count();
                assert_eq!(
                    diff, 0,
                    "B={batch}, chunk {chunk:?}: {diff} values with {threads} threads differ from 1 thread"
                );
            }
        }
    }
}

/// Split from the large batch so that scripts/check-aarch64.sh can run it under qemu in seconds.
#[test]
fn same_results_whatever_the_thread_count() {
    same_bits_at_every_thread_count(&[1, 3, 64]);
}

#[test]
fn same_results_whatever_the_thread_count_at_333_aircraft() {
    same_bits_at_every_thread_count(&[333]);
}

#[test]
fn a_steady_batch_size_reuses_the_output_and_scratch() {
    let cfg = Config::default();
    let w = Weights::random(&cfg, 2).unwrap();
    let hs = random_tracks(&cfg, 40, 3);
    let mut e = engine(&w, Some(2), None);
    let mut out = Predictions::empty(&cfg);
    e.predict_into(&hs, &mut out).unwrap();
    let first = out.clone();
    let (pp, pq) = (out.positions.as_ptr(), out.probabilities.as_ptr());
    e.predict_into(&hs, &mut out).unwrap();
    assert_eq!(
        (out.positions.as_ptr(), out.probabilities.as_ptr()),
        (pp, pq),
        "output storage was reallocated"
    );
    assert_eq!(out, first, "a second call gave other numbers");
}

#[test]
fn an_invalid_history_is_an_error_naming_the_aircraft() {
    let cfg = Config::default();
    let w = Weights::random(&cfg, 2).unwrap();
    let mut hs = random_tracks(&cfg, 5, 3);
    hs[3].points[4][1] = f32::NAN;
    let err = engine(&w, None, None).predict(&hs).unwrap_err().to_string();
    assert!(err.contains("aircraft at batch index 3"), "{err}");
    hs[3] = History::new(vec![[1.0, 2.0, 0.5]; 3]);
    let err = engine(&w, None, None).predict(&hs).unwrap_err().to_string();
    assert!(
        err.contains("aircraft at batch index 3") && err.contains("3 points"),
        "{err}"
    );
}

#[test]
fn bad_options_are_refused() {
    let w = Weights::random(&common::small_config(), 1).unwrap();
    for (threads, chunk) in [
        (Some(0), None),
        (Some(100_000), None),
        (None, Some(0)),
        (None, Some(1 << 20)),
    ] {
        assert!(
            CpuEngine::new(
                &w,
                &CpuOptions {
                    threads,
                    chunk,
                    ..Default::default()
                }
            )
            .is_err(),
            "{threads:?} {chunk:?}"
        );
    }
}

/// Random values in ±scale from a fixed seed.
fn rand_vec(n: usize, seed: u64, scale: f32) -> Vec<f32> {
    let mut r = ascent::rng::Rng::new(seed);
    (0..n)
        .map(|_| (r.uniform() as f32 * 2.0 - 1.0) * scale)
        .collect()
}

#[test]
fn linear_matches_its_cpu_twin_for_every_epilogue_alone_and_split() {
    let pair = Pair::new().unwrap();
    for (rows, inp, out) in [
        (1, 7, 128),
        (7, 128, 384),
        (64, 256, 128),
        (11, 40, 3),
        (5, 256, 61),
        (1, 128, 1024),
    ] {
        let wt = rand_vec(out * inp, 1, 0.2);
        let b = rand_vec(out, 2, 0.2);
        let x = rand_vec(rows * inp, 3, 1.0);
        let t = |data: &[f32], shape: Vec<usize>| ascent::weights::Tensor {
            shape,
            data: data.to_vec(),
        };
        let l = Linear::from_torch(&t(&wt, vec![out, inp]), &t(&b, vec![out]));
        let xs = f64s(&x);
        for epi in [
            Epilogue::Bias,
            Epilogue::BiasRelu,
            Epilogue::AccumulateBias,
            Epilogue::NoBias,
        ] {
            let relu = epi == Epilogue::BiasRelu;
            let mut want =
                cpu::linear::linear(&xs, rows, &t(&wt, vec![out, inp]), &t(&b, vec![out]), relu);
            let init = rand_vec(rows * out, 4, 1.0);
            let mut y = init.clone();
            l.apply(
                &x,
                Rows { rows, stride: inp },
                &mut y,
                out,
                epi,
                Team::Alone,
            );
            // Split over two cores: the same bits.
            let mut split = init.clone();
            pair.session(|| {
                l.apply(
                    &x,
                    Rows { rows, stride: inp },
                    &mut split,
                    out,
                    epi,
                    Team::Pair(&pair),
                )
            });
            assert!(
                y.iter()
                    .zip(&split)
                    .all(|(a, b)| a.to_bits() == b.to_bits()),
                "linear {rows}x{inp}->{out} {epi:?}: the split product differs"
            );
            match epi {
                Epilogue::AccumulateBias => want
                    .iter_mut()
                    .zip(&init)
                    .for_each(|(w, i)| *w += *i as f64),
                Epilogue::NoBias => want
                    .iter_mut()
                    .enumerate()
                    .for_each(|(i, w)| *w -= b[i % out] as f64),
                _ => {}
            }
            Tolerance::STAGE.check(
                &format!("linear {rows}x{inp}->{out} {epi:?}"),
                &f64s(&y),
                &want,
            );
        }
    }
}

#[test]
fn layer_norm_matches_its_cpu_twin_on_every_path() {
    for (rows, d) in [(1, 128), (7, 64), (11, 32), (3, 13), (5, 48)] {
        let x: Vec<f32> = rand_vec(rows * d, 9, 3.0).iter().map(|v| v + 1.5).collect();
        let n = Norm {
            weight: rand_vec(d, 10, 1.0),
            bias: rand_vec(d, 11, 0.5),
        };
        let t = |v: &[f32]| ascent::weights::Tensor {
            shape: vec![d],
            data: v.to_vec(),
        };
        let want = cpu::layer_norm::layer_norm(&f64s(&x), rows, &t(&n.weight), &t(&n.bias), 1e-5);
        for isa in [Isa::Best, Isa::Avx2, Isa::Portable] {
            let mut y = vec![f32::NAN; rows * d];
            layer_norm(&x, rows, d, &n, 1e-5, &mut y, isa);
            let what = format!("layer_norm ({isa:?}: {:?}) {rows}x{d}", isa.resolve());
            Tolerance::STAGE.check(&what, &f64s(&y), &want);
        }
    }
}

#[test]
fn attention_matches_its_cpu_twin_on_every_path() {
    for (t, d, heads_n) in [
        (11, 128, 8),
        (4, 64, 4),
        (16, 64, 4),
        (17, 64, 4),
        (40, 32, 1),
    ] {
        let cfg = Config {
            d_model: d,
            n_heads: heads_n,
            hist_len: t,
            ..Config::default()
        };
        let w = Weights::random(&cfg, 21).unwrap();
        let p = Packed::new(&w);
        let n = 3;
        let x = rand_vec(n * t * d, 22, 1.0);
        let mut qkv = vec![f32::NAN; n * t * 3 * d];
        let b = &p.blocks[0];
        b.qkv.apply(
            &x,
            Rows {
                rows: n * t,
                stride: d,
            },
            &mut qkv,
            3 * d,
            Epilogue::Bias,
            Team::Alone,
        );
        for path in [Isa::Best, Isa::Avx2, Isa::Portable] {
            let mut o = vec![f32::NAN; n * t * d];
            attention(
                &qkv,
                n,
                t,
                d,
                heads_n,
                &mut o,
                &mut AttnScratch::default(),
                path,
            );
            let mut y = vec![f32::NAN; n * t * d];
            b.out.apply(
                &o,
                Rows {
                    rows: n * t,
                    stride: d,
                },
                &mut y,
                d,
                Epilogue::Bias,
                Team::Alone,
            );
            let g = |s: &str| w.get(&format!("encoder.layers.0.attn.{s}"));
            let aw = cpu::attention::AttentionWeights {
                in_w: g("in_proj.weight"),
                in_b: g("in_proj.bias"),
                out_w: g("out_proj.weight"),
                out_b: g("out_proj.bias"),
            };
            for a in 0..n {
                let x64 = f64s(&x[a * t * d..(a + 1) * t * d]);
                let want = cpu::attention::attention(&x64, t, heads_n, &aw);
                Tolerance::STAGE.check(
                    &format!(
                        "attention ({path:?}: {:?}) T={t} D={d} H={heads_n} aircraft {a}",
                        path.resolve()
                    ),
                    &f64s(&y[a * t * d..(a + 1) * t * d]),
                    &want,
                );
            }
        }
    }
}

#[test]
fn decoder_heads_with_folded_mode_queries_match_their_cpu_twin() {
    for cfg in [
        Config::default(),
        Config {
            modes: 20,
            ..Config::default()
        },
        common::small_config(),
    ] {
        let w = Weights::random(&cfg, 31).unwrap();
        let p = Packed::new(&w);
        let (n, d, k) = (5, cfg.d_model, cfg.modes);
        let a = rand_vec(n * d, 32, 1.0);
        let mut out = vec![f32::NAN; n * k * p.head_width];
        heads(
            &p,
            &a,
            n,
            &mut out,
            &mut HeadScratch::default(),
            Team::Alone,
        );
        let q = &w.get("decoder.mode_queries").data;
        for ac in 0..n {
            let e: Vec<f64> = (0..k * d)
                .map(|i| (a[ac * d + i % d] + q[i]) as f64)
                .collect();
            for (h, name) in ascent::weights::HEADS.iter().enumerate() {
                let want = cpu::heads::head(&e, k, &w, name);
                let width = want.len() / k;
                let got: Vec<f64> = (0..k)
                    .flat_map(|m| {
                        let row = (ac * k + m) * p.head_width + p.head_cols[h];
                        f64s(&out[row..row + width])
                    })
                    .collect();
                Tolerance::STAGE.check(
                    &format!("head {name} K={k} D={d} aircraft {ac}"),
                    &got,
                    &want,
                );
            }
        }
    }
}
