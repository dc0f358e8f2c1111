//! The constant-velocity baseline: the velocity of the last history step, extrapolated. One
//! trajectory (K = 1) per aircraft, in the [`Predictions`] layout so that it is scored like the
//! model.
//!
//! F_j = p + (j + 1)·Δt_f · (H_{T−1} − H_{T−2}) / Δt_h

use crate::forecast::{History, Predictions};

/// Constant-velocity forecasts of `fut_len` steps `fut_dt_s` apart from histories sampled every
/// `hist_dt_s`. A history of fewer than two points stands still.
pub fn constant_velocity(
    histories: &[History],
    hist_dt_s: f64,
    fut_len: usize,
    fut_dt_s: f64,
) -> Predictions {
    let mut positions = Vec::with_capacity(histories.len() * fut_len);
    for h in histories {
        let n = h.points.len();
        let p = h.points.last().copied().unwrap_or([0.0; 3]).map(f64::from);
        let v = if n >= 2 {
            let q = h.points[n - 2].map(f64::from);
            [0, 1, 2].map(|c| (p[c] - q[c]) / hist_dt_s)
        } else {
            [0.0; 3]
        };
        for j in 0..fut_len {
            let t = (j + 1) as f64 * fut_dt_s;
            positions.push([0, 1, 2].map(|c| (p[c] + v[c] * t) as f32));
        }
    }
    Predictions {
        modes: 1,
        fut_len,
        fut_dt_s,
        positions,
        probabilities: vec![1.0; histories.len()],
    }
}
