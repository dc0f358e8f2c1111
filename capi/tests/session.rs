//! A C session over pushed SBS-1 lines, and over the same reports pushed as `AscentReport`s,
//! gives the updates, forecasts and alerts (tiers included) of the library's `live::Session`
//! over the same log read by `SbsFile`, the feed of `watch --sbs-file --speed max`: the same
//! update times (a jump of the clock included), the same aircraft, the same numbers.

use std::ffi::{c_char, CStr};
use std::ptr::{null, null_mut};

use ascent::data::sbs::{self, Line};
use ascent::geo::Projection;
use ascent::live::feed::{SbsFile, Speed, State};
use ascent::live::session::{Session, SessionOptions};
use ascent::live::update::Forward;
use ascent::sim::sbs_log::{callsign_line, position_line};
use ascent::{Backend, Predictor, Scene};
use ascent_capi::error::AscentStatus as S;
use ascent_capi::model::*;
use ascent_capi::predictor::AscentBackend;
use ascent_capi::session::*;

mod common;
use common::last;

fn msg3(hex: &str, t: f64, p: [f64; 3]) -> String {
    let (lat, lon, alt) = Projection::new(&Scene::kbtp()).to_geodetic(p);
    position_line(hex, t, lat, lon, alt)
}

const T0: f64 = 1_797_360_000.0;

/// Two aircraft head-on at the same altitude, closing at 100 m/s, a third far off, a garbage
/// line now and then; then, 1,000 s later (a jump of the clock), the same again.
fn log() -> String {
    let mut s = String::new();
    for start in [T0, T0 + 1000.0] {
        for k in 0..30 {
            let t = start + k as f64 + 0.25;
            let mut lines = vec![
                msg3("A00001", t, [-2.5 + 0.05 * k as f64, 1.0, 0.9]),
                msg3("A00002", t + 0.1, [2.5 - 0.05 * k as f64, 1.0, 0.9]),
                msg3("A00003", t + 0.2, [8.0, -6.0 + 0.04 * k as f64, 1.5]),
            ];
            if k % 5 == 0 {
                lines.push(callsign_line("A00001", t, "N1AB"));
            }
            if k % 10 == 3 {
                lines.push("MSG,3,garbage".into());
            }
            for l in lines {
                s += &l;
                s.push('\n');
            }
        }
    }
    s
}

/// One aircraft forecast: its id, callsign, points and probabilities.
type Forecast = (String, Option<String>, Vec<f32>, Vec<f32>);

/// What one update said, as both sides give it.
#[derive(Debug, PartialEq)]
struct Seen {
    time_s: f64,
    aircraft: Vec<Forecast>,
    /// (ids, tier, probability, first loss s)
    alerts: Vec<([String; 2], u32, f64, f64)>,
    jumped: bool,
}

/// The library's session over the log as `watch --sbs-file --speed max --backend cpu` runs it.
fn library(text: &str) -> Vec<Seen> {
    let w = ascent::weights::embedded().unwrap();
    let feed = SbsFile::from_reader(
        "log.sbs".into(),
        Box::new(std::io::Cursor::new(text.to_string().into_bytes())),
        0.0,
        Speed::Max,
    );
    let opts = SessionOptions {
        every_s: 1.0,
        tracker: Default::default(),
        conflict: Default::default(),
        envelope: Default::default(),
        record_positions: false,
        tiers: Default::default(),
    };
    let mut s = Session::start(Box::new(feed), &w.config.scene, &w.config, opts).unwrap();
    let mut p = Predictor::new(&w, Backend::Cpu, &Default::default()).unwrap();
    let mut out = Vec::new();
    loop {
        let step = s
            .step(Forward {
                predictor: &mut p,
                fallback: None,
            })
            .unwrap();
        let u = &step.update;
        let per = u.predictions.modes * u.predictions.fut_len;
        out.push(Seen {
            time_s: u.time_s,
            aircraft: u
                .aircraft
                .iter()
                .enumerate()
                .map(|(b, a)| {
                    (
                        a.id.clone(),
                        a.callsign.clone(),
                        u.predictions.positions[b * per..(b + 1) * per]
                            .iter()
                            .flatten()
                            .copied()
                            .collect(),
                        u.predictions.probabilities
                            [b * u.predictions.modes..(b + 1) * u.predictions.modes]
                            .to_vec(),
                    )
                })
                .collect(),
            alerts: u
                .alerts
                .iter()
                .zip(&step.tiers)
                .map(|(al, t)| {
                    (
                        [u.aircraft[al.a].id.clone(), u.aircraft[al.b].id.clone()],
                        *t as u32,
                        al.probability,
                        al.likely.first_loss_s,
                    )
                })
                .collect(),
            jumped: step.jumped.is_some(),
        });
        if step.state == State::Ended {
            return out;
        }
    }
}

fn text(field: &[c_char]) -> String {
    // SAFETY: the library NUL-terminates every string field.
    unsafe { CStr::from_ptr(field.as_ptr()) }
        .to_string_lossy()
        .into_owned()
}

/// Every update that is due, read through the C API.
fn drain(s: *mut AscentSession, out: &mut Vec<Seen>) {
    while common::step(s) {
        let u = common::update(s);
        let (k, f) = (u.modes, u.fut_len);
        let mut seen = Seen {
            time_s: u.time_s,
            aircraft: Vec::new(),
            alerts: Vec::new(),
            jumped: u.jumped,
        };
        for i in 0..u.aircraft {
            let mut a = std::mem::MaybeUninit::<AscentAircraft>::uninit();
            assert_eq!(
                unsafe { ascent_session_aircraft(s, i, a.as_mut_ptr()) },
                S::Ok
            );
            let a = unsafe { a.assume_init() };
            let mut points = vec![0f32; k * f * 3];
            let mut geo = vec![0f64; k * f * 3];
            let mut probs = vec![0f32; k];
            let st = unsafe {
                ascent_session_forecast(
                    s,
                    i,
                    points.as_mut_ptr(),
                    points.len(),
                    geo.as_mut_ptr(),
                    geo.len(),
                    probs.as_mut_ptr(),
                    k,
                )
            };
            assert_eq!(st, S::Ok, "{}", last());
            // The geodetic points are the scene points, projected.
            let proj = Projection::new(&Scene::kbtp());
            for (q, g) in points.chunks(3).zip(geo.chunks(3)) {
                let back = proj.to_scene(g[0], g[1], g[2]);
                for d in 0..3 {
                    assert!((back[d] - f64::from(q[d])).abs() < 1e-9, "{q:?} {g:?}");
                }
            }
            let callsign = Some(text(&a.callsign)).filter(|c| !c.is_empty());
            seen.aircraft.push((text(&a.id), callsign, points, probs));
        }
        for j in 0..u.alerts {
            let mut al = std::mem::MaybeUninit::<AscentAlert>::uninit();
            assert_eq!(
                unsafe { ascent_session_alert(s, j, al.as_mut_ptr()) },
                S::Ok
            );
            let al = unsafe { al.assume_init() };
            let id = |i: usize| seen.aircraft[i].0.clone();
            seen.alerts.push((
                [id(al.a), id(al.b)],
                al.tier as u32,
                al.probability,
                al.first_loss_s,
            ));
        }
        out.push(seen);
    }
}

fn session() -> *mut AscentSession {
    let mut m = null_mut();
    assert_eq!(
        unsafe { ascent_model_embedded(c"h11-k5".as_ptr(), &mut m) },
        S::Ok
    );
    let mut o = AscentSessionOptions::default();
    assert_eq!(unsafe { ascent_session_options_default(&mut o) }, S::Ok);
    o.backend = AscentBackend::Cpu as u32;
    let mut s = null_mut();
    assert_eq!(
        unsafe { ascent_session_new(m, null(), &o, &mut s) },
        S::Ok,
        "{}",
        last()
    );
    unsafe { ascent_model_free(m) };
    s
}

fn check(want: &[Seen], got: &[Seen]) {
    assert_eq!(got.len(), want.len(), "updates");
    for (g, w) in got.iter().zip(want) {
        assert_eq!(g, w, "at {}", w.time_s);
    }
    assert!(want.iter().any(|u| u.jumped), "the log's clock jumps once");
    let tiers: Vec<u32> = want
        .iter()
        .flat_map(|u| u.alerts.iter().map(|a| a.1))
        .collect();
    assert!(tiers.contains(&(AscentTier::Warning as u32)), "{tiers:?}");
    assert!(tiers.contains(&(AscentTier::None as u32)), "{tiers:?}");
}

#[test]
fn sbs_lines_pushed_one_by_one_give_the_updates_of_watch() {
    let text = log();
    let want = library(&text);
    let s = session();
    let mut got = Vec::new();
    let mut malformed = 0;
    for line in text.lines() {
        match unsafe { ascent_session_push_sbs(s, line.as_ptr().cast(), line.len()) } {
            S::Ok => {}
            S::Parse => malformed += 1,
            other => panic!("{other:?}: {}", last()),
        }
        drain(s, &mut got);
    }
    assert_eq!(unsafe { ascent_session_finish(s) }, S::Ok);
    drain(s, &mut got);
    assert_eq!(malformed, 6);
    check(&want, &got);
    unsafe { ascent_session_free(s) };
}

/// The report a line gives, as an app that decoded it itself would fill it in.
fn report(r: &ascent::data::Report) -> AscentReport {
    let mut c = AscentReport {
        address: r.icao.unwrap().0,
        time_s: r.time_s,
        ..Default::default()
    };
    if let Some((lat, lon)) = r.position {
        c.fields |= ASCENT_REPORT_POSITION;
        (c.lat_deg, c.lon_deg) = (lat, lon);
    }
    if let Some(a) = r.alt_ft {
        c.fields |= ASCENT_REPORT_ALTITUDE;
        c.alt_ft = a;
    }
    if let Some(g) = r.on_ground {
        c.fields |= ASCENT_REPORT_ON_GROUND;
        c.on_ground = g.into();
    }
    if let Some(cs) = &r.callsign {
        c.fields |= ASCENT_REPORT_CALLSIGN;
        for (d, b) in c.callsign.iter_mut().zip(cs.bytes()) {
            *d = b as c_char;
        }
    }
    c
}

#[test]
fn reports_pushed_by_the_app_give_the_same_updates() {
    let text = log();
    let want = library(&text);
    let s = session();
    let mut got = Vec::new();
    for line in text.lines() {
        let Ok(Line::Report(r)) = sbs::parse_line(line, 0.0) else {
            continue;
        };
        let st = unsafe { ascent_session_push_report(s, &report(&r)) };
        assert_eq!(st, S::Ok, "{}", last());
        drain(s, &mut got);
    }
    assert_eq!(unsafe { ascent_session_finish(s) }, S::Ok);
    drain(s, &mut got);
    check(&want, &got);
    unsafe { ascent_session_free(s) };
}

#[test]
fn pushes_from_another_thread_meet_the_steps_of_this_one() {
    let text = log();
    let want = library(&text);
    struct Handle(*mut AscentSession);
    // SAFETY: the header allows pushes on one thread while another steps.
    unsafe impl Send for Handle {}
    let s = session();
    let h = Handle(s);
    let pusher = std::thread::spawn(move || {
        let h = h;
        for line in text.lines() {
            unsafe { ascent_session_push_sbs(h.0, line.as_ptr().cast(), line.len()) };
        }
        unsafe { ascent_session_finish(h.0) };
    });
    let mut got = Vec::new();
    loop {
        drain(s, &mut got);
        if got.last().is_some_and(|u| u.time_s >= T0 + 1030.0) {
            break;
        }
        std::thread::yield_now();
    }
    pusher.join().unwrap();
    drain(s, &mut got);
    check(&want, &got);
    unsafe { ascent_session_free(s) };
}
