//! Alert tiers with hysteresis, as avionics do: each update's alerts are graded advisory, caution
//! or warning from the probability and the predicted time to the first loss of separation; a
//! pair's tier rises only when the grade holds in [`TierPolicy::raise_of`] of the last
//! [`TierPolicy::window`] updates, and falls only after it has not held for
//! [`TierPolicy::hold_s`]. So one noisy update neither raises an alarm nor silences one.
//!
//! A pair inside the separation volume at every update for [`TierPolicy::together_s`] is flying
//! together on purpose (a glider on tow behind its towplane, a formation, two gliders circling
//! in one thermal): it stays an advisory while it stays inside, so the cockpit is told once, not
//! alarmed all the way. So is a pair first alerted already inside the volume and moving together
//! ([`TOGETHER_RELATIVE_KT`]): a tow lifting off.

use std::collections::{BTreeMap, VecDeque};

use crate::error::{Error, Result};

/// How urgent an alert is (ordered: `Warning` is the most urgent).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, PartialOrd, Ord, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Tier {
    #[default]
    None,
    Advisory,
    Caution,
    Warning,
}

impl std::fmt::Display for Tier {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Tier::None => "none",
            Tier::Advisory => "advisory",
            Tier::Caution => "caution",
            Tier::Warning => "warning",
        })
    }
}

/// The grades and the hysteresis (docs/LIVE.md, "What an alert means").
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TierPolicy {
    /// Caution: at least this probability and a first loss within `caution_s`.
    pub caution_probability: f64,
    pub caution_s: f64,
    /// Warning: at least this probability and a first loss within `warning_s`.
    pub warning_probability: f64,
    pub warning_s: f64,
    /// Updates looked back over (at most 16).
    pub window: usize,
    /// Of which the grade must hold in at least this many to raise the tier.
    pub raise_of: usize,
    /// A tier stays at least this long after it last held, s.
    pub hold_s: f64,
    /// A pair inside the volume at every update for at least this long is together on purpose:
    /// an advisory at most until it is outside at an update, s (0: never).
    pub together_s: f64,
}

impl Default for TierPolicy {
    /// Every alert (a first loss within the probe's look-ahead more likely than its threshold)
    /// is an advisory; a first loss within 60 s 50 % likely a caution, within 30 s 50 % likely
    /// a warning; raised on 2 of the last 4 updates, held 8 s. The caution's probability is the
    /// point of the development sets' operating curve chosen in docs/LIVE.md; the warning takes
    /// it at half the look-ahead. A pair inside the volume for 30 s is together on purpose.
    fn default() -> Self {
        TierPolicy {
            caution_probability: 0.5,
            caution_s: 60.0,
            warning_probability: 0.5,
            warning_s: 30.0,
            window: 4,
            raise_of: 2,
            hold_s: 8.0,
            together_s: 30.0,
        }
    }
}

impl TierPolicy {
    /// Checks every field against its range.
    pub fn validate(&self) -> Result<()> {
        let p = |v: f64| (0.0..=1.0).contains(&v);
        let s = |v: f64| v > 0.0 && v <= 3600.0;
        let ok = p(self.caution_probability)
            && p(self.warning_probability)
            && self.warning_probability >= self.caution_probability
            && s(self.caution_s)
            && s(self.warning_s)
            && self.warning_s <= self.caution_s
            && (1..=16).contains(&self.window)
            && (1..=self.window).contains(&self.raise_of)
            && (0.0..=600.0).contains(&self.hold_s)
            && (0.0..=3600.0).contains(&self.together_s);
        if ok {
            Ok(())
        } else {
            Err(Error::Config(format!(
                "alert tiers {self:?}: probabilities in [0, 1] with warning ≥ caution, times in (0, 3600] s with warning ≤ caution, 1 ≤ raise_of ≤ window ≤ 16, hold 0 to 600 s, together 0 to 3600 s"
            )))
        }
    }

    /// The grade of one update's alert from `within(s)`, its probability of a first loss of
    /// separation within s seconds ([`crate::conflict::Alert::within`]).
    pub fn grade(&self, within: impl Fn(f64) -> f64) -> Tier {
        if within(self.warning_s) >= self.warning_probability {
            Tier::Warning
        } else if within(self.caution_s) >= self.caution_probability {
            Tier::Caution
        } else {
            Tier::Advisory
        }
    }
}

/// One update's alert of a pair, as [`Tiers::update`] takes it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PairGrade<'a> {
    /// The two aircraft's ids (either order).
    pub a: &'a str,
    pub b: &'a str,
    /// Its grade ([`TierPolicy::grade`]).
    pub grade: Tier,
    /// Inside the volume now ([`crate::conflict::Alert::inside_now`]).
    pub inside_now: bool,
    /// How fast one moves relative to the other, horizontally, over the last seconds, kt
    /// ([`crate::live::update::relative_kt`]).
    pub relative_kt: f64,
}

/// A pair first alerted inside the volume, moving relative to each other slower than this, kt,
/// is together on purpose from its first update: a glider and its towplane lifting off, a
/// formation taking off or coming into coverage together. A pair that flew into the volume was
/// alerted before it was inside.
pub const TOGETHER_RELATIVE_KT: f64 = 20.0;

/// One pair's recent grades and its tier.
#[derive(Clone, Debug, Default)]
struct PairState {
    grades: VecDeque<Tier>,
    tier: Tier,
    /// When the tier last held by the 2-of-4 rule, s.
    held_at_s: f64,
    /// The first of the updates in a row, up to now, at which the pair was inside the volume.
    inside_since_s: Option<f64>,
}

impl PairState {
    fn together(&self, now_s: f64, policy: &TierPolicy) -> bool {
        policy.together_s > 0.0
            && self
                .inside_since_s
                .is_some_and(|s| now_s - s >= policy.together_s)
    }
}

/// The tier of every pair, by the pair's two ids (in order).
#[derive(Clone, Debug, Default)]
pub struct Tiers {
    policy: TierPolicy,
    pairs: BTreeMap<(String, String), PairState>,
}

impl Tiers {
    pub fn new(policy: TierPolicy) -> Result<Tiers> {
        policy.validate()?;
        Ok(Tiers {
            policy,
            pairs: BTreeMap::new(),
        })
    }

    /// The policy the tiers follow.
    pub fn policy(&self) -> &TierPolicy {
        &self.policy
    }

    /// Takes one update at `time_s`: its `alerts`, each pair once. Returns the tier of each of
    /// them, in their order; pairs without an alert now are graded `None` for this update and
    /// forgotten once their tier has fallen. A pair together on purpose ([`Tiers::together`])
    /// is an advisory at most, at once.
    pub fn update(&mut self, time_s: f64, alerts: &[PairGrade]) -> Vec<Tier> {
        let pol = self.policy;
        let mut now: BTreeMap<(String, String), (Tier, bool)> = BTreeMap::new();
        for al in alerts {
            let (a, b) = (al.a, al.b);
            let key = (a.min(b).to_string(), a.max(b).to_string());
            if !self.pairs.contains_key(&key) {
                // New and already inside, barely moving apart: together from the start.
                let together = al.inside_now && al.relative_kt < TOGETHER_RELATIVE_KT;
                let st = PairState {
                    inside_since_s: together.then_some(time_s - pol.together_s),
                    ..PairState::default()
                };
                self.pairs.insert(key.clone(), st);
            }
            now.insert(key, (al.grade, al.inside_now));
        }
        for (key, st) in self.pairs.iter_mut() {
            let (mut g, inside) = now.get(key).copied().unwrap_or((Tier::None, false));
            st.inside_since_s = if inside {
                st.inside_since_s.or(Some(time_s))
            } else {
                None
            };
            let together = st.together(time_s, &pol);
            if together {
                g = g.min(Tier::Advisory);
                for old in &mut st.grades {
                    *old = (*old).min(Tier::Advisory);
                }
                st.tier = st.tier.min(Tier::Advisory);
            }
            if st.grades.len() == pol.window {
                st.grades.pop_front();
            }
            st.grades.push_back(g);
            // The highest tier held in at least raise_of of the window.
            let mut held = Tier::None;
            for t in [Tier::Advisory, Tier::Caution, Tier::Warning] {
                if st.grades.iter().filter(|&&g| g >= t).count() >= pol.raise_of {
                    held = t;
                }
            }
            if held >= st.tier {
                st.tier = held;
                if held > Tier::None {
                    st.held_at_s = time_s;
                }
            } else if time_s - st.held_at_s >= pol.hold_s {
                // Falls to what still holds (and is held from now at that level).
                st.tier = held;
                st.held_at_s = time_s;
            }
        }
        self.pairs
            .retain(|_, st| st.tier > Tier::None || st.grades.iter().any(|&g| g > Tier::None));
        alerts
            .iter()
            .map(|al| self.state(al.a, al.b).map_or(Tier::None, |st| st.tier))
            .collect()
    }

    fn state(&self, a: &str, b: &str) -> Option<&PairState> {
        let key = if a <= b { (a, b) } else { (b, a) };
        self.pairs.get(&(key.0.to_string(), key.1.to_string()))
    }

    /// Whether the pair `a`, `b` was together on purpose at the last update: inside the
    /// volume at every update for at least [`TierPolicy::together_s`].
    pub fn together(&self, a: &str, b: &str, now_s: f64) -> bool {
        self.state(a, b)
            .is_some_and(|st| st.together(now_s, &self.policy))
    }

    /// The pairs with a tier now, most urgent first: what an output that lists every active
    /// alert (including those held after their last alert) reads.
    pub fn active(&self) -> Vec<(&str, &str, Tier)> {
        let mut v: Vec<_> = self
            .pairs
            .iter()
            .filter(|(_, st)| st.tier > Tier::None)
            .map(|((a, b), st)| (a.as_str(), b.as_str(), st.tier))
            .collect();
        v.sort_by_key(|x| std::cmp::Reverse(x.2));
        v
    }

    /// Pairs remembered (bounded by the alerts of the last `window` updates and the held ones).
    pub fn len(&self) -> usize {
        self.pairs.len()
    }

    pub fn is_empty(&self) -> bool {
        self.pairs.is_empty()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The grade of an alert whose first loss is `p` likely at `s` seconds (and not before).
    fn graded(p: f64, s: f64) -> Tier {
        TierPolicy::default().grade(|within| if within >= s { p } else { 0.0 })
    }

    fn run(tiers: &mut Tiers, t: f64, alert: Option<(f64, f64)>) -> Tier {
        let v: Vec<_> = alert
            .map(|(p, s)| PairGrade {
                a: "a00001",
                b: "a00002",
                grade: graded(p, s),
                inside_now: false,
                relative_kt: 200.0,
            })
            .into_iter()
            .collect();
        tiers.update(t, &v);
        tiers
            .active()
            .first()
            .map_or(Tier::None, |&(_, _, tier)| tier)
    }

    #[test]
    fn grades_follow_probability_and_time_to_loss() {
        assert_eq!(graded(0.9, 10.0), Tier::Warning);
        assert_eq!(graded(0.9, 45.0), Tier::Caution);
        assert_eq!(graded(0.5, 60.0), Tier::Caution);
        assert_eq!(graded(0.45, 60.0), Tier::Advisory);
        assert_eq!(graded(0.4, 10.0), Tier::Advisory);
        assert_eq!(graded(0.2, 10.0), Tier::Advisory);
        assert_eq!(graded(0.9, 100.0), Tier::Advisory);
        // A probability spread over the horizon: 20 % by 30 s, 60 % by 60 s.
        let spread = |s: f64| {
            if s >= 60.0 {
                0.6
            } else if s >= 30.0 {
                0.2
            } else {
                0.0
            }
        };
        assert_eq!(TierPolicy::default().grade(spread), Tier::Caution);
    }

    #[test]
    fn one_update_neither_raises_nor_silences_and_a_tier_is_held() {
        let mut t = Tiers::new(TierPolicy::default()).unwrap();
        let warn = Some((0.9, 10.0));
        // One warning alone: nothing yet; the second within four updates raises it.
        assert_eq!(run(&mut t, 0.0, warn), Tier::None);
        assert_eq!(run(&mut t, 1.0, None), Tier::None);
        assert_eq!(run(&mut t, 2.0, warn), Tier::Warning);
        // A missed update does not silence it.
        assert_eq!(run(&mut t, 3.0, None), Tier::Warning);
        assert_eq!(run(&mut t, 4.0, warn), Tier::Warning);
        // Then the alerts stop: 2 of 4 no longer holds after t = 5, the tier is held 8 s after
        // it last held (t = 5), so it falls at t = 13.
        let mut fell_at = None;
        for k in 5..20 {
            if run(&mut t, k as f64, None) == Tier::None && fell_at.is_none() {
                fell_at = Some(k);
            }
        }
        assert_eq!(fell_at, Some(13));
        assert!(t.is_empty(), "a pair whose tier fell is forgotten");
    }

    #[test]
    fn a_tier_is_held_then_falls_to_what_still_holds_and_rises_at_once() {
        let mut t = Tiers::new(TierPolicy::default()).unwrap();
        for k in 0..4 {
            run(&mut t, k as f64, Some((0.9, 10.0)));
        }
        assert_eq!(run(&mut t, 4.0, Some((0.2, 100.0))), Tier::Warning);
        // Advisories go on: the warning is held 8 s, then it is an advisory.
        let mut seen = Vec::new();
        for k in 5..16 {
            seen.push(run(&mut t, k as f64, Some((0.2, 100.0))));
        }
        assert_eq!(seen[0], Tier::Warning);
        assert_eq!(*seen.last().unwrap(), Tier::Advisory);
        // A warning twice again raises it straight back.
        run(&mut t, 16.0, Some((0.9, 10.0)));
        assert_eq!(run(&mut t, 17.0, Some((0.9, 10.0))), Tier::Warning);
    }

    #[test]
    fn pairs_are_the_same_whichever_id_comes_first_and_bad_policies_are_refused() {
        let mut t = Tiers::new(TierPolicy::default()).unwrap();
        let warn = |a, b| PairGrade {
            a,
            b,
            grade: Tier::Warning,
            inside_now: false,
            relative_kt: 200.0,
        };
        t.update(0.0, &[warn("b", "a")]);
        let got = t.update(1.0, &[warn("a", "b")]);
        assert_eq!(got, [Tier::Warning]);
        for bad in [
            TierPolicy {
                raise_of: 5,
                ..TierPolicy::default()
            },
            TierPolicy {
                warning_probability: 0.1,
                ..TierPolicy::default()
            },
            TierPolicy {
                hold_s: f64::NAN,
                ..TierPolicy::default()
            },
            TierPolicy {
                together_s: -1.0,
                ..TierPolicy::default()
            },
        ] {
            assert!(Tiers::new(bad).is_err(), "{bad:?}");
        }
    }

    #[test]
    fn a_pair_inside_the_volume_for_the_together_time_is_an_advisory_until_it_is_outside() {
        let mut t = Tiers::new(TierPolicy::default()).unwrap();
        let inside = |grade, inside_now| PairGrade {
            a: "tow",
            b: "glider",
            grade,
            inside_now,
            relative_kt: 150.0,
        };
        // Inside from t = 0, a warning at every update: a warning until 30 s inside, then an
        // advisory at once, for as long as they stay inside.
        let mut seen = Vec::new();
        for k in 0..60 {
            let got = t.update(k as f64, &[inside(Tier::Warning, true)]);
            seen.push(got[0]);
            assert_eq!(t.together("glider", "tow", k as f64), k >= 30, "t = {k}");
        }
        assert!(seen[1..30].iter().all(|&x| x == Tier::Warning), "{seen:?}");
        assert!(seen[30..].iter().all(|&x| x == Tier::Advisory), "{seen:?}");
        // Outside at one update (the tow released, say), then a warning again: it counts afresh,
        // and rises by the 2-of-4 rule.
        assert_eq!(
            t.update(60.0, &[inside(Tier::Warning, false)]),
            [Tier::Advisory]
        );
        assert!(!t.together("tow", "glider", 60.0));
        assert_eq!(
            t.update(61.0, &[inside(Tier::Warning, true)]),
            [Tier::Warning]
        );
        // An update without the alert breaks the run too.
        let mut t = Tiers::new(TierPolicy::default()).unwrap();
        for k in 0..29 {
            t.update(k as f64, &[inside(Tier::Warning, true)]);
        }
        t.update(29.0, &[]);
        assert_eq!(
            t.update(35.0, &[inside(Tier::Warning, true)]),
            [Tier::Warning]
        );
        // together_s 0: never together.
        let mut t = Tiers::new(TierPolicy {
            together_s: 0.0,
            ..TierPolicy::default()
        })
        .unwrap();
        for k in 0..100 {
            assert_eq!(
                t.update(k as f64, &[inside(Tier::Warning, true)])[0] == Tier::Warning,
                k >= 1
            );
        }
    }

    #[test]
    fn a_pair_first_alerted_inside_and_moving_together_is_together_at_once() {
        let grade = |relative_kt, inside_now| PairGrade {
            a: "tow",
            b: "glider",
            grade: Tier::Warning,
            inside_now,
            relative_kt,
        };
        // A tow lifting off: inside from its first update, 2 kt apart: an advisory from its
        // second update (the first raises nothing, as any alert's), never more.
        let mut t = Tiers::new(TierPolicy::default()).unwrap();
        for k in 0..10 {
            let want = if k == 0 { Tier::None } else { Tier::Advisory };
            assert_eq!(t.update(k as f64, &[grade(2.0, true)]), [want], "t = {k}");
            assert!(t.together("tow", "glider", k as f64));
        }
        // First seen inside but closing fast: a loss, warned as any.
        let mut t = Tiers::new(TierPolicy::default()).unwrap();
        t.update(0.0, &[grade(120.0, true)]);
        assert_eq!(t.update(1.0, &[grade(120.0, true)]), [Tier::Warning]);
        // Alerted outside first, then inside slowly (an overtaking): not together until 30 s.
        let mut t = Tiers::new(TierPolicy::default()).unwrap();
        t.update(0.0, &[grade(10.0, false)]);
        assert_eq!(t.update(1.0, &[grade(10.0, true)]), [Tier::Warning]);
        assert!(!t.together("tow", "glider", 1.0));
    }
}
