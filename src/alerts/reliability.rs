//! Whether the alerts' probabilities are probabilities: of every pair-update the probe listed
//! with probability p of a first loss within the look-ahead, how often the pair really was
//! inside the volume within it, bin by bin of p (a reliability table and its expected
//! calibration error, as for the mode probabilities in `crate::calibration`).

/// One bin of p.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize)]
pub struct Bin {
    pub lo: f64,
    pub hi: f64,
    pub count: usize,
    /// Mean p of the bin's pair-updates.
    pub mean_p: f64,
    /// The share of them followed by a loss within the look-ahead.
    pub rate: f64,
}

/// The reliability of one system's alert probabilities.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize)]
pub struct Reliability {
    pub look_ahead_s: f64,
    /// Judged pair-updates (those whose look-ahead the recording covers, or with a loss).
    pub samples: usize,
    /// Σ over bins of count/samples × |mean p − rate|; `None` without samples.
    pub ece: Option<f64>,
    pub bins: Vec<Bin>,
}

/// Bins of p.
pub const BINS: usize = 10;

impl Reliability {
    /// From (p, followed by a loss) of every judged pair-update.
    pub fn new(look_ahead_s: f64, outcomes: &[(f64, bool)]) -> Reliability {
        let mut sums = [(0usize, 0.0f64, 0usize); BINS];
        for &(p, hit) in outcomes {
            let b = ((p.clamp(0.0, 1.0) * BINS as f64) as usize).min(BINS - 1);
            sums[b].0 += 1;
            sums[b].1 += p;
            sums[b].2 += usize::from(hit);
        }
        let samples = outcomes.len();
        let bins: Vec<Bin> = sums
            .iter()
            .enumerate()
            .map(|(b, &(count, sum_p, hits))| Bin {
                lo: b as f64 / BINS as f64,
                hi: (b + 1) as f64 / BINS as f64,
                count,
                mean_p: if count > 0 { sum_p / count as f64 } else { 0.0 },
                rate: if count > 0 {
                    hits as f64 / count as f64
                } else {
                    0.0
                },
            })
            .collect();
        let ece = (samples > 0).then(|| {
            bins.iter()
                .map(|b| b.count as f64 / samples as f64 * (b.mean_p - b.rate).abs())
                .sum()
        });
        Reliability {
            look_ahead_s,
            samples,
            ece,
            bins,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_calibrated_forecaster_has_a_small_ece_and_an_overconfident_one_a_large_one() {
        let mut rng = crate::rng::Rng::new(11);
        let fair: Vec<(f64, bool)> = (0..20_000)
            .map(|_| {
                let p = rng.uniform();
                (p, rng.uniform() < p)
            })
            .collect();
        let r = Reliability::new(60.0, &fair);
        assert_eq!(r.samples, 20_000);
        assert_eq!(r.bins.iter().map(|b| b.count).sum::<usize>(), 20_000);
        assert!(r.ece.unwrap() < 0.02, "{r:?}");
        // Says 0.9 where a loss follows one time in ten.
        let bold: Vec<(f64, bool)> = (0..1000).map(|k| (0.9, k % 10 == 0)).collect();
        let r = Reliability::new(60.0, &bold);
        assert!((r.ece.unwrap() - 0.8).abs() < 1e-9, "{r:?}");
        assert_eq!(r.bins[9].count, 1000);
        assert_eq!(Reliability::new(60.0, &[]).ece, None);
    }
}
