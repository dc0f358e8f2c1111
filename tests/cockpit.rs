//! The cockpit outputs of `watch`: GDL90 (our messages through a decoder no one here wrote, the
//! `gdl90` crate, then end to end over UDP) and FLARM's data port (end to end over TCP, three
//! clients; pynmea2 checks the sentences in `training/tests/test_flarm_nmea.py`).
//!
//! The `gdl90` crate: It decodes
//! Heartbeats, Ownship and Traffic Reports; each message of ours of those kinds must come back
//! with its fields. Where the crate disagrees with the ICD, the field
//! is checked on our bytes and the difference said: its frame reader drops the CRC before undoing
//! the byte stuffing (a frame whose CRC holds a 0x7D or 0x7E reads as a bad checksum there: those
//! are skipped and counted; `output::gdl90`'s own test unstuffs one), it reads the alert and
//! address-type nibbles swapped, and it reads the Ownship Geometric Altitude least significant
//! byte first (the ICD and Stratux put the most significant first; `output::gdl90`'s own test
//! checks ours), then multiplies it by 5 in an i16, which overflows: that message is not
//! checked with it.

mod common;

use ::gdl90::types::report::{Altitude, TrafficAlert, VelocityType};
use ascent::output::gdl90 as ours;
use ascent::rng::Rng;
use common::cockpit_check::{crc_stuffed, decode, messages, nmea_ok, M};
use ours::{id, Emitter, Heartbeat, Report};

#[test]
fn heartbeats_decode_with_their_status_and_time() {
    for s in [0u32, 1, 53_467, 65_535, 65_536, 86_399] {
        let h = Heartbeat {
            gps_position_valid: s % 2 == 0,
            initialized: true,
            utc_ok: true,
            seconds_of_day: s,
            ..Heartbeat::default()
        };
        let m = h.encode();
        if crc_stuffed(&m) {
            continue;
        }
        let M::Heartbeat {
            status_byte_1,
            status_byte_2,
            uat_timestamp,
            ..
        } = decode(&m)
        else {
            panic!("not a heartbeat")
        };
        assert_eq!(uat_timestamp as u32, s & 0xFFFF);
        assert_eq!(status_byte_1.gps_pos_valid(), s % 2 == 0);
        assert_eq!(status_byte_2.timestamp_msb(), s >> 16 == 1);
        assert!(status_byte_2.utc_ok());
    }
}

#[test]
fn traffic_and_ownship_reports_decode_with_every_field() {
    let mut rng = Rng::new(20261217);
    let (mut checked, mut stuffed) = (0, 0);
    for k in 0..2000 {
        let r = Report {
            alert: k % 3 == 0,
            address: rng.below(1 << 24) as u32,
            lat_deg: rng.range(-89.0, 89.0),
            lon_deg: rng.range(-179.9, 179.9),
            pressure_alt_ft: Some(rng.range(-1000.0, 60_000.0)),
            airborne: true,
            nic: 8,
            nacp: 9,
            ground_speed_kt: Some(rng.range(0.0, 600.0)),
            vertical_rate_fpm: Some(rng.range(-6000.0, 6000.0)),
            track_deg: Some(rng.range(0.0, 360.0)),
            emitter: Emitter::Light,
            callsign: format!("N{}", rng.below(99_999)),
        };
        let kind = if k % 10 == 0 {
            id::OWNSHIP
        } else {
            id::TRAFFIC
        };
        let m = r.encode(kind);
        if crc_stuffed(&m) {
            stuffed += 1;
            continue;
        }
        let report = match (kind, decode(&m)) {
            (id::OWNSHIP, M::OwnshipReport { report }) => report,
            (id::TRAFFIC, M::TrafficReport { report }) => report,
            (_, other) => panic!("message {kind:#x} read as {other:?}"),
        };
        let unit = 180.0 / (1 << 23) as f64;
        assert!(
            (report.latitude() as f64 - r.lat_deg).abs() < unit + 1e-4,
            "{r:?}"
        );
        assert!(
            (report.longitude() as f64 - r.lon_deg).abs() < unit + 1e-4,
            "{r:?}"
        );
        assert_eq!(report.participant().participant_address, r.address);
        let want_alt = ((r.pressure_alt_ft.unwrap() + 1000.0) / 25.0).round() as i32 * 25 - 1000;
        assert_eq!(report.altitude(), Altitude::Valid(want_alt), "{r:?}");
        assert_eq!((report.nic(), report.nacp()), (8, 9));
        let v = report.velocity();
        assert_eq!(
            v.h_vel,
            VelocityType::Horizontal(r.ground_speed_kt.unwrap().round() as u16)
        );
        assert_eq!(
            v.v_vel,
            VelocityType::Vertical((r.vertical_rate_fpm.unwrap() / 64.0).round() as i16 * 64)
        );
        let track = (r.track_deg.unwrap() * 256.0 / 360.0).round() as u32 as u8;
        assert_eq!(report.track_heading(), track);
        assert_eq!(report.call_sign().tail_number, r.callsign);
        // The alert bit is the high nibble of byte 2 (ICD Table 8, "st"; Stratux sets 0x10
        // there too); the crate reads the two nibbles the other way round, so it is checked on
        // our bytes, with the crate agreeing that the low nibble (its "alert") is clear.
        assert_eq!(m[1], (r.alert as u8) << 4);
        assert_eq!(report.traffic_alert_status(), TrafficAlert::NoTraffic);
        checked += 1;
    }
    // About 2 in 128 CRCs hold a stuffed byte.
    assert!(
        checked > 1900 && stuffed > 0,
        "{checked} checked, {stuffed} stuffed"
    );
}

/// Two aircraft head-on at the same altitude from 8 km, closing at 100 m/s, and a third 5 km
/// to the side flying parallel: a log of 60 s.
fn encounter_log() -> String {
    use ascent::geo::Projection;
    let proj = Projection::new(&ascent::Scene::kbtp());
    let mut s = String::new();
    for k in 0..60 {
        let t = 1_797_360_000.0 + k as f64 + 0.25;
        for (hex, p) in [
            ("A00001", [-4.0 + 0.05 * k as f64, 1.0, 0.9]),
            ("A00002", [4.0 - 0.05 * k as f64, 1.0, 0.9]),
            ("A00003", [-4.0 + 0.05 * k as f64, 6.0, 0.9]),
        ] {
            let (lat, lon, alt) = proj.to_geodetic(p);
            let (d, h) = ascent::data::time::format(t);
            s += &format!(
                "MSG,3,1,1,{hex},1,{d},{h},{d},{h},,{alt:.0},,,{lat:.6},{lon:.6},,,0,0,0,0\n"
            );
        }
    }
    s
}

/// `ascent watch` replaying `log` at `speed` times real time on the CPU backend, with `extra`.
fn watch_replay(log: &std::path::Path, speed: &str, extra: &[&str]) -> std::process::Command {
    let mut c = std::process::Command::new(env!("CARGO_BIN_EXE_ascent"));
    c.args([
        "watch",
        "--sbs-file",
        log.to_str().unwrap(),
        "--speed",
        speed,
    ])
    .args(["--backend", "cpu"])
    .args(extra);
    c
}

/// A folder of this test's own with [`encounter_log`] in it: (folder, log). Hold the folder to
/// the end of the test (`let (_dir, log)`, not `let (_, log)`): dropping it removes the log.
fn encounter_file(test: &str) -> (common::Scratch, std::path::PathBuf) {
    let dir = common::Scratch::new(test);
    let log = dir.join("encounter.sbs");
    std::fs::write(&log, encounter_log()).unwrap();
    (dir, log)
}

#[test]
fn watch_sends_gdl90_with_ownship_never_as_traffic_and_the_alert_bit_on_the_intruder() {
    let (_dir, log) = encounter_file("gdl90");
    let rx = std::net::UdpSocket::bind("127.0.0.1:0").unwrap();
    rx.set_read_timeout(Some(std::time::Duration::from_millis(200)))
        .unwrap();
    let addr = rx.local_addr().unwrap().to_string();
    let child = watch_replay(&log, "20", &["--ownship", "a00001", "--gdl90", &addr])
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let mut datagrams = Vec::new();
    let start = std::time::Instant::now();
    let mut buf = [0u8; 2048];
    let mut child = child;
    loop {
        if let Ok(n) = rx.recv(&mut buf) {
            assert!(n <= ours::MAX_DATAGRAM_BYTES);
            datagrams.push(buf[..n].to_vec());
        }
        if child.try_wait().unwrap().is_some() {
            // What is still in flight.
            while let Ok(n) = rx.recv(&mut buf) {
                datagrams.push(buf[..n].to_vec());
            }
            break;
        }
        assert!(start.elapsed().as_secs() < 60, "watch ran over 60 s");
    }
    assert!(child.wait().unwrap().success());
    let mut heartbeats = 0;
    let mut ownship = 0;
    let mut alerted = Vec::new();
    let mut traffic = std::collections::BTreeSet::new();
    let (mut now_s, mut first_alert_s) = (0u32, None);
    for d in &datagrams {
        for m in messages(d) {
            let address = || u32::from_be_bytes([0, m[2], m[3], m[4]]);
            match m[0] {
                id::HEARTBEAT => {
                    heartbeats += 1;
                    now_s = u32::from_le_bytes([m[3], m[4], 0, 0]) | ((m[2] as u32 >> 7) << 16);
                }
                id::OWNSHIP => {
                    assert_eq!(address(), 0xA00001);
                    ownship += 1;
                }
                id::TRAFFIC => {
                    assert_ne!(address(), 0xA00001, "ownship sent as traffic");
                    traffic.insert(address());
                    if m[1] >> 4 == 1 {
                        alerted.push(address());
                        first_alert_s.get_or_insert(now_s);
                    }
                    if !crc_stuffed(&m) {
                        assert!(matches!(decode(&m), M::TrafficReport { .. }));
                    }
                }
                id::FOREFLIGHT | id::OWNSHIP_GEOMETRIC_ALTITUDE => {}
                other => panic!("message {other:#x}"),
            }
        }
    }
    assert_eq!(heartbeats, 60, "one per update");
    assert!(ownship >= 40, "{ownship} ownship reports");
    assert_eq!(traffic, [0xA00002, 0xA00003].into());
    assert!(!alerted.is_empty(), "the intruder never alerted");
    assert!(
        alerted.iter().all(|&a| a == 0xA00002),
        "the parallel aircraft alerted: {alerted:?}"
    );
    // They come within 1,500 ft (457 m) at 75.4 s into the log: the alert is up 30 s before.
    let loss_s = (1_797_360_000u32 % 86_400) as f64 + 0.25 + (8000.0 - 457.2) / 100.0;
    let first = first_alert_s.unwrap() as f64;
    assert!(
        first <= loss_s - 30.0,
        "first alert at {first}, loss at {loss_s}"
    );
}

/// Whether an NMEA line's checksum is right.
#[test]
fn watch_serves_flarm_to_three_clients_with_the_intruder_alarmed_and_never_ownship() {
    use std::io::BufRead;
    let (_dir, log) = encounter_file("flarm");
    let port = std::net::TcpListener::bind("127.0.0.1:0")
        .unwrap()
        .local_addr()
        .unwrap()
        .port();
    let addr = format!("127.0.0.1:{port}");
    let mut child = watch_replay(
        &log,
        "10",
        &["--ownship", "a00001", "--flarm-listen", &addr],
    )
    .stderr(std::process::Stdio::null())
    .spawn()
    .unwrap();
    let start = std::time::Instant::now();
    let mut clients = Vec::new();
    while clients.len() < 3 {
        match std::net::TcpStream::connect(&addr) {
            Ok(c) => clients.push(c),
            Err(_) => std::thread::sleep(std::time::Duration::from_millis(20)),
        }
        assert!(start.elapsed().as_secs() < 20, "no FLARM port");
    }
    let readers: Vec<_> = clients
        .into_iter()
        .map(|c| {
            std::thread::spawn(move || {
                std::io::BufReader::new(c)
                    .lines()
                    .map_while(Result::ok)
                    .collect::<Vec<String>>()
            })
        })
        .collect();
    assert!(child.wait().unwrap().success());
    for r in readers {
        let lines = r.join().unwrap();
        assert!(
            lines.iter().filter(|l| l.starts_with("$PFLAU")).count() >= 40,
            "{}",
            lines.len()
        );
        let mut alarmed = false;
        for l in &lines {
            assert!(nmea_ok(l), "bad checksum: {l}");
            let f: Vec<&str> = l.split('*').next().unwrap().split(',').collect();
            match f[0] {
                "$PFLAA" => {
                    assert_ne!(f[6], "A00001", "ownship as traffic: {l}");
                    assert!(
                        !f[2].is_empty() && !f[3].is_empty() && !f[4].is_empty(),
                        "{l}"
                    );
                    if f[6] == "A00003" {
                        assert_eq!(f[1], "0", "the parallel aircraft alarmed: {l}");
                    }
                }
                "$PFLAU" => {
                    if f[5] != "0" {
                        assert_eq!(f[10], "A00002", "{l}");
                        alarmed = true;
                    }
                }
                "$GPRMC" | "$GPGGA" => {}
                other => panic!("sentence {other}"),
            }
        }
        assert!(alarmed, "the intruder never alarmed");
    }
    // Without ownship there is no FLARM port to speak of.
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_ascent"))
        .args([
            "watch",
            "--sbs-file",
            log.to_str().unwrap(),
            "--flarm-listen",
            &addr,
        ])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&o.stderr).contains("needs --ownship"));
}

#[test]
fn an_efb_announcing_itself_as_foreflight_does_gets_gdl90_on_the_port_it_names() {
    let (_dir, log) = encounter_file("discover");
    let efb = std::net::UdpSocket::bind("127.0.0.1:0").unwrap();
    efb.set_read_timeout(Some(std::time::Duration::from_millis(100)))
        .unwrap();
    let efb_port = efb.local_addr().unwrap().port();
    // A free port for the discovery listener (freed again for watch to take).
    let listen = std::net::UdpSocket::bind("127.0.0.1:0")
        .unwrap()
        .local_addr()
        .unwrap();
    let mut child = watch_replay(&log, "10", &["--gdl90-discover", &listen.to_string()])
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let announce = format!(r#"{{"App":"ForeFlight","GDL90":{{"port":{efb_port}}}}}"#);
    let start = std::time::Instant::now();
    let mut heartbeats = 0;
    let mut traffic = 0;
    let mut buf = [0u8; 2048];
    while start.elapsed() < std::time::Duration::from_secs(20) && traffic == 0 {
        let _ = efb.send_to(announce.as_bytes(), listen);
        let _ = efb.send_to(b"not an announcement", listen);
        if let Ok(n) = efb.recv(&mut buf) {
            for m in messages(&buf[..n]) {
                match m.first() {
                    Some(0x00) => heartbeats += 1,
                    Some(0x14) => traffic += 1,
                    _ => {}
                }
            }
        }
    }
    let _ = child.kill();
    let _ = child.wait();
    assert!(
        heartbeats > 0 && traffic > 0,
        "{heartbeats} heartbeats, {traffic} traffic reports"
    );
}

#[test]
fn bad_cockpit_and_map_flags_are_refused_with_the_reason() {
    let cases: [(&[&str], &str); 4] = [
        (&["--tiles", "https://t/{z}/{x}/{y}.png"], "--http"),
        (
            &["--http", "127.0.0.1:0", "--tiles", "https://t/{z}/{x}.png"],
            "--tiles",
        ),
        (&["--warning-probability", "0.2"], "alert tiers"),
        (&["--gdl90-discover", "nohost"], "--gdl90-discover"),
    ];
    for (extra, want) in cases {
        let mut args = vec!["watch", "--sbs-file", "/dev/null", "--backend", "cpu"];
        args.extend_from_slice(extra);
        let out = common::ascent_bounded(&args, std::time::Duration::from_secs(20));
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(!out.status.success(), "{args:?}: {err}");
        assert!(err.contains(want), "{args:?}: {err}");
    }
}
