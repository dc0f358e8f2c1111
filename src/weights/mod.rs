//! Model weights: the tensors of `docs/MODEL.md`, validated against the config they carry.

pub mod fields;
mod io;
mod random;

use std::collections::BTreeMap;

pub use crate::config::tensors::{head_out, layout, HEADS};
pub use io::CONFIG_KEY;

use crate::config::Config;

/// One tensor in PyTorch layout (row-major, out × in), upcast to f32.
#[derive(Clone, Debug, PartialEq)]
pub struct Tensor {
    pub shape: Vec<usize>,
    pub data: Vec<f32>,
}

/// A validated set of weights: every tensor of [`layout`] for `config`, with the right shape.
/// Two are equal when they are the same model (config, fields, tensors), whatever provenance
/// their files record in [`Weights::metadata`].
#[derive(Clone, Debug)]
pub struct Weights {
    pub config: Config,
    /// The real fields whose recordings trained the model (metadata [`fields::FIELDS_KEY`]);
    /// empty for a model trained only in its config's scene.
    pub fields: Vec<crate::config::Scene>,
    /// The file's other metadata (training provenance, calibration, blends), as it has them: for
    /// `ascent model` and the bindings to show; no computation reads it, and
    /// [`Weights::to_bytes`] does not write it back (its `extra` says what a new file carries).
    pub metadata: BTreeMap<String, String>,
    tensors: BTreeMap<String, Tensor>,
}

impl PartialEq for Weights {
    fn eq(&self, other: &Self) -> bool {
        self.config == other.config && self.fields == other.fields && self.tensors == other.tensors
    }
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
pub const EMBEDDED_NAME: &str = "weights/ascent-general-h11-k5.safetensors";
const EMBEDDED: &[u8] = include_bytes!("../../weights/ascent-general-h11-k5.safetensors");

/// The default weights shipped in `weights/` and embedded in the binary: the generalist with the
/// default config, pretrained on SIMULATED traffic at KBTP and 48 made-up fields, then fine-tuned
/// on the real recordings of 19 airports with the simulated data mixed in (`docs/TRAINING.md`,
/// `docs/EVAL.md`). Parsed once, on first use; `tests/weights.rs` checks that they load. (The
/// web build calls only this, so the other [`Embedded`] models stay out of it.)
pub fn embedded() -> Option<Weights> {
    static PARSED: std::sync::OnceLock<Option<Weights>> = std::sync::OnceLock::new();
    PARSED
        .get_or_init(|| Weights::from_bytes(EMBEDDED, EMBEDDED_NAME).ok())
        .clone()
}

/// The models embedded in the binary, one per setting of the paper (`docs/TRAINING.md`,
/// `docs/EVAL.md`); `--model NAME` picks one.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Embedded {
    /// 11 s of history at 1 Hz, 12 × 10 s ahead, K = 5 (the default): the generalist, for any
    /// field in its own runway frame ([`embedded`]).
    H11K5,
    /// 16 s of history at 0.2 Hz (4 samples 5 s apart), 24 × 5 s ahead, K = 5: the generalist of
    /// that setting, for any field in its own runway frame.
    H16K5,
    /// 40 s of history at 1 Hz, 12 × 10 s ahead, K = 20: the generalist of that setting, for any
    /// field in its own runway frame.
    H40K20,
    /// The h11-k5 setting trained on SIMULATED KBTP traffic only: ahead of the generalist on
    /// simulated KBTP traffic, behind it on real traffic elsewhere (`docs/EVAL.md`).
    KbtpH11K5,
    /// The h16-k5 setting trained on SIMULATED KBTP traffic only (`docs/EVAL.md`).
    KbtpH16K5,
    /// The h40-k20 setting trained on SIMULATED KBTP traffic only (`docs/EVAL.md`).
    KbtpH40K20,
}

impl Embedded {
    pub const ALL: [Embedded; 6] = [
        Embedded::H11K5,
        Embedded::H16K5,
        Embedded::H40K20,
        Embedded::KbtpH11K5,
        Embedded::KbtpH16K5,
        Embedded::KbtpH40K20,
    ];

    /// The name `--model` takes.
    pub fn name(self) -> &'static str {
        match self {
            Embedded::H11K5 => "h11-k5",
            Embedded::H16K5 => "h16-k5",
            Embedded::H40K20 => "h40-k20",
            Embedded::KbtpH11K5 => "kbtp-h11-k5",
            Embedded::KbtpH16K5 => "kbtp-h16-k5",
            Embedded::KbtpH40K20 => "kbtp-h40-k20",
        }
    }

    /// The file in `weights/` it was compiled from.
    pub fn file(self) -> &'static str {
        match self {
            Embedded::H11K5 => EMBEDDED_NAME,
            Embedded::H16K5 => "weights/ascent-general-h16-0.2hz-k5.safetensors",
            Embedded::H40K20 => "weights/ascent-general-h40-k20.safetensors",
            Embedded::KbtpH11K5 => "weights/ascent-kbtp-h11-k5.safetensors",
            Embedded::KbtpH16K5 => "weights/ascent-kbtp-h16-0.2hz-k5.safetensors",
            Embedded::KbtpH40K20 => "weights/ascent-kbtp-h40-k20.safetensors",
        }
    }

    /// The file's bytes, as compiled in.
    pub fn bytes(self) -> &'static [u8] {
        match self {
            Embedded::H11K5 => EMBEDDED,
            Embedded::H16K5 => {
                include_bytes!("../../weights/ascent-general-h16-0.2hz-k5.safetensors")
            }
            Embedded::H40K20 => include_bytes!("../../weights/ascent-general-h40-k20.safetensors"),
            Embedded::KbtpH11K5 => include_bytes!("../../weights/ascent-kbtp-h11-k5.safetensors"),
            Embedded::KbtpH16K5 => {
                include_bytes!("../../weights/ascent-kbtp-h16-0.2hz-k5.safetensors")
            }
            Embedded::KbtpH40K20 => include_bytes!("../../weights/ascent-kbtp-h40-k20.safetensors"),
        }
    }

    /// The parsed weights (once per model, on first use).
    pub fn load(self) -> Option<Weights> {
        static H16: std::sync::OnceLock<Option<Weights>> = std::sync::OnceLock::new();
        static H40: std::sync::OnceLock<Option<Weights>> = std::sync::OnceLock::new();
        static KBTP: std::sync::OnceLock<Option<Weights>> = std::sync::OnceLock::new();
        static KBTP16: std::sync::OnceLock<Option<Weights>> = std::sync::OnceLock::new();
        static KBTP40: std::sync::OnceLock<Option<Weights>> = std::sync::OnceLock::new();
        let cell = match self {
            Embedded::H11K5 => return embedded(),
            Embedded::H16K5 => &H16,
            Embedded::H40K20 => &H40,
            Embedded::KbtpH11K5 => &KBTP,
            Embedded::KbtpH16K5 => &KBTP16,
            Embedded::KbtpH40K20 => &KBTP40,
        };
        cell.get_or_init(|| Weights::from_bytes(self.bytes(), self.file()).ok())
            .clone()
    }
}

impl std::str::FromStr for Embedded {
    type Err = String;

    fn from_str(s: &str) -> std::result::Result<Self, String> {
        Embedded::ALL
            .into_iter()
            .find(|m| m.name() == s)
            .ok_or_else(|| {
                let names: Vec<&str> = Embedded::ALL.iter().map(|m| m.name()).collect();
                format!(
                    "no embedded model `{s}`: the models are {}",
                    names.join(", ")
                )
            })
    }
}
