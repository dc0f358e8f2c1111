//! `AscentSession`: the live path of `ascent watch` for an app that has positions, not
//! histories. The app pushes reports (or SBS-1 lines) as they come; each step runs the
//! library's own `live::Session` (tracker, plausibility envelope, forward pass, conflict probe,
//! alert tiers with hysteresis) for the next update, exactly as `watch --sbs-file LOG --speed
//! max` runs it on a log of the same reports, and keeps that update's forecasts and alerts for
//! the accessors of `results`.

mod inbox;
mod report;
mod results;

use std::sync::{Arc, Mutex};

use ascent::conflict::tier::TierPolicy;
use ascent::conflict::ConflictOptions;
use ascent::geo::FT_KM;
use ascent::live::feed::State as FeedState;
use ascent::live::session::{Session, SessionOptions, MAX_EVERY_S, MIN_EVERY_S};
use ascent::live::tracker::TrackerOptions;
use ascent::{Config, Scene};

use crate::args;
use crate::error::{guard, AscentStatus, Failure, Result};
use crate::model::{AscentModel, AscentScene};
use crate::predictor::{self, Engine};

pub use inbox::ASCENT_MAX_QUEUED_REPORTS;
use inbox::{Inbox, Pushed};
pub use report::*;
pub use results::*;

/// How a session tracks, forecasts and alerts: `ascent_session_options_default` gives the
/// defaults of `ascent watch`, each field the flag of the same name (docs/LIVE.md).
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AscentSessionOptions {
    /// An `AscentBackend` (default `ASCENT_BACKEND_AUTO`).
    pub backend: u32,
    /// CPU backend worker threads, 0 for every core (default), at most `ASCENT_MAX_THREADS`.
    pub threads: u32,
    /// Seconds of the reports' clock between updates, 0.1 to 60 (default 1).
    pub every_s: f64,
    /// Positions farther than this from the scene origin are ignored, km (default 50).
    pub radius_km: f64,
    /// A longer silence between two positions restarts a track, s (default 10).
    pub max_gap_s: f64,
    /// An aircraft not heard for this long is dropped, s (default 60).
    pub drop_after_s: f64,
    /// An aircraft is forecast only if its last position is at most this old, s (default 3).
    pub max_stale_s: f64,
    /// The most aircraft tracked at once, 1 to 100,000 (default 5,000).
    pub max_tracked: u32,
    /// The separation minima of the conflict probe, ft (default 1,500 and 450).
    pub sep_horizontal_ft: f64,
    pub sep_vertical_ft: f64,
    /// An alert when a first loss of separation within `alert_within_s` is more likely than
    /// this, 0 to 1 (default 0.3 within 60 s).
    pub alert_threshold: f64,
    pub alert_within_s: f64,
    /// A caution at this probability or more, 0 to 1, of a first loss within
    /// `caution_within_s` (default 0.5 within 60 s).
    pub caution_probability: f64,
    pub caution_within_s: f64,
    /// A warning at this probability or more (at least the caution's) within
    /// `warning_within_s` (at most the caution's; default 0.5 within 30 s).
    pub warning_probability: f64,
    pub warning_within_s: f64,
    /// A tier is held at least this long after its grade last held, s, 0 to 600 (default 8).
    pub alert_hold_s: f64,
    /// The offset from UTC of the date and time fields of the SBS-1 lines given to
    /// `ascent_session_push_sbs`, s (default 0; `watch --sbs-timezone`).
    pub sbs_utc_offset_s: f64,
}

impl Default for AscentSessionOptions {
    fn default() -> Self {
        let t = TrackerOptions::default();
        let c = ConflictOptions::default();
        let p = TierPolicy::default();
        AscentSessionOptions {
            backend: predictor::AscentBackend::Auto as u32,
            threads: 0,
            every_s: 1.0,
            radius_km: t.radius_km,
            max_gap_s: t.max_gap_s,
            drop_after_s: t.drop_after_s,
            max_stale_s: t.max_stale_s,
            max_tracked: t.max_tracked as u32,
            sep_horizontal_ft: c.horizontal_km / FT_KM,
            sep_vertical_ft: c.vertical_km / FT_KM,
            alert_threshold: c.threshold,
            alert_within_s: c.within_s,
            caution_probability: p.caution_probability,
            caution_within_s: p.caution_s,
            warning_probability: p.warning_probability,
            warning_within_s: p.warning_s,
            alert_hold_s: p.hold_s,
            sbs_utc_offset_s: 0.0,
        }
    }
}

impl AscentSessionOptions {
    /// The library's options, as `watch` builds them from its flags, checked against their
    /// limits and against `config` (the model's forecast step).
    fn to_library(self, config: &Config) -> Result<SessionOptions> {
        let finite = [
            ("every_s", self.every_s),
            ("radius_km", self.radius_km),
            ("max_gap_s", self.max_gap_s),
            ("drop_after_s", self.drop_after_s),
            ("max_stale_s", self.max_stale_s),
            ("sep_horizontal_ft", self.sep_horizontal_ft),
            ("sep_vertical_ft", self.sep_vertical_ft),
            ("alert_threshold", self.alert_threshold),
            ("alert_within_s", self.alert_within_s),
            ("caution_probability", self.caution_probability),
            ("caution_within_s", self.caution_within_s),
            ("warning_probability", self.warning_probability),
            ("warning_within_s", self.warning_within_s),
            ("alert_hold_s", self.alert_hold_s),
            ("sbs_utc_offset_s", self.sbs_utc_offset_s),
        ];
        if let Some((name, v)) = finite.iter().find(|(_, v)| !v.is_finite()) {
            return Err(Failure::argument(format!(
                "`options->{name}` is {v}: not a number"
            )));
        }
        if !(MIN_EVERY_S..=MAX_EVERY_S).contains(&self.every_s) {
            return Err(Failure::new(
                AscentStatus::Config,
                format!(
                    "`options->every_s` is {} s: {MIN_EVERY_S} to {MAX_EVERY_S} s (docs/LIMITS.md)",
                    self.every_s
                ),
            ));
        }
        // Probabilities are read at the forecast's steps: a look-ahead shorter than one step
        // would read none and never alert.
        for (name, s) in [
            ("alert_within_s", self.alert_within_s),
            ("caution_within_s", self.caution_within_s),
            ("warning_within_s", self.warning_within_s),
        ] {
            if s < config.fut_dt_s {
                return Err(Failure::new(
                    AscentStatus::Config,
                    format!(
                        "`options->{name}` is {s} s: shorter than the model's forecast step of {} s",
                        config.fut_dt_s
                    ),
                ));
            }
        }
        if self.sbs_utc_offset_s.abs() > 14.0 * 3600.0 {
            return Err(Failure::argument(format!(
                "`options->sbs_utc_offset_s` is {} s: UTC offsets are at most 14 h",
                self.sbs_utc_offset_s
            )));
        }
        let tracker = TrackerOptions {
            radius_km: self.radius_km,
            max_gap_s: self.max_gap_s,
            drop_after_s: self.drop_after_s,
            max_stale_s: self.max_stale_s,
            max_tracked: self.max_tracked as usize,
        };
        tracker.validate().map_err(in_options)?;
        let conflict = ConflictOptions {
            horizontal_km: self.sep_horizontal_ft * FT_KM,
            vertical_km: self.sep_vertical_ft * FT_KM,
            threshold: self.alert_threshold,
            within_s: self.alert_within_s,
        };
        conflict.validate().map_err(in_options)?;
        let tiers = TierPolicy {
            caution_probability: self.caution_probability,
            caution_s: self.caution_within_s,
            warning_probability: self.warning_probability,
            warning_s: self.warning_within_s,
            hold_s: self.alert_hold_s,
            ..TierPolicy::default()
        };
        tiers.validate().map_err(in_options)?;
        Ok(SessionOptions {
            every_s: self.every_s,
            tracker,
            conflict,
            envelope: ascent::data::Envelope {
                radius_km: self
                    .radius_km
                    .max(ascent::data::Envelope::default().radius_km),
                ..Default::default()
            },
            record_positions: false,
            tiers,
        })
    }
}

/// A library error about the options, said to be about them.
fn in_options(e: ascent::Error) -> Failure {
    let f = Failure::from(e);
    Failure::new(f.status, format!("`options`: {}", f.msg))
}

/// Writes the defaults of `ascent watch` into `*out`.
///
/// # Safety
/// `out` is NULL or points to a writable `AscentSessionOptions`.
#[no_mangle]
pub unsafe extern "C" fn ascent_session_options_default(
    out: *mut AscentSessionOptions,
) -> AscentStatus {
    guard("ascent_session_options_default", || {
        *unsafe { args::output(out, "out")? } = AscentSessionOptions::default();
        Ok(())
    })
}

/// Everything a step reads and writes.
struct State {
    scene: Scene,
    config: Config,
    opts: SessionOptions,
    engine: Engine,
    /// Started at the first step with a report queued (the first update's time is the first
    /// report's, rounded up to `every_s`).
    session: Option<Session>,
    /// The latest update's results.
    results: Option<Results>,
    /// The update that read the last report after `ascent_session_finish` has run.
    done: bool,
}

/// A live session: a tracker, a predictor and the alert tiers, over the reports pushed into
/// it. Opaque. `ascent_session_push_*` and `ascent_session_finish` may be called from one
/// thread while another steps or reads results; every other call on one session is
/// serialized.
pub struct AscentSession {
    inbox: Arc<Mutex<Inbox>>,
    sbs_offset_s: f64,
    state: Mutex<State>,
}

impl AscentSession {
    fn with<T>(&self, f: impl FnOnce(&mut State) -> Result<T>) -> Result<T> {
        let mut s = self.state.lock().map_err(|_| {
            Failure::new(
                AscentStatus::Internal,
                "a previous call on this session panicked: free it and make a new one",
            )
        })?;
        f(&mut s)
    }

    fn inbox(&self) -> std::sync::MutexGuard<'_, Inbox> {
        // Plain data: a panic elsewhere leaves it whole.
        self.inbox.lock().unwrap_or_else(|e| e.into_inner())
    }
}

/// Makes a session for `model` into `*out`, to be freed with `ascent_session_free`. `scene` is
/// the frame positions are projected onto (NULL: the model's own; `ascent_scene_read` reads a
/// scene file); `options` NULL takes the defaults. Options out of range are
/// `ASCENT_STATUS_CONFIG` naming the option. On failure `*out` is NULL.
///
/// # Safety
/// `model` is NULL or a live model; `scene` and `options` are NULL or point to readable
/// structs; `out` is NULL or points to writable storage for a pointer.
#[no_mangle]
pub unsafe extern "C" fn ascent_session_new(
    model: *const AscentModel,
    scene: *const AscentScene,
    options: *const AscentSessionOptions,
    out: *mut *mut AscentSession,
) -> AscentStatus {
    guard("ascent_session_new", || {
        let out = unsafe { args::output(out, "out")? };
        *out = std::ptr::null_mut();
        let m = unsafe { args::required(model, "model")? };
        let o = match options.is_null() {
            true => AscentSessionOptions::default(),
            false => *unsafe { args::required(options, "options")? },
        };
        let config = m.weights.config.clone();
        let scene = match scene.is_null() {
            true => config.scene.clone(),
            false => unsafe { args::required(scene, "scene")? }.to_scene("the session's scene")?,
        };
        let opts = o.to_library(&config)?;
        // Session::start checks what depends on the model (the look-aheads against its step):
        // on an empty feed now, so that a bad option fails here and not at the first step.
        let probe = Box::new(Pushed::new(Arc::default()));
        Session::start(probe, &scene, &config, opts.clone())?;
        let backend = predictor::backend(o.backend)?;
        let engine = Engine::new(m.weights.clone(), backend, predictor::options(o.threads)?)?;
        let s = AscentSession {
            inbox: Arc::default(),
            sbs_offset_s: o.sbs_utc_offset_s,
            state: Mutex::new(State {
                scene,
                config,
                opts,
                engine,
                session: None,
                results: None,
                done: false,
            }),
        };
        *out = Box::into_raw(Box::new(s));
        Ok(())
    })
}

/// Frees a session and everything it holds (its results too). NULL is ignored.
///
/// # Safety
/// `session` is NULL or a session not freed yet, which no other thread is using.
#[no_mangle]
pub unsafe extern "C" fn ascent_session_free(session: *mut AscentSession) {
    if !session.is_null() {
        // SAFETY: made by Box::into_raw in ascent_session_new, not freed yet.
        let _ = std::panic::catch_unwind(|| drop(unsafe { Box::from_raw(session) }));
    }
}

/// Says that no more reports will come (the end of a log): the steps after it run the updates
/// that remain, the last of them with `ended` set, and then no more. Pushing after it is
/// `ASCENT_STATUS_STATE`.
///
/// # Safety
/// `session` is NULL or a live session.
#[no_mangle]
pub unsafe extern "C" fn ascent_session_finish(session: *mut AscentSession) -> AscentStatus {
    guard("ascent_session_finish", || {
        let s = unsafe { args::required(session, "session")? };
        s.inbox().ended = true;
        Ok(())
    })
}

/// Runs the next update when every report it reads has come: when a report dated after the
/// update's time is queued, or after `ascent_session_finish`. `*ran` says whether it ran; when
/// it did, `ascent_session_update` and the other result calls give its forecasts and alerts
/// (until the next update that runs). An app calls it after each push, and again while it
/// runs (one push may complete several updates):
///
/// ```c
/// ascent_session_push_sbs(s, line, len);
/// for (bool ran = true; ascent_session_step(s, &ran) == ASCENT_STATUS_OK && ran;) { ... }
/// ```
///
/// The updates run on the reports' own clock, every `every_s` from the first report, as `watch`
/// replays a log; a jump of the clock by over 600 s starts the session afresh at the new time.
///
/// # Safety
/// `session` is NULL or a live session; `ran` is NULL or points to a writable `bool`.
#[no_mangle]
pub unsafe extern "C" fn ascent_session_step(
    session: *mut AscentSession,
    ran: *mut bool,
) -> AscentStatus {
    guard("ascent_session_step", || {
        let s = unsafe { args::required(session, "session")? };
        let ran = unsafe { args::output(ran, "ran")? };
        *ran = false;
        let inbox = s.inbox.clone();
        s.with(|st| {
            if st.done {
                return Ok(());
            }
            if st.session.is_none() {
                if s.inbox().len() == 0 {
                    return Ok(());
                }
                st.session = Some(Session::start(
                    Box::new(Pushed::new(inbox)),
                    &st.scene,
                    &st.config,
                    st.opts.clone(),
                )?);
            }
            let session = st.session.as_mut().expect("started above");
            if !s.inbox().ready(session.next_time_s()) {
                return Ok(());
            }
            let step = session.step(st.engine.forward())?;
            st.done = step.state == FeedState::Ended;
            st.results = Some(Results::new(
                &step,
                session,
                &st.scene,
                st.opts.conflict.within_s,
                st.done,
            ));
            *ran = true;
            Ok(())
        })
    })
}
