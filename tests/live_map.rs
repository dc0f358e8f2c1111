//! The live map's server (`serve::map`, behind `watch --http`): every route, bad requests
//! answered with their status, events reaching every stream, a stalled client costing the
//! publisher nothing, the client bound, and the server gone when dropped. The page itself is
//! checked in Chromium by scripts/check-live-map.sh.

use std::io::{Read, Write};
use std::net::{SocketAddr, TcpStream};
use std::time::{Duration, Instant};

use ascent::serve::map::{MapServer, Published, ServerOptions};

fn server(opts: ServerOptions) -> MapServer {
    MapServer::bind("127.0.0.1:0", opts).unwrap()
}

/// Sends `request` and reads the whole response (the server closes the connection).
fn ask(addr: SocketAddr, request: &str) -> String {
    let mut s = TcpStream::connect(addr).unwrap();
    s.set_read_timeout(Some(Duration::from_secs(5))).unwrap();
    s.write_all(request.as_bytes()).unwrap();
    let mut out = String::new();
    let _ = s.read_to_string(&mut out);
    out
}

fn get(addr: SocketAddr, path: &str) -> String {
    ask(addr, &format!("GET {path} HTTP/1.1\r\nHost: x\r\n\r\n"))
}

fn published(n: usize) -> Published {
    Published {
        event: format!(r#"{{"seq":{n},"aircraft":[]}}"#),
        aircraft_json: format!(r#"{{"now":{n},"messages":0,"aircraft":[]}}"#),
        geojson: format!(r#"{{"type":"FeatureCollection","features":[],"n":{n}}}"#),
    }
}

/// Reads from an event stream until `want` appears, within 5 s.
fn read_until(s: &mut TcpStream, want: &str) -> String {
    let deadline = Instant::now() + Duration::from_secs(5);
    s.set_read_timeout(Some(Duration::from_millis(200)))
        .unwrap();
    let mut got = Vec::new();
    let mut buf = [0u8; 4096];
    while Instant::now() < deadline {
        match s.read(&mut buf) {
            Ok(0) => break,
            Ok(n) => got.extend_from_slice(&buf[..n]),
            Err(_) => {}
        }
        if String::from_utf8_lossy(&got).contains(want) {
            break;
        }
    }
    String::from_utf8_lossy(&got).into_owned()
}

#[test]
fn every_route_answers_with_its_type_and_the_latest_update() {
    let srv = server(ServerOptions::default());
    let addr = srv.local_addr();
    // Before the first update: empty documents, not errors.
    let r = get(addr, "/aircraft.json");
    assert!(r.starts_with("HTTP/1.1 200 OK\r\n"), "{r}");
    assert!(
        r.ends_with(r#"{"now":null,"messages":0,"aircraft":[]}"#),
        "{r}"
    );
    assert!(get(addr, "/forecast.geojson").ends_with(r#""features":[]}"#));
    srv.publish(published(1));
    srv.publish(published(2));
    let page = get(addr, "/");
    assert!(page.contains("Content-Type: text/html"), "{page}");
    assert!(page.contains("Content-Security-Policy: default-src 'self'"));
    assert!(page.contains(r#"data-status="connecting""#));
    assert!(get(addr, "/map.js").contains("EventSource(\"/events\")"));
    let a = get(addr, "/aircraft.json?t=1");
    assert!(a.contains("Content-Type: application/json\r\n"), "{a}");
    assert!(a.contains("Access-Control-Allow-Origin: *"));
    assert!(
        a.ends_with(r#"{"now":2,"messages":0,"aircraft":[]}"#),
        "{a}"
    );
    let g = get(addr, "/forecast.geojson");
    assert!(
        g.contains("application/geo+json") && g.ends_with(r#""n":2}"#),
        "{g}"
    );
    let head = ask(addr, "HEAD /aircraft.json HTTP/1.1\r\n\r\n");
    assert!(
        head.contains("Content-Length: 36\r\n") && head.ends_with("\r\n\r\n"),
        "{head}"
    );
    assert!(get(addr, "/secret").starts_with("HTTP/1.1 404 "));
    assert!(get(addr, "/favicon.ico").starts_with("HTTP/1.1 204 "));
    let s = srv.stats();
    assert_eq!((s.not_found, s.bad_requests), (1, 0), "{s:?}");
}

#[test]
fn bad_requests_get_their_status_and_a_reason() {
    let srv = server(ServerOptions::default());
    let addr = srv.local_addr();
    let r = ask(addr, "POST /aircraft.json HTTP/1.1\r\n\r\n");
    assert!(
        r.starts_with("HTTP/1.1 405 ") && r.contains("only GET and HEAD"),
        "{r}"
    );
    let r = ask(addr, "GET / SPDY/3\r\n\r\n");
    assert!(r.starts_with("HTTP/1.1 400 "), "{r}");
    let big = format!("GET / HTTP/1.1\r\nX: {}\r\n\r\n", "a".repeat(20_000));
    let r = ask(addr, &big);
    assert!(r.starts_with("HTTP/1.1 431 "), "{r}");
    assert_eq!(srv.stats().bad_requests, 3);
}

#[test]
fn events_reach_every_stream_and_a_stalled_client_does_not_hold_the_publisher() {
    let srv = server(ServerOptions {
        io_timeout: Duration::from_millis(500),
        ..ServerOptions::default()
    });
    let addr = srv.local_addr();
    srv.publish(published(1));
    let mut streams: Vec<TcpStream> = (0..3)
        .map(|_| {
            let mut s = TcpStream::connect(addr).unwrap();
            s.write_all(b"GET /events HTTP/1.1\r\n\r\n").unwrap();
            s
        })
        .collect();
    // The latest update at once.
    for s in &mut streams {
        let got = read_until(s, "\"seq\":1");
        assert!(got.contains("Content-Type: text/event-stream"), "{got}");
        assert!(
            got.contains("id: 1\nevent: update\ndata: {\"seq\":1,"),
            "{got}"
        );
    }
    // Readers that keep reading until the last event, on their own threads.
    let readers: Vec<_> = streams
        .into_iter()
        .map(|mut s| {
            std::thread::spawn(move || {
                s.set_read_timeout(Some(Duration::from_secs(30))).unwrap();
                let mut tail = Vec::new();
                let mut buf = vec![0u8; 1 << 16];
                loop {
                    match s.read(&mut buf) {
                        Ok(0) | Err(_) => return false,
                        Ok(n) => tail.extend_from_slice(&buf[..n]),
                    }
                    if tail.windows(11).any(|w| w == b"\"last\":true") {
                        return true;
                    }
                    let keep = tail.len().saturating_sub(64);
                    tail.drain(..keep);
                }
            })
        })
        .collect();
    // A client that asks for events and never reads: its socket fills with big events.
    let mut stalled = TcpStream::connect(addr).unwrap();
    stalled.write_all(b"GET /events HTTP/1.1\r\n\r\n").unwrap();
    let started = Instant::now();
    let mut n = 2;
    let mut slowest = Duration::ZERO;
    // Until the stalled client is dropped: its socket full (the kernel takes megabytes first)
    // and a write timed out.
    while srv.stats().dropped == 0 && started.elapsed() < Duration::from_secs(20) {
        let mut p = published(n);
        p.event = format!(r#"{{"seq":{n},"pad":"{}"}}"#, "x".repeat(1_000_000));
        let t = Instant::now();
        srv.publish(p);
        slowest = slowest.max(t.elapsed());
        n += 1;
        std::thread::sleep(Duration::from_millis(20));
    }
    assert!(srv.stats().dropped >= 1, "{:?}", srv.stats());
    // Publishing never waited for a client.
    assert!(slowest < Duration::from_millis(100), "{slowest:?}");
    drop(stalled);
    let mut p = published(n);
    p.event = r#"{"last":true}"#.into();
    srv.publish(p);
    for r in readers {
        assert!(r.join().unwrap(), "a reading client missed the last event");
    }
    let s = srv.stats();
    assert_eq!(s.dropped, 1, "only the stalled client is dropped: {s:?}");
}

#[test]
fn clients_beyond_the_bound_are_refused_and_a_dropped_server_stops_listening() {
    let srv = server(ServerOptions {
        max_clients: 2,
        ..ServerOptions::default()
    });
    let addr = srv.local_addr();
    let mut held: Vec<TcpStream> = (0..2)
        .map(|_| {
            let mut s = TcpStream::connect(addr).unwrap();
            s.write_all(b"GET /events HTTP/1.1\r\n\r\n").unwrap();
            s
        })
        .collect();
    for s in &mut held {
        read_until(s, "retry: 2000");
    }
    let r = get(addr, "/aircraft.json");
    assert!(
        r.starts_with("HTTP/1.1 503 ") && r.contains("Retry-After: 5"),
        "{r}"
    );
    assert_eq!(srv.stats().refused_busy, 1);
    assert_eq!(srv.stats().streams_open, 2);
    drop(held);
    drop(srv);
    std::thread::sleep(Duration::from_millis(100));
    assert!(
        TcpStream::connect_timeout(&addr, Duration::from_millis(500)).is_err(),
        "still listening on {addr}"
    );
}

#[test]
fn a_client_dribbling_its_request_loses_its_slot_when_its_time_is_up() {
    // One byte every 100 ms of a head that would take 3 s, with io_timeout 400 ms: a timeout
    // per read (reset by every byte) let such a client hold its slot for hours; the deadline
    // for the whole head closes it at 400 ms, and the slot serves the next client.
    let srv = server(ServerOptions {
        max_clients: 1,
        io_timeout: Duration::from_millis(400),
        ..ServerOptions::default()
    });
    let addr = srv.local_addr();
    let mut slow = TcpStream::connect(addr).unwrap();
    let mut closed = false;
    for b in b"GET /aircraft.json HTTP/1.1\r\nHost: x\r\nX-Padding: aaaaaaaaaa\r\n\r\n" {
        std::thread::sleep(Duration::from_millis(100));
        if slow.write_all(&[*b]).is_err() {
            closed = true;
            break;
        }
        let mut probe = [0u8; 1];
        slow.set_read_timeout(Some(Duration::from_millis(1)))
            .unwrap();
        if matches!(slow.read(&mut probe), Ok(0)) {
            closed = true;
            break;
        }
    }
    assert!(closed, "the dribbling client was never cut off");
    std::thread::sleep(Duration::from_millis(100));
    let r = get(addr, "/aircraft.json");
    assert!(r.starts_with("HTTP/1.1 200 "), "{r}");
}

#[test]
fn head_of_the_event_stream_gets_its_headers() {
    let srv = server(ServerOptions::default());
    let r = ask(srv.local_addr(), "HEAD /events HTTP/1.1\r\nHost: x\r\n\r\n");
    assert!(
        r.starts_with("HTTP/1.1 200 ") && r.contains("text/event-stream"),
        "{r}"
    );
}
