//! Order statistics of latency samples. Percentiles interpolate linearly between the two nearest
//! ranks (numpy's default), so the peers' script computes the same numbers from its samples.

/// The `q`-th percentile (0 ≤ q ≤ 100) of `samples`, interpolating between ranks; `NaN` when
/// there are no samples.
///
/// ```
/// use ascent::bench::percentile;
/// assert_eq!(percentile(&[4.0, 1.0, 3.0, 2.0], 50.0), 2.5);
/// ```
pub fn percentile(samples: &[f64], q: f64) -> f64 {
    if samples.is_empty() {
        return f64::NAN;
    }
    let mut s = samples.to_vec();
    s.sort_by(f64::total_cmp);
    let pos = q.clamp(0.0, 100.0) / 100.0 * (s.len() - 1) as f64;
    let lo = pos.floor() as usize;
    let hi = pos.ceil() as usize;
    s[lo] + (s[hi] - s[lo]) * (pos - lo as f64)
}

/// What one batch size measured.
#[derive(Clone, Debug, PartialEq)]
pub struct Summary {
    pub batch: usize,
    pub reps: usize,
    /// The fastest call: on a shared machine, the least disturbed one.
    pub min_ms: f64,
    pub median_ms: f64,
    pub p90_ms: f64,
}

impl Summary {
    /// Summarizes the per-call latencies `samples_ms` of batches of `batch` aircraft.
    pub fn new(batch: usize, samples_ms: &[f64]) -> Self {
        Summary {
            batch,
            reps: samples_ms.len(),
            min_ms: percentile(samples_ms, 0.0),
            median_ms: percentile(samples_ms, 50.0),
            p90_ms: percentile(samples_ms, 90.0),
        }
    }

    /// Aircraft forecast per second at the median latency.
    pub fn aircraft_per_s(&self) -> f64 {
        self.batch as f64 / (self.median_ms / 1e3)
    }

    /// Achieved GFLOP/s at the median latency, for a model of `flops_per_aircraft`.
    pub fn gflops(&self, flops_per_aircraft: u64) -> f64 {
        (flops_per_aircraft as f64 * self.batch as f64) / (self.median_ms / 1e3) / 1e9
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn percentile_interpolates_like_numpy() {
        // np.percentile([1..10], 90) == 9.1; np.percentile([5], q) == 5.
        let v: Vec<f64> = (1..=10).map(f64::from).collect();
        assert!((percentile(&v, 90.0) - 9.1).abs() < 1e-12);
        assert_eq!(percentile(&v, 50.0), 5.5);
        assert_eq!(percentile(&v, 0.0), 1.0);
        assert_eq!(percentile(&v, 100.0), 10.0);
        assert_eq!(percentile(&[5.0], 90.0), 5.0);
        assert!(percentile(&[], 50.0).is_nan());
    }

    #[test]
    fn percentile_ignores_input_order() {
        assert_eq!(percentile(&[3.0, 1.0, 2.0], 50.0), 2.0);
        assert_eq!(percentile(&[3.0, 1.0, 2.0], 90.0), 2.8);
    }

    #[test]
    fn throughput_and_gflops_follow_the_median() {
        let s = Summary::new(1024, &[100.0, 100.0, 200.0]);
        assert_eq!(s.reps, 3);
        assert_eq!(s.median_ms, 100.0);
        assert_eq!(s.min_ms, 100.0);
        assert!((s.aircraft_per_s() - 10_240.0).abs() < 1e-9);
        // 10 MFLOP per aircraft × 1024 aircraft in 0.1 s = 102.4 GFLOP/s.
        assert!((s.gflops(10_000_000) - 102.4).abs() < 1e-9);
    }
}
