//! Model weights: the tensors of `docs/MODEL.md`, validated against the config they carry.

mod io;
mod layout;
mod random;

use std::collections::BTreeMap;

pub use io::CONFIG_KEY;
pub use layout::{head_out, layout, HEADS};

use crate::config::Config;

/// One tensor in PyTorch layout (row-major, out × in), upcast to f32.
#[derive(Clone, Debug, PartialEq)]
pub struct Tensor {
    pub shape: Vec<usize>,
    pub data: Vec<f32>,
}

/// A validated set of weights: every tensor of [`layout`] for `config`, with the right shape.
#[derive(Clone, Debug, PartialEq)]
pub struct Weights {
    pub config: Config,
    tensors: BTreeMap<String, Tensor>,
}

impl Weights {
    /// The tensor `name`. Panics on a name outside [`layout`]: that is a bug in the caller, since
    /// loading guarantees every layout tensor is present.
    pub fn get(&self, name: &str) -> &Tensor {
        self.tensors
            .get(name)
            .unwrap_or_else(|| panic!("no tensor `{name}` in the layout"))
    }

    /// Mutable access to a tensor, for tests and tools that edit weights.
    pub fn get_mut(&mut self, name: &str) -> &mut Tensor {
        self.tensors
            .get_mut(name)
            .unwrap_or_else(|| panic!("no tensor `{name}` in the layout"))
    }

    /// Tensors by name.
    pub fn tensors(&self) -> &BTreeMap<String, Tensor> {
        &self.tensors
    }
}

/// The default model file shipped in `weights/`, compiled into the binary.
pub const EMBEDDED_NAME: &str = "weights/ascent-kbtp-h11-k5.safetensors";
const EMBEDDED: &[u8] = include_bytes!("../../weights/ascent-kbtp-h11-k5.safetensors");

/// The default weights shipped in `weights/` and embedded in the binary: the KBTP model with the
/// default config, trained on SIMULATED traffic (`docs/TRAINING.md`). Parsed once, on first use;
/// `tests/weights.rs` checks that they load.
pub fn embedded() -> Option<Weights> {
    static PARSED: std::sync::OnceLock<Option<Weights>> = std::sync::OnceLock::new();
    PARSED
        .get_or_init(|| Weights::from_bytes(EMBEDDED, EMBEDDED_NAME).ok())
        .clone()
}
