//! The native CPU backend: the production forward pass on machines without a GPU, in f32, over
//! all aircraft of a call at once (batched matrix products through `gemm`, attention per
//! aircraft, both cores and more). [`crate::cpu`] stays the f64 reference that checks it.
//!
//! One module per stage, named like the reference's: [`normalize`] (frame and tokens),
//! [`layer_norm`], [`attention`], [`heads`] (decoder), [`integrate`]; [`matmul`] wraps the
//! products and [`pair`] lends them a second core for one-chunk batches; [`packed`] holds the weights in the layout they are read in; [`forward`] chains the
//! stages over one chunk of aircraft; [`engine`] splits a batch over the workers.

pub mod attention;
pub mod engine;
pub mod forward;
pub mod heads;
pub mod integrate;
pub mod layer_norm;
pub mod matmul;
pub mod normalize;
pub mod packed;
pub mod pair;
pub mod simd;

pub use engine::{
    CpuEngine, CpuOptions, CpuStats, DEFAULT_CHUNK, MAX_CHUNK, MAX_THREADS, MIN_CHUNKS,
};
