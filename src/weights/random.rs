//! Deterministic random weights with PyTorch's default initialization scale.

use std::collections::BTreeMap;

use super::{layout, Tensor, Weights};
use crate::config::Config;
use crate::error::Result;
use crate::rng::Rng;

impl Weights {
    /// Random weights for `config`, the same for the same seed on every platform: Linear weight
    /// and bias uniform in ±1/sqrt(fan_in) (PyTorch's default), LayerNorm weight 1 ± 0.1 and bias
    /// ±0.1 (perturbed so a kernel that ignores them fails), mode queries standard normal.
    pub fn random(config: &Config, seed: u64) -> Result<Weights> {
        config.validate()?;
        let mut rng = Rng::new(seed);
        let shapes = layout(config);
        let fan_in: BTreeMap<String, usize> = shapes
            .iter()
            .filter(|(n, s)| n.ends_with(".weight") && s.len() == 2)
            .map(|(n, s)| (n.trim_end_matches(".weight").to_string(), s[1]))
            .collect();
        let mut tensors = BTreeMap::new();
        for (name, shape) in shapes {
            let n: usize = shape.iter().product();
            let base = name.rsplit_once('.').map(|(b, _)| b).unwrap_or(&name);
            let is_norm =
                base.ends_with("norm") || base.ends_with("norm1") || base.ends_with("norm2");
            let data: Vec<f32> = if name == "decoder.mode_queries" {
                (0..n).map(|_| rng.normal() as f32).collect()
            } else if is_norm && name.ends_with(".weight") {
                (0..n).map(|_| rng.range(0.9, 1.1) as f32).collect()
            } else if is_norm {
                (0..n).map(|_| rng.range(-0.1, 0.1) as f32).collect()
            } else {
                let bound = 1.0 / (fan_in[base] as f64).sqrt();
                (0..n).map(|_| rng.range(-bound, bound) as f32).collect()
            };
            tensors.insert(name, Tensor { shape, data });
        }
        Ok(Weights {
            config: config.clone(),
            fields: Vec::new(),
            metadata: BTreeMap::new(),
            tensors,
        })
    }
}
