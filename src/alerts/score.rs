//! One alert system's alerts against the truth: how far ahead each loss of separation was
//! warned of, which were missed, and how many alerts were followed by no loss at all.
//!
//! - A loss is **warned L s ahead** when the pair was alerted at every update from L s before
//!   its onset up to the last update before it (an alert that lapses and comes back counts from
//!   its return), L at most the look-ahead. L = 0 when the last update before the onset had no
//!   alert.
//! - A loss is **missed** when the pair had no alert at any update within the system's horizon
//!   before the onset.
//! - An alerted pair-update at t is a **nuisance** when the pair is not inside the volume at any
//!   second of [t, t + horizon]; it is **unjudged** when the recording ends before t + horizon
//!   without a loss (what came next is unknown). An aircraft that leaves the recording (landed,
//!   out of range) has no loss after it.
//! - An **episode** is a run of consecutive updates alerting one pair; a nuisance when no loss
//!   falls between its first update and its last plus the horizon.

use std::collections::HashMap;

use super::truth::{Pair, Truth};

/// The updates at which one system alerted each pair, at one level.
#[derive(Clone, Debug, Default)]
pub struct Alerted {
    by_pair: HashMap<Pair, Vec<u32>>,
    count: usize,
}

impl Alerted {
    /// Records that `p` was alerted at update `u` (updates in ascending order, each pair once
    /// per update).
    pub fn push(&mut self, u: u32, p: Pair) {
        let v = self.by_pair.entry(p).or_default();
        if v.last() != Some(&u) {
            v.push(u);
            self.count += 1;
        }
    }

    /// Alerted pair-updates.
    pub fn len(&self) -> usize {
        self.count
    }

    pub fn is_empty(&self) -> bool {
        self.count == 0
    }

    /// Whether `p` was alerted at update `u`.
    pub fn contains(&self, u: u32, p: Pair) -> bool {
        self.by_pair
            .get(&p)
            .is_some_and(|v| v.binary_search(&u).is_ok())
    }
}

/// Quantiles of a distribution, s.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize)]
pub struct Quantiles {
    pub count: usize,
    pub p10: Option<f64>,
    pub p25: Option<f64>,
    pub median: Option<f64>,
    pub p75: Option<f64>,
    pub p90: Option<f64>,
}

impl Quantiles {
    /// Nearest-rank quantiles of `v`.
    pub fn of(v: &[f64]) -> Quantiles {
        let mut s: Vec<f64> = v.to_vec();
        s.sort_by(f64::total_cmp);
        let q = |f: f64| {
            (!s.is_empty()).then(|| s[((f * s.len() as f64).ceil() as usize).clamp(1, s.len()) - 1])
        };
        Quantiles {
            count: s.len(),
            p10: q(0.1),
            p25: q(0.25),
            median: q(0.5),
            p75: q(0.75),
            p90: q(0.9),
        }
    }
}

/// One system's figures at one level.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize)]
pub struct Score {
    /// Loss onsets in the recording (the same for every system).
    pub losses: usize,
    pub warned_15_s: usize,
    pub warned_30_s: usize,
    /// Losses not warned at least 30 s ahead (the figure the target halves).
    pub not_warned_30_s: usize,
    pub missed: usize,
    /// Each loss's lead, s, in the order of the truth's onsets (0: not warned).
    pub lead_s: Vec<f64>,
    /// The leads of the losses warned at all (lead above 0).
    pub lead_warned_s: Quantiles,
    pub alerted_pair_updates: usize,
    pub alerted_pair_updates_per_hour: f64,
    pub nuisance_pair_updates: usize,
    pub unjudged_pair_updates: usize,
    /// Nuisance share of the judged pair-updates (None when none were judged).
    pub nuisance_share: Option<f64>,
    /// Nuisance pair-updates per hour.
    pub nuisance_per_hour: f64,
    pub episodes: usize,
    pub episodes_per_hour: f64,
    pub nuisance_episodes: usize,
    pub unjudged_episodes: usize,
    pub nuisance_episode_share: Option<f64>,
}

/// Scores `alerted` (update indices into `times`, s on the recording's clock) against `truth`
/// for a system whose alerts look `horizon_s` ahead; `hours` is the time the updates covered.
pub fn score(alerted: &Alerted, times: &[f64], truth: &Truth, horizon_s: f64, hours: f64) -> Score {
    let mut s = Score {
        losses: truth.onsets.len(),
        ..Score::default()
    };
    for o in &truth.onsets {
        let onset = o.time_s as f64;
        // The last update before the onset, then back while the pair stays alerted.
        let before = times.partition_point(|&t| t < onset);
        let mut lead = 0.0;
        let mut u = before;
        // Back while alerted, no further than the look-ahead: an alert held longer before it
        // was not this loss's warning.
        while u > 0 && times[u - 1] >= onset - horizon_s && alerted.contains((u - 1) as u32, o.pair)
        {
            u -= 1;
            lead = onset - times[u];
        }
        let first = times.partition_point(|&t| t < onset - horizon_s);
        let any = (first..before).any(|u| alerted.contains(u as u32, o.pair));
        s.missed += usize::from(!any);
        s.warned_15_s += usize::from(lead >= 15.0);
        s.warned_30_s += usize::from(lead >= 30.0);
        s.lead_s.push(lead);
    }
    s.not_warned_30_s = s.losses - s.warned_30_s;
    let warned: Vec<f64> = s.lead_s.iter().copied().filter(|&l| l > 0.0).collect();
    s.lead_warned_s = Quantiles::of(&warned);
    // Deterministic order for the episodes (HashMap order does not matter to the counts).
    for (&p, us) in &alerted.by_pair {
        s.alerted_pair_updates += us.len();
        let verdict = |from: f64, to: f64| match truth.loss_within(p, from, to) {
            Some(_) => Some(false),
            None if truth.covers(to) => Some(true),
            None => None,
        };
        for &u in us {
            let t = times[u as usize];
            match verdict(t, t + horizon_s) {
                Some(true) => s.nuisance_pair_updates += 1,
                Some(false) => {}
                None => s.unjudged_pair_updates += 1,
            }
        }
        let mut i = 0;
        while i < us.len() {
            let mut j = i;
            while j + 1 < us.len() && us[j + 1] == us[j] + 1 {
                j += 1;
            }
            s.episodes += 1;
            match verdict(times[us[i] as usize], times[us[j] as usize] + horizon_s) {
                Some(true) => s.nuisance_episodes += 1,
                Some(false) => {}
                None => s.unjudged_episodes += 1,
            }
            i = j + 1;
        }
    }
    let share = |n: usize, of: usize| (of > 0).then(|| n as f64 / of as f64);
    s.nuisance_share = share(
        s.nuisance_pair_updates,
        s.alerted_pair_updates - s.unjudged_pair_updates,
    );
    s.nuisance_episode_share = share(s.nuisance_episodes, s.episodes - s.unjudged_episodes);
    let per_hour = |n: usize| if hours > 0.0 { n as f64 / hours } else { 0.0 };
    s.alerted_pair_updates_per_hour = per_hour(s.alerted_pair_updates);
    s.nuisance_per_hour = per_hour(s.nuisance_pair_updates);
    s.episodes_per_hour = per_hour(s.episodes);
    s
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::data::Icao;

    /// A head-on pair entering the volume at 48 s (see truth's test), then holding 2 km apart;
    /// updates every second.
    fn head_on() -> Truth {
        let mut s = Vec::new();
        for t in 0..400i64 {
            let x = 0.1 * t.min(60) as f64;
            s.push((Icao(1), t, [x, 0.0, 1.0]));
            s.push((Icao(2), t, [10.0 - x, 0.0, 1.1]));
            s.push((Icao(3), t, [50.0, 0.0, 1.0]));
            s.push((Icao(4), t, [50.0, 3.0, 1.0]));
        }
        Truth::new(&s, 0.4572, 0.1372).unwrap()
    }

    #[test]
    fn leads_misses_and_nuisance_follow_their_definitions() {
        let truth = head_on();
        assert_eq!(truth.onsets.len(), 1);
        let times: Vec<f64> = (0..400).map(f64::from).collect();
        let p12 = (Icao(1), Icao(2));
        let p34 = (Icao(3), Icao(4));
        // Alerted 10..=47 with a lapse at 20: the lead counts from 21, 27 s ahead.
        let mut a = Alerted::default();
        for u in (10..48).filter(|&u| u != 20) {
            a.push(u, p12);
        }
        // A pair that never loses separation, alerted for 5 updates: one nuisance episode.
        for u in 100..105 {
            a.push(u, p34);
        }
        // The last updates: the horizon runs past the recording's end, unjudged.
        a.push(390, p34);
        let s = score(&a, &times, &truth, 120.0, 400.0 / 3600.0);
        assert_eq!(s.lead_s, vec![27.0]);
        assert_eq!((s.warned_15_s, s.warned_30_s, s.missed), (1, 0, 0));
        assert_eq!(s.not_warned_30_s, 1);
        assert_eq!(s.alerted_pair_updates, 37 + 5 + 1);
        assert_eq!(s.nuisance_pair_updates, 5);
        assert_eq!(s.unjudged_pair_updates, 1);
        assert_eq!(
            (s.episodes, s.nuisance_episodes, s.unjudged_episodes),
            (4, 1, 1)
        );
        assert!((s.alerted_pair_updates_per_hour - 43.0 * 9.0).abs() < 1e-9);
        assert_eq!(s.nuisance_share, Some(5.0 / 42.0));
        // Nothing alerted: the loss is missed, lead 0.
        let none = score(&Alerted::default(), &times, &truth, 120.0, 1.0);
        assert_eq!(
            (none.missed, none.lead_s[0], none.nuisance_share),
            (1, 0.0, None)
        );
        // Alerted only long before the horizon: still missed.
        let mut early = Alerted::default();
        early.push(0, p12);
        assert_eq!(score(&early, &times, &truth, 30.0, 1.0).missed, 1);
        assert_eq!(score(&early, &times, &truth, 120.0, 1.0).missed, 0);
    }

    #[test]
    fn quantiles_are_nearest_rank() {
        let q = Quantiles::of(&[5.0, 1.0, 3.0, 2.0, 4.0]);
        assert_eq!((q.p10, q.median, q.p90), (Some(1.0), Some(3.0), Some(5.0)));
        assert_eq!(Quantiles::of(&[]).median, None);
    }
}
