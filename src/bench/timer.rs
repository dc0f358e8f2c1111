//! The repetition loop: warm-up calls first (pipeline caches, buffer growth, thread pools), then
//! timed calls until both a minimum count and a minimum time are reached, capped in count and
//! time so a slow backend (the f64 reference at B = 4096) still finishes.

use std::time::{Duration, Instant};

/// How many calls to time.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RepPolicy {
    /// Untimed calls first.
    pub warmup: usize,
    /// At least this many timed calls...
    pub min_reps: usize,
    /// ...and at least this much timed time, unless a cap is hit.
    pub min_time: Duration,
    /// Never more calls than this.
    pub max_reps: usize,
    /// Stop after this much timed time once `MIN_REPS_AFTER_CAP` calls are in.
    pub max_time: Duration,
}

/// Fewest timed calls even past `max_time`: a median of fewer is noise.
pub const MIN_REPS_AFTER_CAP: usize = 3;

impl Default for RepPolicy {
    fn default() -> Self {
        RepPolicy {
            warmup: 3,
            min_reps: 10,
            min_time: Duration::from_secs(1),
            max_reps: 10_000,
            max_time: Duration::from_secs(20),
        }
    }
}

impl RepPolicy {
    /// Whether to time another call after `reps` calls and `spent` timed time.
    pub fn wants_more(&self, reps: usize, spent: Duration) -> bool {
        if reps >= self.max_reps {
            return false;
        }
        if spent >= self.max_time && reps >= MIN_REPS_AFTER_CAP.min(self.min_reps) {
            return false;
        }
        reps < self.min_reps || spent < self.min_time
    }
}

/// Runs `f` per `policy` and returns each timed call's wall time in milliseconds. The first
/// error stops the loop and is returned.
pub fn measure<E>(policy: &RepPolicy, mut f: impl FnMut() -> Result<(), E>) -> Result<Vec<f64>, E> {
    for _ in 0..policy.warmup {
        f()?;
    }
    let mut samples = Vec::new();
    let mut spent = Duration::ZERO;
    while policy.wants_more(samples.len(), spent) {
        let t = Instant::now();
        f()?;
        let dt = t.elapsed();
        spent += dt;
        samples.push(dt.as_secs_f64() * 1e3);
    }
    Ok(samples)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn policy() -> RepPolicy {
        RepPolicy {
            warmup: 2,
            min_reps: 10,
            min_time: Duration::from_secs(1),
            max_reps: 100,
            max_time: Duration::from_secs(5),
        }
    }

    #[test]
    fn needs_both_the_count_and_the_time() {
        let p = policy();
        assert!(p.wants_more(5, Duration::from_secs(2)));
        assert!(p.wants_more(20, Duration::from_millis(500)));
        assert!(!p.wants_more(10, Duration::from_secs(1)));
    }

    #[test]
    fn caps_stop_the_loop() {
        let p = policy();
        assert!(!p.wants_more(100, Duration::ZERO));
        // Past max_time, three calls suffice even below min_reps.
        assert!(p.wants_more(2, Duration::from_secs(6)));
        assert!(!p.wants_more(3, Duration::from_secs(6)));
    }

    #[test]
    fn measure_runs_warmup_then_the_timed_calls() {
        let p = RepPolicy {
            min_time: Duration::ZERO,
            ..policy()
        };
        let mut calls = 0;
        let samples = measure::<()>(&p, || {
            calls += 1;
            Ok(())
        })
        .unwrap();
        assert_eq!(samples.len(), 10);
        assert_eq!(calls, 12);
    }

    #[test]
    fn measure_stops_at_the_first_error() {
        let mut calls = 0;
        let r = measure(&policy(), || {
            calls += 1;
            if calls == 4 {
                Err("boom")
            } else {
                Ok(())
            }
        });
        assert_eq!(r, Err("boom"));
        assert_eq!(calls, 4);
    }
}
