//! The text format of MIT Lincoln Laboratory's encounter-model parameter files (what the MATLAB
//! `em_read` reads), checked against documented limits before anything is allocated.
//!
//! A file is a list of sections, each a header line `# NAME` and its rows (blank lines skipped):
//!
//! | section | rows | content |
//! | --- | --- | --- |
//! | `labels_initial` | 1 | the `n` variable names, quoted, comma-separated |
//! | `G_initial` | `n` | the graph: `n` values 0 or 1 a row, a 1 in row `i`, column `j` making `i` a parent of `j` |
//! | `r_initial` | 1 | the bins of each variable |
//! | `N_initial` | 1 | every variable's counts, one table after another (layout: [`super::network`]) |
//! | `labels_transition` | 1 | the `n` initial variables (a changing one written `X(t)`), then each `X(t+1)` |
//! | `G_transition`, `r_transition` | `n_t`, 1 | as above, over the `n_t` transition variables |
//! | `N_transition` | 1 | the tables of the `(t+1)` variables only |
//! | `boundaries` | `n` | per initial variable its `r + 1` bin edges, or `*` for a categorical one |
//! | `resample_rates` | 1 | per initial variable, 0 to 1 |
//!
//! The four transition sections come together or not at all (the correlated terminal model's
//! geometry file has none). Every error names the file and the line.

use std::collections::HashMap;
use std::path::Path;

use super::model::{Model, Transition};
use super::network::{topological_order, Network, Table};
use super::values::Values;
use crate::error::{Error, Result};

/// The largest model file read (the largest of MIT LL's is 3.3 MB).
pub const MAX_MODEL_BYTES: u64 = 8 << 20;
/// The most variables a network may have (the models have 5 to 15).
pub const MAX_VARIABLES: usize = 64;
/// The most bins a variable may have (the models have at most 36).
pub const MAX_BINS: usize = 1024;
/// The most counts one variable's table may have (the largest of the shipped models: 125,440).
pub const MAX_TABLE: usize = 1 << 22;
/// The longest variable label, bytes.
pub const MAX_LABEL_BYTES: usize = 64;

const SECTIONS: [&str; 10] = [
    "labels_initial",
    "G_initial",
    "r_initial",
    "N_initial",
    "labels_transition",
    "G_transition",
    "r_transition",
    "N_transition",
    "boundaries",
    "resample_rates",
];

/// One section: its header's line and its non-blank rows with their lines.
struct Section<'a> {
    line: usize,
    rows: Vec<(usize, &'a str)>,
}

/// The file's sections by name, and what is needed to name its places in errors.
struct Sections<'a> {
    origin: &'a Path,
    last_line: usize,
    by_name: HashMap<&'a str, Section<'a>>,
}

impl<'a> Sections<'a> {
    fn err(&self, line: usize, msg: impl Into<String>) -> Error {
        Error::parse(self.origin, line, msg)
    }

    fn get(&self, name: &str) -> Result<&Section<'a>> {
        self.by_name.get(name).ok_or_else(|| {
            self.err(
                self.last_line,
                format!("the file ends without a `# {name}` section"),
            )
        })
    }

    /// The rows of section `name`, which must have `n` of them.
    fn rows(&self, name: &str, n: usize) -> Result<&[(usize, &'a str)]> {
        let s = self.get(name)?;
        if s.rows.len() != n {
            return Err(self.err(
                s.line,
                format!("`# {name}` has {} rows; expected {n}", s.rows.len()),
            ));
        }
        Ok(&s.rows)
    }

    fn row(&self, name: &str) -> Result<(usize, &'a str)> {
        Ok(self.rows(name, 1)?[0])
    }

    /// The numbers of one row, which must have `n` of them (counted before any is kept).
    fn numbers(&self, (line, text): (usize, &str), n: usize, what: &str) -> Result<Vec<f64>> {
        let found = text.split_whitespace().count();
        if found != n {
            return Err(self.err(line, format!("{what}: {found} numbers; expected {n}")));
        }
        let mut out = Vec::with_capacity(n);
        for (i, tok) in text.split_whitespace().enumerate() {
            match tok.parse::<f64>() {
                Ok(x) if x.is_finite() => out.push(x),
                _ => {
                    return Err(self.err(
                        line,
                        format!("{what}: number {} is `{tok}`, not a finite number", i + 1),
                    ))
                }
            }
        }
        Ok(out)
    }

    /// The labels of section `name`, between 1 and [`MAX_VARIABLES`] of them.
    fn labels(&self, name: &str) -> Result<Vec<String>> {
        let (line, text) = self.row(name)?;
        let labels: Vec<String> = text
            .split(',')
            .map(|l| l.trim().trim_matches('"').to_string())
            .collect();
        if labels.len() > MAX_VARIABLES {
            return Err(self.err(
                line,
                format!(
                    "{} variables; at most {MAX_VARIABLES} (docs/LIMITS.md)",
                    labels.len()
                ),
            ));
        }
        for (i, l) in labels.iter().enumerate() {
            if l.is_empty() || l.len() > MAX_LABEL_BYTES {
                return Err(self.err(
                    line,
                    format!("label {} must be 1 to {MAX_LABEL_BYTES} bytes", i + 1),
                ));
            }
            if labels[..i].contains(l) {
                return Err(self.err(line, format!("label `{l}` appears twice")));
            }
        }
        Ok(labels)
    }

    /// The bins of `n` variables, each 1 to [`MAX_BINS`].
    fn bins(&self, name: &str, n: usize) -> Result<Vec<usize>> {
        let row = self.row(name)?;
        let r = self.numbers(row, n, &format!("`# {name}`"))?;
        r.iter()
            .enumerate()
            .map(|(i, &x)| {
                if x.fract() == 0.0 && (1.0..=MAX_BINS as f64).contains(&x) {
                    Ok(x as usize)
                } else {
                    Err(self.err(
                        row.0,
                        format!("variable {} has {x} bins; give 1 to {MAX_BINS}", i + 1),
                    ))
                }
            })
            .collect()
    }

    /// The parents of each of `n` variables from the adjacency matrix of section `name`.
    fn graph(&self, name: &str, n: usize) -> Result<Vec<Vec<usize>>> {
        let rows = self.rows(name, n)?;
        let mut parents = vec![Vec::new(); n];
        for (i, &row) in rows.iter().enumerate() {
            let values = self.numbers(row, n, &format!("`# {name}` row {}", i + 1))?;
            for (j, &g) in values.iter().enumerate() {
                match g {
                    0.0 => {}
                    1.0 if i == j => {
                        return Err(self.err(row.0, format!("variable {} is its own parent", i + 1)))
                    }
                    1.0 => parents[j].push(i),
                    _ => {
                        return Err(self.err(
                            row.0,
                            format!("column {}: {g}; the graph holds 0 or 1", j + 1),
                        ))
                    }
                }
            }
        }
        Ok(parents)
    }

    /// The tables of the variables in `sampled` from the one row of section `name`: the counts
    /// each must have are computed (and checked against [`MAX_TABLE`]) before any is read.
    fn tables(
        &self,
        name: &str,
        bins: &[usize],
        parents: &[Vec<usize>],
        sampled: std::ops::Range<usize>,
    ) -> Result<Vec<Option<Table>>> {
        let row = self.row(name)?;
        let mut sizes = Vec::with_capacity(sampled.len());
        for v in sampled.clone() {
            let size = parents[v]
                .iter()
                .try_fold(bins[v], |acc, &p| acc.checked_mul(bins[p]))
                .filter(|&s| s <= MAX_TABLE)
                .ok_or_else(|| {
                    self.err(
                        row.0,
                        format!(
                            "variable {}'s table would hold more than {MAX_TABLE} counts (docs/LIMITS.md)",
                            v + 1
                        ),
                    )
                })?;
            sizes.push(size);
        }
        let total: usize = sizes.iter().sum();
        let counts = self.numbers(row, total, &format!("`# {name}`"))?;
        if let Some(i) = counts.iter().position(|&c| c < 0.0) {
            return Err(self.err(
                row.0,
                format!("count {} is {}; counts are at least 0", i + 1, counts[i]),
            ));
        }
        let mut tables = vec![None; bins.len()];
        let mut at = 0;
        for (v, size) in sampled.zip(sizes) {
            tables[v] = Some(Table {
                bins: bins[v],
                counts: counts[at..at + size].to_vec(),
            });
            at += size;
        }
        Ok(tables)
    }

    /// A network of `labels` from the sections `G_{suffix}`, `r_{suffix}`, `N_{suffix}`, with
    /// tables for the variables in `sampled`.
    fn network(
        &self,
        suffix: &str,
        labels: Vec<String>,
        sampled: std::ops::Range<usize>,
    ) -> Result<Network> {
        let n = labels.len();
        let g = format!("G_{suffix}");
        let parents = self.graph(&g, n)?;
        let order = topological_order(&parents)
            .ok_or_else(|| self.err(self.by_name[g.as_str()].line, "the graph has a cycle"))?;
        let bins = self.bins(&format!("r_{suffix}"), n)?;
        let tables = self.tables(&format!("N_{suffix}"), &bins, &parents, sampled)?;
        Ok(Network {
            labels,
            bins,
            parents,
            tables,
            order,
        })
    }
}

/// Splits `text` into its sections.
fn sections<'a>(text: &'a str, origin: &'a Path) -> Result<Sections<'a>> {
    let mut by_name: HashMap<&str, Section> = HashMap::new();
    let mut current: Option<&str> = None;
    let mut last_line = 1;
    for (i, raw) in text.lines().enumerate() {
        let line = i + 1;
        last_line = line;
        let t = raw.trim();
        if t.is_empty() {
            continue;
        }
        if let Some(name) = t.strip_prefix('#') {
            let name = name.trim();
            let Some(&known) = SECTIONS.iter().find(|&&s| s == name) else {
                return Err(Error::parse(
                    origin,
                    line,
                    format!(
                        "unknown section `# {name}` (sections: {})",
                        SECTIONS.join(", ")
                    ),
                ));
            };
            if let Some(first) = by_name.get(known) {
                return Err(Error::parse(
                    origin,
                    line,
                    format!(
                        "a second `# {known}` section (the first is at line {})",
                        first.line
                    ),
                ));
            }
            by_name.insert(
                known,
                Section {
                    line,
                    rows: Vec::new(),
                },
            );
            current = Some(known);
            continue;
        }
        let Some(name) = current else {
            return Err(Error::parse(
                origin,
                line,
                "text before the first section header (`# labels_initial`)",
            ));
        };
        if let Some(s) = by_name.get_mut(name) {
            s.rows.push((line, t));
        }
    }
    Ok(Sections {
        origin,
        last_line,
        by_name,
    })
}

/// Parses a model file's `text`; `origin` names it in errors.
pub fn parse(text: &str, origin: &Path) -> Result<Model> {
    let s = sections(text, origin)?;
    let labels = s.labels("labels_initial")?;
    let n = labels.len();
    let initial = s.network("initial", labels, 0..n)?;
    let transition = transition(&s, &initial)?;
    let values = boundaries(&s, &initial)?;
    let rates_row = s.row("resample_rates")?;
    let resample_rates = s.numbers(rates_row, n, "`# resample_rates`")?;
    if let Some(i) = resample_rates.iter().position(|r| !(0.0..=1.0).contains(r)) {
        return Err(s.err(
            rates_row.0,
            format!("rate {} is {}; a rate is 0 to 1", i + 1, resample_rates[i]),
        ));
    }
    Ok(Model {
        origin: origin.to_path_buf(),
        initial,
        transition,
        values,
        resample_rates,
    })
}

/// The transition network, if the file has one, with its `(t)` → `(t+1)` map.
fn transition(s: &Sections, initial: &Network) -> Result<Option<Transition>> {
    let names = [
        "labels_transition",
        "G_transition",
        "r_transition",
        "N_transition",
    ];
    let present: Vec<&str> = names
        .into_iter()
        .filter(|n| s.by_name.contains_key(n))
        .collect();
    if present.is_empty() {
        return Ok(None);
    }
    if present.len() < names.len() {
        let missing = names.iter().find(|n| !present.contains(n)).unwrap_or(&"");
        return Err(s.err(
            s.by_name[present[0]].line,
            format!(
                "`# {}` without `# {missing}`: the transition sections come together",
                present[0]
            ),
        ));
    }
    let n = initial.labels.len();
    let labels = s.labels("labels_transition")?;
    let line = s.row("labels_transition")?.0;
    if labels.len() <= n {
        return Err(s.err(
            line,
            format!(
                "{} transition variables; expected the {n} initial ones and at least one `(t+1)`",
                labels.len()
            ),
        ));
    }
    for (i, l) in labels[..n].iter().enumerate() {
        let own = &initial.labels[i];
        if l != own && *l != format!("{own}(t)") {
            return Err(s.err(
                line,
                format!(
                    "transition variable {} is `{l}`; expected `{own}` or `{own}(t)`",
                    i + 1
                ),
            ));
        }
    }
    let mut next = vec![None; n];
    for (j, l) in labels.iter().enumerate().skip(n) {
        let base = l.strip_suffix("(t+1)").ok_or_else(|| {
            s.err(
                line,
                format!(
                    "transition variable {} is `{l}`; expected a `(t+1)` variable",
                    j + 1
                ),
            )
        })?;
        let Some(i) = labels[..n].iter().position(|x| *x == format!("{base}(t)")) else {
            return Err(s.err(
                line,
                format!("`{l}` has no `{base}(t)` among the first {n}"),
            ));
        };
        next[i] = Some(j);
    }
    if let Some(i) = (0..n).find(|&i| labels[i].ends_with("(t)") && next[i].is_none()) {
        return Err(s.err(line, format!("`{}` has no `(t+1)` variable", labels[i])));
    }
    let nt = labels.len();
    // The bins agree with the initial network's before any table is sized by them.
    let bins = s.bins("r_transition", nt)?;
    let r_line = s.row("r_transition")?.0;
    for i in 0..n {
        if bins[i] != initial.bins[i] {
            return Err(s.err(
                r_line,
                format!(
                    "`{}` has {} bins here and {} in the initial network",
                    labels[i], bins[i], initial.bins[i]
                ),
            ));
        }
        if let Some(j) = next[i] {
            if bins[j] != bins[i] {
                return Err(s.err(
                    r_line,
                    format!(
                        "`{}` has {} bins and `{}` {}",
                        labels[j], bins[j], labels[i], bins[i]
                    ),
                ));
            }
        }
    }
    let network = s.network("transition", labels, n..nt)?;
    if let Some(i) = (0..n).find(|&i| !network.parents[i].is_empty()) {
        return Err(s.err(
            s.by_name["G_transition"].line,
            format!(
                "`{}` has parents in the transition network; only the (t+1) variables are sampled there",
                network.labels[i]
            ),
        ));
    }
    Ok(Some(Transition { network, next }))
}

/// The values of each initial variable's bins.
fn boundaries(s: &Sections, initial: &Network) -> Result<Vec<Values>> {
    let n = initial.labels.len();
    let rows = s.rows("boundaries", n)?;
    let mut out = Vec::with_capacity(n);
    for (i, &(line, text)) in rows.iter().enumerate() {
        let name = &initial.labels[i];
        if text == "*" {
            out.push(Values::Categorical);
            continue;
        }
        let r = initial.bins[i];
        let edges = s.numbers((line, text), r + 1, &format!("`{name}`'s {r} bins' edges"))?;
        if edges.windows(2).any(|w| w[0] >= w[1]) {
            return Err(s.err(line, format!("`{name}`'s edges must increase")));
        }
        out.push(Values::intervals(edges));
    }
    Ok(out)
}

#[cfg(test)]
mod tests;
