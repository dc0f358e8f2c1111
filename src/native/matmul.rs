//! Row-major f32 matrix products `Y = X · Wᵀ (+ b)` through the `gemm` crate, with weights
//! repacked once at load from PyTorch's `out × in` layout to `in × out` (the layout in which `gemm`
//! reads its right-hand side fastest at the small row counts of this model: BENCHMARKS.md).
//!
//! Every product runs single-threaded inside one worker: the engine parallelizes over chunks of
//! aircraft instead, so a worker's activations stay in its own cache and no product waits for
//! another thread.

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
    /// apart, `y` rows of `out` values `y_stride` apart.
    ///
    /// Single-threaded: splitting one product of a one-aircraft batch over two cores with
    /// `gemm`'s own threads made B = 1 slower (0.27 vs 0.17 ms, BENCHMARKS.md).
    pub fn apply(&self, x: &[f32], xr: Rows, y: &mut [f32], y_stride: usize, epi: Epilogue) {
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
        let read_dst = epi == Epilogue::AccumulateBias;
        // SAFETY: the asserts above keep every row the product reads or writes inside `x`, `y`
        // and `self.w` (in × out, checked at construction); `y` does not alias `x` (&mut).
        unsafe {
            gemm::gemm(
                m,
                self.out,
                self.inp,
                y.as_mut_ptr(),
                1,
                y_stride as isize,
                read_dst,
                x.as_ptr(),
                1,
                xr.stride as isize,
                self.w.as_ptr(),
                1,
                self.out as isize,
                1.0,
                1.0,
                false,
                false,
                false,
                gemm::Parallelism::None,
            );
        }
        for r in 0..m {
            let row = &mut y[r * y_stride..r * y_stride + self.out];
            match epi {
                Epilogue::NoBias => {}
                Epilogue::Bias | Epilogue::AccumulateBias => {
                    row.iter_mut().zip(&self.b).for_each(|(v, b)| *v += b)
                }
                Epilogue::BiasRelu => row
                    .iter_mut()
                    .zip(&self.b)
                    .for_each(|(v, b)| *v = (*v + b).max(0.0)),
            }
        }
    }
}
