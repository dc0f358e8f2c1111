//! Training and evaluation windows cut from a scene file (the protocol of `docs/DATA.md`).
//!
//! A window starting at frame s spans S = (hist_len − 1)·hist_step + fut_len·fut_step + 1 frames.
//! Start frames slide by one frame over every s with s..s+S−1 inside the file's
//! [min_frame, max_frame]; `stride` keeps every n-th of them, counted from min_frame. An aircraft
//! belongs to the window when it has a sample at every frame s..s+S−1; its history is the samples
//! at s + i·hist_step, its future those at s + (hist_len − 1)·hist_step + j·fut_step (j = 1..fut_len).
//! Windows without any aircraft are not returned. Order: by start frame, aircraft by id (string
//! order).

use crate::data::scene_file::SceneFile;
use crate::error::{Error, Result};

/// Shape of a window, in frames (1 frame = 1 s).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct WindowSpec {
    pub hist_len: usize,
    pub hist_step: usize,
    pub fut_len: usize,
    pub fut_step: usize,
    /// Keep every `stride`-th start frame (1 = all).
    pub stride: usize,
}

impl Default for WindowSpec {
    /// The paper's TrajAir setting: 11 s of history at 1 Hz, 120 s of future every 10 s.
    fn default() -> Self {
        WindowSpec {
            hist_len: 11,
            hist_step: 1,
            fut_len: 12,
            fut_step: 10,
            stride: 1,
        }
    }
}

impl WindowSpec {
    /// Frames a window spans, S.
    pub fn span(&self) -> usize {
        (self.hist_len - 1) * self.hist_step + self.fut_len * self.fut_step + 1
    }

    /// Checks that every length and step is usable.
    /// Checks the shape, with the upper bounds of docs/LIMITS.md (so no window arithmetic can
    /// overflow and no window is sized from an absurd flag).
    pub fn validate(&self) -> Result<()> {
        if self.hist_len < 2 || self.hist_step == 0 || self.fut_len == 0 || self.fut_step == 0 {
            return Err(Error::Config(format!(
                "window needs hist_len ≥ 2 and positive hist_step, fut_len, fut_step; got {self:?}"
            )));
        }
        if self.stride == 0 {
            return Err(Error::Config("stride must be at least 1".into()));
        }
        let lim = &crate::config::LIMITS;
        for (name, v, max) in [
            ("hist_len", self.hist_len, lim.hist_len),
            ("fut_len", self.fut_len, lim.fut_len),
            ("hist_step", self.hist_step, MAX_STEP_FRAMES),
            ("fut_step", self.fut_step, MAX_STEP_FRAMES),
            ("stride", self.stride, MAX_STRIDE),
        ] {
            if v > max {
                return Err(Error::Config(format!(
                    "window {name} is {v}, above the limit of {max} (docs/LIMITS.md)"
                )));
            }
        }
        Ok(())
    }
}

/// The most frames between two samples of a window (an hour at 1 Hz).
pub const MAX_STEP_FRAMES: usize = 3600;
/// The largest stride between window start frames.
pub const MAX_STRIDE: usize = 1_000_000;

/// One aircraft of one window.
#[derive(Clone, Debug, PartialEq)]
pub struct Agent {
    pub id: String,
    /// `hist_len` points, oldest first, km.
    pub history: Vec<[f64; 3]>,
    /// `fut_len` points, km.
    pub future: Vec<[f64; 3]>,
}

/// The aircraft of one start frame.
#[derive(Clone, Debug, PartialEq)]
pub struct Window {
    pub start: i64,
    pub agents: Vec<Agent>,
}

/// Every non-empty window of `scene`.
pub fn windows(scene: &SceneFile, spec: &WindowSpec) -> Result<Vec<Window>> {
    spec.validate()?;
    let (Some(min), Some(max)) = (
        scene.rows.iter().map(|r| r.frame).min(),
        scene.rows.iter().map(|r| r.frame).max(),
    ) else {
        return Ok(Vec::new());
    };
    let span = spec.span() as i64;
    let n_starts = (max - min + 1 - span + 1).max(0) as usize;
    let mut out: Vec<Window> = Vec::new();
    // Per aircraft, the runs of consecutive frames; each run of length ≥ S gives its starts.
    // Aircraft are visited in id order, so pushing keeps each window's agents sorted.
    let mut per_start: Vec<Vec<Agent>> = vec![Vec::new(); n_starts];
    for (id, track) in scene.tracks() {
        let frames: Vec<i64> = track.keys().copied().collect();
        let mut run_start = 0;
        for i in 0..frames.len() {
            let end_of_run = i + 1 == frames.len() || frames[i + 1] != frames[i] + 1;
            if !end_of_run {
                continue;
            }
            let (a, b) = (frames[run_start], frames[i]);
            run_start = i + 1;
            let mut s = a;
            while s + span - 1 <= b {
                if (s - min) % spec.stride as i64 == 0 {
                    let at = |f: i64| track[&f];
                    let last = s + ((spec.hist_len - 1) * spec.hist_step) as i64;
                    let history = (0..spec.hist_len)
                        .map(|k| at(s + (k * spec.hist_step) as i64))
                        .collect();
                    let future = (1..=spec.fut_len)
                        .map(|j| at(last + (j * spec.fut_step) as i64))
                        .collect();
                    per_start[(s - min) as usize].push(Agent {
                        id: id.to_string(),
                        history,
                        future,
                    });
                }
                s += 1;
            }
        }
    }
    for (k, agents) in per_start.into_iter().enumerate() {
        if !agents.is_empty() {
            out.push(Window {
                start: min + k as i64,
                agents,
            });
        }
    }
    Ok(out)
}
