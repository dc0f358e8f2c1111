//! minADE_K and minFDE_K in km (3D Euclidean distance), under two protocols.
//!
//! For aircraft a, mode k and step j let d_akj = ‖F_akj − Y_aj‖₂, ADE_ak = mean_j d_akj and
//! FDE_ak = d_ak,T−1.
//!
//! - **Agent** (default): minADE = mean over aircraft of min_k ADE_ak; minFDE = mean over aircraft
//!   of min_k FDE_ak (the two minima are taken independently). Per-step errors d_ak*j use
//!   k* = argmin_k ADE_ak.
//! - **Scene** (TrajAirNet's): per window w, k*_w = argmin_k mean_{a∈w} ADE_ak; the window's ADE
//!   and FDE are the means over its aircraft of ADE_ak*_w and FDE_ak*_w; minADE and minFDE are
//!   the means over windows. Per-step errors are averaged the same way.
//!
//! ```
//! use ascent::metrics::{Metrics, Protocol};
//! let mut m = Metrics::new(Protocol::Agent, 1, 1);
//! m.add_window(&[[3.0, 4.0, 0.0]], &[[0.0, 0.0, 0.0]]);
//! assert_eq!(m.summary().min_ade_km, 5.0);
//! ```

use serde::Serialize;

/// How the best of K modes is chosen.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[cfg_attr(not(target_arch = "wasm32"), derive(clap::ValueEnum))]
#[serde(rename_all = "lowercase")]
pub enum Protocol {
    /// Best mode per aircraft, independently for ADE and FDE.
    Agent,
    /// One mode index per window (scene), by the lowest scene-averaged ADE.
    Scene,
}

/// d_amj = ‖F_amj − Y_aj‖₂, flat as `[a][m][j]`, for `truth` of `n × t` points and `pred` of
/// `n × k × t` (the layout of [`crate::Predictions::positions`]).
pub fn distances<T: Copy + Into<f64>>(
    truth: &[[f64; 3]],
    pred: &[[T; 3]],
    k: usize,
    t: usize,
) -> Vec<f64> {
    let n = truth.len() / t;
    assert_eq!(
        pred.len(),
        n * k * t,
        "prediction shape does not match truth"
    );
    let mut d = vec![0.0; n * k * t];
    for a in 0..n {
        for m in 0..k {
            for j in 0..t {
                let p = pred[(a * k + m) * t + j];
                let y = truth[a * t + j];
                let dx = p[0].into() - y[0];
                let dy = p[1].into() - y[1];
                let dz = p[2].into() - y[2];
                d[(a * k + m) * t + j] = (dx * dx + dy * dy + dz * dz).sqrt();
            }
        }
    }
    d
}

/// The `n` most probable of each aircraft's `k` modes, most probable first (ties: the lower mode
/// index), as `aircraft × n × t` points: what a K-mode forecast scores as a K = n one
/// (`ascent eval --top-k`), so a K = 20 model and a K = 5 one are compared on five modes each.
/// `positions` is `aircraft × k × t` and `probabilities` `aircraft × k` (the layout of
/// [`crate::Predictions`]); `n` must be 1 to `k`.
pub fn most_probable<T: Copy>(
    positions: &[[T; 3]],
    probabilities: &[f32],
    k: usize,
    t: usize,
    n: usize,
) -> Vec<[T; 3]> {
    assert!((1..=k).contains(&n), "top {n} of {k} modes");
    let aircraft = probabilities.len() / k;
    assert_eq!(
        positions.len(),
        aircraft * k * t,
        "positions do not match probabilities"
    );
    let mut out = Vec::with_capacity(aircraft * n * t);
    let mut order: Vec<usize> = Vec::with_capacity(k);
    for a in 0..aircraft {
        let p = &probabilities[a * k..(a + 1) * k];
        order.clear();
        order.extend(0..k);
        // Stable: equal probabilities keep the lower index first.
        order.sort_by(|&x, &y| p[y].total_cmp(&p[x]));
        for &m in &order[..n] {
            out.extend_from_slice(&positions[(a * k + m) * t..(a * k + m + 1) * t]);
        }
    }
    out
}

/// Running sums of the errors.
#[derive(Clone, Debug)]
pub struct Metrics {
    protocol: Protocol,
    k: usize,
    fut_len: usize,
    ade_sum: f64,
    fde_sum: f64,
    step_sum: Vec<f64>,
    /// Units averaged over: aircraft (agent protocol) or windows (scene protocol).
    count: usize,
    windows: usize,
    aircraft: usize,
}

/// The averaged errors.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Summary {
    pub min_ade_km: f64,
    pub min_fde_km: f64,
    pub per_step_km: Vec<f64>,
    pub windows: usize,
    pub aircraft: usize,
}

impl Metrics {
    /// Empty sums for `k` modes of `fut_len` steps.
    pub fn new(protocol: Protocol, k: usize, fut_len: usize) -> Self {
        Metrics {
            protocol,
            k,
            fut_len,
            ade_sum: 0.0,
            fde_sum: 0.0,
            step_sum: vec![0.0; fut_len],
            count: 0,
            windows: 0,
            aircraft: 0,
        }
    }

    /// How the windows are averaged.
    pub fn protocol(&self) -> Protocol {
        self.protocol
    }

    /// Adds one window: `truth` is `aircraft × fut_len` points, `pred` `aircraft × k × fut_len`
    /// (the layout of [`crate::Predictions::positions`]).
    pub fn add_window<T: Copy + Into<f64>>(&mut self, truth: &[[f64; 3]], pred: &[[T; 3]]) {
        let (k, t) = (self.k, self.fut_len);
        let d = distances(truth, pred, k, t);
        let n = truth.len() / t;
        if n == 0 {
            return;
        }
        let ade = |a: usize, m: usize| {
            d[(a * k + m) * t..(a * k + m + 1) * t].iter().sum::<f64>() / t as f64
        };
        let fde = |a: usize, m: usize| d[(a * k + m) * t + t - 1];
        let argmin =
            |f: &dyn Fn(usize) -> f64| (0..k).min_by(|&x, &y| f(x).total_cmp(&f(y))).unwrap_or(0);
        match self.protocol {
            Protocol::Agent => {
                for a in 0..n {
                    let best = argmin(&|m| ade(a, m));
                    self.ade_sum += ade(a, best);
                    self.fde_sum += (0..k).map(|m| fde(a, m)).fold(f64::INFINITY, f64::min);
                    for j in 0..t {
                        self.step_sum[j] += d[(a * k + best) * t + j];
                    }
                }
                self.count += n;
            }
            Protocol::Scene => {
                let best = argmin(&|m| (0..n).map(|a| ade(a, m)).sum::<f64>());
                let nf = n as f64;
                self.ade_sum += (0..n).map(|a| ade(a, best)).sum::<f64>() / nf;
                self.fde_sum += (0..n).map(|a| fde(a, best)).sum::<f64>() / nf;
                for j in 0..t {
                    self.step_sum[j] += (0..n).map(|a| d[(a * k + best) * t + j]).sum::<f64>() / nf;
                }
                self.count += 1;
            }
        }
        self.windows += 1;
        self.aircraft += n;
    }

    /// The averages so far (zeros before any window).
    pub fn summary(&self) -> Summary {
        let c = self.count.max(1) as f64;
        Summary {
            min_ade_km: self.ade_sum / c,
            min_fde_km: self.fde_sum / c,
            per_step_km: self.step_sum.iter().map(|s| s / c).collect(),
            windows: self.windows,
            aircraft: self.aircraft,
        }
    }
}
