//! The live map's server (`watch --http ADDR:PORT`, docs/LIVE.md "The live map"): the page
//! (`/`, `/map.js`), each update as a Server-Sent Event (`/events`), the latest update as
//! dump1090's `/aircraft.json` and as `/forecast.geojson`. The update loop only hands over a
//! [`Snapshot`] of the update ([`MapServer::publish`]): each document is written from it when a
//! client first asks for it, on that client's thread, once per update whoever else asks. Every
//! client has its own thread and socket time bounds, so a slow or stalled client costs the loop
//! nothing and is dropped, and at most [`ServerOptions::max_clients`] are served at once.

use std::io::Write;
use std::net::{SocketAddr, TcpListener, TcpStream, ToSocketAddrs};
use std::sync::atomic::{AtomicBool, AtomicU64, AtomicUsize, Ordering};
use std::sync::{Arc, Condvar, Mutex, OnceLock};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use crate::error::{Error, Result};

use super::http::{self, Method};

/// The page and its script, built into the binary (no CDN, nothing to install).
const PAGE_HTML: &str = include_str!("../../web/live/index.html");
const PAGE_JS: &str = include_str!("../../web/live/map.js");

/// The page may load tiles from the `--tiles` server and nothing else from elsewhere.
const PAGE_CSP: &str = "default-src 'self'; img-src * data:; style-src 'self' 'unsafe-inline'";

/// How many clients at once, and how long one may stall.
#[derive(Clone, Copy, Debug)]
pub struct ServerOptions {
    /// Connections served at once (pages, event streams, polls); more are answered 503.
    pub max_clients: usize,
    /// A client that sends no whole request, or takes no data, for this long is dropped.
    pub io_timeout: Duration,
    /// An idle event stream gets a comment this often (so a dead client is found).
    pub keepalive: Duration,
}

impl Default for ServerOptions {
    fn default() -> Self {
        ServerOptions {
            max_clients: 64,
            io_timeout: Duration::from_secs(5),
            keepalive: Duration::from_secs(10),
        }
    }
}

/// One update, as the map serves it: each document written on demand (`output::map_feed`,
/// `output::aircraft_json`, `output::geojson`).
pub trait Snapshot: Send + Sync {
    /// The page's event: one line of JSON.
    fn event(&self) -> String;
    /// dump1090's schema with the forecasts.
    fn aircraft_json(&self) -> String;
    /// The update's GeoJSON FeatureCollection.
    fn geojson(&self) -> String;
}

/// A snapshot of documents already written (tests, hosts that have the texts).
#[derive(Clone, Debug, Default)]
pub struct Published {
    pub event: String,
    pub aircraft_json: String,
    pub geojson: String,
}

impl Snapshot for Published {
    fn event(&self) -> String {
        self.event.clone()
    }
    fn aircraft_json(&self) -> String {
        self.aircraft_json.clone()
    }
    fn geojson(&self) -> String {
        self.geojson.clone()
    }
}

/// The documents of one update, each written the first time a client asks.
struct Entry {
    snap: Box<dyn Snapshot>,
    event: OnceLock<Arc<str>>,
    aircraft_json: OnceLock<Arc<str>>,
    geojson: OnceLock<Arc<str>>,
}

/// Which document of an [`Entry`].
#[derive(Clone, Copy)]
enum Doc {
    Event,
    AircraftJson,
    Geojson,
}

impl Entry {
    fn get(&self, d: Doc) -> Arc<str> {
        let (cell, write): (_, fn(&dyn Snapshot) -> String) = match d {
            Doc::Event => (&self.event, |s| s.event()),
            Doc::AircraftJson => (&self.aircraft_json, |s| s.aircraft_json()),
            Doc::Geojson => (&self.geojson, |s| s.geojson()),
        };
        cell.get_or_init(|| write(self.snap.as_ref()).into())
            .clone()
    }
}

/// What the server has done (the status block of every update).
#[derive(Clone, Debug, Default, serde::Serialize)]
pub struct ServerStats {
    pub connections: u64,
    /// Answered 503: [`ServerOptions::max_clients`] were being served.
    pub refused_busy: u64,
    pub bad_requests: u64,
    pub not_found: u64,
    pub events_sent: u64,
    /// Clients dropped on a failed or timed-out write.
    pub dropped: u64,
    /// Event streams open now.
    pub streams_open: usize,
}

#[derive(Default)]
struct Counters {
    connections: AtomicU64,
    refused_busy: AtomicU64,
    bad_requests: AtomicU64,
    not_found: AtomicU64,
    events_sent: AtomicU64,
    dropped: AtomicU64,
    streams_open: AtomicUsize,
}

#[derive(Default)]
struct Latest {
    seq: u64,
    entry: Option<Arc<Entry>>,
}

struct Shared {
    latest: Mutex<Latest>,
    changed: Condvar,
    stop: AtomicBool,
    clients: AtomicUsize,
    counters: Counters,
    opts: ServerOptions,
}

/// The running server; dropping it stops it (the event streams end within a keepalive).
pub struct MapServer {
    addr: SocketAddr,
    shared: Arc<Shared>,
    accept: Option<JoinHandle<()>>,
}

impl MapServer {
    /// Binds `addr` (HOST:PORT; port 0 picks a free one) and starts serving.
    pub fn bind(addr: &str, opts: ServerOptions) -> Result<MapServer> {
        let bad = |msg: String| Error::Net {
            addr: addr.to_string(),
            msg,
        };
        let target = addr
            .to_socket_addrs()
            .map_err(|e| bad(e.to_string()))?
            .next()
            .ok_or_else(|| bad("no address".into()))?;
        let listener = TcpListener::bind(target).map_err(|e| bad(e.to_string()))?;
        let local = listener.local_addr().map_err(|e| bad(e.to_string()))?;
        let shared = Arc::new(Shared {
            latest: Mutex::new(Latest::default()),
            changed: Condvar::new(),
            stop: AtomicBool::new(false),
            clients: AtomicUsize::new(0),
            counters: Counters::default(),
            opts,
        });
        let s = shared.clone();
        let accept = std::thread::Builder::new()
            .name("ascent-http".into())
            .spawn(move || accept_loop(listener, s))
            .map_err(|e| bad(format!("no thread: {e}")))?;
        Ok(MapServer {
            addr: local,
            shared,
            accept: Some(accept),
        })
    }

    /// The address it listens on.
    pub fn local_addr(&self) -> SocketAddr {
        self.addr
    }

    /// Serves `snap` from now on, and sends its event to every open stream.
    pub fn publish(&self, snap: impl Snapshot + 'static) {
        let entry = Arc::new(Entry {
            snap: Box::new(snap),
            event: OnceLock::new(),
            aircraft_json: OnceLock::new(),
            geojson: OnceLock::new(),
        });
        let mut l = lock(&self.shared.latest);
        l.seq += 1;
        let old = l.entry.replace(entry);
        drop(l);
        self.shared.changed.notify_all();
        // The last reference to the old update may be this one: freed after the lock.
        drop(old);
    }

    /// What it has done so far.
    pub fn stats(&self) -> ServerStats {
        let c = &self.shared.counters;
        ServerStats {
            connections: c.connections.load(Ordering::Relaxed),
            refused_busy: c.refused_busy.load(Ordering::Relaxed),
            bad_requests: c.bad_requests.load(Ordering::Relaxed),
            not_found: c.not_found.load(Ordering::Relaxed),
            events_sent: c.events_sent.load(Ordering::Relaxed),
            dropped: c.dropped.load(Ordering::Relaxed),
            streams_open: c.streams_open.load(Ordering::Relaxed),
        }
    }
}

impl Drop for MapServer {
    fn drop(&mut self) {
        self.shared.stop.store(true, Ordering::SeqCst);
        self.shared.changed.notify_all();
        // Wakes the blocking accept.
        let _ = TcpStream::connect_timeout(&self.addr, Duration::from_millis(200));
        if let Some(h) = self.accept.take() {
            let _ = h.join();
        }
    }
}

/// A poisoned lock only means a client thread panicked mid-copy of an `Arc`: the data is whole.
fn lock(m: &Mutex<Latest>) -> std::sync::MutexGuard<'_, Latest> {
    m.lock().unwrap_or_else(|e| e.into_inner())
}

fn accept_loop(listener: TcpListener, shared: Arc<Shared>) {
    for stream in listener.incoming() {
        if shared.stop.load(Ordering::SeqCst) {
            break;
        }
        let Ok(mut stream) = stream else {
            // Out of descriptors, say: wait rather than spin.
            std::thread::sleep(Duration::from_millis(20));
            continue;
        };
        let c = &shared.counters;
        c.connections.fetch_add(1, Ordering::Relaxed);
        let _ = stream.set_read_timeout(Some(shared.opts.io_timeout));
        let _ = stream.set_write_timeout(Some(shared.opts.io_timeout));
        if shared.clients.fetch_add(1, Ordering::SeqCst) >= shared.opts.max_clients {
            shared.clients.fetch_sub(1, Ordering::SeqCst);
            c.refused_busy.fetch_add(1, Ordering::Relaxed);
            let _ = stream.set_write_timeout(Some(Duration::from_millis(200)));
            let _ = http::respond(
                &mut stream,
                (503, "Service Unavailable"),
                &[("Retry-After", "5"), ("Content-Type", "text/plain")],
                b"too many clients\n",
                false,
            );
            continue;
        }
        let s = shared.clone();
        let spawned = std::thread::Builder::new()
            .name("ascent-http-client".into())
            .spawn(move || {
                serve(&mut stream, &s);
                s.clients.fetch_sub(1, Ordering::SeqCst);
            });
        if spawned.is_err() {
            shared.clients.fetch_sub(1, Ordering::SeqCst);
        }
    }
}

/// What the documents are before the first update: empty, not an error.
const EMPTY_AIRCRAFT: &str = r#"{"now":null,"messages":0,"aircraft":[]}"#;
const EMPTY_GEOJSON: &str = r#"{"type":"FeatureCollection","features":[]}"#;

/// The latest of one document, or `empty` before the first update.
fn latest_or(shared: &Shared, doc: Doc, empty: &str) -> Arc<str> {
    // Written outside the lock: the publisher never waits for a document being written.
    let entry = lock(&shared.latest).entry.clone();
    match entry {
        Some(e) => e.get(doc),
        None => empty.into(),
    }
}

/// A connection with one deadline for a whole exchange: each read or write waits at most until
/// then, so a client dribbling a byte every few seconds cannot hold its slot for longer (a
/// timeout per call was reset by every byte).
struct Deadline<'a> {
    stream: &'a mut TcpStream,
    until: Instant,
}

impl Deadline<'_> {
    fn left(&self) -> std::io::Result<Duration> {
        let left = self.until.saturating_duration_since(Instant::now());
        if left.is_zero() {
            return Err(std::io::Error::new(
                std::io::ErrorKind::TimedOut,
                "the client's time is up",
            ));
        }
        Ok(left)
    }
}

impl std::io::Read for Deadline<'_> {
    fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
        let left = self.left()?;
        self.stream.set_read_timeout(Some(left))?;
        self.stream.read(buf)
    }
}

impl std::io::Write for Deadline<'_> {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        let left = self.left()?;
        self.stream.set_write_timeout(Some(left))?;
        self.stream.write(buf)
    }
    fn flush(&mut self) -> std::io::Result<()> {
        self.stream.flush()
    }
}

/// The longest a whole response may take to go out, as a multiple of `io_timeout`: a phone on
/// a weak link takes the largest document (a full tracker's) in a few seconds.
const RESPONSE_TIMEOUTS: u32 = 6;

/// Serves one connection.
fn serve(stream: &mut TcpStream, shared: &Shared) {
    let c = &shared.counters;
    let head_until = Instant::now() + shared.opts.io_timeout;
    let req = match http::read_request(&mut Deadline {
        stream,
        until: head_until,
    }) {
        Ok(r) => r,
        Err(e) => {
            c.bad_requests.fetch_add(1, Ordering::Relaxed);
            if let Some(status) = e.status() {
                let body = format!("{e}\n");
                let _ = http::respond(
                    stream,
                    status,
                    &[("Content-Type", "text/plain")],
                    body.as_bytes(),
                    false,
                );
            }
            return;
        }
    };
    let head_only = req.method == Method::Head;
    if req.path == "/events" {
        let _ = stream.set_read_timeout(Some(shared.opts.io_timeout));
        let _ = stream.set_write_timeout(Some(shared.opts.io_timeout));
        if head_only {
            let _ = http::respond(
                stream,
                (200, "OK"),
                &[("Content-Type", "text/event-stream")],
                b"",
                true,
            );
        } else {
            stream_events(stream, shared);
        }
        return;
    }
    let stream = &mut Deadline {
        stream,
        until: Instant::now() + shared.opts.io_timeout * RESPONSE_TIMEOUTS,
    };
    let (kind, body): (&str, Arc<str>) = match req.path.as_str() {
        "/favicon.ico" => {
            let _ = http::respond(stream, (204, "No Content"), &[], b"", head_only);
            return;
        }
        "/" | "/index.html" => ("text/html; charset=utf-8", PAGE_HTML.into()),
        "/map.js" => ("text/javascript; charset=utf-8", PAGE_JS.into()),
        "/aircraft.json" => (
            "application/json",
            latest_or(shared, Doc::AircraftJson, EMPTY_AIRCRAFT),
        ),
        "/forecast.geojson" => (
            "application/geo+json",
            latest_or(shared, Doc::Geojson, EMPTY_GEOJSON),
        ),
        _ => {
            c.not_found.fetch_add(1, Ordering::Relaxed);
            let _ = http::respond(
                stream,
                (404, "Not Found"),
                &[("Content-Type", "text/plain")],
                b"not found: try /, /events, /aircraft.json or /forecast.geojson\n",
                head_only,
            );
            return;
        }
    };
    let mut headers = vec![("Content-Type", kind)];
    if kind.starts_with("text/html") {
        headers.push(("Content-Security-Policy", PAGE_CSP));
    } else if kind.contains("json") {
        // Other maps on other origins may poll it, as they poll dump1090's.
        headers.push(("Access-Control-Allow-Origin", "*"));
    }
    if http::respond(stream, (200, "OK"), &headers, body.as_bytes(), head_only).is_err() {
        c.dropped.fetch_add(1, Ordering::Relaxed);
    }
}

/// `/events`: every update from now on (the latest at once, if there is one), until the
/// client leaves, stalls past the write timeout, or the server stops.
fn stream_events(stream: &mut TcpStream, shared: &Shared) {
    let c = &shared.counters;
    let head = "HTTP/1.1 200 OK\r\nContent-Type: text/event-stream\r\nCache-Control: no-store\r\nConnection: keep-alive\r\nX-Content-Type-Options: nosniff\r\n\r\nretry: 2000\n\n";
    if stream.write_all(head.as_bytes()).is_err() {
        c.dropped.fetch_add(1, Ordering::Relaxed);
        return;
    }
    c.streams_open.fetch_add(1, Ordering::Relaxed);
    let mut sent = 0u64;
    loop {
        let (seq, entry) = {
            let l = lock(&shared.latest);
            let (l, _) = shared
                .changed
                .wait_timeout_while(l, shared.opts.keepalive, |l| {
                    l.seq == sent && !shared.stop.load(Ordering::SeqCst)
                })
                .unwrap_or_else(|e| e.into_inner());
            (l.seq, l.entry.clone())
        };
        if shared.stop.load(Ordering::SeqCst) {
            break;
        }
        let is_event = seq != sent && entry.is_some();
        let wrote = match (is_event, entry) {
            (true, Some(e)) => {
                sent = seq;
                let msg = format!("id: {seq}\nevent: update\ndata: {}\n\n", e.get(Doc::Event));
                stream.write_all(msg.as_bytes())
            }
            _ => stream.write_all(b": keepalive\n\n"),
        };
        if wrote.and_then(|_| stream.flush()).is_err() {
            c.dropped.fetch_add(1, Ordering::Relaxed);
            break;
        }
        if is_event {
            c.events_sent.fetch_add(1, Ordering::Relaxed);
        }
    }
    c.streams_open.fetch_sub(1, Ordering::Relaxed);
}
