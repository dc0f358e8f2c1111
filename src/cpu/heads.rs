//! Spec step 8: the four decoder MLPs applied to every mode embedding.

use super::linear::linear;
use crate::weights::Weights;

/// Head `name` (`speed`, `yaw`, `pitch`, `score`) on `e` (`k × d`); returns `k × out`.
pub fn head(e: &[f64], k: usize, w: &Weights, name: &str) -> Vec<f64> {
    let l = |i: usize, part: &str| w.get(&format!("decoder.{name}.linear{i}.{part}"));
    let h1 = linear(e, k, l(1, "weight"), l(1, "bias"), true);
    let h2 = linear(&h1, k, l(2, "weight"), l(2, "bias"), true);
    linear(&h2, k, l(3, "weight"), l(3, "bias"), false)
}
