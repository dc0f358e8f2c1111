//! What a recording says happened: every aircraft's positions at whole seconds, and each pair's
//! losses of separation (both airborne, closer than the minima horizontally and vertically at
//! the same second), the onsets among them the losses an alert should have warned of.

use std::collections::{BTreeMap, HashMap};

use crate::conflict::surface::MIN_AIRBORNE_KT;
use crate::data::Icao;

/// Two aircraft, the lower address first.
pub type Pair = (Icao, Icao);

/// The pair of `a` and `b` in order.
pub fn pair(a: Icao, b: Icao) -> Pair {
    if a <= b {
        (a, b)
    } else {
        (b, a)
    }
}

/// A loss of separation counts as a new one (an onset) only after the pair has been separated
/// for at least this long, s: a pair that drifts in and out of the volume for a minute (two
/// aircraft on one downwind, a glider under its towplane) is one loss, not one per entry.
pub const REARM_S: i64 = 30;

/// The start of one loss of separation.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct Onset {
    #[serde(skip)]
    pub pair: Pair,
    /// Whole second (the recording's clock) of the first position inside the volume.
    pub time_s: i64,
}

/// The recording's truth, in the scene frame.
pub struct Truth {
    /// Per whole second, the aircraft with a position then.
    seconds: BTreeMap<i64, Vec<(Icao, [f64; 3])>>,
    /// Per pair, the seconds it was inside the volume, ascending.
    losses: HashMap<Pair, Vec<i64>>,
    /// The onsets, by time then pair.
    pub onsets: Vec<Onset>,
    /// Pairs first seen together already inside the volume (nothing could have warned of it):
    /// counted, not onsets.
    pub inside_at_first_sight: usize,
    /// First and last second with a position.
    pub start_s: i64,
    pub end_s: i64,
    pub aircraft: usize,
}

/// The most pair-seconds inside the volume a recording may hold (docs/LIMITS.md): 3,000
/// aircraft stacked at one point make 4.5 million a second; no traffic comes near this.
pub const MAX_LOSS_PAIR_SECONDS: usize = 20_000_000;

/// Seconds either side of a sample over which its ground speed is measured.
const SPEED_WINDOW_S: i64 = 5;

impl Truth {
    /// From `(address, whole second, scene position km)` samples (at most one per aircraft and
    /// second) and the minima, km. A sample moving slower than
    /// [`crate::conflict::surface::MIN_AIRBORNE_KT`] over the seconds around it is on the surface
    /// (a recording without surface flags holds parked and taxiing aircraft): it is seen, but
    /// never in a loss of separation, as the probe never pairs such an aircraft.
    pub fn new(
        samples: &[(Icao, i64, [f64; 3])],
        horizontal_km: f64,
        vertical_km: f64,
    ) -> crate::error::Result<Truth> {
        let mut tracks: HashMap<Icao, BTreeMap<i64, [f64; 3]>> = HashMap::new();
        for &(icao, t, p) in samples {
            tracks.entry(icao).or_default().insert(t, p);
        }
        let min_km_s = MIN_AIRBORNE_KT * crate::data::envelope::KT_KM_S;
        let moving = |icao: Icao, t: i64| {
            let around: Vec<(f64, [f64; 3])> = tracks[&icao]
                .range(t - SPEED_WINDOW_S..=t + SPEED_WINDOW_S)
                .map(|(&s, &p)| (s as f64, p))
                .collect();
            // Too short a track to tell: taken as airborne.
            crate::conflict::surface::track_speed_km_s(&around).is_none_or(|v| v >= min_km_s)
        };
        let mut seconds: BTreeMap<i64, Vec<(Icao, [f64; 3])>> = BTreeMap::new();
        let mut surface: std::collections::HashSet<(Icao, i64)> = Default::default();
        for &(icao, t, p) in samples {
            seconds.entry(t).or_default().push((icao, p));
            if !moving(icao, t) {
                surface.insert((icao, t));
            }
        }
        let mut aircraft: Vec<Icao> = samples.iter().map(|s| s.0).collect();
        aircraft.sort_unstable();
        aircraft.dedup();
        let mut losses: HashMap<Pair, Vec<i64>> = HashMap::new();
        let mut pair_seconds = 0usize;
        for (&t, now) in seconds.iter_mut() {
            // Sorted by x: a sweep finds the pairs within the horizontal minimum on x.
            now.sort_by(|a, b| a.1[0].total_cmp(&b.1[0]).then(a.0.cmp(&b.0)));
            for (i, &(a, p)) in now.iter().enumerate() {
                if surface.contains(&(a, t)) {
                    continue;
                }
                for &(b, q) in &now[i + 1..] {
                    if q[0] - p[0] >= horizontal_km {
                        break;
                    }
                    if surface.contains(&(b, t)) {
                        continue;
                    }
                    let h = (q[0] - p[0]).hypot(q[1] - p[1]);
                    if h < horizontal_km && (q[2] - p[2]).abs() < vertical_km {
                        losses.entry(pair(a, b)).or_default().push(t);
                        pair_seconds += 1;
                        if pair_seconds > MAX_LOSS_PAIR_SECONDS {
                            return Err(crate::error::Error::Config(format!(
                                "the recording holds more than {MAX_LOSS_PAIR_SECONDS} pair-seconds inside the separation volume (by second {t}): denser than any traffic, not scored (docs/LIMITS.md)"
                            )));
                        }
                    }
                }
            }
        }
        let seen = |icao: Icao, t: i64| {
            seconds
                .get(&t)
                .is_some_and(|v| v.iter().any(|&(i, _)| i == icao))
        };
        let mut onsets = Vec::new();
        let mut inside_at_first_sight = 0;
        for (&p, ts) in &losses {
            let mut last: Option<i64> = None;
            for &t in ts {
                let rearmed = last.is_none_or(|l| t - l > REARM_S);
                if rearmed {
                    // Seen apart the second before: an onset. Not seen together then: they
                    // appeared inside the volume.
                    if seen(p.0, t - 1) && seen(p.1, t - 1) {
                        onsets.push(Onset { pair: p, time_s: t });
                    } else {
                        inside_at_first_sight += 1;
                    }
                }
                last = Some(t);
            }
        }
        onsets.sort_by_key(|o| (o.time_s, o.pair));
        let start_s = seconds.keys().next().copied().unwrap_or(0);
        let end_s = seconds.keys().next_back().copied().unwrap_or(0);
        Ok(Truth {
            seconds,
            losses,
            onsets,
            inside_at_first_sight,
            start_s,
            end_s,
            aircraft: aircraft.len(),
        })
    }

    /// The first second in `[from_s, to_s]` at which `p` is inside the volume, if any.
    pub fn loss_within(&self, p: Pair, from_s: f64, to_s: f64) -> Option<i64> {
        let ts = self.losses.get(&p)?;
        let lo = from_s.ceil() as i64;
        let i = ts.partition_point(|&t| t < lo);
        ts.get(i).copied().filter(|&t| (t as f64) <= to_s)
    }

    /// Whether the recording goes on to `t_s` (what happens up to then is known).
    pub fn covers(&self, t_s: f64) -> bool {
        t_s <= self.end_s as f64
    }

    /// Seconds with at least one position.
    pub fn seconds(&self) -> usize {
        self.seconds.len()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Two aircraft converging head-on at 100 m/s each at the same height; the loss begins
    /// where their distance first falls below the minimum.
    #[test]
    fn a_head_on_pair_has_one_onset_at_the_second_it_enters_the_volume() {
        let h = 0.4572;
        let mut s = Vec::new();
        for t in 0..60i64 {
            let x = 0.1 * t as f64;
            s.push((Icao(1), t, [x, 0.0, 1.0]));
            s.push((Icao(2), t, [10.0 - x, 0.0, 1.1]));
            // A third, 300 ft above the first: vertical 0.0914 km, inside too once close.
            s.push((Icao(3), t, [50.0, 0.0, 1.0]));
        }
        let truth = Truth::new(&s, h, 0.1372).unwrap();
        // Distance 10 - 0.2 t < 0.4572 from t = 47.714: the first whole second is 48.
        assert_eq!(
            truth.onsets,
            vec![Onset {
                pair: (Icao(1), Icao(2)),
                time_s: 48
            }]
        );
        assert_eq!(truth.loss_within((Icao(1), Icao(2)), 0.0, 47.9), None);
        assert_eq!(truth.loss_within((Icao(1), Icao(2)), 10.0, 60.0), Some(48));
        assert_eq!(truth.loss_within((Icao(1), Icao(3)), 0.0, 60.0), None);
        assert_eq!((truth.start_s, truth.end_s, truth.aircraft), (0, 59, 3));
    }

    #[test]
    fn a_pair_seen_together_first_inside_the_volume_is_not_an_onset_and_re_entry_rearms() {
        let mut s = Vec::new();
        for t in 0..200i64 {
            // Inside from the start until 20, apart 20..=59 (40 s), inside again from 60.
            let apart = (20..60).contains(&t) || (75..80).contains(&t);
            let dy = if apart { 2.0 } else { 0.1 };
            // Both flying east at 60 m/s (standing still, they would be surface traffic).
            let x = 0.06 * t as f64;
            s.push((Icao(7), t, [x, 0.0, 1.0]));
            s.push((Icao(9), t, [x, dy, 1.0]));
        }
        let truth = Truth::new(&s, 0.4572, 0.1372).unwrap();
        // The 5 s apart at 75..80 is shorter than REARM_S: still the loss of 60.
        assert_eq!(truth.onsets.len(), 1);
        assert_eq!(truth.onsets[0].time_s, 60);
        assert_eq!(truth.inside_at_first_sight, 1);
        // Parked side by side: never a loss.
        let parked: Vec<_> = (0..100i64)
            .flat_map(|t| {
                [
                    (Icao(1), t, [0.0, 0.0, 0.3]),
                    (Icao(2), t, [0.01, 0.0, 0.3]),
                ]
            })
            .collect();
        let truth = Truth::new(&parked, 0.4572, 0.1372).unwrap();
        assert_eq!((truth.onsets.len(), truth.inside_at_first_sight), (0, 0));
    }
}
