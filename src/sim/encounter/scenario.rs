//! SIMULATED encounters at a field, flown by the project's own simulator ([`crate::sim`]): the
//! conflicts of the traffic pattern that a learned model should see coming and a straight line
//! should not, each two aircraft flown alone and brought together by [`super::align`].
//! `docs/DATA.md` ("Field scenarios") describes each.
//!
//! | name | aircraft a | aircraft b | where they meet |
//! | --- | --- | --- | --- |
//! | `overshoot` | circuit, base turn overshooting the centreline 0.25-0.7 km | straight-in | a's base and final, b's final |
//! | `opposite-ends` | entry or circuit for one runway end | the same for the other end | anywhere |
//! | `straight-in` | straight-in | 45° entry, base entry or circuit | a's final, b's base and final |
//! | `go-around` | straight-in or circuit going around 0.3-1.5 km out | departure | a's climb after the go-around, b's upwind |
//! | `thermal` | glider (winch launch) | glider in the same first thermal | both circling |
//! | `towplane` | towplane after the release, descending to land | glider (winch launch) | a off tow |
//! | `helicopter` | helicopter crossing at 500-1,200 ft | circuit or entry | anywhere |
//! | `parallel` | circuit, overshooting 0.2-0.7 km towards a parallel runway | straight-in to a parallel runway 1,600-2,500 ft away | a's base and final, b's final |
//!
//! Half the encounters lose separation (1,500 ft / 450 ft) and half pass within twice that
//! without losing it ([`align::Outcome`]); gliders sharing a thermal meet as the draw falls,
//! nearly always inside it.
//!
//! Both fly in one steady wind (0-6 m/s from anywhere) on a runway end drawn at random, with
//! exact positions every second (no measurement model, as the LL sets).

use super::align::{self, Miss, Outcome, Pair, State};
use super::{Encounter, Stats};
use crate::error::{Error, Result};
use crate::geo::FT_KM;
use crate::rng::Rng;
use crate::sim::airport::{Airfield, End, Runway};
use crate::sim::flight::{Aircraft, Leg};
use crate::sim::routes::{self, Operation};
use crate::sim::{glider, helicopter};

/// One kind of field encounter (the table of the module documentation).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Scenario {
    Overshoot,
    OppositeEnds,
    StraightIn,
    GoAround,
    Thermal,
    Towplane,
    Helicopter,
    Parallel,
}

/// Pairs drawn for one encounter before giving up with an error.
pub const MAX_TRIES: usize = 2_000;

impl Scenario {
    pub const ALL: [Scenario; 8] = [
        Scenario::Overshoot,
        Scenario::OppositeEnds,
        Scenario::StraightIn,
        Scenario::GoAround,
        Scenario::Thermal,
        Scenario::Towplane,
        Scenario::Helicopter,
        Scenario::Parallel,
    ];

    /// The name `--encounter-scenario` takes.
    pub fn name(self) -> &'static str {
        match self {
            Scenario::Overshoot => "overshoot",
            Scenario::OppositeEnds => "opposite-ends",
            Scenario::StraightIn => "straight-in",
            Scenario::GoAround => "go-around",
            Scenario::Thermal => "thermal",
            Scenario::Towplane => "towplane",
            Scenario::Helicopter => "helicopter",
            Scenario::Parallel => "parallel",
        }
    }

    pub fn from_name(name: &str) -> Option<Scenario> {
        Scenario::ALL.into_iter().find(|s| s.name() == name)
    }

    /// Two flights of this scenario at `field`, or `None` when the draw gave no usable pair
    /// (a glider without a thermal).
    fn pair(self, field: &Airfield, rng: &mut Rng) -> Option<Pair> {
        let end = if rng.chance(0.5) {
            End::First
        } else {
            End::Second
        };
        let rwy = field.runway(end);
        let (speed, from) = (rng.range(0.0, 0.006), rng.range(0.0, std::f64::consts::TAU));
        let wind = [-speed * from.cos(), -speed * from.sin()];
        let fly = |a: Aircraft| align::fly(a, wind, |_| {});
        let circuit = |rng: &mut Rng| {
            *pick(
                rng,
                &[
                    Operation::TouchAndGo(1),
                    Operation::FortyFiveEntry,
                    Operation::BaseEntry,
                ],
            )
        };
        Some(match self {
            Scenario::Overshoot | Scenario::Parallel => {
                let (lo, hi) = if self == Scenario::Overshoot {
                    (0.25, 0.7)
                } else {
                    (0.2, 0.7)
                };
                let op = circuit(rng);
                let mut a = routes::build(0, op, field, rwy, rng);
                overshoot(&mut a, rng.range(lo, hi));
                let b = routes::build(1, Operation::StraightIn, field, rwy, rng);
                let mut b = fly(b);
                if self == Scenario::Parallel {
                    // The parallel runway on the side away from a's pattern.
                    let s = rwy.side();
                    let d = -rng.range(1600.0, 2500.0) * FT_KM;
                    for st in &mut b {
                        st.pos[0] += d * s[0];
                        st.pos[1] += d * s[1];
                    }
                }
                Pair {
                    a: fly(a),
                    b,
                    zone_a: |s| matches!(s.leg, Leg::Base | Leg::Final),
                    zone_b: |s| s.leg == Leg::Final,
                }
            }
            Scenario::OppositeEnds => {
                let other = field.runway(match end {
                    End::First => End::Second,
                    End::Second => End::First,
                });
                let (oa, ob) = (circuit(rng), circuit(rng));
                Pair {
                    a: fly(routes::build(0, oa, field, rwy, rng)),
                    b: fly(routes::build(1, ob, field, other, rng)),
                    zone_a: anywhere,
                    zone_b: anywhere,
                }
            }
            Scenario::StraightIn => {
                let op = circuit(rng);
                Pair {
                    a: fly(routes::build(0, Operation::StraightIn, field, rwy, rng)),
                    b: fly(routes::build(1, op, field, rwy, rng)),
                    zone_a: |s| s.leg == Leg::Final,
                    zone_b: |s| matches!(s.leg, Leg::Base | Leg::Final),
                }
            }
            Scenario::GoAround => {
                let op = *pick(rng, &[Operation::StraightIn, Operation::TouchAndGo(0)]);
                let a = routes::build(0, op, field, rwy, rng);
                let at_km = rng.range(0.3, 1.5);
                let mut ga_rng = Rng::new(rng.next_u64());
                let a = align::fly(a, wind, |a| {
                    if !a.went_around && a.leg() == Leg::Final && to_threshold(a, rwy) < at_km {
                        routes::go_around(a, field, &mut ga_rng);
                    }
                });
                let op = *pick(
                    rng,
                    &[Operation::StraightOut, Operation::CrosswindDeparture],
                );
                Pair {
                    a,
                    b: fly(routes::build(1, op, field, rwy, rng)),
                    zone_a: |s| s.went_around && matches!(s.leg, Leg::Upwind | Leg::Crosswind),
                    zone_b: |s| s.leg == Leg::Upwind,
                }
            }
            Scenario::Thermal => {
                let (a, _) = glider::launch(0, glider::Launch::Winch, field, rwy, rng);
                let (mut b, _) = glider::launch(1, glider::Launch::Winch, field, rwy, rng);
                let ta = a.route.iter().find(|w| w.leg == Leg::Thermal)?.clone();
                let tb = b.route.iter_mut().find(|w| w.leg == Leg::Thermal)?;
                (tb.p, tb.z, tb.lift) = (ta.p, ta.z, ta.lift);
                Pair {
                    a: fly(a),
                    b: fly(b),
                    zone_a: |s| s.circling,
                    zone_b: |s| s.circling,
                }
            }
            Scenario::Towplane => {
                let (_, towplane) = glider::launch(0, glider::Launch::Aerotow, field, rwy, rng);
                let (b, _) = glider::launch(2, glider::Launch::Winch, field, rwy, rng);
                Pair {
                    a: fly(towplane?),
                    b: fly(b),
                    zone_a: |s| s.leg != Leg::Tow,
                    zone_b: anywhere,
                }
            }
            Scenario::Helicopter => {
                let op = circuit(rng);
                Pair {
                    a: fly(helicopter::transit(0, rwy, rng)),
                    b: fly(routes::build(1, op, field, rwy, rng)),
                    zone_a: anywhere,
                    zone_b: anywhere,
                }
            }
        })
    }
}

fn anywhere(_: &State) -> bool {
    true
}

fn pick<'a, T>(rng: &mut Rng, of: &'a [T]) -> &'a T {
    &of[rng.below(of.len())]
}

/// Distance along the landing direction to the threshold, km (negative past it).
fn to_threshold(a: &Aircraft, rwy: Runway) -> f64 {
    let (t, d) = (rwy.threshold(), rwy.dir());
    -((a.pos[0] - t[0]) * d[0] + (a.pos[1] - t[1]) * d[1])
}

/// Moves every base turn of `a`'s circuit `km` past the extended centreline (away from the
/// pattern), so that it flies through the final and turns back onto it late.
fn overshoot(a: &mut Aircraft, km: f64) {
    let s = a.runway.side();
    for w in a.route.iter_mut().filter(|w| w.leg == Leg::Base) {
        w.p[0] -= km * s[0];
        w.p[1] -= km * s[1];
    }
}

/// What `--encounter-scenario` names: one scenario, or all of them in turn.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Choice {
    One(Scenario),
    /// Encounter `k` is of scenario `k mod 8`.
    Mixed,
}

impl Choice {
    /// A scenario's name or `mixed`.
    pub fn from_name(name: &str) -> Option<Choice> {
        if name == "mixed" {
            return Some(Choice::Mixed);
        }
        Scenario::from_name(name).map(Choice::One)
    }

    pub fn scenario(self, k: u64) -> Scenario {
        match self {
            Choice::One(s) => s,
            Choice::Mixed => Scenario::ALL[(k % Scenario::ALL.len() as u64) as usize],
        }
    }
}

/// Encounters of a [`Choice`] at one field.
#[derive(Clone, Debug)]
pub struct Scenarios {
    pub field: Airfield,
    pub choice: Choice,
}

impl Scenarios {
    /// Encounter `k`, from its own stream `rng`.
    pub fn encounter(&self, k: u64, rng: &mut Rng, stats: &mut Stats) -> Result<Encounter> {
        let scenario = self.choice.scenario(k);
        let want = match scenario {
            Scenario::Thermal => Outcome::Either,
            _ => Outcome::draw(rng),
        };
        for _ in 0..MAX_TRIES {
            stats.drawn += 1;
            let Some(pair) = scenario.pair(&self.field, rng) else {
                stats.empty_initial += 1;
                continue;
            };
            match align::place(&pair, want, self.field.field_km(), rng) {
                Ok(e) => return Ok(e),
                Err(Miss::NoMeeting) => stats.unplaced += 1,
                Err(Miss::NoOutcome) => stats.rejected += 1,
            }
        }
        Err(Error::Config(format!(
            "scenario `{}` at {}: no encounter in {MAX_TRIES} draws (encounter {k}); the field's geometry may keep the two apart",
            scenario.name(),
            self.field.name
        )))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::derive_seed;
    use crate::sim::encounter::align::MIN_LEAD_S;
    use crate::sim::encounter::pair::{LOSS_FT, SECONDS, TCA_S};

    const SEED: u64 = 20_261_224;
    const N: u64 = 48;

    fn encounter(s: Scenario, k: u64) -> Encounter {
        let gen = Scenarios {
            field: Airfield::kbtp(),
            choice: Choice::One(s),
        };
        let mut rng = Rng::new(derive_seed(&[SEED, k]));
        gen.encounter(k, &mut rng, &mut Stats::default())
            .unwrap_or_else(|e| panic!("{} encounter {k}: {e}", s.name()))
    }

    /// Both aircraft's points at second `t` of the encounter, if both fly then (above 50 ft).
    fn both(e: &Encounter, t: usize) -> Option<([f64; 3], [f64; 3])> {
        let at = |(first, pts): &(usize, Vec<[f64; 3]>)| {
            t.checked_sub(*first)
                .and_then(|j| pts.get(j))
                .copied()
                .filter(|p| p[2] > 50.0)
        };
        Some((at(&e.tracks[0])?, at(&e.tracks[1])?))
    }

    fn box_distance(p: [f64; 3], q: [f64; 3]) -> f64 {
        ((p[0] - q[0]).hypot(p[1] - q[1]) / LOSS_FT.0).max((p[2] - q[2]).abs() / LOSS_FT.1)
    }

    #[test]
    fn every_scenario_meets_in_its_window_with_the_lead_a_warning_needs() {
        for s in Scenario::ALL {
            let mut losses = 0;
            for k in 0..N {
                let e = encounter(s, k);
                let what = format!("{} encounter {k} (seed {SEED})", s.name());
                assert!(
                    (TCA_S.0..=TCA_S.1).contains(&e.tca_s),
                    "{what}: tca {}",
                    e.tca_s
                );
                for (first, pts) in &e.tracks {
                    assert!(first + pts.len() <= SECONDS + 1, "{what}: past the window");
                    assert!(pts.len() >= 30, "{what}: {} points", pts.len());
                    assert!(pts.iter().flatten().all(|v| v.is_finite()), "{what}");
                    assert!(pts.iter().all(|p| p[2] > -1.0), "{what}: below the field");
                }
                // The closest approach is the second the encounter says, and the miss distances
                // are those there.
                let d: Vec<Option<f64>> = (0..=SECONDS)
                    .map(|t| both(&e, t).map(|(p, q)| box_distance(p, q)))
                    .collect();
                let best = d.iter().flatten().fold(f64::INFINITY, |m, &v| m.min(v));
                let (p, q) = both(&e, e.tca_s).expect("both fly at the closest approach");
                assert_eq!(box_distance(p, q), best, "{what}");
                assert!(
                    (e.hmd_ft - (p[0] - q[0]).hypot(p[1] - q[1])).abs() < 1e-6,
                    "{what}"
                );
                assert!((e.vmd_ft - (q[2] - p[2])).abs() < 1e-6, "{what}");
                assert!(best < 2.0, "{what}: no nearer than {best:.2} boxes");
                assert_eq!(e.loses(LOSS_FT.0, LOSS_FT.1), best < 1.0, "{what}");
                // Both fly, apart, for the lead before the loss (or the closest approach).
                let key = d
                    .iter()
                    .position(|v| v.is_some_and(|v| v < 1.0))
                    .unwrap_or(e.tca_s);
                let lead = MIN_LEAD_S as usize;
                assert!(key >= lead, "{what}: key second {key}");
                assert!(
                    d[key - lead..key]
                        .iter()
                        .all(|v| v.is_some_and(|v| v >= 1.0)),
                    "{what}: not {lead} s apart before second {key}"
                );
                losses += usize::from(best < 1.0);
            }
            let share = losses as f64 / N as f64;
            if s == Scenario::Thermal {
                // Two gliders in one thermal lose separation nearly whenever they meet there.
                assert!(share > 0.75, "thermal: {losses} of {N} losses");
            } else {
                // Half drawn to lose separation: within 5 standard errors of ½.
                let tol = 5.0 * (0.25 / N as f64).sqrt();
                assert!(
                    (share - 0.5).abs() <= tol,
                    "{}: {losses} of {N} losses",
                    s.name()
                );
            }
        }
    }

    #[test]
    fn gliders_sharing_a_thermal_both_circle_about_the_closest_approach() {
        // Heading turned through over the 80 s around the closest approach, degrees (the
        // jitter moves one glider up to 25 s from where they met, both circling).
        fn turned(pts: &[[f64; 3]], at: usize) -> f64 {
            let h: Vec<f64> = pts[at.saturating_sub(40)..(at + 40).min(pts.len() - 1)]
                .windows(2)
                .map(|w| (w[1][1] - w[0][1]).atan2(w[1][0] - w[0][0]))
                .collect();
            let wrap = |a: f64| {
                (a + 180.0f64.to_radians()).rem_euclid(std::f64::consts::TAU)
                    - 180.0f64.to_radians()
            };
            h.windows(2)
                .map(|w| wrap(w[1] - w[0]).abs())
                .sum::<f64>()
                .to_degrees()
        }
        for k in 0..16 {
            let e = encounter(Scenario::Thermal, k);
            for (i, (first, pts)) in e.tracks.iter().enumerate() {
                let deg = turned(pts, e.tca_s - first);
                assert!(
                    deg > 360.0,
                    "thermal encounter {k}, aircraft {i}: {deg:.0}° in 80 s"
                );
            }
        }
    }

    #[test]
    fn an_encounter_is_the_same_for_its_seed_and_index_and_another_for_another() {
        for s in [Scenario::GoAround, Scenario::Parallel] {
            assert_eq!(encounter(s, 3), encounter(s, 3));
            assert_ne!(encounter(s, 3), encounter(s, 4));
        }
        assert_eq!(Choice::from_name("mixed"), Some(Choice::Mixed));
        assert_eq!(Choice::Mixed.scenario(9), Scenario::ALL[1]);
        for s in Scenario::ALL {
            assert_eq!(Scenario::from_name(s.name()), Some(s));
        }
        assert_eq!(Choice::from_name("pattern"), None);
    }
}
