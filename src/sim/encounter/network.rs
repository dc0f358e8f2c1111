//! A discrete Bayesian network as the encounter-model files hold it: variables with a number of
//! bins each, a directed acyclic graph of parents, and for every sampled variable a table of
//! counts, one column per configuration of its parents.
//!
//! Table layout (the files' own, column-major): the counts of variable `i` with `r_i` bins and
//! parents `p_1 < p_2 < … < p_m` form an `r_i × q_i` matrix, `q_i = r_{p_1} ⋯ r_{p_m}`, stored
//! column after column, so the count of bin `b` under parent bins `(x_1, …, x_m)` (all from 0) is
//! at `j·r_i + b` with
//!
//! ```text
//! j = x_1 + r_{p_1}·(x_2 + r_{p_2}·(x_3 + …))      (the first parent varies fastest)
//! ```

/// The counts of one variable: `bins` rows, one column per parent configuration.
#[derive(Clone, Debug, PartialEq)]
pub struct Table {
    pub bins: usize,
    /// Column-major, `columns × bins` values, each finite and at least 0.
    pub counts: Vec<f64>,
}

impl Table {
    /// How many parent configurations the table has.
    pub fn columns(&self) -> usize {
        self.counts.len() / self.bins
    }

    /// The counts of column `j`.
    pub fn column(&self, j: usize) -> &[f64] {
        &self.counts[j * self.bins..(j + 1) * self.bins]
    }
}

/// A network whose tables, parents and bins agree (the parser checks them).
#[derive(Clone, Debug, PartialEq)]
pub struct Network {
    /// Variable names as the file writes them, without the quotes (`\dot h(t+1)`).
    pub labels: Vec<String>,
    /// Bins of each variable (`r`).
    pub bins: Vec<usize>,
    /// Parents of each variable, in increasing index order.
    pub parents: Vec<Vec<usize>>,
    /// The counts of each variable sampled in this network (`None`: given, not sampled: the
    /// initial-network variables of a transition network).
    pub tables: Vec<Option<Table>>,
    /// A topological order: every variable after its parents, ties by index (the order
    /// MATLAB's `toposort(…, 'Order', 'stable')` gives `bn_sort`).
    pub order: Vec<usize>,
}

impl Network {
    /// The column of variable `v`'s table for the parent bins in `x` (one bin per variable of the
    /// network, from 0).
    pub fn column(&self, v: usize, x: &[usize]) -> usize {
        let mut j = 0;
        let mut stride = 1;
        for &p in &self.parents[v] {
            j += x[p] * stride;
            stride *= self.bins[p];
        }
        j
    }

    /// The bins of variable `v`'s parents in column `j` (the inverse of [`Network::column`]),
    /// written into `x` at the parents' indices.
    pub fn parent_bins(&self, v: usize, mut j: usize, x: &mut [usize]) {
        for &p in &self.parents[v] {
            x[p] = j % self.bins[p];
            j /= self.bins[p];
        }
    }

    /// The index of the variable labelled `label`.
    pub fn index(&self, label: &str) -> Option<usize> {
        self.labels.iter().position(|l| l == label)
    }
}

/// A topological order of the graph whose parents are `parents` (Kahn's algorithm, the smallest
/// ready index first), or `None` when it has a cycle.
pub fn topological_order(parents: &[Vec<usize>]) -> Option<Vec<usize>> {
    let n = parents.len();
    let mut missing: Vec<usize> = parents.iter().map(Vec::len).collect();
    let mut children = vec![Vec::new(); n];
    for (v, ps) in parents.iter().enumerate() {
        for &p in ps {
            children[p].push(v);
        }
    }
    let mut ready = std::collections::BTreeSet::new();
    ready.extend((0..n).filter(|&v| missing[v] == 0));
    let mut order = Vec::with_capacity(n);
    while let Some(v) = ready.pop_first() {
        order.push(v);
        for &c in &children[v] {
            missing[c] -= 1;
            if missing[c] == 0 {
                ready.insert(c);
            }
        }
    }
    (order.len() == n).then_some(order)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn net(bins: Vec<usize>, parents: Vec<Vec<usize>>) -> Network {
        let order = topological_order(&parents).unwrap();
        Network {
            labels: (0..bins.len()).map(|i| format!("x{i}")).collect(),
            tables: vec![None; bins.len()],
            bins,
            parents,
            order,
        }
    }

    #[test]
    fn column_puts_the_first_parent_fastest_and_inverts() {
        // x2 has parents x0 (3 bins) and x1 (4 bins): j = x0 + 3·x1.
        let n = net(vec![3, 4, 2], vec![vec![], vec![], vec![0, 1]]);
        assert_eq!(n.column(2, &[2, 0, 0]), 2);
        assert_eq!(n.column(2, &[0, 1, 0]), 3);
        assert_eq!(n.column(2, &[2, 3, 0]), 11);
        let mut x = [0; 3];
        for j in 0..12 {
            n.parent_bins(2, j, &mut x);
            assert_eq!(n.column(2, &x), j);
        }
    }

    #[test]
    fn order_is_topological_with_ties_by_index_and_finds_cycles() {
        // 3 → 0 → 2, 1 alone.
        let parents = vec![vec![3], vec![], vec![0], vec![]];
        assert_eq!(topological_order(&parents), Some(vec![1, 3, 0, 2]));
        assert_eq!(topological_order(&[vec![1], vec![0]]), None);
        assert_eq!(topological_order(&[vec![0]]), None);
    }
}
