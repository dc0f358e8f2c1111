//! What a bin means: the `# boundaries` of a model file turn a sampled bin back into a value.
//!
//! A variable with boundaries `e_0 < e_1 < … < e_r` has `r` bins, bin `k` (from 0) being
//! `[e_k, e_{k+1})`; a sampled bin becomes a value drawn uniformly in it, except the bin that
//! straddles zero (`e_k < 0 < e_{k+1}`, as in a vertical rate's `[-250, 250)` ft/min), which means
//! "none" and becomes exactly 0 (MATLAB's `dediscretize` with the `zero_bins` that `em_read`
//! finds). A variable written `*` is categorical (a geographic domain, an airspace class, an
//! intent): its value is its bin's number counted from 1, as the model's documentation numbers
//! the categories.

use crate::rng::Rng;

/// The values of one variable's bins.
#[derive(Clone, Debug, PartialEq)]
pub enum Values {
    /// Categories numbered from 1.
    Categorical,
    /// Intervals between increasing finite edges; `zero_bin` is the bin straddling 0, if any.
    Intervals {
        edges: Vec<f64>,
        zero_bin: Option<usize>,
    },
}

impl Values {
    /// Intervals with `edges` (at least two, increasing: the parser checks).
    pub fn intervals(edges: Vec<f64>) -> Values {
        let zero_bin = edges.windows(2).position(|w| w[0] < 0.0 && w[1] > 0.0);
        Values::Intervals { edges, zero_bin }
    }

    /// A value of bin `bin`, drawn from `rng` where it is an interval (and not the zero bin).
    pub fn value(&self, bin: usize, rng: &mut Rng) -> f64 {
        match self {
            Values::Categorical => (bin + 1) as f64,
            Values::Intervals { zero_bin, .. } if *zero_bin == Some(bin) => 0.0,
            Values::Intervals { edges, .. } => rng.range(edges[bin], edges[bin + 1]),
        }
    }

    /// The lowest and highest value any bin can give (`None` for categories).
    pub fn range(&self) -> Option<(f64, f64)> {
        match self {
            Values::Categorical => None,
            Values::Intervals { edges, .. } => Some((edges[0], edges[edges.len() - 1])),
        }
    }

    /// The upper edge of bin `bin` (`None` for categories).
    pub fn upper_edge(&self, bin: usize) -> Option<f64> {
        match self {
            Values::Categorical => None,
            Values::Intervals { edges, .. } => edges.get(bin + 1).copied(),
        }
    }
}

/// One variable's values second by second, from its bins second by second: a new value where
/// the bin changes; where it stays, the value stays too, except that with probability `rate`
/// each second a new value is drawn within the same bin (the model's `# resample_rates`, MATLAB's
/// `resample_events`: the rate at which a value moves within its bin in the training tracks).
pub fn over_time(values: &Values, bins: &[usize], rate: f64, rng: &mut Rng) -> Vec<f64> {
    let mut out = Vec::with_capacity(bins.len());
    for (k, &b) in bins.iter().enumerate() {
        let v = match out.last() {
            Some(&last) if bins[k - 1] == b && !rng.chance(rate) => last,
            _ => values.value(b, rng),
        };
        out.push(v);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_bin_straddling_zero_is_zero_and_others_uniform_within() {
        let v = Values::intervals(vec![-2000.0, -1250.0, -250.0, 250.0, 1250.0, 2000.0]);
        assert_eq!(
            v,
            Values::Intervals {
                edges: vec![-2000.0, -1250.0, -250.0, 250.0, 1250.0, 2000.0],
                zero_bin: Some(2)
            }
        );
        let mut rng = Rng::new(5);
        for _ in 0..1000 {
            assert_eq!(v.value(2, &mut rng), 0.0);
            let x = v.value(3, &mut rng);
            assert!((250.0..1250.0).contains(&x), "{x}");
        }
        // An edge at 0 is not a zero bin: speeds 0-30 kt are speeds.
        assert_eq!(
            Values::intervals(vec![0.0, 30.0, 60.0]),
            Values::Intervals {
                edges: vec![0.0, 30.0, 60.0],
                zero_bin: None
            }
        );
        assert_eq!(Values::Categorical.value(3, &mut rng), 4.0);
    }

    #[test]
    fn a_value_holds_in_its_bin_unless_resampled() {
        let v = Values::intervals(vec![0.0, 1.0, 2.0]);
        let mut rng = Rng::new(9);
        let bins = [0, 0, 0, 1, 1, 1];
        let held = over_time(&v, &bins, 0.0, &mut rng);
        assert_eq!(held[0], held[1]);
        assert_eq!(held[1], held[2]);
        assert!((1.0..2.0).contains(&held[3]) && held[3] == held[5]);
        let moving = over_time(&v, &bins, 1.0, &mut rng);
        assert!(moving[0] != moving[1] && moving[1] != moving[2]);
    }
}
