//! The conflict probe against an oracle that prunes nothing: every pair of aircraft, every mode
//! pair, every segment through `segment::first_loss`, written here from the definition of
//! docs/LIVE.md ("What an alert means") and sharing none of the probe's code but the segment
//! test. On dense random traffic with curving paths the probe (its boxes, its mode-pair and
//! segment skips) must give the same alerts, bit for bit.

use ascent::conflict::probe::MAX_WITHIN_S;
use ascent::conflict::segment::first_loss;
use ascent::conflict::{probe, Alert, ConflictOptions, ModePair};
use ascent::rng::Rng;
use ascent::Predictions;

/// Each aircraft's mode probabilities as the definition takes them: clamped to [0, 1] and
/// renormalized (equal ones where all are zero).
fn probabilities(p: &Predictions, a: usize) -> Vec<f64> {
    let row: Vec<f64> = (0..p.modes)
        .map(|m| f64::from(p.probability(a, m)).clamp(0.0, 1.0))
        .collect();
    let sum: f64 = row.iter().sum();
    if sum > 0.0 && sum.is_finite() {
        row.iter().map(|v| v / sum).collect()
    } else {
        vec![1.0 / p.modes as f64; p.modes]
    }
}

/// Aircraft `a`'s path in mode `m`: now, then every forecast step.
fn path(current: &[[f32; 3]], p: &Predictions, a: usize, m: usize) -> Vec<[f64; 3]> {
    std::iter::once(current[a])
        .chain(p.trajectory(a, m).iter().copied())
        .map(|q| q.map(f64::from))
        .collect()
}

fn lerp(x: [f64; 3], y: [f64; 3], t: f64) -> [f64; 3] {
    [0, 1, 2].map(|c| x[c] + t * (y[c] - x[c]))
}

/// The alert of pair (a, b) from the definition, before any threshold.
fn pair(
    current: &[[f32; 3]],
    p: &Predictions,
    a: usize,
    b: usize,
    o: &ConflictOptions,
) -> Option<Alert> {
    let steps = p.fut_len;
    let (pa_w, pb_w) = (probabilities(p, a), probabilities(p, b));
    let (mut per_step, mut first_at) = (vec![0.0; steps], vec![0.0; steps]);
    let mut probability = 0.0;
    let (mut earliest, mut likely): (Option<ModePair>, Option<ModePair>) = (None, None);
    for (k, &wa) in pa_w.iter().enumerate() {
        let pa = path(current, p, a, k);
        for (l, &wb) in pb_w.iter().enumerate() {
            let pb = path(current, p, b, l);
            let w = wa * wb;
            let mut first = None;
            for j in 0..steps {
                let r = |i: usize| [0, 1, 2].map(|c| pb[i][c] - pa[i][c]);
                if let Some(tau) = first_loss(r(j), r(j + 1), o.horizontal_km, o.vertical_km) {
                    per_step[j] += w;
                    if first.is_none() {
                        first_at[j] += w;
                        let at = |q: &[[f64; 3]]| lerp(q[j], q[j + 1], tau);
                        first = Some(ModePair {
                            modes: [k, l],
                            probability: w,
                            first_loss_s: (j as f64 + tau) * p.fut_dt_s,
                            place_km: lerp(at(&pa), at(&pb), 0.5),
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
    let mut sum = 0.0;
    let cumulative = first_at
        .iter()
        .map(|&w| {
            sum += w;
            f64::clamp(sum, 0.0, 1.0)
        })
        .collect();
    let (p0, q0) = (current[a].map(f64::from), current[b].map(f64::from));
    let (h, v) = (o.horizontal_km, o.vertical_km);
    Some(Alert {
        inside_now: (q0[0] - p0[0]).hypot(q0[1] - p0[1]) < h && (q0[2] - p0[2]).abs() < v,
        a,
        b,
        probability: probability.clamp(0.0, 1.0),
        per_step: per_step.into_iter().map(|v| v.clamp(0.0, 1.0)).collect(),
        cumulative,
        step_s: p.fut_dt_s,
        earliest: earliest?,
        likely: likely?,
    })
}

/// Every pair's alert above the threshold, in the probe's order.
fn oracle(current: &[[f32; 3]], p: &Predictions, o: &ConflictOptions) -> Vec<Alert> {
    let n = current.len();
    let mut v: Vec<Alert> = (0..n)
        .flat_map(|a| (a + 1..n).map(move |b| (a, b)))
        .filter_map(|(a, b)| pair(current, p, a, b, o))
        .filter(|al| al.within(o.within_s) > o.threshold)
        .collect();
    v.sort_by(|x, y| {
        y.within(o.within_s)
            .total_cmp(&x.within(o.within_s))
            .then(y.probability.total_cmp(&x.probability))
            .then(x.earliest.first_loss_s.total_cmp(&y.earliest.first_loss_s))
            .then((x.a, x.b).cmp(&(y.a, y.b)))
    });
    v
}

/// `n` aircraft within `spread_km` of the origin, K = 5 curving paths each.
fn traffic(rng: &mut Rng, n: usize, spread_km: f64) -> (Vec<[f32; 3]>, Predictions) {
    let (modes, fut_len) = (5, 12);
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
            rng.range(-spread_km, spread_km),
            rng.range(-spread_km, spread_km),
            rng.range(0.3, 1.0),
        ];
        current.push(now.map(|v| v as f32));
        let raw: Vec<f64> = (0..modes).map(|_| rng.range(0.05, 1.0)).collect();
        let sum: f64 = raw.iter().sum();
        for r in &raw {
            let (speed, mut heading) = (rng.range(0.03, 0.07), rng.range(0.0, 6.3));
            let (turn, climb) = (rng.range(-0.3, 0.3), rng.range(-0.004, 0.004));
            let mut q = now;
            for _ in 0..fut_len {
                heading += turn;
                q = [
                    q[0] + 10.0 * speed * heading.cos(),
                    q[1] + 10.0 * speed * heading.sin(),
                    q[2] + 10.0 * climb,
                ];
                p.positions.push(q.map(|v| v as f32));
            }
            p.probabilities.push((r / sum) as f32);
        }
    }
    (current, p)
}

#[test]
fn the_pruned_probe_gives_the_oracles_alerts_bit_for_bit() {
    let seed = 23;
    let mut rng = Rng::new(seed);
    for (n, spread_km) in [(8, 2.0), (40, 5.0), (90, 12.0)] {
        let (current, p) = traffic(&mut rng, n, spread_km);
        for (threshold, within_s) in [(0.0, MAX_WITHIN_S), (0.2, 60.0), (0.5, 90.0)] {
            let o = ConflictOptions {
                threshold,
                within_s,
                ..Default::default()
            };
            let want = oracle(&current, &p, &o);
            let got = probe(&current, &p, &o).unwrap();
            assert!(
                !want.is_empty() || threshold > 0.0,
                "n = {n}: nothing to compare (seed {seed})"
            );
            assert_eq!(
                got, want,
                "n = {n}, threshold {threshold}, within {within_s} s (seed {seed})"
            );
            for al in &got {
                // The first losses by step: non-decreasing, ending at the probability, nothing
                // before the earliest loss's step.
                let c = &al.cumulative;
                assert!(c.windows(2).all(|w| w[0] <= w[1]), "{c:?}");
                assert!((c[c.len() - 1] - al.probability).abs() < 1e-12);
                let step = (al.earliest.first_loss_s / p.fut_dt_s) as usize;
                assert!(c[..step.min(c.len())].iter().all(|&v| v == 0.0), "{al:?}");
                assert!(al.within(within_s) > threshold);
            }
        }
    }
}
