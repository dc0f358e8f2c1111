//! Row-major f32 matrix products `Y = X · Wᵀ (+ b)` through the `gemm` crate, with weights
//! repacked once at load from PyTorch's `out × in` layout to `in × out` (the layout in which `gemm`
//! reads its right-hand side fastest at the small row counts of this model: BENCHMARKS.md).
//!
//! A product runs inside one worker: the engine parallelizes over chunks of aircraft, so a
//! worker's activations stay in its own cache and no product waits for another thread; only a
//! batch of one chunk splits its products' columns over two cores ([`Team::Pair`]).

use super::pair::Pair;
use crate::weights::Tensor;

/// One linear layer, stored for [`Linear::apply`]: `w` is `in × out` row-major, `b` has `out`
/// entries.
#[derive(Clone, Debug)]
pub struct Linear {
    pub inp: usize,
    pub out: usize,
    pub w: Vec<f32>,
    pub b: Vec<f32>,
}

/// Where a product's rows go, and what it does with what is already there.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Epilogue {
    /// `Y = X·Wᵀ` (the bias is added by the caller).
    NoBias,
    /// `Y = X·Wᵀ + b`.
    Bias,
    /// `Y = ReLU(X·Wᵀ + b)`.
    BiasRelu,
    /// `Y += X·Wᵀ + b` (a residual connection).
    AccumulateBias,
}

/// A strided row-major view: `rows` rows of `cols` used values, `stride` values apart.
#[derive(Clone, Copy, Debug)]
pub struct Rows {
    pub rows: usize,
    pub stride: usize,
}

impl Linear {
    /// Repacks PyTorch's `out × in` weight and its bias.
    pub fn from_torch(weight: &Tensor, bias: &Tensor) -> Linear {
        let (out, inp) = (weight.shape[0], weight.shape[1]);
        Linear::from_rows(&weight.data, &bias.data, out, inp)
    }

    /// From an `out × in` row-major slice.
    pub fn from_rows(weight: &[f32], bias: &[f32], out: usize, inp: usize) -> Linear {
        assert_eq!(weight.len(), out * inp, "weight is not out × in");
        assert_eq!(bias.len(), out, "bias does not match the weight's rows");
        let mut w = vec![0.0; inp * out];
        for o in 0..out {
            for i in 0..inp {
                w[i * out + o] = weight[o * inp + i];
            }
        }
        Linear {
            inp,
            out,
            w,
            b: bias.to_vec(),
        }
    }

    /// Stacks layers that read the same input side by side: one product computes all of them,
    /// outputs concatenated in order.
    pub fn concat(parts: &[Linear]) -> Linear {
        let inp = parts[0].inp;
        assert!(parts.iter().all(|p| p.inp == inp), "inputs differ");
        let out: usize = parts.iter().map(|p| p.out).sum();
        let mut w = vec![0.0; inp * out];
        let mut b = Vec::with_capacity(out);
        let mut col = 0;
        for p in parts {
            for i in 0..inp {
                w[i * out + col..i * out + col + p.out]
                    .copy_from_slice(&p.w[i * p.out..(i + 1) * p.out]);
            }
            b.extend_from_slice(&p.b);
            col += p.out;
        }
        Linear { inp, out, w, b }
    }

    /// `y[r] (op)= x[r] · Wᵀ + b` for `x.rows` rows. `x` holds rows of `inp` values `x.stride`
    /// apart, `y` rows of `out` values `y_stride` apart. With [`Team::Pair`] the helper core takes
    /// the right half of the columns; each output is computed the same way either way.
    pub fn apply(
        &self,
        x: &[f32],
        xr: Rows,
        y: &mut [f32],
        y_stride: usize,
        epi: Epilogue,
        team: Team,
    ) {
        let m = xr.rows;
        if m == 0 {
            return;
        }
        assert!(xr.stride >= self.inp && y_stride >= self.out);
        assert!(
            x.len() >= (m - 1) * xr.stride + self.inp,
            "input rows out of bounds"
        );
        assert!(
            y.len() >= (m - 1) * y_stride + self.out,
            "output rows out of bounds"
        );
        let y = OutPtr(y.as_mut_ptr());
        let p = Product {
            lin: self,
            x,
            xr,
            y_stride,
            epi,
        };
        match team {
            Team::Pair(pair) if self.out >= 2 * SPLIT_ALIGN => {
                let mid = (self.out / 2).div_ceil(SPLIT_ALIGN) * SPLIT_ALIGN;
                let theirs = || {
                    // SAFETY: rows and columns [mid, out) of y, disjoint from the caller's
                    // [0, mid); bounds checked above.
                    unsafe { p.columns(y, mid, self.out) }
                };
                // SAFETY: as above, columns [0, mid).
                pair.run(|| unsafe { p.columns(y, 0, mid) }, &theirs);
            }
            // SAFETY: all columns, bounds checked above.
            _ => unsafe { p.columns(y, 0, self.out) },
        }
    }
}

std::thread_local! {
    static IN_GEMM: std::cell::Cell<bool> = const { std::cell::Cell::new(false) };
}

/// Whether this thread is inside a `gemm` call. `gemm` allocates its packing buffers on every
/// call; `tests/native_alloc.rs` counts every other allocation of a steady call, which must be 0.
#[doc(hidden)]
pub fn in_gemm() -> bool {
    IN_GEMM.with(|c| c.get())
}

/// Who computes a product: the calling thread alone, or it and a [`Pair`] helper.
#[derive(Clone, Copy)]
pub enum Team<'a> {
    Alone,
    Pair(&'a Pair),
}

/// Column split points are multiples of this (a 64-byte cache line of f32), so the two cores
/// never write the same line of an output row.
const SPLIT_ALIGN: usize = 16;

/// The output's base pointer, shared by the two halves of a split product.
#[derive(Clone, Copy)]
struct OutPtr(*mut f32);
// SAFETY: the halves write disjoint columns (see `Linear::apply`).
unsafe impl Send for OutPtr {}
unsafe impl Sync for OutPtr {}

/// One product's operands.
struct Product<'a> {
    lin: &'a Linear,
    x: &'a [f32],
    xr: Rows,
    y_stride: usize,
    epi: Epilogue,
}

impl Product<'_> {
    /// Output columns `[c0, c1)` of every row.
    ///
    /// # Safety
    /// `y` points to `(rows − 1) · y_stride + out` values, and no other thread touches columns
    /// `[c0, c1)` of them meanwhile.
    unsafe fn columns(&self, y: OutPtr, c0: usize, c1: usize) {
        let (l, m) = (self.lin, self.xr.rows);
        if c0 >= c1 {
            return;
        }
        let accumulate = self.epi == Epilogue::AccumulateBias;
        IN_GEMM.with(|c| c.set(true));
        gemm::gemm(
            m,
            c1 - c0,
            l.inp,
            y.0.add(c0),
            1,
            self.y_stride as isize,
            accumulate,
            self.x.as_ptr(),
            1,
            self.xr.stride as isize,
            l.w.as_ptr().add(c0),
            1,
            l.out as isize,
            1.0,
            1.0,
            false,
            false,
            false,
            gemm::Parallelism::None,
        );
        IN_GEMM.with(|c| c.set(false));
        let b = &l.b[c0..c1];
        for r in 0..m {
            let row = std::slice::from_raw_parts_mut(y.0.add(r * self.y_stride + c0), c1 - c0);
            match self.epi {
                Epilogue::NoBias => {}
                Epilogue::Bias | Epilogue::AccumulateBias => {
                    row.iter_mut().zip(b).for_each(|(v, b)| *v += b)
                }
                Epilogue::BiasRelu => row
                    .iter_mut()
                    .zip(b)
                    .for_each(|(v, b)| *v = (*v + b).max(0.0)),
            }
        }
    }
}
