//! The dynamic limits a sampled track must keep (MATLAB's `UncorEncounterModel/getDynamicLimits`
//! and the rejection in `UncorEncounterModel/track`), from the model's own distributions:
//!
//! * speed between the upper edges of the bins holding the 1st and the 99th percentile of the
//!   speed's distribution given the track's static variables (the geographic domain, airspace
//!   class and altitude layer that are its parents);
//! * vertical rate, in magnitude, at most the larger magnitude of the upper edges of the bins
//!   holding the 1st and 99th percentile of the vertical rate's distribution given its static
//!   parents (summed over its changing ones);
//! * altitude within the altitude variable's edges, the model's altitude scope above ground.

use super::model::Model;
use super::values::Values;

/// Percentiles of the distributions that bound speed and vertical rate.
const LOW_PERCENT: f64 = 1.0;
const HIGH_PERCENT: f64 = 99.0;

/// What one track may do.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Limits {
    /// Lowest and highest speed, kt.
    pub speed_kt: (f64, f64),
    /// Largest vertical rate either way, ft/min.
    pub vertical_fpm: f64,
    /// Lowest and highest altitude above ground, ft.
    pub agl_ft: (f64, f64),
}

/// The distribution (unnormalized) of initial variable `v` given the bins `x` of its parents that
/// do not change over time, summed over those that do.
fn given_static(model: &Model, v: usize, x: &[usize]) -> Vec<f64> {
    let net = &model.initial;
    let dynamic = model.dynamic();
    let Some(table) = &net.tables[v] else {
        return Vec::new();
    };
    let mut dist = vec![0.0; table.bins];
    let mut bins = vec![0; net.labels.len()];
    for j in 0..table.columns() {
        net.parent_bins(v, j, &mut bins);
        let matches = net.parents[v]
            .iter()
            .all(|&p| dynamic.contains(&p) || bins[p] == x[p]);
        if matches {
            for (d, c) in dist.iter_mut().zip(table.column(j)) {
                *d += c;
            }
        }
    }
    dist
}

/// The bins holding the low and high percentiles of `dist`, `None` for an empty distribution.
fn percentile_bins(dist: &[f64]) -> Option<(usize, usize)> {
    let total: f64 = dist.iter().sum();
    if total.is_nan() || total <= 0.0 {
        return None;
    }
    let mut acc = 0.0;
    let (mut lo, mut hi) = (None, None);
    for (b, d) in dist.iter().enumerate() {
        acc += 100.0 * d / total;
        if lo.is_none() && acc >= LOW_PERCENT {
            lo = Some(b);
        }
        if hi.is_none() && acc >= HIGH_PERCENT {
            hi = Some(b);
        }
    }
    let last = dist.len() - 1;
    Some((lo.unwrap_or(last), hi.unwrap_or(last)))
}

/// The upper edges of the percentile bins of `v`'s distribution given `x`, or its whole range.
fn percentile_edges(model: &Model, v: usize, x: &[usize]) -> (f64, f64) {
    let values = &model.values[v];
    let whole = values.range().unwrap_or((f64::NEG_INFINITY, f64::INFINITY));
    match percentile_bins(&given_static(model, v, x)) {
        Some((lo, hi)) => (
            values.upper_edge(lo).unwrap_or(whole.0),
            values.upper_edge(hi).unwrap_or(whole.1),
        ),
        None => whole,
    }
}

/// The limits of a track whose initial bins are `x`; `speed`, `vertical` and `altitude` are the
/// indices of those variables.
pub fn limits(
    model: &Model,
    x: &[usize],
    speed: usize,
    vertical: usize,
    altitude: usize,
) -> Limits {
    let (lo, hi) = percentile_edges(model, vertical, x);
    let agl_ft = match &model.values[altitude] {
        Values::Intervals { edges, .. } => (edges[0], edges[edges.len() - 1]),
        Values::Categorical => (0.0, f64::INFINITY),
    };
    Limits {
        speed_kt: percentile_edges(model, speed, x),
        vertical_fpm: lo.abs().max(hi.abs()),
        agl_ft,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn percentile_bins_are_where_the_cumulative_share_passes_1_and_99_percent() {
        assert_eq!(percentile_bins(&[0.5, 50.0, 49.0, 0.5]), Some((1, 2)));
        assert_eq!(percentile_bins(&[2.0, 96.0, 2.0]), Some((0, 2)));
        assert_eq!(percentile_bins(&[0.0, 0.0]), None);
    }
}
