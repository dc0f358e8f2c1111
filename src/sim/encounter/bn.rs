//! Sampling a network's variables from its counts (MATLAB's `bn_sample` and `select_random`):
//! in topological order, each variable's bin is drawn from the column of its table that its
//! parents' bins pick, with probability
//!
//! ```text
//! P(bin b | parents) = (N[b, j] + α) / Σ_b' (N[b', j] + α)
//! ```
//!
//! where `α` is the Dirichlet prior ([`Prior`]). Variables may be preset (MATLAB's `start`):
//! a preset variable keeps its bin, and may only be preset when its parents are too.

use super::network::{Network, Table};
use crate::error::{Error, Result};
use crate::rng::Rng;

/// The Dirichlet prior added to every count (MATLAB's `bn_dirichlet_prior`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Prior {
    /// The same pseudo-count everywhere; `Constant(0.0)` is what `UncorEncounterModel` samples
    /// with (its `prior` property's default): the counts alone.
    Constant(f64),
    /// The BDeu-style `1 / (r·q)` per cell (`'dbe'`).
    Dbe,
}

impl Prior {
    /// The pseudo-count of every cell of `table`.
    pub fn alpha(self, table: &Table) -> f64 {
        match self {
            Prior::Constant(a) => a,
            Prior::Dbe => 1.0 / table.counts.len() as f64,
        }
    }
}

/// A bin drawn with probability `(counts[b] + alpha) / Σ`, or `None` when every weight is 0 (a
/// parent configuration the training data never saw, without a prior).
pub fn draw(counts: &[f64], alpha: f64, rng: &mut Rng) -> Option<usize> {
    let total: f64 = counts.iter().map(|c| c + alpha).sum();
    if !(total > 0.0 && total.is_finite()) {
        return None;
    }
    let u = rng.uniform() * total;
    let mut acc = 0.0;
    for (b, c) in counts.iter().enumerate() {
        acc += c + alpha;
        // `>`, not MATLAB's `>=`: a bin of weight 0 is never drawn, even for u = 0.
        if acc > u {
            return Some(b);
        }
    }
    // Rounding left u at the very top: the last bin with weight.
    counts.iter().rposition(|c| c + alpha > 0.0)
}

/// Presets of a network's variables, checked: every preset's parents are preset too and every
/// bin exists.
#[derive(Clone, Debug, PartialEq)]
pub struct Start {
    bins: Vec<Option<usize>>,
}

impl Start {
    /// No presets.
    pub fn none(net: &Network) -> Start {
        Start {
            bins: vec![None; net.labels.len()],
        }
    }

    /// These presets with variable `v` set to `bin`.
    pub fn with(mut self, net: &Network, v: usize, bin: usize) -> Result<Start> {
        if bin >= net.bins[v] {
            return Err(Error::Config(format!(
                "`{}` has {} bins; bin {} does not exist",
                net.labels[v],
                net.bins[v],
                bin + 1
            )));
        }
        if let Some(&p) = net.parents[v].iter().find(|&&p| self.bins[p].is_none()) {
            return Err(Error::Config(format!(
                "`{}` can only be preset with its parent `{}`",
                net.labels[v], net.labels[p]
            )));
        }
        self.bins[v] = Some(bin);
        Ok(self)
    }

    /// Whether every parent of `v` is preset (so that `v` may be).
    pub fn can_set(&self, net: &Network, v: usize) -> bool {
        net.parents[v].iter().all(|&p| self.bins[p].is_some())
    }

    /// The preset of variable `v`.
    pub fn get(&self, v: usize) -> Option<usize> {
        self.bins[v]
    }
}

/// Samples every variable of `net` (which must have a table for each that is not preset) into
/// `x`, one bin per variable. A column with no weight at all draws uniformly (the limit of a
/// symmetric Dirichlet prior as it goes to 0); returns how many draws did so.
pub fn sample(net: &Network, start: &Start, prior: Prior, rng: &mut Rng, x: &mut [usize]) -> usize {
    let mut empty = 0;
    for &v in &net.order {
        if let Some(b) = start.get(v) {
            x[v] = b;
            continue;
        }
        let Some(table) = &net.tables[v] else {
            continue;
        };
        let col = table.column(net.column(v, x));
        x[v] = draw(col, prior.alpha(table), rng).unwrap_or_else(|| {
            empty += 1;
            rng.below(table.bins)
        });
    }
    empty
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::encounter::network::topological_order;

    #[test]
    fn draws_follow_the_counts_and_never_pick_an_empty_bin() {
        let seed = 11;
        let mut rng = Rng::new(seed);
        let counts = [0.0, 3.0, 0.0, 1.0];
        let mut n = [0usize; 4];
        for _ in 0..40_000 {
            n[draw(&counts, 0.0, &mut rng).unwrap()] += 1;
        }
        assert_eq!((n[0], n[2]), (0, 0), "seed {seed}");
        let p1 = n[1] as f64 / 40_000.0;
        // 5 standard errors of a binomial share at p = 0.75.
        assert!(
            (p1 - 0.75).abs() < 5.0 * (0.75f64 * 0.25 / 40_000.0).sqrt(),
            "{p1}"
        );
        assert_eq!(draw(&[0.0, 0.0], 0.0, &mut rng), None);
        // A prior gives every bin a chance.
        assert!((0..1000).any(|_| draw(&counts, 1.0, &mut rng) == Some(0)));
    }

    #[test]
    fn presets_need_their_parents_and_are_kept() {
        let parents = vec![vec![], vec![0]];
        let net = Network {
            labels: vec!["a".into(), "b".into()],
            bins: vec![2, 3],
            order: topological_order(&parents).unwrap(),
            parents,
            tables: vec![
                Some(Table {
                    bins: 2,
                    counts: vec![1.0, 1.0],
                }),
                Some(Table {
                    bins: 3,
                    counts: vec![1.0, 0.0, 0.0, 0.0, 0.0, 1.0],
                }),
            ],
        };
        assert!(Start::none(&net).with(&net, 1, 0).is_err());
        assert!(Start::none(&net).with(&net, 0, 2).is_err());
        let start = Start::none(&net).with(&net, 0, 1).unwrap();
        let mut rng = Rng::new(3);
        let mut x = [0; 2];
        for _ in 0..100 {
            assert_eq!(
                sample(&net, &start, Prior::Constant(0.0), &mut rng, &mut x),
                0
            );
            // b's column for a = 1 holds only bin 2.
            assert_eq!(x, [1, 2]);
        }
    }
}
