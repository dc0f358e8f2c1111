//! Where reports come from: a recorded SBS-1 log replayed at its own timestamps, an SBS-1 TCP
//! stream (reconnecting with backoff), or an `aircraft.json` polled as the decoder rewrites it.
//! Each keeps a clock in seconds since the epoch: the log's timestamps for a replay, the wall
//! clock for live inputs. Native only (sockets, files, sleeping).

use std::collections::HashMap;
use std::io::{BufRead, Read};
use std::net::TcpStream;
use std::path::PathBuf;
use std::time::{Duration, Instant, SystemTime, UNIX_EPOCH};

use crate::error::{Error, Result};

use crate::data::aircraft_json;
use crate::data::report::{Icao, Report};
use crate::data::sbs::{self, Line};

/// What a feed has done so far (the status block of every update).
#[derive(Clone, Debug, Default, serde::Serialize)]
pub struct FeedStats {
    /// Lines (SBS-1) or files (aircraft.json) read.
    pub messages: u64,
    pub malformed: u64,
    /// The latest malformed input, with the reason.
    pub last_malformed: Option<String>,
    pub connected: bool,
    pub reconnects: u64,
    /// The latest connection or read error.
    pub last_error: Option<String>,
    /// Times a replayed log's clock jumped past [`MAX_REPLAY_JUMP_S`] and the replay re-anchored.
    pub jumps: u64,
    /// The latest such jump, with its line.
    pub last_jump: Option<String>,
}

/// The largest step, forwards or backwards, between consecutive reports of a replayed log that
/// is still one recording: beyond it (logs joined out of order, a line dated 2199, a receiver
/// clock reset) the replay re-anchors at the new time instead of stepping through the gap one
/// update at a time or swallowing an hour of reports in one update (docs/LIMITS.md).
pub const MAX_REPLAY_JUMP_S: f64 = 600.0;

/// Whether more reports can come.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum State {
    Open,
    /// A replayed log has been read to its end.
    Ended,
    /// A replayed log's clock jumped from `from_s` to `to_s` at `line`: the reports up to the
    /// jump were delivered; the next update should start afresh at `to_s`.
    Jumped {
        from_s: f64,
        to_s: f64,
        line: u64,
    },
}

/// A source of reports.
pub trait Feed {
    /// The feed time of the first update.
    fn start_s(&mut self) -> Result<f64>;
    /// Hands every report up to feed time `until_s` to `sink` as it is read, waiting (live
    /// feeds, paced replays) until then. Nothing is buffered: a peer that floods the socket
    /// costs time, not memory.
    fn read_until(&mut self, until_s: f64, sink: &mut dyn FnMut(Report)) -> Result<State>;
    fn stats(&self) -> &FeedStats;
    /// True when the feed's clock is the wall clock (an update that ran late skips ahead).
    fn is_live(&self) -> bool;
    /// The live clock, s since the epoch: the wall clock (a test's feed may script it).
    fn now_s(&self) -> f64 {
        wall_s()
    }
    /// The feed's time that is due now when the feed is paced by the wall clock (a live feed:
    /// its clock; a replay at `--speed N`: the log time N times the wall time since it began),
    /// else `None` (`--speed max`, files polled at their own pace). An update that ran late
    /// skips ahead to it rather than queueing up.
    fn paced_now_s(&self) -> Option<f64> {
        self.is_live().then(|| self.now_s())
    }
    /// How late, in wall-clock seconds, an update for feed time `t_s` starts (0 when it is on
    /// time or the feed is not paced).
    fn late_s(&self, t_s: f64) -> f64 {
        if self.is_live() {
            (self.now_s() - t_s).max(0.0)
        } else {
            0.0
        }
    }
}

/// Seconds since the epoch now.
pub fn wall_s() -> f64 {
    SystemTime::now()
        .duration_since(UNIX_EPOCH)
        .map_or(0.0, |d| d.as_secs_f64())
}

fn malformed(stats: &mut FeedStats, what: String) {
    stats.malformed += 1;
    stats.last_malformed = Some(what);
}

/// Splits a byte stream into lines of at most [`sbs::MAX_LINE_BYTES`]; a longer one is reported
/// once and skipped to its end, so a peer that never sends a newline cannot grow memory.
#[derive(Default)]
struct Lines {
    partial: Vec<u8>,
    overlong: bool,
}

impl Lines {
    fn push(&mut self, bytes: &[u8], mut each: impl FnMut(std::result::Result<&str, String>)) {
        for &b in bytes {
            if b == b'\n' {
                if self.overlong {
                    each(Err(format!(
                        "line longer than {} bytes",
                        sbs::MAX_LINE_BYTES
                    )));
                } else {
                    match std::str::from_utf8(&self.partial) {
                        Ok(s) => each(Ok(s.trim_end_matches('\r'))),
                        Err(_) => each(Err("not UTF-8".into())),
                    }
                }
                self.partial.clear();
                self.overlong = false;
            } else if self.partial.len() < sbs::MAX_LINE_BYTES {
                self.partial.push(b);
            } else {
                self.overlong = true;
            }
        }
    }
}

fn take_line(
    stats: &mut FeedStats,
    line: std::result::Result<&str, String>,
    offset_s: f64,
) -> Option<Report> {
    stats.messages += 1;
    let parsed = line.and_then(|l| {
        sbs::parse_line(l, offset_s)
            .map_err(|e| format!("{e}: `{}`", l.chars().take(80).collect::<String>()))
    });
    match parsed {
        Ok(Line::Report(r)) => Some(r),
        Ok(Line::Ignored) => None,
        Err(e) => {
            malformed(stats, format!("line {}: {e}", stats.messages));
            None
        }
    }
}

/// A feed time as `YYYY/MM/DD HH:MM:SS.sss UTC`, for messages.
fn utc(t_s: f64) -> String {
    let (d, h) = crate::data::time::format(t_s);
    format!("{d} {h} UTC")
}

/// How fast a log is replayed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Speed {
    /// N seconds of log per second.
    Times(f64),
    /// As fast as the updates run.
    Max,
}

/// A recorded SBS-1 log, replayed at its own timestamps.
pub struct SbsFile {
    path: PathBuf,
    reader: std::io::BufReader<Box<dyn Read + Send>>,
    lines: Lines,
    offset_s: f64,
    speed: Speed,
    pending: Option<Report>,
    ended: bool,
    first_s: Option<f64>,
    /// The time of the latest report read, for [`MAX_REPLAY_JUMP_S`].
    last_s: Option<f64>,
    wall_start: Instant,
    stats: FeedStats,
}

impl SbsFile {
    /// Opens the log at `path` (through [`crate::files::open_input`]: a device, folder or
    /// socket is refused, a FIFO does not block).
    pub fn open(path: PathBuf, offset_s: f64, speed: Speed) -> Result<SbsFile> {
        let file = crate::files::open_input(&path)?;
        Ok(SbsFile::from_reader(path, Box::new(file), offset_s, speed))
    }

    /// A log read from `reader` (a test's bytes, a decompressor); `name` is the path its
    /// messages give.
    pub fn from_reader(
        name: PathBuf,
        reader: Box<dyn Read + Send>,
        offset_s: f64,
        speed: Speed,
    ) -> SbsFile {
        SbsFile {
            path: name,
            reader: std::io::BufReader::with_capacity(1 << 16, reader),
            lines: Lines::default(),
            offset_s,
            speed,
            pending: None,
            ended: false,
            first_s: None,
            last_s: None,
            wall_start: Instant::now(),
            stats: FeedStats {
                connected: true,
                ..FeedStats::default()
            },
        }
    }

    /// The next report of the log, or `None` at its end.
    fn next_report(&mut self) -> Result<Option<Report>> {
        if let Some(r) = self.pending.take() {
            return Ok(Some(r));
        }
        let mut got = None;
        while got.is_none() && !self.ended {
            let buf = self
                .reader
                .fill_buf()
                .map_err(|e| Error::io(&self.path, e))?;
            let (stats, offset, lines) = (&mut self.stats, self.offset_s, &mut self.lines);
            let mut take = |l: std::result::Result<&str, String>| {
                if let Some(r) = take_line(stats, l, offset) {
                    got = Some(r);
                }
            };
            if buf.is_empty() {
                // A last line without its newline is still a line.
                self.ended = true;
                if !lines.partial.is_empty() || lines.overlong {
                    lines.push(b"\n", &mut take);
                }
                break;
            }
            // One line at a time, so that the reports after this one stay in the reader.
            let n = buf
                .iter()
                .position(|&b| b == b'\n')
                .map_or(buf.len(), |i| i + 1);
            lines.push(&buf[..n], &mut take);
            self.reader.consume(n);
        }
        Ok(got)
    }
}

impl Feed for SbsFile {
    fn start_s(&mut self) -> Result<f64> {
        let r = self
            .next_report()?
            .ok_or_else(|| Error::parse(&self.path, 1, "no SBS-1 report in the file"))?;
        let t = r.time_s;
        self.first_s = Some(t);
        self.last_s = Some(t);
        self.pending = Some(r);
        self.wall_start = Instant::now();
        Ok(t)
    }

    fn read_until(&mut self, until_s: f64, sink: &mut dyn FnMut(Report)) -> Result<State> {
        loop {
            match self.next_report()? {
                Some(r)
                    if self
                        .last_s
                        .is_some_and(|l| (r.time_s - l).abs() > MAX_REPLAY_JUMP_S) =>
                {
                    let (from_s, to_s, line) = (
                        self.last_s.unwrap_or(r.time_s),
                        r.time_s,
                        self.stats.messages,
                    );
                    self.stats.jumps += 1;
                    self.stats.last_jump = Some(format!(
                        "line {line}: the log's clock jumps {:+.0} s, from {} to {}; the replay re-anchors there",
                        to_s - from_s,
                        utc(from_s),
                        utc(to_s)
                    ));
                    // Paced from the new time on, as if the log started there.
                    self.first_s = Some(to_s);
                    self.wall_start = Instant::now();
                    self.last_s = Some(to_s);
                    self.pending = Some(r);
                    return Ok(State::Jumped { from_s, to_s, line });
                }
                Some(r) if r.time_s > until_s => {
                    self.pending = Some(r);
                    break;
                }
                Some(r) => {
                    self.last_s = Some(r.time_s);
                    sink(r);
                }
                None => break,
            }
        }
        if let (Speed::Times(n), Some(first)) = (self.speed, self.first_s) {
            // `--speed` is bounded (0.01 to 1e6), so this fits a Duration for any log time; the
            // checked conversion keeps an unforeseen value from panicking (no wait instead).
            let due = Duration::try_from_secs_f64(((until_s - first) / n).max(0.0))
                .unwrap_or(Duration::ZERO);
            if let Some(wait) = due.checked_sub(self.wall_start.elapsed()) {
                std::thread::sleep(wait);
            }
        }
        Ok(if self.ended && self.pending.is_none() {
            State::Ended
        } else {
            State::Open
        })
    }

    fn stats(&self) -> &FeedStats {
        &self.stats
    }

    fn is_live(&self) -> bool {
        false
    }

    fn paced_now_s(&self) -> Option<f64> {
        match (self.speed, self.first_s) {
            (Speed::Times(n), Some(first)) => {
                Some(first + self.wall_start.elapsed().as_secs_f64() * n)
            }
            _ => None,
        }
    }

    fn late_s(&self, t_s: f64) -> f64 {
        match (self.speed, self.first_s) {
            (Speed::Times(n), Some(first)) => {
                (self.wall_start.elapsed().as_secs_f64() - (t_s - first) / n).max(0.0)
            }
            _ => 0.0,
        }
    }
}

/// An SBS-1 TCP stream (dump1090 `--net-sbs-port`, usually 30003).
pub struct SbsTcp {
    addr: String,
    stream: Option<TcpStream>,
    lines: Lines,
    offset_s: f64,
    backoff: Duration,
    retry_at: Instant,
    /// When the connection last gave a whole line (or was made).
    last_line: Instant,
    silent_after: Duration,
    stats: FeedStats,
}

/// A connection that gives no whole line for this long is dropped and made again: a receiver
/// that stalled with its socket open (or a peer sending one endless line) looked connected for
/// ever. A quiet sky costs one reconnection a minute.
pub const SILENT_AFTER: Duration = Duration::from_secs(60);

/// Backoff between reconnection attempts: doubling from 0.5 s to at most 30 s.
const BACKOFF_MIN: Duration = Duration::from_millis(500);
const BACKOFF_MAX: Duration = Duration::from_secs(30);

/// Checks that `addr` is HOST:PORT (a name, an IPv4 address or a bracketed IPv6 one, and a port
/// 1 to 65535) before anything connects: a missing or bad port used to be retried forever. A
/// name that does not resolve yet is not refused here (a receiver may come up later).
pub fn check_address(addr: &str) -> std::result::Result<(), String> {
    let (host, port) = addr.rsplit_once(':').ok_or_else(|| {
        format!("`{addr}` has no port: use HOST:PORT (dump1090 serves SBS-1 on 30003)")
    })?;
    if !port.parse::<u16>().is_ok_and(|p| p > 0) {
        return Err(format!(
            "`{addr}`: the port `{port}` is not a number from 1 to 65535"
        ));
    }
    let host_ok = match host.strip_prefix('[').and_then(|h| h.strip_suffix(']')) {
        Some(v6) => v6.parse::<std::net::Ipv6Addr>().is_ok(),
        None => {
            !host.is_empty()
                && host.len() <= 253
                && host
                    .bytes()
                    .all(|c| c.is_ascii_alphanumeric() || c == b'.' || c == b'-' || c == b'_')
        }
    };
    if !host_ok {
        return Err(format!(
            "`{addr}`: `{host}` is not a host name or address (IPv6 goes in brackets: [::1]:30003)"
        ));
    }
    Ok(())
}

impl SbsTcp {
    pub fn new(addr: String, offset_s: f64) -> SbsTcp {
        SbsTcp {
            addr,
            stream: None,
            lines: Lines::default(),
            offset_s,
            backoff: BACKOFF_MIN,
            retry_at: Instant::now(),
            last_line: Instant::now(),
            silent_after: SILENT_AFTER,
            stats: FeedStats::default(),
        }
    }

    /// The same, dropping a connection silent for `d` instead of [`SILENT_AFTER`] (tests).
    pub fn with_silence(mut self, d: Duration) -> SbsTcp {
        self.silent_after = d;
        self
    }

    fn fail(&mut self, e: String) {
        self.stats.last_error = Some(e);
        self.stats.connected = false;
        self.stream = None;
        self.lines = Lines::default();
        self.retry_at = Instant::now() + self.backoff;
        self.backoff = (self.backoff * 2).min(BACKOFF_MAX);
    }

    fn connect(&mut self) {
        use std::net::ToSocketAddrs;
        let addrs = match self.addr.to_socket_addrs() {
            Ok(a) => a.collect::<Vec<_>>(),
            Err(e) => return self.fail(format!("{}: {e}", self.addr)),
        };
        if addrs.is_empty() {
            return self.fail(format!("{}: no address", self.addr));
        }
        // Each address in turn: `localhost` may give ::1 first to a receiver on IPv4 only.
        let mut result = Err(std::io::Error::other("no address"));
        for addr in &addrs {
            result = TcpStream::connect_timeout(addr, Duration::from_secs(2));
            if result.is_ok() {
                break;
            }
        }
        match result {
            Ok(s) => {
                if self.stats.connected || self.stats.last_error.is_some() {
                    self.stats.reconnects += 1;
                }
                self.stats.connected = true;
                self.backoff = BACKOFF_MIN;
                self.last_line = Instant::now();
                self.stream = Some(s);
            }
            Err(e) => self.fail(format!("{}: {e}", self.addr)),
        }
    }
}

impl Feed for SbsTcp {
    fn start_s(&mut self) -> Result<f64> {
        Ok(wall_s())
    }

    fn read_until(&mut self, until_s: f64, sink: &mut dyn FnMut(Report)) -> Result<State> {
        let mut buf = [0u8; 1 << 16];
        loop {
            let left = until_s - wall_s();
            if left <= 0.0 {
                return Ok(State::Open);
            }
            let left = Duration::from_secs_f64(left.min(1.0));
            if self.stream.is_none() {
                if Instant::now() < self.retry_at {
                    std::thread::sleep(left.min(self.retry_at - Instant::now()));
                    continue;
                }
                self.connect();
                continue;
            }
            if self.last_line.elapsed() >= self.silent_after {
                let secs = self.silent_after.as_secs_f64();
                self.fail(format!(
                    "{}: no line for {secs} s (a stalled receiver, or a quiet sky): connecting again",
                    self.addr
                ));
                continue;
            }
            let stream = self.stream.as_mut().expect("connected");
            let _ = stream.set_read_timeout(Some(left.max(Duration::from_millis(1))));
            match stream.read(&mut buf) {
                Ok(0) => self.fail(format!("{}: the receiver closed the connection", self.addr)),
                Ok(n) => {
                    let (stats, offset, last) =
                        (&mut self.stats, self.offset_s, &mut self.last_line);
                    self.lines.push(&buf[..n], |l| {
                        *last = Instant::now();
                        take_line(stats, l, offset).into_iter().for_each(&mut *sink)
                    });
                }
                Err(e)
                    if matches!(
                        e.kind(),
                        std::io::ErrorKind::WouldBlock | std::io::ErrorKind::TimedOut
                    ) => {}
                Err(e) => self.fail(format!("{}: {e}", self.addr)),
            }
        }
    }

    fn stats(&self) -> &FeedStats {
        &self.stats
    }

    fn is_live(&self) -> bool {
        true
    }
}

/// dump1090's or readsb's `aircraft.json`, read once per update. A missing, unreadable or
/// half-written file is counted and retried at the next update, never fatal.
pub struct AircraftJson {
    path: PathBuf,
    /// The latest position time forwarded per aircraft, so a position repeated by later files is
    /// not reported twice.
    last: HashMap<Icao, f64>,
    stats: FeedStats,
}

impl AircraftJson {
    pub fn new(path: PathBuf) -> AircraftJson {
        AircraftJson {
            path,
            last: HashMap::new(),
            stats: FeedStats::default(),
        }
    }

    fn poll(&mut self, sink: &mut dyn FnMut(Report)) {
        self.stats.messages += 1;
        let bytes = match crate::files::read_limited(
            &self.path,
            aircraft_json::MAX_FILE_BYTES,
            "aircraft.json",
        ) {
            Ok(b) => b,
            Err(e) => {
                self.stats.connected = false;
                self.stats.last_error = Some(e.to_string());
                return;
            }
        };
        let snap = match aircraft_json::parse(&bytes) {
            Ok(s) => s,
            Err(e) => {
                self.stats.connected = false;
                malformed(&mut self.stats, format!("{}: {e}", self.path.display()));
                return;
            }
        };
        self.stats.connected = true;
        for m in snap.malformed {
            malformed(&mut self.stats, format!("{}: {m}", self.path.display()));
        }
        let mut seen = HashMap::with_capacity(snap.reports.len());
        for r in snap.reports {
            let Some(icao) = r.icao else { continue };
            // A time past this file's `now` came from a file whose clock ran ahead (refused by
            // the clock check): kept, it would hide every true position until the clock got
            // there.
            let before = self
                .last
                .get(&icao)
                .copied()
                .filter(|&t| t <= snap.now_s)
                .unwrap_or(f64::NEG_INFINITY);
            let latest = if r.time_s > before { r.time_s } else { before };
            seen.insert(icao, latest);
            if r.time_s > before || r.position.is_none() {
                sink(r);
            }
        }
        // Only the aircraft of the latest file: the map cannot grow with every aircraft ever seen.
        self.last = seen;
    }
}

impl Feed for AircraftJson {
    fn start_s(&mut self) -> Result<f64> {
        Ok(wall_s())
    }

    fn read_until(&mut self, until_s: f64, sink: &mut dyn FnMut(Report)) -> Result<State> {
        let left = until_s - wall_s();
        if left > 0.0 {
            std::thread::sleep(Duration::from_secs_f64(left.min(60.0)));
        }
        self.poll(sink);
        Ok(State::Open)
    }

    fn stats(&self) -> &FeedStats {
        &self.stats
    }

    fn is_live(&self) -> bool {
        true
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_receiver_silent_with_its_socket_open_is_connected_again() {
        // One line, then nothing, the connection held open: after the silence the feed says so
        // and connects again (the listener sees a second connection).
        use std::io::Write as _;
        let listener = std::net::TcpListener::bind("127.0.0.1:0").unwrap();
        let addr = listener.local_addr().unwrap().to_string();
        let server = std::thread::spawn(move || {
            let mut held = Vec::new();
            for _ in 0..2 {
                let (mut c, _) = listener.accept().unwrap();
                c.write_all(b"MSG,8,1,1,A0BEEF,1,2026/12/15,18:40:00.000,2026/12/15,18:40:00.000,,,,,,,,,,,,0\n")
                    .unwrap();
                held.push(c);
            }
            held
        });
        let mut feed = SbsTcp::new(addr, 0.0).with_silence(Duration::from_millis(300));
        let until = wall_s() + 3.0;
        while feed.stats().reconnects == 0 && wall_s() < until {
            feed.read_until(wall_s() + 0.2, &mut |_| {}).unwrap();
        }
        assert_eq!(feed.stats().reconnects, 1, "{:?}", feed.stats().last_error);
        assert!(feed
            .stats()
            .last_error
            .as_deref()
            .unwrap()
            .contains("no line for 0.3 s"));
        drop(server.join().unwrap());
    }

    #[test]
    fn one_aircraft_json_from_a_clock_ahead_does_not_hide_the_true_positions() {
        // The clock policy refuses the first file's report (an hour ahead); the poller must not
        // keep its time as the aircraft's latest, or no true position would pass until then.
        let dir = std::env::temp_dir().join(format!("ascent-ajson-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("aircraft.json");
        let file = |now: f64, seen_pos: f64| {
            format!(
                r#"{{"now": {now}, "aircraft": [{{"hex": "a0beef", "lat": 40.8, "lon": -79.9, "alt_baro": 2500, "seen_pos": {seen_pos}}}]}}"#
            )
        };
        let mut feed = AircraftJson::new(path.clone());
        let mut times = Vec::new();
        let now = 1_797_360_000.0;
        for (n, seen) in [(now + 3600.0, 1.0), (now + 1.0, 0.5), (now + 2.0, 0.5)] {
            std::fs::write(&path, file(n, seen)).unwrap();
            feed.poll(&mut |r| times.push(r.time_s));
        }
        assert_eq!(times, [now + 3599.0, now + 0.5, now + 1.5]);
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
