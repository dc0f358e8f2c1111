//! All weights in one buffer, uploaded once. Tensors keep PyTorch's layout (out × in) but start
//! at a multiple of 4 words and have their rows padded with zeros to a multiple of 4, so that a
//! kernel reads a weight row, and the matching activations, 4 words at a time.

use std::collections::HashMap;

use crate::weights::Weights;

/// Rounds up to a multiple of 4.
pub fn align4(n: usize) -> usize {
    n.div_ceil(4) * 4
}

/// The packed weights and where each tensor starts.
#[derive(Clone, Debug)]
pub struct PackedWeights {
    pub data: Vec<f32>,
    /// (offset, row stride) in words.
    entries: HashMap<String, (u32, u32)>,
}

impl PackedWeights {
    /// Packs every tensor of `w`.
    pub fn new(w: &Weights) -> Self {
        let mut data = Vec::new();
        let mut entries = HashMap::new();
        for (name, t) in w.tensors() {
            let cols = if t.shape.len() == 2 {
                t.shape[1]
            } else {
                t.data.len()
            };
            let rows = t.data.len() / cols.max(1);
            let stride = if t.shape.len() == 2 {
                align4(cols)
            } else {
                cols
            };
            entries.insert(name.clone(), (data.len() as u32, stride as u32));
            for r in 0..rows {
                data.extend_from_slice(&t.data[r * cols..(r + 1) * cols]);
                data.resize(data.len() + stride - cols, 0.0);
            }
            data.resize(align4(data.len()), 0.0);
        }
        PackedWeights { data, entries }
    }

    /// Word offset of tensor `name`.
    pub fn at(&self, name: &str) -> u32 {
        self.entry(name).0
    }

    /// Row stride (words) of matrix `name`.
    pub fn stride(&self, name: &str) -> u32 {
        self.entry(name).1
    }

    fn entry(&self, name: &str) -> (u32, u32) {
        *self
            .entries
            .get(name)
            .unwrap_or_else(|| panic!("no packed tensor `{name}`"))
    }
}
