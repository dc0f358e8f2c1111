//! One clock policy for live input: each report's time against the update clock (the wall
//! clock). A report dated too far ahead or behind is counted by reason and never tracked, so a
//! report from years ahead cannot pin a tracker slot and a receiver on local time cannot fill
//! the tracker with histories from another hour; a receiver whose clock is off as a whole is
//! named, with the offset, in the status. Replays run on the log's own clock and are not checked
//! here (a jump in a log re-anchors the replay: `feed::MAX_REPLAY_JUMP_S`).

use std::collections::VecDeque;

/// How far ahead of the update clock a report may be dated, s: a receiver a little fast, the
/// update's own rounding.
pub const MAX_AHEAD_S: f64 = 30.0;
/// How far behind, s: older than this the tracker would drop it on arrival anyway
/// (`--drop-after-s` defaults to 60).
pub const MAX_BEHIND_S: f64 = 60.0;
/// Reports whose offsets decide whether the receiver's clock is off as a whole.
const RECENT: usize = 256;
/// At least this many of them before a verdict.
const MIN_FOR_VERDICT: usize = 20;

/// Reports refused for their time, and the receiver's clock offset when one is clear.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize)]
pub struct ClockCounts {
    /// Reports dated more than [`MAX_AHEAD_S`] ahead of the update clock.
    pub ahead: u64,
    /// Reports dated more than [`MAX_BEHIND_S`] behind it.
    pub behind: u64,
    /// The median offset of the recent reports, s, when most of them are refused: the
    /// receiver's clock (or its time zone) is off.
    pub receiver_offset_s: Option<f64>,
    /// Reports admitted but dated after the update being read, held until the feed reached
    /// their time (a receiver a little fast, or one bogus line dated ahead).
    pub held: u64,
    /// Of those, dropped because [`crate::live::session::MAX_HELD`] were already waiting.
    pub held_dropped: u64,
}

/// The policy's state: counts and the recent offsets.
#[derive(Clone, Debug, Default)]
pub struct Clock {
    pub counts: ClockCounts,
    recent: VecDeque<f64>,
}

impl Clock {
    /// Whether a report dated `report_s` may be tracked at update time `now_s`; counts it if not.
    pub fn admit(&mut self, report_s: f64, now_s: f64) -> bool {
        let off = report_s - now_s;
        if self.recent.len() == RECENT {
            self.recent.pop_front();
        }
        self.recent.push_back(off);
        if off > MAX_AHEAD_S {
            self.counts.ahead += 1;
            false
        } else if off < -MAX_BEHIND_S {
            self.counts.behind += 1;
            false
        } else {
            true
        }
    }

    /// Decides, once per update (not per report: it sorts the recent offsets), whether the
    /// receiver's clock is off as a whole.
    pub fn end_update(&mut self) {
        self.counts.receiver_offset_s = self.offset();
    }

    /// The median recent offset, when it lies outside the admitted window.
    fn offset(&self) -> Option<f64> {
        if self.recent.len() < MIN_FOR_VERDICT {
            return None;
        }
        let mut v: Vec<f64> = self.recent.iter().copied().collect();
        v.sort_by(f64::total_cmp);
        let m = v[v.len() / 2];
        (!(-MAX_BEHIND_S..=MAX_AHEAD_S).contains(&m)).then_some(m)
    }

    /// What a person should know about the receiver's clock, if anything.
    pub fn describe(&self) -> Option<String> {
        let off = self.counts.receiver_offset_s?;
        let hours = off / 3600.0;
        let hint =
            if (hours - hours.round()).abs() < 0.05 && hours.abs() <= 14.0 && hours.abs() >= 0.5 {
                let h = hours.round() as i64;
                format!(
                    ": a receiver sending local time needs --sbs-timezone {}{:02}:00",
                    if h >= 0 { '+' } else { '-' },
                    h.abs()
                )
            } else {
                String::new()
            };
        Some(format!(
            "the receiver's clock is {:+.0} s ({hours:+.2} h) off the update clock; its reports are not tracked ({} ahead, {} behind){hint}",
            off, self.counts.ahead, self.counts.behind
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reports_outside_the_window_are_refused_and_counted() {
        let mut c = Clock::default();
        assert!(c.admit(1000.0, 1000.0));
        assert!(c.admit(1029.0, 1000.0));
        assert!(!c.admit(1031.0, 1000.0));
        assert!(c.admit(941.0, 1000.0));
        assert!(!c.admit(939.0, 1000.0));
        assert!(!c.admit(1000.0 + 86_400.0 * 365.0 * 3.0, 1000.0));
        assert_eq!((c.counts.ahead, c.counts.behind), (2, 1));
        c.end_update();
        assert_eq!(
            c.counts.receiver_offset_s, None,
            "too few reports for a verdict"
        );
    }

    #[test]
    fn a_receiver_on_local_time_is_named_with_its_offset() {
        let mut c = Clock::default();
        for k in 0..50 {
            let now = 1_797_360_000.0 + k as f64;
            assert!(!c.admit(now + 7200.0 + 0.3, now));
        }
        c.end_update();
        assert!((c.counts.receiver_offset_s.unwrap() - 7200.3).abs() < 1e-6);
        let d = c.describe().unwrap();
        assert!(
            d.contains("+2.00 h") && d.contains("--sbs-timezone +02:00"),
            "{d}"
        );
        // A few stray reports do not make a verdict.
        let mut ok = Clock::default();
        for k in 0..50 {
            let now = k as f64;
            ok.admit(if k % 10 == 0 { now + 1e6 } else { now }, now);
        }
        ok.end_update();
        assert_eq!(ok.counts.receiver_offset_s, None);
        assert!(ok.describe().is_none());
    }
}
