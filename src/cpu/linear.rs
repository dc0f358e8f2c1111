//! A linear layer, y = x·Wᵀ + b with optional ReLU, W in PyTorch layout (out × in).

use crate::weights::Tensor;

/// `x` is `rows × in` row-major; returns `rows × out`.
pub fn linear(x: &[f64], rows: usize, w: &Tensor, b: &Tensor, relu: bool) -> Vec<f64> {
    let (out, inp) = (w.shape[0], w.shape[1]);
    assert_eq!(x.len(), rows * inp, "linear: input is not rows × in");
    let mut y = vec![0.0; rows * out];
    for r in 0..rows {
        let xr = &x[r * inp..(r + 1) * inp];
        for o in 0..out {
            let wr = &w.data[o * inp..(o + 1) * inp];
            let mut acc = b.data[o] as f64;
            for i in 0..inp {
                acc += xr[i] * wr[i] as f64;
            }
            y[r * out + o] = if relu { acc.max(0.0) } else { acc };
        }
    }
    y
}
