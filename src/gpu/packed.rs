//! All weights in one buffer, uploaded once. Every tensor starts at a multiple of 4 words. In the
//! CPU kernel family a matrix keeps PyTorch's layout (out × in) with its rows padded with zeros
//! to a multiple of 4, so that a kernel reads a weight row, and the matching activations, 4
//! words at a time. In the GPU family the matrices that the linear kernel reads
//! ([`is_linear_weight`]) are stored transposed (in × out, both padded with zeros to a multiple
//! of 4), so that neighbouring invocations, which own neighbouring output columns, read
//! neighbouring words; the other tensors keep the CPU layout. With [`WeightFormat::F16`] (GPU
//! family only) those transposed matrices are stored as IEEE half floats, two to a word (the
//! `half` crate rounds to nearest even), and their offsets and strides count halves, not words;
//! everything else stays f32.

use std::collections::HashMap;

use super::env_choice::EnvChoice;
use super::kernels::Kernels;
use crate::error::{Error, Result};
use crate::weights::Weights;

/// How the linear weight matrices are stored on the device.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum WeightFormat {
    /// f32, as trained (the default).
    #[default]
    F32,
    /// IEEE f16, two per word, converted back to f32 in the kernel (`unpack2x16float`, core
    /// WGSL: no device feature needed); accumulation stays f32. Half the weight bytes; the
    /// forecasts move by up to about 10 m (tests/f16_emulation.rs, tests/gpu_f16.rs).
    F16,
}

/// Every (kernel family, weight format) the engine can build: f16 weights exist in the GPU
/// family only.
pub const VARIANTS: [(Kernels, WeightFormat); 3] = [
    (Kernels::Cpu, WeightFormat::F32),
    (Kernels::Gpu, WeightFormat::F32),
    (Kernels::Gpu, WeightFormat::F16),
];

/// The environment variable that picks the weight format when the engine option does not:
/// `f32` or `f16`.
pub const WEIGHTS_ENV: &str = "ASCENT_WEIGHTS";

impl WeightFormat {
    /// `f32` or `f16`.
    pub fn label(self) -> &'static str {
        match self {
            WeightFormat::F32 => "f32",
            WeightFormat::F16 => "f16",
        }
    }

    /// The option if given, else [`WEIGHTS_ENV`] (`env`, if set), else f32.
    pub fn resolve(option: Option<WeightFormat>, env: Option<&str>) -> Result<WeightFormat> {
        EnvChoice {
            var: WEIGHTS_ENV,
            what: "weight format",
            choices: &[("f32", WeightFormat::F32), ("f16", WeightFormat::F16)],
        }
        .resolve(option, env, WeightFormat::F32)
    }
}

impl std::fmt::Display for WeightFormat {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.label())
    }
}

/// Rounds up to a multiple of 4.
pub fn align4(n: usize) -> usize {
    n.div_ceil(4) * 4
}

/// Whether tensor `name` is a weight matrix that the linear kernel (and attention's projections,
/// which run through it) reads; the others (the input embedding, the time encoding, the mode
/// queries) are read row by row by their own ops.
pub fn is_linear_weight(name: &str) -> bool {
    name.ends_with(".weight") && (name.contains(".linear") || name.ends_with("_proj.weight"))
}

/// Where one tensor is and how it is laid out.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
struct Entry {
    offset: u32,
    /// Words from one stored row to the next.
    stride: u32,
    /// Stored in × out (GPU family linear weights).
    transposed: bool,
    /// Stored as halves: `offset` and `stride` count halves.
    half: bool,
}

impl Entry {
    /// Offset of element (`o`, `i`) in this tensor's layout.
    fn element(self, o: usize, i: usize) -> usize {
        let (major, minor) = if self.transposed { (i, o) } else { (o, i) };
        self.offset as usize + major * self.stride as usize + minor
    }
}

/// The packed weights and where each tensor starts.
#[derive(Clone, Debug)]
pub struct PackedWeights {
    /// The words uploaded (f16 tensors hold two halves' bits per word).
    pub data: Vec<f32>,
    entries: HashMap<String, Entry>,
    kernels: Kernels,
    format: WeightFormat,
}

impl PackedWeights {
    /// Packs every tensor of `w` in the CPU family's layout.
    pub fn new(w: &Weights) -> Self {
        Self::for_kernels(w, Kernels::Cpu)
    }

    /// Packs every tensor of `w` in the layout of `kernels`, with f32 weights.
    pub fn for_kernels(w: &Weights, kernels: Kernels) -> Self {
        Self::build(w, kernels, WeightFormat::F32).expect("f32 packs in every family")
    }

    /// Packs every tensor of `w` in the layout of `kernels` with the linear weights in `format`;
    /// f16 needs the GPU family (its linear kernel is the one that reads halves).
    pub fn build(w: &Weights, kernels: Kernels, format: WeightFormat) -> Result<Self> {
        if format == WeightFormat::F16 && kernels != Kernels::Gpu {
            return Err(Error::Gpu(format!(
                "f16 weights need the gpu kernel family (ASCENT_KERNELS=gpu), not the {kernels} family"
            )));
        }
        let mut data = Vec::new();
        let mut entries = HashMap::new();
        for (name, t) in w.tensors() {
            let offset = data.len() as u32;
            let matrix = t.shape.len() == 2;
            let transposed = matrix && kernels == Kernels::Gpu && is_linear_weight(name);
            let is_half = transposed && format == WeightFormat::F16;
            let stride = if transposed {
                let (out, inp) = (t.shape[0], t.shape[1]);
                let stride = align4(out);
                let mut halves = Vec::new();
                for i in 0..align4(inp) {
                    for o in 0..stride {
                        let v = if i < inp && o < out {
                            t.data[o * inp + i]
                        } else {
                            0.0
                        };
                        if is_half {
                            halves.push(half::f16::from_f32(v).to_bits());
                        } else {
                            data.push(v);
                        }
                    }
                }
                // Two halves per word, the first in the low bits (`unpack2x16float`'s order).
                for pair in halves.chunks(2) {
                    let bits = pair[0] as u32 | (pair.get(1).copied().unwrap_or(0) as u32) << 16;
                    data.push(f32::from_bits(bits));
                }
                stride
            } else {
                let cols = if matrix { t.shape[1] } else { t.data.len() };
                let rows = t.data.len() / cols.max(1);
                let stride = if matrix { align4(cols) } else { cols };
                for r in 0..rows {
                    data.extend_from_slice(&t.data[r * cols..(r + 1) * cols]);
                    data.resize(data.len() + stride - cols, 0.0);
                }
                stride
            };
            entries.insert(
                name.clone(),
                Entry {
                    offset: if is_half { 2 * offset } else { offset },
                    stride: stride as u32,
                    transposed,
                    half: is_half,
                },
            );
            data.resize(align4(data.len()), 0.0);
        }
        let mut packed = PackedWeights {
            data,
            entries,
            kernels,
            format,
        };
        packed.add_mode_biases(w);
        Ok(packed)
    }

    /// Appends, for every decoder head, `decoder.<head>.mode_bias`: `W₁·Q_m + b₁` for each mode m
    /// (K rows of G, rows padded to 4), accumulated in f64 from W₁ as stored (rounded to f16 in
    /// that format), so the plan can run the heads' first layer once per aircraft: the heads
    /// see `E_m = A + Q_m`, and `W₁·E_m + b₁ = W₁·A + (W₁·Q_m + b₁)` (exact algebra; the native
    /// backend folds the same way).
    fn add_mode_biases(&mut self, w: &Weights) {
        let q = &w.get("decoder.mode_queries").data;
        for h in crate::weights::HEADS {
            let name = format!("decoder.{h}.linear1.weight");
            let wt = w.get(&name);
            let (g, d) = (wt.shape[0], wt.shape[1]);
            let k = q.len() / d.max(1);
            let b = &w.get(&format!("decoder.{h}.linear1.bias")).data;
            let w1 = self.entry(&name);
            let offset = self.data.len() as u32;
            let stride = align4(g);
            for m in 0..k {
                for (o, &bias) in b.iter().enumerate().take(g) {
                    let dot: f64 = (0..d)
                        .map(|i| self.value_in(w1, o, i) as f64 * q[m * d + i] as f64)
                        .sum();
                    self.data.push((dot + bias as f64) as f32);
                }
                self.data.resize(self.data.len() + stride - g, 0.0);
            }
            self.entries.insert(
                format!("decoder.{h}.mode_bias"),
                Entry {
                    offset,
                    stride: stride as u32,
                    transposed: false,
                    half: false,
                },
            );
            self.data.resize(align4(self.data.len()), 0.0);
        }
    }

    /// The format of the linear weights.
    pub fn format(&self) -> WeightFormat {
        self.format
    }

    /// Whether tensor `name` is stored as halves (its offsets count halves).
    pub fn is_half(&self, name: &str) -> bool {
        self.entry(name).half
    }

    /// The value of element (`o`, `i`) of matrix `name` as stored (an f16 one rounded).
    pub fn value(&self, name: &str, o: usize, i: usize) -> f32 {
        self.value_in(self.entry(name), o, i)
    }

    /// [`value`](Self::value) of a tensor already looked up (the load-time loops).
    fn value_in(&self, e: Entry, o: usize, i: usize) -> f32 {
        let at = e.element(o, i);
        if e.half {
            let bits = self.data[at / 2].to_bits();
            half::f16::from_bits((bits >> (16 * (at % 2) as u32)) as u16).to_f32()
        } else {
            self.data[at]
        }
    }

    /// The kernel family this packing is for.
    pub fn kernels(&self) -> Kernels {
        self.kernels
    }

    /// Offset of tensor `name`: in words, in halves for an f16 tensor ([`is_half`](Self::is_half)).
    pub fn at(&self, name: &str) -> u32 {
        self.entry(name).offset
    }

    /// Words between stored rows of matrix `name` (a row of the weight, or of its transpose).
    pub fn stride(&self, name: &str) -> u32 {
        self.entry(name).stride
    }

    /// Whether matrix `name` is stored transposed (in × out).
    pub fn transposed(&self, name: &str) -> bool {
        self.entry(name).transposed
    }

    /// Offset of element (`o`, `i`) (output row, input column) of matrix `name`, in whichever
    /// layout it is stored (in halves for an f16 tensor).
    pub fn element(&self, name: &str, o: usize, i: usize) -> usize {
        self.entry(name).element(o, i)
    }

    /// The tensor that word `word` of the packed data belongs to.
    pub fn tensor_at(&self, word: u32) -> Option<&str> {
        let words = |e: &Entry| if e.half { e.offset / 2 } else { e.offset };
        self.entries
            .iter()
            .filter(|(_, e)| words(e) <= word)
            .max_by_key(|(_, e)| words(e))
            .map(|(n, _)| n.as_str())
            .filter(|_| (word as usize) < self.data.len())
    }

    fn entry(&self, name: &str) -> Entry {
        *self
            .entries
            .get(name)
            .unwrap_or_else(|| panic!("no packed tensor `{name}`"))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::Config;

    #[test]
    fn every_layout_holds_every_element_where_element_says_and_zeros_around() {
        let c = Config::small();
        let w = Weights::random(&c, 3).unwrap();
        for (kernels, format) in VARIANTS {
            let p = PackedWeights::build(&w, kernels, format).unwrap();
            let mut transposed = 0;
            for (name, t) in w.tensors() {
                assert_eq!(p.at(name) % 4, 0, "{name}");
                if t.shape.len() != 2 {
                    let at = p.at(name) as usize;
                    assert_eq!(&p.data[at..at + t.data.len()], &t.data[..], "{name}");
                    continue;
                }
                let (out, inp) = (t.shape[0], t.shape[1]);
                assert_eq!(
                    p.transposed(name),
                    kernels == Kernels::Gpu && is_linear_weight(name),
                    "{name}"
                );
                transposed += p.transposed(name) as usize;
                // f16 holds exactly the linear weights, rounded to nearest even.
                let half = format == WeightFormat::F16 && is_linear_weight(name);
                assert_eq!(p.is_half(name), half, "{name}");
                assert_eq!(p.stride(name) % 4, 0, "{name}");
                for o in 0..out {
                    for i in 0..inp {
                        let v = t.data[o * inp + i];
                        let want = if half {
                            half::f16::from_f32(v).to_f32()
                        } else {
                            v
                        };
                        assert_eq!(p.value(name, o, i), want, "{name} ({o}, {i})");
                    }
                }
                // The padding a kernel reads 4 words at a time is zero: the columns past `inp`
                // (and in the transposed layout the outputs past `out` as well).
                let (o_end, i_end) = if p.transposed(name) {
                    (align4(out), align4(inp))
                } else {
                    (out, align4(inp))
                };
                for o in 0..o_end {
                    for i in 0..i_end {
                        if o >= out || i >= inp {
                            assert_eq!(p.value(name, o, i), 0.0, "{name} ({o}, {i})");
                        }
                    }
                }
            }
            // Every linear of the model: 2 attention projections and 2 FFN layers per block,
            // 2 pose layers, 3 per head.
            let want = if kernels == Kernels::Gpu {
                4 * c.n_layers + 2 + 3 * crate::weights::HEADS.len()
            } else {
                0
            };
            assert_eq!(transposed, want, "{kernels}");
        }
    }
}

#[cfg(test)]
mod f16_tests {
    use super::*;
    use crate::config::Config;

    #[test]
    fn f16_packing_halves_the_words_aligns_for_vec4_reads_and_needs_the_gpu_family() {
        let c = Config::small();
        let w = Weights::random(&c, 4).unwrap();
        let f32s = PackedWeights::for_kernels(&w, Kernels::Gpu);
        let f16s = PackedWeights::build(&w, Kernels::Gpu, WeightFormat::F16).unwrap();
        assert!(f16s.data.len() < f32s.data.len());
        for name in w.tensors().keys().filter(|n| is_linear_weight(n)) {
            // 4 halves from a multiple of 4 sit in one half of an aligned vec4 of words.
            assert_eq!(f16s.element(name, 0, 0) % 8, 0, "{name}");
        }
        let err = PackedWeights::build(&w, Kernels::Cpu, WeightFormat::F16).unwrap_err();
        assert!(err.to_string().contains("gpu kernel family"), "{err}");
        assert_eq!(
            WeightFormat::resolve(None, Some("F16")).unwrap(),
            WeightFormat::F16
        );
        assert_eq!(
            WeightFormat::resolve(None, None).unwrap(),
            WeightFormat::F32
        );
        assert_eq!(
            WeightFormat::resolve(Some(WeightFormat::F32), Some("f16")).unwrap(),
            WeightFormat::F32
        );
        assert!(WeightFormat::resolve(None, Some("bf16")).is_err());
    }
}
