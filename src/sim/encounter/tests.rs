//! The samplers against the models' own numbers, on the shipped files, with fixed printed seeds.
//!
//! Frequencies are checked by one rule ([`check_shares`]): over `n` draws the share of a bin of
//! probability `p` must be within 5 standard errors, `5·√(p(1−p)/n)`, of `p` (a false failure
//! about once in 1.7 million bins), and a bin of probability 0 must never be drawn.

use super::bn::{self, Prior, Start};
use super::network::{Network, Table};
use super::pair::{self, LOSS_FT, MAX_MISS_FT, SECONDS, TCA_S};
use super::track::{Track, Uncorrelated, KT_FTPS};
use super::values::Values;
use super::*;
use crate::rng::Rng;

const SEED: u64 = 20_260_601;
const SAMPLES: usize = 20_000;

/// Checks `counts` of `n` draws against the probabilities `want` by the module's rule.
fn check_shares(what: &str, counts: &[usize], n: usize, want: &[f64]) {
    let mut bad = Vec::new();
    for (b, (&c, &p)) in counts.iter().zip(want).enumerate() {
        let share = c as f64 / n as f64;
        let tol = 5.0 * (p * (1.0 - p) / n as f64).sqrt();
        let ok = if p == 0.0 {
            c == 0
        } else {
            (share - p).abs() <= tol
        };
        if !ok || share.is_nan() {
            bad.push(format!(
                "bin {b}: {share:.5} drawn, {p:.5} expected (±{tol:.5})"
            ));
        }
    }
    assert!(
        bad.is_empty(),
        "{what} (seed {SEED}, {n} draws): {} bins off: {}",
        bad.len(),
        bad.join("; ")
    );
}

/// `counts` normalized to probabilities.
fn normalized(counts: &[f64]) -> Vec<f64> {
    let total: f64 = counts.iter().sum();
    counts.iter().map(|c| c / total).collect()
}

/// Among `draws` (each the column of `table` it was drawn from and the bin drawn), those of the
/// most frequent column, against that column normalized.
fn check_busiest_column(what: &str, table: &Table, draws: &[(usize, usize)]) {
    let mut per_column = vec![0usize; table.columns()];
    for &(j, _) in draws {
        per_column[j] += 1;
    }
    let (j, &n) = per_column
        .iter()
        .enumerate()
        .max_by_key(|(_, &n)| n)
        .unwrap();
    let mut counts = vec![0; table.bins];
    for &(_, b) in draws.iter().filter(|(c, _)| *c == j) {
        counts[b] += 1;
    }
    check_shares(
        &format!("{what} in column {j}"),
        &counts,
        n,
        &normalized(table.column(j)),
    );
}

/// The exact marginal of every variable of `net` (each sampled from its table, presets in
/// `start`), by enumerating the joint distribution in topological order; an empty column is
/// uniform, as [`bn::sample`] draws it.
fn exact_marginals(net: &Network, start: &Start) -> Vec<Vec<f64>> {
    fn walk(
        net: &Network,
        start: &Start,
        depth: usize,
        p: f64,
        x: &mut Vec<usize>,
        out: &mut Vec<Vec<f64>>,
    ) {
        if depth == net.order.len() {
            for (v, &b) in x.iter().enumerate() {
                out[v][b] += p;
            }
            return;
        }
        let v = net.order[depth];
        if let Some(b) = start.get(v) {
            x[v] = b;
            return walk(net, start, depth + 1, p, x, out);
        }
        let table = net.tables[v].as_ref().unwrap();
        // The column by the layout the files document, written out apart from `Network::column`.
        let (mut j, mut stride) = (0, 1);
        for &q in &net.parents[v] {
            j += x[q] * stride;
            stride *= net.bins[q];
        }
        let col = table.counts[j * table.bins..(j + 1) * table.bins].to_vec();
        let total: f64 = col.iter().sum();
        for (b, c) in col.iter().enumerate() {
            let q = if total > 0.0 {
                c / total
            } else {
                1.0 / col.len() as f64
            };
            if q > 0.0 {
                x[v] = b;
                walk(net, start, depth + 1, p * q, x, out);
            }
        }
    }
    let mut out: Vec<Vec<f64>> = net.bins.iter().map(|&r| vec![0.0; r]).collect();
    let mut x = vec![0; net.labels.len()];
    walk(net, start, 0, 1.0, &mut x, &mut out);
    out
}

/// Counts of each variable's bins over `n` samples of `net`.
fn sampled_counts(net: &Network, start: &Start, n: usize, rng: &mut Rng) -> Vec<Vec<usize>> {
    let mut counts: Vec<Vec<usize>> = net.bins.iter().map(|&r| vec![0; r]).collect();
    let mut x = vec![0; net.labels.len()];
    for _ in 0..n {
        bn::sample(net, start, Prior::Constant(0.0), rng, &mut x);
        for (v, &b) in x.iter().enumerate() {
            counts[v][b] += 1;
        }
    }
    counts
}

#[test]
fn the_shipped_tables_agree_with_one_another_in_the_documented_layout() {
    // Where a variable's parents are another variable `w` and `w`'s own parents, the counts of
    // each of its columns add up to `w`'s count of that column's bin of `w`: true of counts
    // from one data set, and only if the layout (first parent fastest) is read right.
    for b in Builtin::ALL {
        let m = b.model().unwrap();
        let net = &m.initial;
        let mut checked = 0;
        for v in 0..net.labels.len() {
            let Some((&w, rest)) = net.parents[v].split_last() else {
                continue;
            };
            if net.parents[w] != rest {
                continue;
            }
            let (tv, tw) = (
                net.tables[v].as_ref().unwrap(),
                net.tables[w].as_ref().unwrap(),
            );
            for j in 0..tv.columns() {
                let (jw, bw) = (j % tw.columns(), j / tw.columns());
                let sum: f64 = tv.column(j).iter().sum();
                assert_eq!(
                    sum,
                    tw.column(jw)[bw],
                    "{} `{}` column {j}",
                    b.name(),
                    net.labels[v]
                );
                checked += 1;
            }
        }
        assert!(checked >= 16, "{}: {checked} columns", b.name());
    }
}

#[test]
fn root_variables_are_drawn_as_their_normalized_counts() {
    for b in Builtin::ALL {
        let m = b.model().unwrap();
        let net = &m.initial;
        let mut rng = Rng::new(SEED);
        let counts = sampled_counts(net, &Start::none(net), SAMPLES, &mut rng);
        let roots: Vec<usize> = (0..net.labels.len())
            .filter(|&v| net.parents[v].is_empty())
            .collect();
        assert!(!roots.is_empty());
        for v in roots {
            let want = normalized(net.tables[v].as_ref().unwrap().column(0));
            check_shares(
                &format!("{} `{}`", b.name(), net.labels[v]),
                &counts[v],
                SAMPLES,
                &want,
            );
        }
    }
}

#[test]
fn every_initial_variable_follows_the_networks_exact_marginal() {
    // The uncorrelated models' networks are small enough to enumerate (125,440 and 7,840 joint
    // states); with the 1200-code model's presets too.
    let uncor = Builtin::Uncor.model().unwrap();
    let glider = Builtin::Glider.model().unwrap();
    let preset = Start::none(&uncor.initial)
        .with(&uncor.initial, 0, 0)
        .unwrap()
        .with(&uncor.initial, 1, 3)
        .unwrap();
    let cases = [
        ("uncor", &uncor.initial, Start::none(&uncor.initial)),
        ("uncor G=1 A=4", &uncor.initial, preset),
        ("glider", &glider.initial, Start::none(&glider.initial)),
    ];
    for (name, net, start) in cases {
        let exact = exact_marginals(net, &start);
        let mut rng = Rng::new(SEED);
        let counts = sampled_counts(net, &start, SAMPLES, &mut rng);
        for v in 0..net.labels.len() {
            let total: f64 = exact[v].iter().sum();
            assert!(
                (total - 1.0).abs() < 1e-9,
                "{name}: marginal of {v} sums to {total}"
            );
            check_shares(
                &format!("{name} `{}`", net.labels[v]),
                &counts[v],
                SAMPLES,
                &exact[v],
            );
        }
    }
}

#[test]
fn terminal_variables_follow_their_column_given_the_sampled_parents() {
    // Too many joint states to enumerate: each non-root variable's bins among the samples whose
    // parents took their most frequent configuration, against that column normalized.
    let m = Builtin::Terminal.model().unwrap();
    let net = &m.initial;
    let mut rng = Rng::new(SEED);
    let mut draws = Vec::with_capacity(SAMPLES);
    let mut x = vec![0; net.labels.len()];
    for _ in 0..SAMPLES {
        bn::sample(
            net,
            &Start::none(net),
            Prior::Constant(0.0),
            &mut rng,
            &mut x,
        );
        draws.push(x.clone());
    }
    for v in (0..net.labels.len()).filter(|&v| !net.parents[v].is_empty()) {
        let table = net.tables[v].as_ref().unwrap();
        let pairs: Vec<(usize, usize)> = draws.iter().map(|d| (net.column(v, d), d[v])).collect();
        check_busiest_column(&format!("terminal `{}`", net.labels[v]), table, &pairs);
    }
}

#[test]
fn the_dynamic_network_steps_by_its_columns_given_the_current_state() {
    // One-second steps of the 1200-code model from many states: the (t+1) bins drawn under the
    // most frequent parent configuration, against that column.
    let m = Builtin::Uncor.model().unwrap();
    let t = m.transition.as_ref().unwrap();
    let net = &t.network;
    let mut rng = Rng::new(SEED);
    let mut x0 = vec![0; m.initial.labels.len()];
    let mut steps: Vec<(Vec<usize>, Vec<usize>)> = Vec::new();
    for _ in 0..SAMPLES / 20 {
        bn::sample(
            &m.initial,
            &Start::none(&m.initial),
            Prior::Constant(0.0),
            &mut rng,
            &mut x0,
        );
        let run = dbn::run(t, &x0, 21, Prior::Constant(0.0), &mut rng);
        for k in 0..20 {
            let now = run.bins[k * run.n..(k + 1) * run.n].to_vec();
            let next = run.bins[(k + 1) * run.n..(k + 2) * run.n].to_vec();
            steps.push((now, next));
        }
    }
    for (i, next) in t.next.iter().enumerate() {
        let Some(j) = *next else { continue };
        let table = net.tables[j].as_ref().unwrap();
        let state = |now: &[usize]| {
            let mut x = vec![0; net.labels.len()];
            x[..now.len()].copy_from_slice(now);
            net.column(j, &x)
        };
        let pairs: Vec<(usize, usize)> = steps
            .iter()
            .map(|(now, after)| (state(now), after[i]))
            .collect();
        check_busiest_column(&format!("uncor `{}` step", net.labels[j]), table, &pairs);
    }
}

/// The largest magnitude a variable's edges allow.
fn edge_max(v: &Values) -> f64 {
    let (lo, hi) = v.range().unwrap();
    lo.abs().max(hi.abs())
}

/// Checks `t` against its limits from its points alone: speed, climb and turn between seconds.
fn check_track(name: &str, m: &Model, u: &Uncorrelated, t: &Track) {
    let l = t.limits;
    let (max_fpm, max_turn) = (
        edge_max(&m.values[u.kin.vertical]),
        edge_max(&m.values[u.kin.turn]),
    );
    assert_eq!(t.points.len(), SECONDS + 1);
    for k in 0..SECONDS {
        let (a, b) = (t.points[k], t.points[k + 1]);
        let kt = (b[0] - a[0]).hypot(b[1] - a[1]) / KT_FTPS;
        assert!(
            (kt - t.speed_kt[k]).abs() < 1e-6,
            "{name} s {k}: {kt} kt flown, {} kt",
            t.speed_kt[k]
        );
        assert!(
            kt >= l.speed_kt.0 - 1e-9 && kt <= l.speed_kt.1 + 1e-9,
            "{name} s {k}: {kt} kt, limits {l:?}"
        );
        let fpm = (b[2] - a[2]) * 60.0;
        assert!(
            fpm.abs() <= l.vertical_fpm.min(max_fpm) + 1e-6,
            "{name} s {k}: {fpm} ft/min"
        );
        assert!(
            b[2] >= l.agl_ft.0 && b[2] <= l.agl_ft.1,
            "{name} s {k}: {} ft",
            b[2]
        );
        if k + 2 <= SECONDS {
            let c = t.points[k + 2];
            let (h1, h2) = (
                (b[0] - a[0]).atan2(b[1] - a[1]),
                (c[0] - b[0]).atan2(c[1] - b[1]),
            );
            let turn = (h2 - h1 + 3.0 * std::f64::consts::PI).rem_euclid(std::f64::consts::TAU)
                - std::f64::consts::PI;
            assert!(
                turn.to_degrees().abs() <= max_turn + 1e-6,
                "{name} s {k}: turns {}°/s",
                turn.to_degrees()
            );
        }
    }
}

#[test]
fn tracks_keep_the_models_dynamic_limits() {
    for b in [Builtin::Uncor, Builtin::Glider] {
        let m = b.model().unwrap();
        let u = Uncorrelated::new(&m).unwrap();
        let mut rng = Rng::new(SEED);
        let mut stats = Stats::default();
        let start = Start::none(&m.initial);
        for i in 0..200 {
            let t = u.track(&start, SECONDS, &mut rng, &mut stats).unwrap();
            check_track(&format!("{} track {i} (seed {SEED})", b.name()), &m, &u, &t);
        }
        assert_eq!(stats.drawn - stats.rejected, 200);
    }
}

#[test]
fn placed_pairs_have_the_drawn_miss_distances_at_the_drawn_time() {
    let m = Builtin::Uncor.model().unwrap();
    let u = Uncorrelated::new(&m).unwrap();
    let mut rng = Rng::new(SEED);
    let mut stats = Stats::default();
    let start = Start::none(&m.initial);
    let mut placed = 0;
    for _ in 0..300 {
        let own = u.track(&start, SECONDS, &mut rng, &mut stats).unwrap();
        let int = u.track(&start, SECONDS, &mut rng, &mut stats).unwrap();
        let tca = TCA_S.0 + rng.below(TCA_S.1 - TCA_S.0 + 1);
        let (hmd, vmd) = pair::draw_miss(&mut rng);
        let Some(e) = pair::place(&own, &int, tca, hmd, vmd, &mut rng) else {
            continue;
        };
        placed += 1;
        let [(_, a), (_, b)] = &e.tracks;
        let range = |k: usize| (b[k][0] - a[k][0]).hypot(b[k][1] - a[k][1]);
        assert!(
            (range(tca) - hmd).abs() < 1e-6,
            "{} drawn, {} at t_ca",
            hmd,
            range(tca)
        );
        assert!(((b[tca][2] - a[tca][2]).abs() - vmd).abs() < 1e-6);
        assert_eq!((e.tca_s, e.hmd_ft.to_bits()), (tca, range(tca).to_bits()));
        assert!(
            (0..=SECONDS).all(|k| range(k) >= range(tca)),
            "closest approach is at t_ca"
        );
        // The tracks are turned and moved, never reshaped.
        for (orig, placed) in [(&own.points, a), (&int.points, b)] {
            for k in 0..SECONDS {
                let step = |p: &[[f64; 3]]| (p[k + 1][0] - p[k][0]).hypot(p[k + 1][1] - p[k][1]);
                assert!((step(orig) - step(placed)).abs() < 1e-6);
            }
        }
    }
    assert!(placed > 250, "{placed} of 300 pairs placed (seed {SEED})");
}

#[test]
fn about_half_the_encounters_lose_separation_and_all_are_within_the_drawn_box() {
    for b in [Builtin::Uncor, Builtin::Glider] {
        let m = b.model().unwrap();
        let g = Generator::new(&m, b.presets()).unwrap();
        let mut stats = Stats::default();
        let n = 2000;
        let mut losses = 0;
        for k in 0..n {
            let e = g.encounter(SEED, k, &mut stats).unwrap();
            assert!((TCA_S.0..=TCA_S.1).contains(&e.tca_s));
            assert!(e.hmd_ft <= MAX_MISS_FT.0 && e.vmd_ft.abs() <= MAX_MISS_FT.1 + 1e-9);
            losses += usize::from(e.loses(LOSS_FT.0, LOSS_FT.1));
        }
        // Drawn with probability ½; placement refusals move it a little: within 5 standard
        // errors of ½ (0.056 at n = 2000).
        let share = losses as f64 / n as f64;
        assert!(
            (share - 0.5).abs() < 5.0 * (0.25 / n as f64).sqrt(),
            "{}: {share} (seed {SEED})",
            b.name()
        );
    }
}

#[test]
fn encounters_are_the_same_for_a_seed_and_differ_between_seeds() {
    for b in Builtin::ALL {
        let m = b.model().unwrap();
        let g = Generator::new(&m, b.presets()).unwrap();
        let mut s = Stats::default();
        let e1 = g.encounter(SEED, 3, &mut s).unwrap();
        assert_eq!(e1, g.encounter(SEED, 3, &mut s).unwrap());
        assert_ne!(e1, g.encounter(SEED + 1, 3, &mut s).unwrap());
        assert_ne!(e1, g.encounter(SEED, 4, &mut s).unwrap());
    }
}

#[test]
fn terminal_encounters_fly_the_sampled_geometry_near_the_runway() {
    let m = Builtin::Terminal.model().unwrap();
    let g = Generator::new(&m, Builtin::Terminal.presets()).unwrap();
    let mut stats = Stats::default();
    for k in 0..300 {
        let e = g.encounter(SEED, k, &mut stats).unwrap();
        let [(fa, a), (fb, b)] = &e.tracks;
        let (from, to) = ((*fa).max(*fb), (fa + a.len()).min(fb + b.len()));
        assert!(to >= from + terminal::MIN_OVERLAP_S);
        assert!(e.tca_s.abs_diff(90) <= 30 + terminal::MAX_CPA_SHIFT_S);
        for p in a.iter().chain(b) {
            assert!(p[2] >= 0.0 && p[0].hypot(p[1]) < 20.0 * 6076.115, "{p:?}");
        }
        // The ownship flies the approach or departure path: along x, never past the runway.
        assert!(a
            .iter()
            .all(|p| p[0] <= terminal::RUNWAY_NM * 6076.115 + 1e-6));
        let range = |t: usize| {
            let (p, q) = (a[t - fa], b[t - fb]);
            (q[0] - p[0]).hypot(q[1] - p[1])
        };
        assert!((from..to).all(|t| range(t) >= e.hmd_ft));
    }
}

#[test]
fn a_set_is_written_whole_with_its_layout_and_read_back() {
    let m = Builtin::Glider.model().unwrap();
    let g = Generator::new(&m, &[]).unwrap();
    let dir = std::env::temp_dir().join(format!("ascent-encounter-set-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("set.csv");
    let place = set::Placement {
        scene: crate::Scene::kbtp(),
        field_ft: 1248.0,
    };
    for bad in [0, set::MAX_ENCOUNTERS + 1] {
        assert!(set::write(&path, &g, bad, SEED, &place).is_err());
        assert!(!path.exists(), "nothing is written for {bad} encounters");
    }
    let s = set::write(&path, &g, 3, SEED, &place).unwrap();
    assert_eq!((s.encounters, s.rows), (3, 3 * 2 * (SECONDS + 1)));
    let text = std::fs::read_to_string(&path).unwrap();
    assert!(text.starts_with("time_s,id,lat,lon,alt_ft\n"));
    let second: Vec<&str> = text.lines().filter(|l| l.starts_with("270,")).collect();
    assert_eq!(second.len(), 2);
    assert!(second[0].starts_with("270,e000001a,") && second[1].starts_with("270,e000001b,"));
    let read = crate::data::geodetic_csv::read(&path, &crate::Scene::kbtp()).unwrap();
    let tracks = read.scene.tracks();
    assert_eq!(tracks.len(), 6);
    assert!(tracks.values().all(|t| t.len() == SECONDS + 1));
    assert_eq!(read.samples, s.rows);
    // Encounter 1's points come back where they were put (to the CSV's 1 cm and 0.1 ft).
    let e = g.encounter(SEED, 1, &mut Stats::default()).unwrap();
    let mut again = String::new();
    set::rows(&e, 1, &place, &mut again);
    assert!(text.contains(&again));
    std::fs::remove_dir_all(&dir).unwrap();
}
