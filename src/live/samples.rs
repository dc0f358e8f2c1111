//! One track's positions, oldest first, with the time of the newest kept beside them: the
//! tracker compares every report with it, and at 20,000 tracks the rings are tens of MB, where
//! reading the newest entry cost a cache miss per report (docs/SCALE.md).

use std::collections::VecDeque;

/// (time s, scene position km), oldest first.
#[derive(Clone, Debug, Default)]
pub(crate) struct Samples {
    ring: VecDeque<(f64, [f64; 3])>,
    /// The time of `ring.back()`, when there is one.
    last_s: f64,
}

impl Samples {
    pub fn is_empty(&self) -> bool {
        self.ring.is_empty()
    }

    /// The samples, oldest first.
    pub fn ring(&self) -> &VecDeque<(f64, [f64; 3])> {
        &self.ring
    }

    /// The newest sample's time, without reading the ring.
    pub fn last_s(&self) -> Option<f64> {
        (!self.ring.is_empty()).then_some(self.last_s)
    }

    pub fn clear(&mut self) {
        self.ring.clear();
        // A burst's ring (up to the tracker's MAX_SAMPLES) is not kept for a track that starts
        // over, nor for one handed back to the side table of addresses heard.
        if self.ring.capacity() > 64 {
            self.ring.shrink_to(64);
        }
    }

    pub fn push_back(&mut self, time_s: f64, p: [f64; 3]) {
        self.ring.push_back((time_s, p));
        self.last_s = time_s;
    }

    pub fn pop_back(&mut self) {
        self.ring.pop_back();
        if let Some(&(t, _)) = self.ring.back() {
            self.last_s = t;
        }
    }

    /// Whether the newest sample is less than `min_dt_s` after the one before it: a report
    /// coming next may replace it, so a feed of hundreds of reports a second keeps a few.
    pub fn newest_within(&self, min_dt_s: f64) -> bool {
        let n = self.ring.len();
        n >= 2 && self.ring[n - 1].0 - self.ring[n - 2].0 < min_dt_s
    }

    /// Drops the oldest while there are more than `max` or the oldest is before `keep_from_s`.
    pub fn prune(&mut self, keep_from_s: f64, max: usize) {
        while self.ring.len() > max || self.ring.front().is_some_and(|s| s.0 < keep_from_s) {
            self.ring.pop_front();
        }
    }

    /// Every position, to carry them into another frame (their times stay).
    pub fn positions_mut(&mut self) -> impl Iterator<Item = &mut [f64; 3]> {
        self.ring.iter_mut().map(|(_, p)| p)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The kept time follows the ring through every change, at random.
    #[test]
    fn the_newest_time_is_the_rings_newest() {
        let mut rng = crate::rng::Rng::new(3);
        let mut s = Samples::default();
        let mut t = 1_700_000_000.0;
        for _ in 0..5000 {
            match rng.range(0.0, 10.0) as u32 {
                0 => s.clear(),
                1 => s.pop_back(),
                2 => s.prune(t - rng.range(0.0, 30.0), rng.range(1.0, 40.0) as usize),
                _ => {
                    t += rng.range(0.1, 2.0);
                    s.push_back(t, [rng.range(-9.0, 9.0), 0.5, 1.0]);
                }
            }
            assert_eq!(s.last_s(), s.ring().back().map(|b| b.0));
            assert_eq!(s.is_empty(), s.ring().is_empty());
        }
    }
}
