//! `ascent watch` against a real decoder no one here wrote: Debian's `dump1090-mutability` in
//! `--net-only` mode is fed REAL recorded ADS-B frames (tests/fixtures/adsb, 10 aircraft near
//! KLAX) on its raw-input port at their recorded pace, and two watchers read its real SBS-1 TCP
//! output and its real aircraft.json at the same time. The SBS-1 watcher also sends every cockpit
//! output and serves the live map: GDL90 decoded by the `gdl90` crate, FLARM sentences with their
//! checksums, `/aircraft.json` and `/forecast.geojson`, with the most heard aircraft as ownship
//! (never traffic). Everything on 127.0.0.1, bounded in time, every process stopped by its id. Without the decoder the test fails under
//! `ASCENT_REQUIRE_DUMP1090=1` (CI) and is skipped otherwise.

mod common;

use std::collections::BTreeSet;
use std::io::Write;
use std::net::{TcpListener, TcpStream};
use std::path::Path;
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

const FIXTURE: &str = "tests/fixtures/adsb/lax-4min.csv";
const SCENE: &str = "tests/fixtures/adsb/klax.scene.json";
const DECODER: &str = "dump1090-mutability";
/// Seconds of the recording fed (at its own pace): enough for full histories and a few updates.
const FEED_S: f64 = 34.0;
const UPDATES: &str = "22";

/// A child process killed (by its id) when dropped.
struct Proc(Child);

impl Drop for Proc {
    fn drop(&mut self) {
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

fn free_port() -> u16 {
    TcpListener::bind("127.0.0.1:0")
        .unwrap()
        .local_addr()
        .unwrap()
        .port()
}

fn decoder_present() -> bool {
    let found = Command::new(DECODER)
        .arg("--help")
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .status()
        .is_ok();
    if !found {
        let required = std::env::var("ASCENT_REQUIRE_DUMP1090").is_ok_and(|v| v == "1");
        assert!(
            !required,
            "{DECODER} is not installed (apt-get install dump1090-mutability)"
        );
        eprintln!("SKIPPED: {DECODER} not installed");
    }
    found
}

/// Connects to `port`, retrying while the decoder starts.
fn connect(port: u16, within: Duration) -> TcpStream {
    let start = Instant::now();
    loop {
        match TcpStream::connect(("127.0.0.1", port)) {
            Ok(s) => return s,
            Err(e) if start.elapsed() > within => panic!("port {port} did not open: {e}"),
            Err(_) => std::thread::sleep(Duration::from_millis(50)),
        }
    }
}

/// (t_s, hex) of the recording's first `FEED_S` seconds.
fn frames() -> Vec<(f64, String)> {
    std::fs::read_to_string(FIXTURE)
        .unwrap()
        .lines()
        .skip(1)
        .map(|l| {
            let (t, hex) = l.split_once(',').unwrap();
            (t.parse().unwrap(), hex.to_string())
        })
        .take_while(|(t, _)| *t < FEED_S)
        .collect()
}

fn watch(args: &[&str], out: &Path) -> Proc {
    Proc(
        Command::new(env!("CARGO_BIN_EXE_ascent"))
            .args([
                "watch",
                "--scene",
                SCENE,
                "--backend",
                "cpu",
                "--updates",
                UPDATES,
            ])
            .args(args)
            .args(["--out-jsonl", out.to_str().unwrap()])
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap(),
    )
}

/// Waits for `p` to end within `limit`; its stderr.
fn finish(mut p: Proc, limit: Duration) -> String {
    let start = Instant::now();
    while p.0.try_wait().unwrap().is_none() {
        assert!(
            start.elapsed() < limit,
            "ascent watch ran for over {limit:?}"
        );
        std::thread::sleep(Duration::from_millis(50));
    }
    let mut err = String::new();
    std::io::Read::read_to_string(p.0.stderr.as_mut().unwrap(), &mut err).unwrap();
    assert!(p.0.wait().unwrap().success(), "{err}");
    err
}

/// The ids predicted in any update of a JSONL output.
fn predicted(path: &Path) -> BTreeSet<String> {
    std::fs::read_to_string(path)
        .unwrap()
        .lines()
        .flat_map(|l| {
            let v: serde_json::Value = serde_json::from_str(l).unwrap();
            v["aircraft"]
                .as_array()
                .unwrap()
                .iter()
                .map(|a| a["id"].as_str().unwrap().to_string())
                .collect::<Vec<_>>()
        })
        .collect()
}

#[test]
fn watch_tracks_and_predicts_real_frames_decoded_by_dump1090() {
    if !decoder_present() {
        return;
    }
    // Declared before the decoder that writes into it, so it is dropped (removed) after the
    // decoder is killed.
    let dir = common::Scratch::new("dump1090");
    let (raw_in, sbs) = (free_port(), free_port());
    let _decoder = Proc(
        Command::new(DECODER)
            .args(["--net-only", "--net-bind-address", "127.0.0.1"])
            .args([
                "--net-ri-port",
                &raw_in.to_string(),
                "--net-sbs-port",
                &sbs.to_string(),
            ])
            .args([
                "--net-ro-port",
                "0",
                "--net-bo-port",
                "0",
                "--net-bi-port",
                "0",
            ])
            .args([
                "--write-json",
                dir.to_str().unwrap(),
                "--write-json-every",
                "1",
            ])
            // The receiver's rough location: single-frame position decoding near it.
            .args(["--lat", "33.9425", "--lon", "-118.408", "--quiet"])
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .expect("start dump1090-mutability"),
    );
    let mut feed = connect(raw_in, Duration::from_secs(10));
    let _ = connect(sbs, Duration::from_secs(10));
    let (from_sbs, from_json) = (dir.join("sbs.jsonl"), dir.join("json.jsonl"));
    let sbs_addr = format!("127.0.0.1:{sbs}");
    let frames = frames();
    let ownship = most_heard(&frames);
    let efb = std::net::UdpSocket::bind("127.0.0.1:0").unwrap();
    efb.set_read_timeout(Some(Duration::from_millis(100)))
        .unwrap();
    let (gdl90_addr, flarm_port, http_port) = (
        efb.local_addr().unwrap().to_string(),
        free_port(),
        free_port(),
    );
    let (flarm_addr, http_addr) = (
        format!("127.0.0.1:{flarm_port}"),
        format!("127.0.0.1:{http_port}"),
    );
    let w1 = watch(
        &[
            "--sbs",
            &sbs_addr,
            "--ownship",
            &ownship,
            "--gdl90",
            &gdl90_addr,
            "--flarm-listen",
            &flarm_addr,
            "--http",
            &http_addr,
        ],
        &from_sbs,
    );
    let outputs = std::thread::spawn(move || cockpit_and_map(efb, flarm_port, http_port));
    let json = dir.join("aircraft.json");
    let w2 = watch(&["--aircraft-json", json.to_str().unwrap()], &from_json);
    // The recording at its own pace.
    let start = Instant::now();
    for (t, hex) in &frames {
        if let Some(wait) = Duration::from_secs_f64(*t).checked_sub(start.elapsed()) {
            std::thread::sleep(wait);
        }
        feed.write_all(format!("*{hex};\n").as_bytes()).unwrap();
    }
    let heard = outputs.join().unwrap();
    let e1 = finish(w1, Duration::from_secs(30));
    let e2 = finish(w2, Duration::from_secs(30));
    let recorded: BTreeSet<String> = frames
        .iter()
        .map(|(_, hex)| hex[2..8].to_ascii_lowercase())
        .collect();
    for (what, path, err) in [("SBS-1", &from_sbs, e1), ("aircraft.json", &from_json, e2)] {
        let ids = predicted(path);
        assert!(
            !ids.is_empty(),
            "{what}: no aircraft predicted; stderr: {err}"
        );
        assert!(
            ids.is_subset(&recorded),
            "{what}: {ids:?} not in the recording"
        );
        eprintln!(
            "{what}: predicted {} of the {} recorded aircraft: {ids:?}",
            ids.len(),
            recorded.len()
        );
    }
    heard.check(&ownship);
}

/// The address heard in the most frames (the ownship of the cockpit outputs), lower case.
fn most_heard(frames: &[(f64, String)]) -> String {
    let mut n = std::collections::BTreeMap::<String, usize>::new();
    for (_, hex) in frames {
        *n.entry(hex[2..8].to_ascii_lowercase()).or_default() += 1;
    }
    n.into_iter().max_by_key(|(_, k)| *k).unwrap().0
}

/// What the cockpit outputs and the map sent while the recording played.
#[derive(Default, Debug)]
struct Heard {
    heartbeats: usize,
    ownship_reports: Vec<u32>,
    traffic: Vec<u32>,
    flarm_lines: Vec<String>,
    map_aircraft: usize,
    map_forecasts: usize,
    geojson_features: usize,
}

impl Heard {
    fn check(&self, ownship: &str) {
        let own = u32::from_str_radix(ownship, 16).unwrap();
        eprintln!(
            "cockpit: {} heartbeats, {} ownship reports, {} traffic reports, {} FLARM sentences; map: {} aircraft ({} with forecasts), {} GeoJSON features",
            self.heartbeats,
            self.ownship_reports.len(),
            self.traffic.len(),
            self.flarm_lines.len(),
            self.map_aircraft,
            self.map_forecasts,
            self.geojson_features
        );
        assert!(self.heartbeats > 5, "{self:?}");
        assert!(!self.traffic.is_empty(), "no GDL90 traffic: {self:?}");
        assert!(
            !self.traffic.contains(&own),
            "ownship {ownship} sent as traffic"
        );
        assert!(
            self.ownship_reports.iter().all(|a| *a == own) && !self.ownship_reports.is_empty(),
            "ownship reports {:?}",
            self.ownship_reports
        );
        for l in &self.flarm_lines {
            assert!(common::cockpit_check::nmea_ok(l), "bad checksum: {l}");
            assert!(
                !l.to_ascii_lowercase().contains(ownship),
                "ownship as a target: {l}"
            );
        }
        for kind in ["$GPRMC", "$GPGGA", "$PFLAU", "$PFLAA"] {
            assert!(
                self.flarm_lines.iter().any(|l| l.starts_with(kind)),
                "no {kind}"
            );
        }
        assert!(
            self.map_forecasts > 0 && self.geojson_features > 0,
            "{self:?}"
        );
    }
}

/// Listens to GDL90, reads FLARM and polls the map for the length of the feed.
fn cockpit_and_map(efb: std::net::UdpSocket, flarm_port: u16, http_port: u16) -> Heard {
    use common::cockpit_check::{decode, messages, M};
    use std::io::{BufRead, Read};
    let mut h = Heard::default();
    let flarm = connect(flarm_port, Duration::from_secs(20));
    flarm
        .set_read_timeout(Some(Duration::from_millis(50)))
        .unwrap();
    let mut flarm = std::io::BufReader::new(flarm);
    let start = Instant::now();
    let mut buf = [0u8; 2048];
    let mut polled = false;
    while start.elapsed() < Duration::from_secs_f64(FEED_S) {
        if let Ok(n) = efb.recv(&mut buf) {
            for m in messages(&buf[..n]) {
                match (m[0], common::cockpit_check::crc_stuffed(&m)) {
                    (0x00, false) => {
                        assert!(matches!(decode(&m), M::Heartbeat { .. }));
                        h.heartbeats += 1;
                    }
                    (0x0A, _) => h
                        .ownship_reports
                        .push(u32::from_be_bytes([0, m[2], m[3], m[4]])),
                    (0x14, stuffed) => {
                        if !stuffed {
                            assert!(matches!(decode(&m), M::TrafficReport { .. }));
                        }
                        h.traffic.push(u32::from_be_bytes([0, m[2], m[3], m[4]]));
                    }
                    _ => {}
                }
            }
        }
        let mut line = String::new();
        while flarm.read_line(&mut line).is_ok_and(|n| n > 0) {
            h.flarm_lines.push(line.trim_end().to_string());
            line.clear();
        }
        // As soon as a forecast exists (traffic is sent): watch stops after UPDATES updates,
        // and under load the first forecasts come late.
        if !polled && h.traffic.len() >= 3 {
            polled = true;
            let get = |path: &str| {
                let mut s = TcpStream::connect(("127.0.0.1", http_port))
                    .unwrap_or_else(|e| panic!("GET {path} from watch --http: {e}"));
                s.set_read_timeout(Some(Duration::from_secs(5))).unwrap();
                write!(s, "GET {path} HTTP/1.1\r\nHost: x\r\n\r\n").unwrap();
                let mut r = String::new();
                s.read_to_string(&mut r).unwrap();
                let body = r.split_once("\r\n\r\n").unwrap().1.to_string();
                serde_json::from_str::<serde_json::Value>(&body).unwrap()
            };
            let doc = get("/aircraft.json");
            let aircraft = doc["aircraft"].as_array().unwrap();
            h.map_aircraft = aircraft.len();
            h.map_forecasts = aircraft
                .iter()
                .filter(|a| a["forecast"].is_object())
                .count();
            h.geojson_features = get("/forecast.geojson")["features"]
                .as_array()
                .unwrap()
                .len();
        }
    }
    h
}
