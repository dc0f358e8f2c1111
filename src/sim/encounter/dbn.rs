//! Sampling the transition network second by second (MATLAB's `dbn_sample`): each second every
//! `(t+1)` variable is drawn, in topological order, from the column its parents pick (the static
//! variables, the `(t)` values and any `(t+1)` already drawn), then becomes the `(t)` value of
//! the next second.
//!
//! The parents are read anew each second, as `dbn_sample` did up to release 1.3.0 and still does
//! when one dynamic variable depends on another. Since 1.4.0 its other branch computes each
//! column once, from the initial state, and keeps it for the whole track; that makes every
//! second an independent draw given the initial state, not a Markov chain, so it is not followed.
//!
//! A column with no counts (a state the training data never reached) keeps the variable in its
//! bin: the prior MIT LL's `setTransitionPriors` puts on not transitioning, which the terminal
//! model's trajectory sampling uses. [`Run::held`] counts such draws.

use super::bn::{draw, Prior};
use super::model::Transition;
use crate::rng::Rng;

/// The bins of the initial variables, second by second.
#[derive(Clone, Debug, PartialEq)]
pub struct Run {
    /// Variables per second.
    pub n: usize,
    /// `seconds × n` bins, second 0 first (the initial state).
    pub bins: Vec<usize>,
    /// Draws from a column without counts, which kept their bin.
    pub held: usize,
}

impl Run {
    /// Variable `v`'s bins over time.
    pub fn series(&self, v: usize) -> Vec<usize> {
        self.bins.iter().skip(v).step_by(self.n).copied().collect()
    }
}

/// `seconds` seconds (at least 1) of the initial variables' bins from `x0`.
pub fn run(t: &Transition, x0: &[usize], seconds: usize, prior: Prior, rng: &mut Rng) -> Run {
    let net = &t.network;
    let n = t.next.len();
    let mut prev = vec![0; net.labels.len()];
    let mut x = vec![0; net.labels.len()];
    x[..n].copy_from_slice(x0);
    for (i, next) in t.next.iter().enumerate() {
        if let Some(j) = *next {
            prev[j] = i;
            x[j] = x0[i];
        }
    }
    let mut bins = Vec::with_capacity(seconds.max(1) * n);
    bins.extend_from_slice(x0);
    let mut held = 0;
    for _ in 1..seconds {
        for &v in &net.order {
            let Some(table) = &net.tables[v] else {
                continue;
            };
            let col = table.column(net.column(v, &x));
            x[v] = draw(col, prior.alpha(table), rng).unwrap_or_else(|| {
                held += 1;
                x[prev[v]]
            });
        }
        for (i, next) in t.next.iter().enumerate() {
            if let Some(j) = *next {
                x[i] = x[j];
            }
        }
        bins.extend_from_slice(&x[..n]);
    }
    Run { n, bins, held }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::encounter::network::{topological_order, Network, Table};

    /// One dynamic variable d(t) with 2 bins; d(t+1) given d(t): from bin 0 always to 1, from
    /// bin 1 never counted (an empty column).
    fn flip() -> Transition {
        let parents = vec![vec![], vec![0]];
        Transition {
            network: Network {
                labels: vec!["d(t)".into(), "d(t+1)".into()],
                bins: vec![2, 2],
                order: topological_order(&parents).unwrap(),
                parents,
                tables: vec![
                    None,
                    Some(Table {
                        bins: 2,
                        counts: vec![0.0, 5.0, 0.0, 0.0],
                    }),
                ],
            },
            next: vec![Some(1)],
        }
    }

    #[test]
    fn the_chain_reads_its_current_state_and_holds_on_an_empty_column() {
        let mut rng = Rng::new(1);
        let r = run(&flip(), &[0], 5, Prior::Constant(0.0), &mut rng);
        // 0 → 1 by the counts, then the empty column of bin 1 holds it.
        assert_eq!(r.series(0), vec![0, 1, 1, 1, 1]);
        assert_eq!(r.held, 3);
        assert_eq!(
            run(&flip(), &[1], 1, Prior::Constant(0.0), &mut rng).bins,
            vec![1]
        );
    }
}
