//! Spec step 3: input projection of the local history plus the linear time embedding.

use crate::weights::Weights;

/// X_i = W_in·l_i + b_in + w_t·τ_i + b_t with τ_i = i/(T_h−1); returns `t × d`.
pub fn tokens(local: &[[f64; 3]], w: &Weights) -> Vec<f64> {
    let (w_in, b_in) = (w.get("encoder.input.weight"), w.get("encoder.input.bias"));
    let (w_t, b_t) = (w.get("encoder.time.weight"), w.get("encoder.time.bias"));
    let d = b_in.data.len();
    let t = local.len();
    let mut x = vec![0.0; t * d];
    for (i, l) in local.iter().enumerate() {
        let tau = i as f64 / (t - 1) as f64;
        for c in 0..d {
            let wi = &w_in.data[c * 3..c * 3 + 3];
            x[i * d + c] = wi[0] as f64 * l[0]
                + wi[1] as f64 * l[1]
                + wi[2] as f64 * l[2]
                + b_in.data[c] as f64
                + w_t.data[c] as f64 * tau
                + b_t.data[c] as f64;
        }
    }
    x
}
