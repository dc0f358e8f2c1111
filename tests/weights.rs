//! The weights file: round trip, dtypes, and errors that name the tensor and both shapes.

mod common;

use std::collections::{BTreeMap, HashMap};

use ascent::weights::{layout, CONFIG_KEY};
use ascent::{Config, Weights};
use common::small_config;
use safetensors::tensor::{Dtype, TensorView};

/// Serializes `tensors` (name → shape, f32 values encoded as `dtype`) with `config` metadata.
fn write_raw(
    config: Option<&str>,
    tensors: &[(String, Vec<usize>, Vec<f32>)],
    dtype: Dtype,
) -> Vec<u8> {
    let bytes: Vec<Vec<u8>> = tensors
        .iter()
        .map(|(_, _, d)| match dtype {
            Dtype::F32 => d.iter().flat_map(|v| v.to_le_bytes()).collect(),
            Dtype::F16 => d
                .iter()
                .flat_map(|v| half::f16::from_f32(*v).to_le_bytes())
                .collect(),
            Dtype::BF16 => d
                .iter()
                .flat_map(|v| half::bf16::from_f32(*v).to_le_bytes())
                .collect(),
            Dtype::F64 => d.iter().flat_map(|v| (*v as f64).to_le_bytes()).collect(),
            _ => unreachable!(),
        })
        .collect();
    let views: Vec<(String, TensorView)> = tensors
        .iter()
        .zip(&bytes)
        .map(|((n, s, _), b)| (n.clone(), TensorView::new(dtype, s.clone(), b).unwrap()))
        .collect();
    let meta = config.map(|c| HashMap::from([(CONFIG_KEY.to_string(), c.to_string())]));
    safetensors::serialize(views, meta).unwrap()
}

fn raw_tensors(w: &Weights) -> Vec<(String, Vec<usize>, Vec<f32>)> {
    w.tensors()
        .iter()
        .map(|(n, t)| (n.clone(), t.shape.clone(), t.data.clone()))
        .collect()
}

fn config_json(c: &Config) -> String {
    serde_json::to_string(c).unwrap()
}

#[test]
fn write_then_load_round_trips() {
    let w = Weights::random(&small_config(), 4).unwrap();
    let bytes = w.to_bytes(&BTreeMap::new()).unwrap();
    let back = Weights::from_bytes(&bytes, "mem").unwrap();
    assert_eq!(back, w);
}

#[test]
fn default_config_has_695101_parameters() {
    assert_eq!(Config::default().parameter_count(), 695_101);
}

#[test]
fn random_weights_are_deterministic_and_match_the_fixture() {
    // The fixture was written by `cargo run --example make_fixtures` with this config and seed; the
    // same seed must give the same bytes on every platform.
    let small = small_config();
    let w = Weights::random(&small, 2).unwrap();
    assert_eq!(w, Weights::random(&small, 2).unwrap());
    assert_ne!(w, Weights::random(&small, 3).unwrap());
    let fixture = Weights::load("tests/fixtures/random-small.safetensors").unwrap();
    assert_eq!(fixture, w);
}

#[test]
fn half_precision_files_are_upcast() {
    let w = Weights::random(&small_config(), 4).unwrap();
    for dtype in [Dtype::F16, Dtype::BF16] {
        let bytes = write_raw(Some(&config_json(&w.config)), &raw_tensors(&w), dtype);
        let back = Weights::from_bytes(&bytes, "half").unwrap();
        let name = "decoder.yaw.linear2.weight";
        let tol = if dtype == Dtype::F16 { 1e-3 } else { 8e-3 };
        for (a, b) in back.get(name).data.iter().zip(&w.get(name).data) {
            assert!(
                (a - b).abs() <= tol * b.abs().max(0.1),
                "{dtype:?}: {a} vs {b}"
            );
        }
    }
}

fn load_err(
    config: Option<&str>,
    tensors: &[(String, Vec<usize>, Vec<f32>)],
    dtype: Dtype,
) -> String {
    Weights::from_bytes(&write_raw(config, tensors, dtype), "bad.safetensors")
        .unwrap_err()
        .to_string()
}

#[test]
fn errors_name_the_tensor_and_shapes() {
    let w = Weights::random(&small_config(), 4).unwrap();
    let cfg = config_json(&w.config);
    let good = raw_tensors(&w);

    let missing: Vec<_> = good
        .iter()
        .filter(|t| t.0 != "pose.linear2.bias")
        .cloned()
        .collect();
    let e = load_err(Some(&cfg), &missing, Dtype::F32);
    assert!(
        e.contains("bad.safetensors")
            && e.contains("`pose.linear2.bias` is missing")
            && e.contains("[32]"),
        "{e}"
    );

    let mut misshapen = good.clone();
    let i = misshapen
        .iter()
        .position(|t| t.0 == "encoder.layers.0.attn.in_proj.weight")
        .unwrap();
    misshapen[i].1 = vec![32, 96];
    let e = load_err(Some(&cfg), &misshapen, Dtype::F32);
    assert!(
        e.contains("in_proj.weight") && e.contains("[32, 96]") && e.contains("[96, 32]"),
        "{e}"
    );

    let mut extra = good.clone();
    extra.push(("decoder.bogus".into(), vec![2], vec![1.0, 2.0]));
    let e = load_err(Some(&cfg), &extra, Dtype::F32);
    assert!(
        e.contains("unknown tensor") && e.contains("decoder.bogus"),
        "{e}"
    );

    let mut nan = good.clone();
    let i = nan
        .iter()
        .position(|t| t.0 == "decoder.score.linear3.bias")
        .unwrap();
    nan[i].2[0] = f32::NAN;
    let e = load_err(Some(&cfg), &nan, Dtype::F32);
    assert!(
        e.contains("decoder.score.linear3.bias") && e.contains("non-finite"),
        "{e}"
    );

    let e = load_err(Some(&cfg), &good, Dtype::F64);
    assert!(e.contains("F64") && e.contains("not supported"), "{e}");

    let e = load_err(None, &good, Dtype::F32);
    assert!(e.contains(CONFIG_KEY) && e.contains("missing"), "{e}");

    let bad_cfg = cfg.replace("\"n_heads\":4", "\"n_heads\":5");
    let e = load_err(Some(&bad_cfg), &good, Dtype::F32);
    assert!(e.contains("n_heads"), "{e}");

    // A config from another model makes every shape wrong: the first mismatch is named.
    let other = config_json(&Config::default());
    let e = load_err(Some(&other), &good, Dtype::F32);
    assert!(e.contains("has shape") && e.contains("expected"), "{e}");
}

#[test]
fn layout_shapes_follow_the_config() {
    let c = small_config();
    let shapes: BTreeMap<String, Vec<usize>> = layout(&c).into_iter().collect();
    assert_eq!(shapes["encoder.layers.0.attn.in_proj.weight"], vec![96, 32]);
    assert_eq!(shapes["encoder.layers.0.ffn.linear1.weight"], vec![48, 32]);
    assert_eq!(shapes["pose.linear1.weight"], vec![32, 7]);
    assert_eq!(shapes["decoder.mode_queries"], vec![3, 32]);
    assert_eq!(shapes["decoder.yaw.linear3.weight"], vec![24, 40]);
    assert_eq!(shapes["decoder.score.linear3.bias"], vec![1]);
}

#[test]
fn embedded_default_weights_load_with_the_default_config() {
    let w = ascent::weights::embedded().expect("the shipped weights parse and validate");
    assert_eq!(w.config, Config::default());
}

/// A config beyond any documented limit (docs/LIMITS.md) is refused by name before anything is
/// sized from it: no layout, no allocation, no panic (a hostile weights file says n_layers = 1e9).
#[test]
fn configs_beyond_the_limits_are_refused_before_anything_is_allocated() {
    use ascent::config::LIMITS;
    let base = Config::default();
    let cases: Vec<(&str, Config)> = vec![
        (
            "n_layers",
            Config {
                n_layers: 1_000_000_000,
                ..base.clone()
            },
        ),
        (
            "hist_len",
            Config {
                hist_len: 1_000_000_000_000,
                ..base.clone()
            },
        ),
        (
            "hist_len",
            Config {
                hist_len: 1 << 62,
                ..base.clone()
            },
        ),
        (
            "d_model",
            Config {
                d_model: LIMITS.d_model + 8,
                n_heads: 8,
                ..base.clone()
            },
        ),
        (
            "modes",
            Config {
                modes: LIMITS.modes + 1,
                ..base.clone()
            },
        ),
        (
            "fut_len",
            Config {
                fut_len: usize::MAX,
                ..base.clone()
            },
        ),
        (
            "speed_scale_km_s",
            Config {
                speed_scale_km_s: 1e40,
                ..base.clone()
            },
        ),
        (
            "fut_dt_s",
            Config {
                fut_dt_s: 1e9,
                ..base.clone()
            },
        ),
        (
            "parameters",
            Config {
                d_model: 4096,
                ffn_dim: 16384,
                head_hidden: 16384,
                n_layers: 64,
                ..base.clone()
            },
        ),
        (
            "not a place on Earth",
            Config {
                scene: ascent::Scene {
                    origin_lat_deg: 123.0,
                    ..ascent::Scene::kbtp()
                },
                ..base.clone()
            },
        ),
    ];
    for (what, c) in cases {
        let e = c.validate().expect_err(what).to_string();
        assert!(e.contains(what), "{what}: {e}");
        let e = load_err(Some(&config_json(&c)), &[], Dtype::F32);
        assert!(
            e.contains("bad.safetensors") && e.contains(what),
            "{what}: {e}"
        );
    }
    base.validate()
        .expect("the default config is within the limits");
}

#[test]
fn every_embedded_model_loads_with_the_setting_its_name_gives_and_equals_its_file() {
    use ascent::weights::Embedded;
    // (hist_len, hist_dt_s, fut_len, fut_dt_s, modes)
    let want = [
        (Embedded::H11K5, (11, 1.0, 12, 10.0, 5)),
        (Embedded::H16K5, (4, 5.0, 24, 5.0, 5)),
        (Embedded::H40K20, (40, 1.0, 12, 10.0, 20)),
        (Embedded::KbtpH11K5, (11, 1.0, 12, 10.0, 5)),
        (Embedded::KbtpH16K5, (4, 5.0, 24, 5.0, 5)),
        (Embedded::KbtpH40K20, (40, 1.0, 12, 10.0, 20)),
    ];
    assert_eq!(want.len(), Embedded::ALL.len());
    for (m, (hl, hdt, fl, fdt, k)) in want {
        let w = m
            .load()
            .unwrap_or_else(|| panic!("{} does not load", m.name()));
        let c = &w.config;
        assert_eq!(
            (c.hist_len, c.hist_dt_s, c.fut_len, c.fut_dt_s, c.modes),
            (hl, hdt, fl, fdt, k),
            "{}",
            m.name()
        );
        assert_eq!(c.scene, ascent::Scene::kbtp(), "{}", m.name());
        assert_eq!(m.name().parse::<Embedded>().unwrap(), m);
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(m.file());
        let file = Weights::load(&path).unwrap();
        assert_eq!(raw_tensors(&file), raw_tensors(&w), "{}", m.name());
        let bytes = std::fs::read(&path).unwrap();
        let (_, meta) = safetensors::SafeTensors::read_metadata(&bytes).unwrap();
        let note = meta
            .metadata()
            .as_ref()
            .and_then(|m| m.get("ascent.training.note").cloned())
            .unwrap_or_default();
        assert!(note.contains("SIMULATED"), "{}: note `{note}`", m.name());
    }
    let e = "h12-k5".parse::<Embedded>().unwrap_err();
    assert!(
        e.contains("h11-k5, h16-k5, h40-k20, kbtp-h11-k5, kbtp-h16-k5, kbtp-h40-k20"),
        "{e}"
    );
}
