//! The scoring loop of `ascent eval` and of the Python bindings' `evaluate`: windows stream in
//! ([`crate::data::windows::for_each_window`]), the aircraft-windows with a point outside the
//! plausibility envelope are left out and counted, the rest are batched into forward passes of
//! at most [`Scorer::batch`] aircraft (the model's, or the constant-velocity baseline's), and
//! minADE_K / minFDE_K (and, if asked, the calibration of the mode probabilities) accumulate;
//! [`Scorer::json`] is what `ascent eval --json` prints.

use serde_json::{json, Value};

use crate::baseline::constant_velocity;
use crate::calibration::Calibration;
use crate::config::Config;
use crate::data::windows::{Window, WindowSpec};
use crate::data::Envelope;
use crate::error::{Error, Result};
use crate::forecast::{History, Predictions};
use crate::metrics::{most_probable, Metrics, Protocol};

/// The most aircraft one forward pass of a scoring run takes (docs/LIMITS.md).
pub const MAX_BATCH: usize = 65_536;

/// `seconds` as a whole number of 1 s frames (at least one).
pub fn whole_frames(seconds: f64, name: &str) -> Result<usize> {
    let f = seconds.round();
    if (seconds - f).abs() < 1e-9 && f >= 1.0 {
        Ok(f as usize)
    } else {
        Err(Error::Config(format!(
            "{name} = {seconds} s is not a whole number of 1 s frames"
        )))
    }
}

/// The window shape of `config` (what a model takes), every `stride`-th start frame.
pub fn window_of(config: &Config, stride: usize) -> Result<WindowSpec> {
    let s = WindowSpec {
        hist_len: config.hist_len,
        hist_step: whole_frames(config.hist_dt_s, "hist_dt_s")?,
        fut_len: config.fut_len,
        fut_step: whole_frames(config.fut_dt_s, "fut_dt_s")?,
        stride,
    };
    s.validate()?;
    Ok(s)
}

/// The constant-velocity baseline's forward pass for windows of `spec`.
pub fn constant_velocity_for<E>(
    spec: WindowSpec,
) -> impl FnMut(&[History]) -> std::result::Result<Predictions, E> {
    move |h| {
        Ok(constant_velocity(
            h,
            spec.hist_step as f64,
            spec.fut_len,
            spec.fut_step as f64,
        ))
    }
}

/// Windows scored so far, and those waiting for a forward pass.
pub struct Scorer {
    spec: WindowSpec,
    /// Aircraft per forward pass.
    batch: usize,
    envelope: Envelope,
    pub metrics: Metrics,
    buffer: Vec<Window>,
    buffered: usize,
    /// Aircraft-windows left out because a point lies outside the envelope.
    pub outside: usize,
    pub calibration: Option<Calibration>,
    /// The forecaster's modes (K).
    modes: usize,
    /// Modes scored: the `top` most probable of the K ([`Scorer::top_modes`]); K when unset.
    top: Option<usize>,
}

impl Scorer {
    /// A scorer of windows of `spec` for a forecaster of `k` modes, `batch` aircraft per forward
    /// pass (1 to [`MAX_BATCH`]), measuring the calibration too if asked.
    pub fn new(
        spec: WindowSpec,
        protocol: Protocol,
        k: usize,
        envelope: Envelope,
        batch: usize,
        calibration: bool,
    ) -> Result<Scorer> {
        spec.validate()?;
        if !(1..=MAX_BATCH).contains(&batch) {
            return Err(Error::Config(format!(
                "batch {batch}: it must be between 1 and {MAX_BATCH} (docs/LIMITS.md)"
            )));
        }
        Ok(Scorer {
            spec,
            batch,
            envelope,
            metrics: Metrics::new(protocol, k, spec.fut_len),
            buffer: Vec::new(),
            buffered: 0,
            outside: 0,
            calibration: calibration.then(|| Calibration::new(k, spec.fut_len)),
            modes: k,
            top: None,
        })
    }

    /// Scores only the `n` most probable of the K modes (1 to K): minADE_n / minFDE_n of a K-mode
    /// forecaster, comparable with an n-mode one. The calibration, if measured, stays over all K.
    /// A setting of the scorer as made: it starts the sums afresh, so it comes before any window.
    pub fn top_modes(mut self, n: usize) -> Result<Scorer> {
        if !(1..=self.modes).contains(&n) {
            return Err(Error::Config(format!(
                "top {n} modes: the forecaster has {} (1 to {} may be scored)",
                self.modes, self.modes
            )));
        }
        self.metrics = Metrics::new(self.metrics.protocol(), n, self.spec.fut_len);
        self.top = (n < self.modes).then_some(n);
        Ok(self)
    }

    /// The modes scored per aircraft (K, or the `n` of [`Scorer::top_modes`]).
    pub fn scored_modes(&self) -> usize {
        self.top.unwrap_or(self.modes)
    }

    /// The window shape scored.
    pub fn spec(&self) -> WindowSpec {
        self.spec
    }

    /// Takes one window; runs `forward` once a batch is full.
    pub fn push<E>(
        &mut self,
        mut w: Window,
        forward: &mut impl FnMut(&[History]) -> std::result::Result<Predictions, E>,
    ) -> std::result::Result<(), E> {
        let (e, dt) = (&self.envelope, self.spec.hist_step as f64);
        let before = w.agents.len();
        w.agents.retain(|a| {
            e.check_history(&a.history, dt).is_none()
                && a.future.iter().all(|p| e.check_point(*p).is_none())
        });
        self.outside += before - w.agents.len();
        if w.agents.is_empty() {
            return Ok(());
        }
        self.buffered += w.agents.len();
        self.buffer.push(w);
        if self.buffered >= self.batch {
            self.flush(forward)?;
        }
        Ok(())
    }

    /// Scores the windows waiting, in one forward pass.
    pub fn flush<E>(
        &mut self,
        forward: &mut impl FnMut(&[History]) -> std::result::Result<Predictions, E>,
    ) -> std::result::Result<(), E> {
        let histories: Vec<History> = self
            .buffer
            .iter()
            .flat_map(|w| &w.agents)
            .map(|a| History::new(a.history.iter().map(|p| p.map(|v| v as f32)).collect()))
            .collect();
        if histories.is_empty() {
            return Ok(());
        }
        let p = forward(&histories)?;
        let scored = match self.top {
            Some(n) => most_probable(&p.positions, &p.probabilities, p.modes, p.fut_len, n),
            None => Vec::new(),
        };
        let (positions, modes) = match self.top {
            Some(n) => (&scored[..], n),
            None => (&p.positions[..], p.modes),
        };
        let per = modes * p.fut_len;
        if let Some(c) = &mut self.calibration {
            let truth: Vec<[f64; 3]> = self
                .buffer
                .iter()
                .flat_map(|w| &w.agents)
                .flat_map(|a| a.future.iter().copied())
                .collect();
            c.add(&truth, &p.positions, &p.probabilities);
        }
        let mut first = 0;
        for w in self.buffer.drain(..) {
            let truth: Vec<[f64; 3]> = w
                .agents
                .iter()
                .flat_map(|a| a.future.iter().copied())
                .collect();
            let n = w.agents.len();
            self.metrics
                .add_window(&truth, &positions[first * per..(first + n) * per]);
            first += n;
        }
        self.buffered = 0;
        Ok(())
    }

    /// What `ascent eval --json` prints: `model` and `backend` say what was scored, `files` how
    /// many files the windows came from; `k` is the modes scored, `model_modes` the forecaster's.
    pub fn json(&self, model: &str, backend: &str, files: usize) -> Value {
        let k = self.scored_modes();
        let s = self.metrics.summary();
        let spec = &self.spec;
        let mut v = json!({
            "model": model,
            "backend": backend,
            "protocol": self.metrics.protocol(),
            "k": k,
            "model_modes": self.modes,
            "files": files,
            "windows": s.windows,
            "aircraft": s.aircraft,
            "outside_envelope": self.outside,
            "window": {"hist_len": spec.hist_len, "hist_step": spec.hist_step, "fut_len": spec.fut_len, "fut_step": spec.fut_step, "stride": spec.stride},
            "min_ade_km": s.min_ade_km,
            "min_fde_km": s.min_fde_km,
            "per_step_km": s.per_step_km,
        });
        if let Some(c) = self.calibration.as_ref().and_then(Calibration::report) {
            v["calibration"] = serde_json::to_value(c).unwrap_or(Value::Null);
        }
        v
    }
}
