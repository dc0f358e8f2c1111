//! The feed of a C session: the reports the app pushes, queued until the session's update
//! reads them, replayed on their own clock as `watch --sbs-file --speed max` replays a log
//! (the same stop at the first report past the update, the same re-anchoring after a jump of
//! the clock of over `MAX_REPLAY_JUMP_S`).

use std::collections::VecDeque;
use std::sync::{Arc, Mutex};

use ascent::data::Report;
use ascent::error::Result;
use ascent::live::feed::{Feed, FeedStats, State, MAX_REPLAY_JUMP_S};

/// The most reports queued at once (docs/LIMITS.md): about 30 MB.
pub const ASCENT_MAX_QUEUED_REPORTS: usize = 200000;

/// What the app has pushed and the session not read yet.
pub struct Inbox {
    /// Reports, oldest pushed first, each with its message number (for a jump's message).
    queue: VecDeque<(Report, u64)>,
    /// The latest time of a queued report (or of one read since the last jump): an update at
    /// `t` has all its reports once a report past `t` is queued.
    newest_s: f64,
    /// The app said no more reports will come.
    pub ended: bool,
    /// Messages pushed (reports and SBS-1 lines), malformed ones among them.
    pub stats: FeedStats,
}

impl Default for Inbox {
    fn default() -> Self {
        Inbox {
            queue: VecDeque::new(),
            newest_s: f64::NEG_INFINITY,
            ended: false,
            stats: FeedStats::default(),
        }
    }
}

impl Inbox {
    /// Queues `r` as message number `stats.messages` (already counted). A report read since
    /// may leave `newest_s` above every queued one, but never above the update that read it.
    pub fn push(&mut self, r: Report) {
        self.newest_s = self.newest_s.max(r.time_s);
        self.queue.push_back((r, self.stats.messages));
    }

    pub fn len(&self) -> usize {
        self.queue.len()
    }

    /// The time of the first queued report: the feed's start.
    pub fn first_s(&self) -> Option<f64> {
        self.queue.front().map(|(r, _)| r.time_s)
    }

    /// Whether the update at `t_s` can run: every report it reads has come.
    pub fn ready(&self, t_s: f64) -> bool {
        self.ended || (!self.queue.is_empty() && self.newest_s > t_s)
    }
}

/// The session's side of the [`Inbox`].
pub struct Pushed {
    inbox: Arc<Mutex<Inbox>>,
    /// The inbox's counts as of the last read, and this feed's jumps.
    stats: FeedStats,
    /// The time of the latest report read, for [`MAX_REPLAY_JUMP_S`].
    last_s: Option<f64>,
}

impl Pushed {
    pub fn new(inbox: Arc<Mutex<Inbox>>) -> Pushed {
        Pushed {
            inbox,
            stats: FeedStats {
                connected: true,
                ..FeedStats::default()
            },
            last_s: None,
        }
    }

    fn lock(&self) -> std::sync::MutexGuard<'_, Inbox> {
        // The inbox holds plain data: a panic elsewhere leaves it whole.
        self.inbox.lock().unwrap_or_else(|e| e.into_inner())
    }
}

impl Feed for Pushed {
    fn start_s(&mut self) -> Result<f64> {
        let t = self.lock().first_s().unwrap_or(0.0);
        self.last_s = Some(t);
        Ok(t)
    }

    fn read_until(&mut self, until_s: f64, sink: &mut dyn FnMut(Report)) -> Result<State> {
        let inbox = self.inbox.clone();
        let mut inbox = inbox.lock().unwrap_or_else(|e| e.into_inner());
        let mut state = State::Open;
        while let Some((r, _)) = inbox.queue.front() {
            let t = r.time_s;
            if let Some(from_s) = self.last_s.filter(|l| (t - l).abs() > MAX_REPLAY_JUMP_S) {
                let line = inbox.queue.front().map_or(0, |q| q.1);
                self.stats.jumps += 1;
                self.stats.last_jump = Some(format!(
                    "message {line}: the clock jumps {:+.0} s, from {from_s:.3} to {t:.3} s; the session re-anchors there",
                    t - from_s
                ));
                self.last_s = Some(t);
                // From the new time on, the reports queued are what an update waits for.
                inbox.newest_s = inbox.queue.iter().map(|(r, _)| r.time_s).fold(t, f64::max);
                state = State::Jumped {
                    from_s,
                    to_s: t,
                    line,
                };
                break;
            }
            if t > until_s {
                break;
            }
            let (r, _) = inbox.queue.pop_front().expect("front above");
            self.last_s = Some(t);
            sink(r);
        }
        if state == State::Open && inbox.ended && inbox.queue.is_empty() {
            state = State::Ended;
        }
        let (jumps, last_jump) = (self.stats.jumps, self.stats.last_jump.take());
        self.stats = FeedStats {
            jumps,
            last_jump,
            ..inbox.stats.clone()
        };
        Ok(state)
    }

    fn stats(&self) -> &FeedStats {
        &self.stats
    }

    fn is_live(&self) -> bool {
        false
    }
}
