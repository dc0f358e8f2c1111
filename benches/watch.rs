//! `ascent watch` update latency for 50, 200 and 1000 simultaneous aircraft: parse one second of
//! SBS-1 lines, track, resample, forward pass, conflict probe, and write the JSONL line and the
//! GeoJSON file (atomically, synced), per backend; then the cockpit outputs (GDL90 datagrams sent
//! to a UDP socket on 127.0.0.1, FLARM sentences around the first aircraft as ownship) and the
//! live map (its event and `/aircraft.json` written and published to a server with one event
//! stream open). SIMULATED traffic: aircraft on random circles within 30 km of KBTP.
//!
//! Run: `cargo bench --bench watch` (native CPU backend), `ASCENT_BENCH_GPU=1 cargo bench --bench
//! watch` adds the GPU engine on whatever adapter wgpu picks (`WGPU_BACKEND` selects one).

use std::io::Write;
use std::time::Instant;

use ascent::conflict::ConflictOptions;
use ascent::data::sbs::{parse_line, Line};
use ascent::data::time;
use ascent::data::Envelope;
use ascent::geo::Projection;
use ascent::live::tracker::{Tracker, TrackerOptions};
use ascent::live::update;
use ascent::output::{feature_collection, geojson::MapAircraft, jsonl::UpdateRecord};
use ascent::rng::Rng;
use ascent::serve::frame::{Frame, FrameView, MapContext};
use ascent::serve::map::Snapshot;
use ascent::{Backend, Predictor, Scene};

const T0: f64 = 1_797_360_000.0;
const WARM_UP_S: usize = 14;
const TIMED: usize = 30;

/// Aircraft `k` of `n` at time `t`: (hex, lat, lon, alt_ft).
struct Circle {
    hex: String,
    centre: [f64; 2],
    radius_km: f64,
    omega: f64,
    phase: f64,
    alt_ft: f64,
}

fn circles(n: usize) -> Vec<Circle> {
    let mut rng = Rng::new(11);
    (0..n)
        .map(|k| {
            let radius_km = rng.range(0.8, 4.0);
            let speed_km_s = rng.range(60.0, 120.0) * 1.852 / 3600.0;
            Circle {
                hex: format!("{:06X}", 0xA00000 + k),
                centre: [rng.range(-26.0, 26.0), rng.range(-26.0, 26.0)],
                radius_km,
                omega: speed_km_s / radius_km * if rng.chance(0.5) { 1.0 } else { -1.0 },
                phase: rng.range(0.0, std::f64::consts::TAU),
                alt_ft: rng.range(1500.0, 6000.0),
            }
        })
        .collect()
}

fn lines(cs: &[Circle], proj: &Projection, t: f64) -> Vec<String> {
    cs.iter()
        .map(|c| {
            let a = c.phase + c.omega * (t - T0);
            let p = [
                c.centre[0] + c.radius_km * a.cos(),
                c.centre[1] + c.radius_km * a.sin(),
                c.alt_ft * 0.0003048,
            ];
            let (lat, lon, alt) = proj.to_geodetic(p);
            let (d, h) = time::format(t);
            format!(
                "MSG,3,1,1,{},1,{d},{h},{d},{h},,{alt:.0},,,{lat:.5},{lon:.5},,,0,0,0,0",
                c.hex
            )
        })
        .collect()
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn main() {
    let weights = ascent::weights::embedded().expect("the build embeds the default weights");
    let scene = Scene::kbtp();
    let proj = Projection::new(&scene);
    let mut backends = vec![Backend::Cpu];
    if std::env::var("ASCENT_BENCH_GPU").is_ok_and(|v| v == "1") {
        backends.push(Backend::Gpu);
    }
    let dir = std::env::temp_dir().join(format!("ascent-bench-watch-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let udp_rx = std::net::UdpSocket::bind("127.0.0.1:0").unwrap();
    let udp_tx = std::net::UdpSocket::bind("127.0.0.1:0").unwrap();
    // The live map's server, one client reading its event stream all along.
    let server = ascent::serve::map::MapServer::bind("127.0.0.1:0", Default::default()).unwrap();
    let mut stream = std::net::TcpStream::connect(server.local_addr()).unwrap();
    stream.write_all(b"GET /events HTTP/1.1\r\n\r\n").unwrap();
    std::thread::spawn(move || std::io::copy(&mut stream, &mut std::io::sink()));
    let context = std::sync::Arc::new(MapContext {
        field: ascent::output::map_feed::Field {
            name: scene.name.clone(),
            lat: scene.origin_lat_deg,
            lon: scene.origin_lon_deg,
            runway: None,
            radius_km: 50.0,
        },
        tiles: None,
        every_s: 1.0,
        proj: proj.clone(),
        x_bearing_deg: scene.x_bearing_deg,
        hist_dt_s: 1.0,
    });
    let mut seq = 0;
    println!("aircraft  backend                                   parse+track  forward   probe   write   update  cockpit      map  map docs (median of {TIMED}, ms)");
    for backend in backends {
        let mut predictor =
            Predictor::new(&weights, backend, &Default::default()).expect("backend");
        for n in [50, 200, 1000] {
            let cs = circles(n);
            let opts = TrackerOptions {
                max_tracked: 5000,
                ..TrackerOptions::default()
            };
            let mut tracker = Tracker::new(&scene, &weights.config, opts).unwrap();
            let mut jsonl =
                std::io::BufWriter::new(std::fs::File::create(dir.join("out.jsonl")).unwrap());
            let (mut ingest, mut forward, mut probe, mut write, mut total, mut cockpit) =
                (vec![], vec![], vec![], vec![], vec![], vec![]);
            let (mut map_cost, mut docs) = (vec![], vec![]);
            let mut alerts = 0;
            for s in 0..WARM_UP_S + TIMED {
                let t = T0 + s as f64;
                let text = lines(&cs, &proj, t - 0.3);
                let start = Instant::now();
                for l in &text {
                    if let Ok(Line::Report(r)) = parse_line(l, 0.0) {
                        tracker.ingest(&r);
                    }
                }
                tracker.expire(t);
                let parsed = start.elapsed().as_secs_f64() * 1e3;
                let u = update::run(
                    &tracker,
                    update::Forward {
                        predictor: &mut predictor,
                        fallback: None,
                    },
                    &Envelope::default(),
                    &ConflictOptions::default(),
                    1.0,
                    t,
                )
                .unwrap();
                let w = Instant::now();
                let map: Vec<MapAircraft> = u
                    .aircraft
                    .iter()
                    .map(|a| MapAircraft {
                        id: &a.id,
                        callsign: None,
                        velocity: None,
                        history: &a.history.points,
                        field: None,
                    })
                    .collect();
                let rec = UpdateRecord {
                    time_s: t,
                    proj: &proj,
                    aircraft: &map,
                    predictions: &u.predictions,
                    skipped: &u.skipped,
                    alerts: &u.alerts,
                    tiers: None,
                    status: &(),
                    frame: None,
                };
                let mut line = serde_json::to_vec(&rec).unwrap();
                line.push(b'\n');
                jsonl.write_all(&line).unwrap();
                jsonl.flush().unwrap();
                let fc = feature_collection(&proj, &map, &u.predictions, &u.alerts, Some(t));
                let geojson = serde_json::to_string(&fc).unwrap();
                // As `watch` writes it: atomic for readers, not synced.
                ascent::files::replace(
                    &dir.join("map.geojson"),
                    geojson.as_bytes(),
                    ascent::files::Durability::Unsynced,
                )
                .unwrap();
                let written = w.elapsed().as_secs_f64() * 1e3;
                let c = Instant::now();
                let states = ascent::output::traffic::states(&proj, scene.x_bearing_deg, &map, 1.0);
                if states.is_empty() {
                    continue; // warming up: no history is full yet
                }
                let reports: Vec<_> = states[1..].iter().map(|s| s.gdl90_report(false)).collect();
                let own = states[0].gdl90_report(false);
                let hb = ascent::output::gdl90::Heartbeat::default();
                for d in ascent::output::gdl90::datagrams(&hb, Some((&own, 1000.0)), &reports) {
                    let _ = udp_tx.send_to(&d, udp_rx.local_addr().unwrap());
                }
                let mut nmea = String::new();
                for s in &states[1..] {
                    let tg = s.flarm_target(
                        &states[0],
                        scene.x_bearing_deg,
                        ascent::output::flarm::AlarmLevel::None,
                    );
                    nmea += &ascent::output::flarm::pflaa(&tg);
                }
                std::hint::black_box(nmea);
                let cockpit_ms = c.elapsed().as_secs_f64() * 1e3;
                // The live map, as `watch --http` does it: a copy handed to the server (the
                // GeoJSON shared with the file's); the documents are written on its threads,
                // timed apart (once per update, whoever asks).
                let m = Instant::now();
                seq += 1;
                let tiers = vec![ascent::conflict::tier::Tier::None; u.alerts.len()];
                let view = || FrameView {
                    time_s: t,
                    aircraft: &map,
                    seen_pos_s: u.aircraft.iter().map(|a| t - a.last_position_s).collect(),
                    predictions: &u.predictions,
                    alerts: &u.alerts,
                    tiers: &tiers,
                    not_forecast: vec![],
                    messages: 0,
                    geojson: Some(geojson.clone()),
                };
                server.publish(Frame::new(context.clone(), seq, view()));
                let map_ms = m.elapsed().as_secs_f64() * 1e3;
                let d = Instant::now();
                let frame = Frame::new(context.clone(), seq, view());
                std::hint::black_box((frame.event(), frame.aircraft_json()));
                let docs_ms = d.elapsed().as_secs_f64() * 1e3;
                if s >= WARM_UP_S {
                    assert_eq!(u.aircraft.len(), n, "every aircraft predicted");
                    ingest.push(parsed + u.timings.histories_ms);
                    forward.push(u.timings.forward_ms);
                    probe.push(u.timings.probe_ms);
                    write.push(written);
                    total.push(start.elapsed().as_secs_f64() * 1e3 - cockpit_ms - map_ms);
                    cockpit.push(cockpit_ms);
                    map_cost.push(map_ms);
                    docs.push(docs_ms);
                    alerts += u.alerts.len();
                }
            }
            println!(
                "{n:>8}  {:<40} {:>11.2} {:>8.2} {:>7.2} {:>7.2} {:>8.2} {:>8.3} {:>8.3} {:>9.2}   ({} alerts in {TIMED} updates)",
                predictor.describe(),
                median(ingest),
                median(forward),
                median(probe),
                median(write),
                median(total),
                median(cockpit),
                median(map_cost),
                median(docs),
                alerts
            );
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
}
