//! Pairs, mode pairs and steps: [`probe`] turns a batch of forecasts into alerts.

use crate::error::{Error, Result};
use crate::forecast::Predictions;
use crate::geo::FT_KM;

use super::segment::first_loss;

/// Separation minima and the alerting threshold.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct ConflictOptions {
    /// Horizontal separation below which a pair has lost separation, km.
    pub horizontal_km: f64,
    /// Vertical separation below which a pair has lost separation, km.
    pub vertical_km: f64,
    /// Alert when the probability of a first loss of separation within `within_s` exceeds
    /// this.
    pub threshold: f64,
    /// The look-ahead of that probability, s (the forecast horizon at most: a longer one is the
    /// whole horizon).
    pub within_s: f64,
}

impl Default for ConflictOptions {
    /// 1,500 ft and 450 ft: about the terminal-area well-clear values of DO-365 for
    /// non-cooperative operations. Alert when a first loss within 60 s is more than 30 %
    /// likely: the point of the development sets' operating curve chosen in docs/LIVE.md
    /// ("How the defaults were chosen").
    fn default() -> Self {
        ConflictOptions {
            horizontal_km: 1500.0 * FT_KM,
            vertical_km: 450.0 * FT_KM,
            threshold: 0.3,
            within_s: 60.0,
        }
    }
}

/// The largest separation minima the probe takes (its pruning boxes grow with them).
pub const MAX_HORIZONTAL_KM: f64 = 50.0;
pub const MAX_VERTICAL_KM: f64 = 10.0;
/// The longest look-ahead an alert's probability may take, s.
pub const MAX_WITHIN_S: f64 = 3600.0;

impl ConflictOptions {
    /// Checks the minima (positive, at most [`MAX_HORIZONTAL_KM`] and [`MAX_VERTICAL_KM`]) and
    /// the threshold (0 to 1).
    pub fn validate(&self) -> Result<()> {
        let ok = self.horizontal_km > 0.0
            && self.horizontal_km <= MAX_HORIZONTAL_KM
            && self.vertical_km > 0.0
            && self.vertical_km <= MAX_VERTICAL_KM
            && (0.0..=1.0).contains(&self.threshold)
            && self.within_s > 0.0
            && self.within_s <= MAX_WITHIN_S;
        if ok {
            Ok(())
        } else {
            Err(Error::Config(format!(
                "conflict probe: horizontal {} km (0 to {MAX_HORIZONTAL_KM}], vertical {} km (0 to {MAX_VERTICAL_KM}], threshold {} [0, 1], within {} s (0 to {MAX_WITHIN_S}] (docs/LIMITS.md)",
                self.horizontal_km, self.vertical_km, self.threshold, self.within_s
            )))
        }
    }
}

/// One mode pair of an alert and its first loss of separation.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct ModePair {
    /// Mode of the first and of the second aircraft.
    pub modes: [usize; 2],
    /// p_a(k)·p_b(l).
    pub probability: f64,
    /// Seconds from now of the first loss of separation on these two paths.
    pub first_loss_s: f64,
    /// Midpoint of the two aircraft at that time, scene frame, km.
    pub place_km: [f64; 3],
}

/// Two aircraft likely to lose separation.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Alert {
    /// Indices of the two aircraft in the batch, a < b.
    pub a: usize,
    pub b: usize,
    /// Probability of a loss of separation within the forecast horizon.
    pub probability: f64,
    /// Probability of a loss of separation during each forecast step (from the previous step, or
    /// from now for the first); a loss that lasts several steps counts in each.
    pub per_step: Vec<f64>,
    /// Probability of a first loss of separation by the end of each forecast step: entry j is
    /// the sum of p_a(k)·p_b(l) over the mode pairs whose first loss is within (j + 1) steps
    /// (non-decreasing; the last is `probability`).
    pub cumulative: Vec<f64>,
    /// Seconds between the forecast steps (of `per_step` and `cumulative`).
    pub step_s: f64,
    /// The earliest loss over every mode pair that loses separation.
    pub earliest: ModePair,
    /// The most likely mode pair that loses separation.
    pub likely: ModePair,
    /// The two are inside the separation volume now (their current positions): every mode
    /// pair's first loss is at 0 s and `probability` is 1. What an output says instead of
    /// "first loss in 0 s"; a pair inside it for long is flying together on purpose
    /// ([`super::tier::TierPolicy::together_s`]).
    pub inside_now: bool,
}

impl Alert {
    /// The probability of a first loss of separation within `s` seconds (of the step ends at or
    /// before it; the whole horizon's beyond it).
    pub fn within(&self, s: f64) -> f64 {
        let n = if self.step_s > 0.0 {
            (s / self.step_s + 1e-9).floor() as usize
        } else {
            usize::MAX
        };
        match n {
            0 => 0.0,
            n if n >= self.cumulative.len() => self.probability,
            n => self.cumulative[n - 1],
        }
    }
}

/// How much work one probe may do: what bounds an update whatever the feed holds (1,000
/// spoofed addresses packed into 2 km × 0.5 km are 500,000 pairs, every one in conflict).
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
pub struct ProbeLimits {
    /// Aircraft pairs probed mode pair by mode pair; beyond it, the pairs closest now are kept.
    pub max_pairs: usize,
    /// Alerts listed, the most probable first; the rest are counted.
    pub max_alerts: usize,
}

impl Default for ProbeLimits {
    /// 20,000 pairs (about 60 ms here; 200 aircraft all within each other's boxes) and 200
    /// alerts per update (docs/LIMITS.md).
    fn default() -> Self {
        ProbeLimits {
            max_pairs: 20_000,
            max_alerts: 200,
        }
    }
}

impl ProbeLimits {
    /// No bound: every candidate pair probed, every alert listed.
    pub const UNBOUNDED: ProbeLimits = ProbeLimits {
        max_pairs: usize::MAX,
        max_alerts: usize::MAX,
    };
}

/// A bounded probe's alerts and what its bounds left out, counted.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize)]
pub struct Probe {
    /// The alerts likeliest to lose separation within the look-ahead, at most
    /// [`ProbeLimits::max_alerts`].
    #[serde(skip)]
    pub alerts: Vec<Alert>,
    /// Aircraft pairs whose boxes overlap (the candidates).
    pub candidate_pairs: usize,
    /// Candidates not probed, past [`ProbeLimits::max_pairs`] (the farthest apart now).
    pub pairs_not_probed: usize,
    /// Alerts found but not listed, past [`ProbeLimits::max_alerts`].
    pub alerts_not_listed: usize,
    /// Aircraft of the update left out of the probe as surface traffic (slower than
    /// [`super::surface::MIN_AIRBORNE_KT`]); set by the update.
    pub surface_aircraft: usize,
}

/// Alerts for every pair of aircraft whose probability of losing separation exceeds
/// `opts.threshold`, most probable first. `current` holds each aircraft's position now (the last
/// history point), in the order of `predictions`. Unbounded: see [`probe_bounded`].
pub fn probe(
    current: &[[f32; 3]],
    predictions: &Predictions,
    opts: &ConflictOptions,
) -> Result<Vec<Alert>> {
    Ok(probe_bounded(current, predictions, opts, ProbeLimits::UNBOUNDED)?.alerts)
}

/// [`probe`] within `limits`: at most `max_pairs` aircraft pairs probed (those closest now) and
/// `max_alerts` alerts listed (the most probable), what was left out counted.
pub fn probe_bounded(
    current: &[[f32; 3]],
    predictions: &Predictions,
    opts: &ConflictOptions,
    limits: ProbeLimits,
) -> Result<Probe> {
    opts.validate()?;
    if current.len() != predictions.len() {
        return Err(Error::Config(format!(
            "conflict probe: {} current positions for {} forecasts",
            current.len(),
            predictions.len()
        )));
    }
    let paths = Paths::new(current, predictions);
    let (pairs, candidates) = candidate_pairs(&paths, opts, current, limits.max_pairs);
    let mut alerts: Vec<Alert> = pairs
        .into_iter()
        .filter_map(|(a, b)| pair(&paths, a, b, opts))
        .filter(|al| al.within(opts.within_s) > opts.threshold)
        .collect();
    // The likeliest first loss within the look-ahead first: what the bound on alerts keeps.
    alerts.sort_by(|x, y| {
        y.within(opts.within_s)
            .total_cmp(&x.within(opts.within_s))
            .then(y.probability.total_cmp(&x.probability))
            .then(x.earliest.first_loss_s.total_cmp(&y.earliest.first_loss_s))
            .then((x.a, x.b).cmp(&(y.a, y.b)))
    });
    let alerts_not_listed = alerts.len().saturating_sub(limits.max_alerts);
    alerts.truncate(limits.max_alerts);
    Ok(Probe {
        alerts,
        candidate_pairs: candidates,
        pairs_not_probed: candidates.saturating_sub(limits.max_pairs),
        alerts_not_listed,
        surface_aircraft: 0,
    })
}

/// Every aircraft's paths in f64: point 0 is now, point j + 1 forecast step j.
struct Paths {
    modes: usize,
    points: usize,
    dt_s: f64,
    /// aircraft × modes × points.
    xyz: Vec<[f64; 3]>,
    /// aircraft × modes.
    prob: Vec<f64>,
    /// Per aircraft, the box holding every point of every mode.
    boxes: Vec<([f64; 3], [f64; 3])>,
    /// Per aircraft and mode, the box holding that path: two paths whose boxes are a minimum
    /// apart on one axis cannot lose separation (the segments stay inside their boxes), so
    /// most mode pairs of a candidate pair are passed over without a segment test.
    mode_boxes: Vec<([f64; 3], [f64; 3])>,
}

impl Paths {
    fn new(current: &[[f32; 3]], p: &Predictions) -> Paths {
        let (modes, points) = (p.modes, p.fut_len + 1);
        let mut xyz = Vec::with_capacity(current.len() * modes * points);
        let mut boxes = Vec::with_capacity(current.len());
        let mut mode_boxes = Vec::with_capacity(current.len() * modes);
        for (a, now) in current.iter().enumerate() {
            let mut all = bounds(&[]);
            for m in 0..modes {
                let start = xyz.len();
                xyz.push(now.map(f64::from));
                xyz.extend(p.trajectory(a, m).iter().map(|q| q.map(f64::from)));
                let b = bounds(&xyz[start..]);
                for c in 0..3 {
                    all.0[c] = all.0[c].min(b.0[c]);
                    all.1[c] = all.1[c].max(b.1[c]);
                }
                mode_boxes.push(b);
            }
            boxes.push(all);
        }
        Paths {
            modes,
            points,
            dt_s: p.fut_dt_s,
            xyz,
            prob: mode_probabilities(&p.probabilities, modes),
            boxes,
            mode_boxes,
        }
    }

    fn path(&self, a: usize, m: usize) -> &[[f64; 3]] {
        let s = (a * self.modes + m) * self.points;
        &self.xyz[s..s + self.points]
    }

    /// Whether mode `k` of `a` and mode `l` of `b` are a minimum apart on some axis all along
    /// (then no segment of theirs can lose separation).
    fn modes_apart(&self, a: usize, k: usize, b: usize, l: usize, h: f64, v: f64) -> bool {
        let (p, q) = (
            &self.mode_boxes[a * self.modes + k],
            &self.mode_boxes[b * self.modes + l],
        );
        apart(p, q, [h, h, v])
    }
}

/// The box around `points` (an empty one for none).
fn bounds(points: &[[f64; 3]]) -> ([f64; 3], [f64; 3]) {
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    for q in points {
        for c in 0..3 {
            lo[c] = lo[c].min(q[c]);
            hi[c] = hi[c].max(q[c]);
        }
    }
    (lo, hi)
}

/// Whether two boxes are at least `min[c]` apart on some axis `c`: every point of one is then
/// that far from every point of the other on that axis, so no separation below the minima.
fn apart(p: &([f64; 3], [f64; 3]), q: &([f64; 3], [f64; 3]), min: [f64; 3]) -> bool {
    (0..3).any(|c| q.0[c] >= p.1[c] + min[c] || p.0[c] >= q.1[c] + min[c])
}

/// Whether the separation `r0 → r1` of one segment stays a minimum apart on one axis (both ends
/// beyond it on the same side): the cheap test before [`first_loss`]'s quadratic.
fn segment_apart(r0: [f64; 3], r1: [f64; 3], h: f64, v: f64) -> bool {
    (r0[2] >= v && r1[2] >= v)
        || (r0[2] <= -v && r1[2] <= -v)
        || (r0[0] >= h && r1[0] >= h)
        || (r0[0] <= -h && r1[0] <= -h)
        || (r0[1] >= h && r1[1] >= h)
        || (r0[1] <= -h && r1[1] <= -h)
}

/// Pairs whose boxes, widened by the minima, overlap: sort by the boxes' low x and sweep, so the
/// cost follows the pairs that are near each other, not n². At most `max` of them are kept, the
/// closest now (selected in batches on the current distance, so memory stays within 2 × `max`
/// whatever the count); returns them in order and the count of all candidates.
fn candidate_pairs(
    paths: &Paths,
    opts: &ConflictOptions,
    current: &[[f32; 3]],
    max: usize,
) -> (Vec<(usize, usize)>, usize) {
    let (h, v) = (opts.horizontal_km, opts.vertical_km);
    let b = &paths.boxes;
    let mut order: Vec<usize> = (0..b.len()).collect();
    order.sort_by(|&i, &j| b[i].0[0].total_cmp(&b[j].0[0]));
    // Distance now, scaled by the minima: a pair one minimum apart horizontally ranks as one a
    // vertical minimum apart. Ties go to the lower indices, so the kept set is deterministic.
    let apart = |i: usize, j: usize| {
        let (p, q) = (current[i], current[j]);
        let dx = f64::from(p[0] - q[0]) / h;
        let dy = f64::from(p[1] - q[1]) / h;
        let dz = f64::from(p[2] - q[2]) / v;
        dx * dx + dy * dy + dz * dz
    };
    // The `max` closest candidates: pushed in a batch and cut back to the `max` smallest keys
    // whenever it holds twice that (linear on average, where a heap pays a logarithm for every
    // candidate), so memory stays within 2 × max whatever the count. Keys are distinct, so the
    // set kept is the same as any exact selection's.
    // After a cut, a key above the largest kept one can never be among the `max` smallest: it
    // is passed over at once (as a full heap would refuse it).
    let mut kept: Vec<Key> = Vec::new();
    let mut bound: Key = (OrdF64(f64::INFINITY), usize::MAX, usize::MAX);
    type Key = (OrdF64, usize, usize);
    fn cut(kept: &mut Vec<Key>, max: usize, bound: &mut Key) {
        if kept.len() > max {
            kept.select_nth_unstable(max - 1);
            kept.truncate(max);
            *bound = kept[max - 1];
        }
    }
    let mut count = 0usize;
    for (n, &i) in order.iter().enumerate() {
        for &j in &order[n + 1..] {
            if b[j].0[0] >= b[i].1[0] + h {
                break;
            }
            let near = b[j].0[1] < b[i].1[1] + h
                && b[i].0[1] < b[j].1[1] + h
                && b[j].0[2] < b[i].1[2] + v
                && b[i].0[2] < b[j].1[2] + v;
            if !near {
                continue;
            }
            count += 1;
            if max == 0 {
                continue;
            }
            let key = (OrdF64(apart(i, j)), i.min(j), i.max(j));
            if key > bound {
                continue;
            }
            kept.push(key);
            if kept.len() >= max.saturating_mul(2) {
                cut(&mut kept, max, &mut bound);
            }
        }
    }
    cut(&mut kept, max, &mut bound);
    let mut out: Vec<(usize, usize)> = kept.into_iter().map(|(_, i, j)| (i, j)).collect();
    out.sort_unstable();
    (out, count)
}

/// An f64 ordered by `total_cmp`, for the selection above.
#[derive(Clone, Copy, Debug, PartialEq)]
struct OrdF64(f64);

impl Eq for OrdF64 {}

impl PartialOrd for OrdF64 {
    fn partial_cmp(&self, other: &Self) -> Option<std::cmp::Ordering> {
        Some(self.cmp(other))
    }
}

impl Ord for OrdF64 {
    fn cmp(&self, other: &Self) -> std::cmp::Ordering {
        self.0.total_cmp(&other.0)
    }
}

/// Each aircraft's mode probabilities in f64, renormalized to sum to 1: the model's f32 softmax
/// can sum to 1 ± a few ulps, and a pair's probability (a sum of products) must never pass 1. An
/// aircraft whose probabilities are all zero (never from the model) gets equal ones.
fn mode_probabilities(f32s: &[f32], modes: usize) -> Vec<f64> {
    let mut out = Vec::with_capacity(f32s.len());
    for row in f32s.chunks(modes.max(1)) {
        let clean = |v: f32| f64::from(v).clamp(0.0, 1.0);
        let sum: f64 = row.iter().map(|&v| clean(v)).sum();
        if sum > 0.0 && sum.is_finite() {
            out.extend(row.iter().map(|&v| clean(v) / sum));
        } else {
            out.extend(row.iter().map(|_| 1.0 / row.len() as f64));
        }
    }
    out
}

/// The alert of one pair before the threshold, if any mode pair loses separation.
fn pair(paths: &Paths, a: usize, b: usize, opts: &ConflictOptions) -> Option<Alert> {
    let steps = paths.points - 1;
    let mut per_step = vec![0.0; steps];
    let mut first_at = vec![0.0; steps];
    let mut probability = 0.0;
    let mut earliest: Option<ModePair> = None;
    let mut likely: Option<ModePair> = None;
    let (h, v) = (opts.horizontal_km, opts.vertical_km);
    for k in 0..paths.modes {
        let pa = paths.path(a, k);
        for l in 0..paths.modes {
            if paths.modes_apart(a, k, b, l, h, v) {
                continue;
            }
            let pb = paths.path(b, l);
            let w = paths.prob[a * paths.modes + k] * paths.prob[b * paths.modes + l];
            let mut first = None;
            for j in 0..steps {
                let r0 = sub(pb[j], pa[j]);
                let r1 = sub(pb[j + 1], pa[j + 1]);
                if segment_apart(r0, r1, h, v) {
                    continue;
                }
                if let Some(tau) = first_loss(r0, r1, h, v) {
                    per_step[j] += w;
                    if first.is_none() {
                        first_at[j] += w;
                        let at = |p: &[[f64; 3]]| lerp(p[j], p[j + 1], tau);
                        first = Some(ModePair {
                            modes: [k, l],
                            probability: w,
                            first_loss_s: (j as f64 + tau) * paths.dt_s,
                            place_km: lerp(at(pa), at(pb), 0.5),
                        });
                    }
                }
            }
            let Some(mp) = first else { continue };
            probability += w;
            if earliest
                .as_ref()
                .is_none_or(|e| mp.first_loss_s < e.first_loss_s)
            {
                earliest = Some(mp.clone());
            }
            if likely
                .as_ref()
                .is_none_or(|e| mp.probability > e.probability)
            {
                likely = Some(mp);
            }
        }
    }
    // Sums of products of probabilities that sum to 1 stay within [0, 1] but for rounding.
    for v in &mut per_step {
        *v = v.clamp(0.0, 1.0);
    }
    let r = sub(paths.path(b, 0)[0], paths.path(a, 0)[0]);
    Some(Alert {
        inside_now: r[0].hypot(r[1]) < h && r[2].abs() < v,
        a,
        b,
        probability: probability.clamp(0.0, 1.0),
        per_step,
        cumulative: cumulative(&first_at),
        step_s: paths.dt_s,
        earliest: earliest?,
        likely: likely?,
    })
}

/// The running sum of the first losses' probabilities by step, within [0, 1].
fn cumulative(first_at: &[f64]) -> Vec<f64> {
    let mut sum = 0.0;
    first_at
        .iter()
        .map(|&w| {
            sum += w;
            sum.clamp(0.0, 1.0)
        })
        .collect()
}

fn sub(x: [f64; 3], y: [f64; 3]) -> [f64; 3] {
    [x[0] - y[0], x[1] - y[1], x[2] - y[2]]
}

fn lerp(x: [f64; 3], y: [f64; 3], t: f64) -> [f64; 3] {
    [0, 1, 2].map(|c| x[c] + t * (y[c] - x[c]))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every pair, no pruning: what `candidate_pairs` must agree with.
    fn all_pairs(n: usize) -> Vec<(usize, usize)> {
        (0..n)
            .flat_map(|a| (a + 1..n).map(move |b| (a, b)))
            .collect()
    }

    #[test]
    fn pruning_never_drops_a_pair_that_loses_separation() {
        let mut rng = crate::rng::Rng::new(7);
        let (modes, fut_len) = (3, 12);
        for n in [2, 10, 60] {
            let mut p = Predictions {
                modes,
                fut_len,
                fut_dt_s: 10.0,
                positions: Vec::new(),
                probabilities: Vec::new(),
            };
            let mut current = Vec::new();
            for _ in 0..n {
                let now = [
                    rng.range(-6.0, 6.0),
                    rng.range(-6.0, 6.0),
                    rng.range(0.3, 1.2),
                ];
                current.push(now.map(|v| v as f32));
                for _ in 0..modes {
                    let v = [
                        rng.range(-0.08, 0.08),
                        rng.range(-0.08, 0.08),
                        rng.range(-0.004, 0.004),
                    ];
                    for j in 1..=fut_len {
                        let t = 10.0 * j as f64;
                        p.positions
                            .push([0, 1, 2].map(|c| (now[c] + v[c] * t) as f32));
                    }
                    p.probabilities.push(1.0 / modes as f32);
                }
            }
            let opts = ConflictOptions {
                threshold: 0.0,
                within_s: MAX_WITHIN_S,
                ..Default::default()
            };
            let paths = Paths::new(&current, &p);
            let (kept, count) = candidate_pairs(&paths, &opts, &current, usize::MAX);
            assert_eq!(kept.len(), count);
            let pruned: Vec<Alert> = kept
                .iter()
                .copied()
                .filter_map(|(a, b)| pair(&paths, a, b, &opts))
                .collect();
            let full: Vec<Alert> = all_pairs(n)
                .into_iter()
                .filter_map(|(a, b)| pair(&paths, a, b, &opts))
                .collect();
            assert_eq!(pruned, full, "n = {n}");
            if n == 60 {
                assert!(!full.is_empty(), "the random traffic has conflicts to find");
                assert!(count < all_pairs(n).len());
                // Capped, the pairs kept are the closest now, and a subset of the candidates.
                let (few, same) = candidate_pairs(&paths, &opts, &current, 5);
                assert_eq!((few.len(), same), (5, count));
                assert!(few.iter().all(|p| kept.contains(p)));
                let dist = |&(a, b): &(usize, usize)| {
                    let (p, q) = (current[a], current[b]);
                    let d = [0, 1, 2].map(|c| f64::from(p[c] - q[c]));
                    let (h, v) = (opts.horizontal_km, opts.vertical_km);
                    (d[0] / h).powi(2) + (d[1] / h).powi(2) + (d[2] / v).powi(2)
                };
                let worst_kept = few.iter().map(dist).fold(0.0, f64::max);
                let best_left = kept
                    .iter()
                    .filter(|p| !few.contains(p))
                    .map(dist)
                    .fold(f64::INFINITY, f64::min);
                assert!(worst_kept <= best_left, "{worst_kept} > {best_left}");
            }
        }
    }
}
