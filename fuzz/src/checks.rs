//! What each fuzz target checks, one function per target (docs/FUZZ.md). Shared by the fuzz
//! targets (nightly, `fuzz/fuzz_targets/`) and by `tests/fuzz_regressions.rs` (stable), which
//! replays the seed corpus and every input in `fuzz/regressions/` through the same functions.
//!
//! A check may return early on an `Err` from the library (rejecting bad input is the point); it
//! panics only when the library panics or breaks a documented property of an `Ok` result.

use std::collections::{BTreeMap, BTreeSet, HashSet};
use std::path::Path;

use ascent::config::LIMITS;
use ascent::data::geodetic_csv::{self, MAX_GAP_S};
use ascent::data::scene_writer::push_row;
use ascent::data::windows::{windows, WindowSpec};
use ascent::data::{select_histories, SceneFile};
use ascent::forecast::validate_histories;
use ascent::{Config, History, Scene, Weights};

/// Window shapes tried on every scene: the paper's, and two that small files can fill.
pub fn window_specs() -> [WindowSpec; 3] {
    [
        WindowSpec::default(),
        WindowSpec {
            hist_len: 2,
            hist_step: 1,
            fut_len: 1,
            fut_step: 1,
            stride: 1,
        },
        WindowSpec {
            hist_len: 3,
            hist_step: 2,
            fut_len: 2,
            fut_step: 3,
            stride: 2,
        },
    ]
}

/// The `scene_file` target: parse, then select histories and cut windows from what parsed.
pub fn scene_file(data: &[u8]) {
    if let Ok(s) = SceneFile::parse(data, Path::new("fuzz.txt")) {
        for r in &s.rows {
            assert!(r.frame.abs() <= 1_000_000_000_000_000, "frame {}", r.frame);
            assert!(r.wind.is_none_or(|w| w.iter().all(|v| v.is_finite())));
        }
        scene(&s);
    }
}

/// Properties of any scene file the library hands out (parsed or converted from a CSV), and of
/// the histories and windows taken from it, whatever the frame range (windows' memory follows
/// the rows: fuzz/regressions/scene_file-windows-frame-range*).
pub fn scene(s: &SceneFile) {
    let mut seen = HashSet::new();
    for r in &s.rows {
        assert!(r.pos.iter().all(|v| v.is_finite()), "row {r:?}");
        assert!(
            !r.id.is_empty() && !r.id.contains(char::is_whitespace),
            "id {:?}",
            r.id
        );
        assert!(
            seen.insert((r.frame, r.id.as_str())),
            "aircraft {} twice in frame {}",
            r.id,
            r.frame
        );
    }
    let ids: BTreeSet<&str> = s.rows.iter().map(|r| r.id.as_str()).collect();
    let (Some(min), Some(max)) = (
        s.rows.iter().map(|r| r.frame).min(),
        s.rows.iter().map(|r| r.frame).max(),
    ) else {
        let c = Config::default();
        assert!(select_histories(s, &c, None).is_err());
        assert!(windows(s, &WindowSpec::default()).unwrap().is_empty());
        return;
    };

    let configs = [
        Config::default(),
        Config {
            hist_len: 2,
            ..Config::default()
        },
        Config {
            hist_len: 3,
            hist_dt_s: 3.0,
            ..Config::default()
        },
    ];
    for c in &configs {
        for frame in [None, Some(min), Some(max), Some(min.wrapping_sub(1))] {
            let Ok(sel) = select_histories(s, c, frame) else {
                // The only reason left to refuse: a frame that is not in the file.
                assert!(frame.is_some_and(|f| !s.rows.iter().any(|r| r.frame == f)));
                continue;
            };
            assert_eq!(sel.frame, frame.unwrap_or(max));
            assert_eq!(sel.aircraft.len() + sel.skipped.len(), ids.len());
            assert!(sel.aircraft.windows(2).all(|w| w[0].0 < w[1].0));
            for (_, h) in &sel.aircraft {
                assert_eq!(h.points.len(), c.hist_len);
            }
            let histories: Vec<History> = sel.aircraft.into_iter().map(|(_, h)| h).collect();
            // Positions past f32's range become infinite: an error, never a panic.
            let _ = validate_histories(c, &histories);
        }
    }

    for spec in window_specs() {
        let ws = windows(s, &spec).expect("a valid window spec is never refused");
        assert!(ws.windows(2).all(|w| w[0].start < w[1].start));
        for w in &ws {
            assert!(!w.agents.is_empty());
            assert!(w.start >= min && w.start + spec.span() as i64 - 1 <= max);
            assert_eq!((w.start - min) % spec.stride as i64, 0);
            assert!(w.agents.windows(2).all(|a| a[0].id < a[1].id));
            for a in &w.agents {
                assert_eq!(a.history.len(), spec.hist_len);
                assert_eq!(a.future.len(), spec.fut_len);
            }
        }
    }
}

/// The `geodetic_csv` target: convert the bytes (as UTF-8 where valid) onto KBTP's frame. What
/// comes out must be a scene file: sorted rows, at most one per aircraft and frame, finite, no
/// more rows than the samples can cover, and written out as text it must parse back.
pub fn geodetic_csv(data: &[u8]) {
    let text = String::from_utf8_lossy(data);
    let Ok(c) = geodetic_csv::convert(&text, Path::new("fuzz.csv"), &Scene::kbtp()) else {
        return;
    };
    let rows = &c.scene.rows;
    assert!(rows
        .windows(2)
        .all(|w| (w[0].frame, &w[0].id) < (w[1].frame, &w[1].id)));
    assert!(rows.iter().all(|r| r.frame >= 0), "negative frame");
    // A gap-free piece of n samples spans at most (n − 1)·MAX_GAP_S seconds.
    let per_sample = MAX_GAP_S as usize + 1;
    assert!(
        rows.len() <= c.samples * per_sample,
        "{} rows from {} samples",
        rows.len(),
        c.samples
    );
    if !rows.is_empty() {
        assert!(c.t0_s.is_finite());
    }
    scene(&c.scene);

    let mut out = String::new();
    for r in rows {
        push_row(&mut out, r.frame, &r.id, r.pos, r.wind.unwrap_or([0.0; 2]));
    }
    let back = SceneFile::parse(out.as_bytes(), Path::new("converted.txt"))
        .expect("a converted CSV, written as a scene file, parses");
    assert_eq!(back.rows.len(), rows.len());
    for (a, b) in back.rows.iter().zip(rows) {
        assert_eq!((a.frame, &a.id), (b.frame, &b.id));
    }
}

/// The `weights` target: parse; what loads has a valid config, every tensor of the layout with
/// its shape and finite values, and survives a write and a second load unchanged.
pub fn weights(data: &[u8]) {
    let Ok(w) = Weights::from_bytes(data, "fuzz") else {
        return;
    };
    w.config
        .validate()
        .expect("loaded weights have a valid config");
    let layout = ascent::weights::layout(&w.config);
    assert_eq!(w.tensors().len(), layout.len());
    for (name, shape) in &layout {
        let t = w.get(name);
        assert_eq!(&t.shape, shape, "{name}");
        assert_eq!(t.data.len(), shape.iter().product::<usize>(), "{name}");
        assert!(t.data.iter().all(|v| v.is_finite()), "{name}");
    }
    let bytes = w
        .to_bytes(&BTreeMap::new())
        .expect("loaded weights can be written");
    let back = Weights::from_bytes(&bytes, "rewritten").expect("written weights load again");
    assert_eq!(back.tensors(), w.tensors());
    assert_same_config(&back.config, &w.config);
}

/// The `config` target's JSON half: a config straight from JSON bytes.
pub fn config_json(data: &[u8]) {
    if let Ok(c) = serde_json::from_slice::<Config>(data) {
        config(&c);
    }
}

/// Largest config (in parameters) whose random weights [`config`] builds, writes, loads and runs.
pub const CONFIG_FORWARD_MAX_PARAMETERS: usize = 20_000;

/// The `config` target: `validate()` never panics; a config it accepts has a layout within the
/// documented limits, survives JSON, and (when small) gives weights that write, load and run.
pub fn config(c: &Config) {
    if c.validate().is_err() {
        return;
    }
    let n = c.parameter_count();
    assert!(n <= LIMITS.parameters, "{n} parameters");
    let layout = ascent::weights::layout(c);
    let mut total = 0usize;
    for (name, shape) in &layout {
        assert!(shape.iter().all(|&d| d > 0), "{name} {shape:?}");
        total += shape.iter().product::<usize>();
    }
    assert_eq!(total, n);
    assert_eq!(c.head_dim() * c.n_heads, c.d_model);

    let json = serde_json::to_vec(c).expect("a valid config serializes");
    let back: Config = serde_json::from_slice(&json).expect("a serialized config parses");
    back.validate()
        .expect("a valid config is still valid after JSON");
    assert_same_config(&back, c);

    // Histories by the config's own sampling, from a small fixed scene.
    let mut text = String::new();
    for f in 0..40 {
        push_row(&mut text, f, "N1", [0.01 * f as f64, 0.0, 0.5], [0.0; 2]);
    }
    let s = SceneFile::parse(text.as_bytes(), Path::new("fixed.txt")).unwrap();
    if let Ok(sel) = select_histories(&s, c, None) {
        for (_, h) in &sel.aircraft {
            assert_eq!(h.points.len(), c.hist_len);
        }
    }

    if n > CONFIG_FORWARD_MAX_PARAMETERS || c.hist_len > 64 || c.fut_len > 64 {
        return;
    }
    let w = Weights::random(c, 1).expect("random weights for a valid config");
    let bytes = w.to_bytes(&BTreeMap::new()).expect("written");
    let loaded = Weights::from_bytes(&bytes, "random").expect("random weights load");
    let history = History::new(
        (0..c.hist_len)
            .map(|i| [0.05 * i as f32, 0.01 * i as f32, 0.6])
            .collect(),
    );
    let p = ascent::cpu::forward(&loaded, &[history]).expect("one valid history runs");
    assert_eq!(p.len(), 1);
}

/// Equal configs, but for floats that JSON may move by an ulp or two (serde_json parses floats
/// fast rather than exactly without its `float_roundtrip` feature).
fn assert_same_config(a: &Config, b: &Config) {
    let close = |x: f64, y: f64| {
        x == y || (x.is_finite() && y.is_finite() && (x - y).abs() <= 4.0 * f64::EPSILON * x.abs())
    };
    let floats = |c: &Config| {
        [
            c.hist_dt_s,
            c.fut_dt_s,
            c.speed_scale_km_s,
            c.ln_eps,
            c.scene.origin_lat_deg,
            c.scene.origin_lon_deg,
            c.scene.x_bearing_deg,
        ]
    };
    for (x, y) in floats(a).into_iter().zip(floats(b)) {
        assert!(close(x, y), "{a:?} != {b:?}");
    }
    let exact = |c: &Config| Config {
        hist_dt_s: 0.0,
        fut_dt_s: 0.0,
        speed_scale_km_s: 0.0,
        ln_eps: 0.0,
        scene: Scene {
            name: c.scene.name.clone(),
            origin_lat_deg: 0.0,
            origin_lon_deg: 0.0,
            x_bearing_deg: 0.0,
        },
        ..c.clone()
    };
    assert_eq!(exact(a), exact(b));
}

/// The `sbs` target: the live parsers (an SBS-1 line, an aircraft.json) and the track reader's
/// SBS-1 and aircraft.json paths. What reads as tracks must be a scene file like any other.
pub fn sbs(data: &[u8]) {
    let text = String::from_utf8_lossy(data);
    for line in text.lines() {
        if let Ok(ascent::data::sbs::Line::Report(r)) = ascent::data::sbs::parse_line(line, 0.0) {
            assert!(r.time_s.is_finite());
            assert!(r
                .position
                .is_none_or(|(a, b)| a.abs() <= 90.0 && b.abs() <= 180.0));
        }
    }
    if let Ok(snap) = ascent::data::aircraft_json::parse(data) {
        assert!(snap.now_s.is_finite());
        assert!(snap.reports.iter().all(|r| r.time_s.is_finite()));
    }
    for name in ["fuzz.sbs", "fuzz.json"] {
        if let Ok(t) = ascent::data::input::parse_tracks(data, Path::new(name), &Scene::kbtp(), 0.0)
        {
            scene(&t.scene);
        }
    }
}

/// The `feed` target: the bytes as a script of SBS-1 traffic (positions of up to 256 dense
/// addresses, bursts of hundreds, clock jumps of up to ±68 years, garbage lines, callsigns,
/// ground reports), replayed as a log or served as a live feed on a scripted wall clock, through
/// the whole update loop of `watch` ([`ascent::live::session::Session`]) with the shipped
/// default model and a tracker of at most 16 aircraft. Checked at every update: the tracker and the
/// probe within their bounds, forecasts and probabilities finite and in range, no report from
/// outside the clock policy's window tracked (live) or from after the update (replay), and the
/// number of updates bounded by the script (a line dated 2199 re-anchors a replay instead of
/// stepping towards it). Returns what the run reached, for the seeds' coverage test.
pub fn feed(data: &[u8]) -> FeedReached {
    use ascent::conflict::{ConflictOptions, ProbeLimits};
    use ascent::data::Envelope;
    use ascent::live::clock::MAX_AHEAD_S;
    use ascent::live::feed::{Feed, SbsFile, Speed, State, MAX_REPLAY_JUMP_S};
    use ascent::live::session::{Session, SessionOptions};
    use ascent::live::tracker::TrackerOptions;
    use ascent::live::update::Forward;

    let mut reached = FeedReached::default();
    let Some((&mode, rest)) = data.split_first() else {
        return reached;
    };
    let Some((&cap, rest)) = rest.split_first() else {
        return reached;
    };
    let live = mode & 1 == 1;
    let every_s = [0.1, 0.5, 1.0, 2.0, 5.0, 60.0][(mode as usize >> 1) % 6];
    let max_tracked = 1 + cap as usize % 16;
    let script = FeedScript::decode(rest);
    let config = MODEL.with(|m| m.borrow().0.clone());
    let scene = Scene::kbtp();
    let opts = SessionOptions {
        every_s,
        tracker: TrackerOptions {
            max_tracked,
            ..TrackerOptions::default()
        },
        conflict: ConflictOptions::default(),
        envelope: Envelope::default(),
        record_positions: true,
        tiers: Default::default(),
    };
    let feed: Box<dyn Feed> = if live {
        Box::new(ScriptedLive::new(&script))
    } else {
        let text: String = script.lines.iter().map(|l| l.2.as_str()).collect();
        Box::new(SbsFile::from_reader(
            "fuzz.sbs".into(),
            Box::new(std::io::Cursor::new(text.into_bytes())),
            0.0,
            Speed::Max,
        ))
    };
    let Ok(mut session) = Session::start(feed, &scene, &config, opts) else {
        return reached;
    };
    // A replay's update clock moves on by at most the log's own steps between consecutive
    // reports, each up to MAX_REPLAY_JUMP_S (a longer one re-anchors it); a live feed's (on the
    // scripted wall clock, which runs on to the next line when idle) by one step per line.
    let lines = script.lines.len() as f64;
    let bound = if live {
        // An idle clock runs to just before the next line (one empty update), then to it.
        2.0 * lines + 3.0
    } else {
        let dated: Vec<f64> = script.lines.iter().filter_map(|l| l.1).collect();
        let span: f64 = dated
            .windows(2)
            .map(|w| (w[1] - w[0]).abs().min(MAX_REPLAY_JUMP_S))
            .sum();
        span / every_s + 2.0 * lines + 3.0
    };
    if bound - 2.0 * lines > 20_000.0 {
        return reached; // a long replay of empty updates: right, but too slow to fuzz
    }
    let bound = bound as u64;
    let limits = ProbeLimits::default();
    let max_stale_s = TrackerOptions::default().max_stale_s;
    MODEL.with(|m| {
        let p = &mut m.borrow_mut().1;
        let mut steps = 0u64;
        let mut last_t = f64::NEG_INFINITY;
        loop {
            let t = session.next_time_s();
            assert!(t.is_finite(), "update time {t}");
            let step = session
                .step(Forward {
                    predictor: p,
                    fallback: None,
                })
                .expect("the CPU backend on a small model does not fail");
            steps += 1;
            assert!(steps <= bound, "{steps} updates for {lines} lines");
            let u = &step.update;
            assert!(session.tracker().len() <= max_tracked);
            assert!(u.aircraft.len() <= max_tracked);
            assert!(u.alerts.len() <= limits.max_alerts);
            assert!(u.probe.candidate_pairs - u.probe.pairs_not_probed <= limits.max_pairs);
            assert!(u.predictions.non_finite().is_empty());
            for al in &u.alerts {
                assert!((0.0..=1.0).contains(&al.probability), "{}", al.probability);
                assert!(al.a < al.b && al.b < u.aircraft.len());
            }
            for a in &u.aircraft {
                assert!(a.history.points.iter().flatten().all(|v| v.is_finite()));
                if live {
                    let off = a.last_position_s - t;
                    assert!(
                        (-max_stale_s..=MAX_AHEAD_S).contains(&off),
                        "tracked a report {off} s from the update"
                    );
                } else {
                    assert!(a.last_position_s <= t, "a report from after the update");
                }
            }
            assert!(u.skipped.iter().all(|s| !s.reason.is_empty()));
            assert_eq!(step.tiers.len(), u.alerts.len());
            // What `watch --record` writes: finite, inside the radius, one per aircraft and
            // second.
            let mut seconds = std::collections::HashSet::new();
            for p in &step.positions {
                assert!([p.time_s, p.lat_deg, p.lon_deg, p.alt_ft]
                    .iter()
                    .all(|v| v.is_finite()));
                let proj = ascent::geo::Projection::new(&scene);
                assert!(
                    proj.distance_km(p.lat_deg, p.lon_deg) <= TrackerOptions::default().radius_km
                );
                assert!(
                    seconds.insert((p.icao, p.time_s.floor() as i64)),
                    "{p:?} twice"
                );
            }
            if step.jumped.is_none() && !matches!(step.state, State::Jumped { .. }) {
                assert!(
                    t > last_t,
                    "updates go forwards between jumps: {last_t} then {t}"
                );
            }
            last_t = t;
            reached.updates = steps;
            reached.predicted = reached.predicted.max(u.aircraft.len());
            reached.alerts += u.alerts.len();
            reached.candidate_pairs += u.probe.candidate_pairs;
            reached.surface_aircraft += u.probe.surface_aircraft;
            reached.jumps += step.jumped.is_some() as u64;
            match step.state {
                State::Ended => break,
                State::Jumped { .. } => last_t = f64::NEG_INFINITY,
                State::Open if live && session.feed_stats().messages >= lines as u64 => break,
                State::Open => {}
            }
        }
    });
    let c = &session.clock().counts;
    reached.clock_refused = c.ahead + c.behind;
    reached.over_capacity = session.tracker().counts.over_capacity;
    reached
}

/// What one `feed` input reached (the seeds must reach each of these somewhere).
#[derive(Clone, Debug, Default)]
pub struct FeedReached {
    pub updates: u64,
    /// The most aircraft forecast in one update.
    pub predicted: usize,
    pub alerts: usize,
    /// Aircraft pairs close enough to probe, summed over the updates.
    pub candidate_pairs: usize,
    /// Aircraft forecast but left out of the probe as surface traffic, summed over updates.
    pub surface_aircraft: usize,
    pub jumps: u64,
    /// Live reports refused by the clock policy.
    pub clock_refused: u64,
    pub over_capacity: u64,
}

thread_local! {
    /// The shipped default model every `feed` input runs on (built once per thread): its
    /// forecasts are what the probe sees in use, so close pairs are probed and alerts found (a
    /// random model's forecasts scatter over kilometres and never reach the probe).
    static MODEL: std::cell::RefCell<(Config, ascent::Predictor)> = std::cell::RefCell::new({
        let w = ascent::weights::embedded().expect("the embedded default weights");
        let p = ascent::Predictor::new(&w, ascent::Backend::Cpu, &ascent::PredictorOptions::default())
            .expect("the CPU backend");
        (w.config, p)
    });
}

/// A decoded `feed` script: each line with the wall time it arrives at (live) and, for a
/// report, the time it is dated by the script's own clock (which jumps).
pub struct FeedScript {
    pub lines: Vec<(f64, Option<f64>, String)>,
}

impl FeedScript {
    /// Op bytes: 0-99 a position (address, time step, place, altitude), 100-119 a clock jump
    /// (i32 seconds), 120-139 a raw line, 140-159 a callsign, 160-179 a burst of 20-5,100
    /// addresses in 2 km x 0.5 km, 180-199 a ground report, 200-255 the wall clock moves on.
    pub fn decode(bytes: &[u8]) -> FeedScript {
        const T0: f64 = 1_797_360_000.0;
        let s = Scene::kbtp();
        let mut b = bytes.iter().copied();
        let mut next = || b.next();
        let (mut clock, mut wall) = (T0, T0);
        let mut lines = Vec::new();
        let push = |wall: f64, dated: Option<f64>, line: String, lines: &mut Vec<_>| {
            if lines.len() < 20_000 {
                lines.push((wall, dated, line));
            }
        };
        let pos = |t: f64, addr: u32, dx: u8, dy: u8, alt: u8| {
            // Bytes 0-127 inside a 2 km x 0.5 km box at the origin; 128-255 up to 250 km out.
            let far = if dx >= 128 {
                (dx - 128) as f64 * 2.0
            } else {
                0.0
            };
            let lat = s.origin_lat_deg + (dy as f64 - 128.0) * 0.0045 / 256.0 + far / 111.2;
            let lon = s.origin_lon_deg + (dx % 128) as f64 * 0.0237 / 128.0;
            let (d, h) = ascent::data::time::format(t);
            format!(
                "MSG,3,1,1,{addr:06X},1,{d},{h},{d},{h},,{},,,{lat:.6},{lon:.6},,,0,0,0,0\n",
                500 + alt as u32 * 20
            )
        };
        while let Some(op) = next() {
            match op {
                0..=99 => {
                    let (Some(a), Some(dt), Some(dx), Some(dy), Some(alt)) =
                        (next(), next(), next(), next(), next())
                    else {
                        break;
                    };
                    clock += (dt as i8) as f64 * 0.1;
                    wall += (dt as i8).unsigned_abs() as f64 * 0.1;
                    let line = pos(clock, 0xA00000 + a as u32, dx, dy, alt);
                    push(wall, Some(clock), line, &mut lines);
                }
                100..=119 => {
                    let (Some(a), Some(b2), Some(c), Some(d)) = (next(), next(), next(), next())
                    else {
                        break;
                    };
                    clock += i32::from_le_bytes([a, b2, c, d]) as f64;
                }
                120..=139 => {
                    let Some(n) = next() else { break };
                    let raw: Vec<u8> = (0..n).map_while(|_| next()).collect();
                    let line = String::from_utf8_lossy(&raw).replace('\n', " ") + "\n";
                    // Garbage, unless it happens to be a report: then its own date counts.
                    let dated = match ascent::data::sbs::parse_line(line.trim_end(), 0.0) {
                        Ok(ascent::data::sbs::Line::Report(r)) => Some(r.time_s),
                        _ => None,
                    };
                    push(wall, dated, line, &mut lines);
                }
                140..=159 => {
                    let Some(a) = next() else { break };
                    let (d, h) = ascent::data::time::format(clock);
                    let line = format!(
                        "MSG,1,1,1,{:06X},1,{d},{h},{d},{h},N{a}X,,,,,,,,,,,0\n",
                        0xA00000 + a as u32
                    );
                    push(wall, Some(clock), line, &mut lines);
                }
                160..=179 => {
                    let (Some(n), Some(seed)) = (next(), next()) else {
                        break;
                    };
                    for k in 0..(1 + n as u32) * 20 {
                        let h = k.wrapping_mul(2_654_435_761).wrapping_add(seed as u32);
                        let at = clock + k as f64 * 1e-4;
                        let line = pos(
                            at,
                            0xB00000 + k,
                            (h >> 8) as u8 % 128,
                            (h >> 16) as u8,
                            (h >> 24) as u8 % 8,
                        );
                        push(wall, Some(at), line, &mut lines);
                    }
                }
                180..=199 => {
                    let Some(a) = next() else { break };
                    let (d, h) = ascent::data::time::format(clock);
                    let line = format!(
                        "MSG,2,1,1,{:06X},1,{d},{h},{d},{h},,0,0,0,{:.6},{:.6},,,0,0,0,-1\n",
                        0xA00000 + a as u32,
                        s.origin_lat_deg,
                        s.origin_lon_deg
                    );
                    push(wall, Some(clock), line, &mut lines);
                }
                _ => {
                    let Some(dt) = next() else { break };
                    wall += dt as f64 * 0.25;
                    clock += dt as f64 * 0.25;
                }
            }
        }
        FeedScript { lines }
    }
}

/// A live feed on a scripted wall clock: each line arrives at its wall time; the clock is the
/// latest update time asked for, and runs on to the next line's time when nothing arrives
/// before it (as a real one would while the feed is idle).
struct ScriptedLive {
    lines: std::collections::VecDeque<(f64, String)>,
    now: f64,
    stats: ascent::live::feed::FeedStats,
}

impl ScriptedLive {
    fn new(script: &FeedScript) -> ScriptedLive {
        ScriptedLive {
            lines: script.lines.iter().map(|l| (l.0, l.2.clone())).collect(),
            now: script.lines.first().map_or(1_797_360_000.0, |l| l.0),
            stats: Default::default(),
        }
    }
}

impl ascent::live::feed::Feed for ScriptedLive {
    fn start_s(&mut self) -> ascent::Result<f64> {
        Ok(self.now)
    }

    fn read_until(
        &mut self,
        until_s: f64,
        sink: &mut dyn FnMut(ascent::live::Report),
    ) -> ascent::Result<ascent::live::feed::State> {
        while self.lines.front().is_some_and(|l| l.0 <= until_s) {
            let (_, line) = self.lines.pop_front().expect("checked");
            self.stats.messages += 1;
            match ascent::data::sbs::parse_line(line.trim_end(), 0.0) {
                Ok(ascent::data::sbs::Line::Report(r)) => sink(r),
                Ok(_) => {}
                Err(_) => self.stats.malformed += 1,
            }
        }
        self.now = self.now.max(until_s);
        Ok(ascent::live::feed::State::Open)
    }

    fn stats(&self) -> &ascent::live::feed::FeedStats {
        &self.stats
    }

    fn is_live(&self) -> bool {
        true
    }

    fn now_s(&self) -> f64 {
        self.lines.front().map_or(self.now, |l| self.now.max(l.0))
    }
}
