//! All weights in one f32 buffer, uploaded once. Matrices are stored transposed (in × out) so
//! that neighbouring invocations, which compute neighbouring outputs, read neighbouring words.

use std::collections::HashMap;

use crate::weights::Weights;

/// The packed weights and where each tensor starts.
#[derive(Clone, Debug)]
pub struct PackedWeights {
    pub data: Vec<f32>,
    offsets: HashMap<String, u32>,
}

impl PackedWeights {
    /// Packs every tensor of `w`; 2D tensors other than the mode queries are transposed.
    pub fn new(w: &Weights) -> Self {
        let mut data = Vec::new();
        let mut offsets = HashMap::new();
        for (name, t) in w.tensors() {
            offsets.insert(name.clone(), data.len() as u32);
            if t.shape.len() == 2 && name != "decoder.mode_queries" {
                let (rows, cols) = (t.shape[0], t.shape[1]);
                for c in 0..cols {
                    data.extend((0..rows).map(|r| t.data[r * cols + c]));
                }
            } else {
                data.extend_from_slice(&t.data);
            }
        }
        PackedWeights { data, offsets }
    }

    /// Word offset of tensor `name`.
    pub fn at(&self, name: &str) -> u32 {
        *self
            .offsets
            .get(name)
            .unwrap_or_else(|| panic!("no packed tensor `{name}`"))
    }
}
