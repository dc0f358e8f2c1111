//! `AscentPredictor`: a model on a backend, and `ascent_predict` from the caller's float buffer
//! of `[B, T, 3]` scene-frame histories into the caller's buffers of `[B, K, F, 3]` points and
//! `[B, K]` probabilities. The histories and the forecasts are kept in the handle from one call
//! to the next, so that on the native CPU backend a call at a steady batch size allocates
//! nothing.

use std::ffi::c_char;
use std::sync::{Arc, Mutex};

use ascent::native::CpuOptions;
use ascent::{Backend, History, Predictions, Predictor, PredictorOptions, Weights};

use crate::args;
use crate::error::{guard, AscentStatus, Failure, Result};
use crate::model::AscentModel;

/// The most aircraft one `ascent_predict` call takes (docs/LIMITS.md).
pub const ASCENT_MAX_BATCH: usize = 1048576;
/// The most worker threads of the CPU backend.
pub const ASCENT_MAX_THREADS: u32 = 256;

/// Where the forward pass runs (the `backend` argument of `ascent_predictor_new` and
/// `AscentSessionOptions`).
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum AscentBackend {
    /// A hardware GPU when one exists and the engine builds on it, else the native CPU backend;
    /// a GPU that fails on a batch hands it, and the calls after it, to the CPU backend.
    Auto = 0,
    /// The native f32 CPU backend, on every core (or `threads`).
    Cpu = 1,
    /// The WGSL engine on a GPU adapter, software ones (llvmpipe, lavapipe) included.
    Gpu = 2,
    /// The f64 CPU reference: 20-35 times slower than `ASCENT_BACKEND_CPU`, the numerical oracle.
    Reference = 3,
}

/// The backend of `code`, or an error naming it.
pub(crate) fn backend(code: u32) -> Result<Backend> {
    Ok(match code {
        0 => Backend::Auto,
        1 => Backend::Cpu,
        2 => Backend::Gpu,
        3 => Backend::Reference,
        c => {
            return Err(Failure::argument(format!(
            "`backend` is {c}: use ASCENT_BACKEND_AUTO (0), _CPU (1), _GPU (2) or _REFERENCE (3)"
        )))
        }
    })
}

/// The library's options for `threads` (0: every core).
pub(crate) fn options(threads: u32) -> Result<PredictorOptions> {
    if threads > ASCENT_MAX_THREADS {
        return Err(Failure::argument(format!(
            "`threads` is {threads}: 0 (every core) to {ASCENT_MAX_THREADS} (docs/LIMITS.md)"
        )));
    }
    Ok(PredictorOptions {
        cpu: CpuOptions {
            threads: (threads > 0).then_some(threads as usize),
            ..Default::default()
        },
        ..Default::default()
    })
}

/// A backend built for its weights, and what `auto` needs to leave the GPU.
pub(crate) struct Engine {
    pub weights: Arc<Weights>,
    pub predictor: Predictor,
    /// Whether `auto` built it (only then does a GPU failure fall back to the CPU).
    pub auto: bool,
    pub opts: PredictorOptions,
}

impl Engine {
    pub fn new(weights: Arc<Weights>, backend: Backend, opts: PredictorOptions) -> Result<Engine> {
        let predictor = match backend {
            Backend::Auto => Predictor::auto(&weights, &opts)?.0,
            b => Predictor::new(&weights, b, &opts)?,
        };
        Ok(Engine {
            weights,
            predictor,
            auto: backend == Backend::Auto,
            opts,
        })
    }

    /// The library's `Forward` of a live update: with the fall back of `auto`.
    pub fn forward(&mut self) -> ascent::live::update::Forward<'_> {
        ascent::live::update::Forward {
            predictor: &mut self.predictor,
            fallback: self.auto.then_some((&*self.weights, &self.opts)),
        }
    }

    fn backend_code(&self) -> AscentBackend {
        match self.predictor.backend() {
            Backend::Gpu => AscentBackend::Gpu,
            Backend::Cpu => AscentBackend::Cpu,
            Backend::Reference => AscentBackend::Reference,
            Backend::Auto => AscentBackend::Auto,
        }
    }
}

/// What a predictor keeps between calls.
struct State {
    engine: Engine,
    /// The last call's histories and forecasts: their storage is reused.
    histories: Vec<History>,
    out: Predictions,
}

/// A model on a backend. Opaque. Its calls may come from any thread and are serialized (one
/// runs at a time per predictor); for forecasts on several threads at once, make one predictor
/// per thread.
pub struct AscentPredictor {
    state: Mutex<State>,
}

impl AscentPredictor {
    fn with<T>(&self, f: impl FnOnce(&mut State) -> Result<T>) -> Result<T> {
        let mut s = self.state.lock().map_err(|_| {
            Failure::new(
                AscentStatus::Internal,
                "a previous call on this predictor panicked: free it and make a new one",
            )
        })?;
        f(&mut s)
    }
}

/// Builds `model` on `backend` (an `AscentBackend`) with `threads` CPU workers (0: every core;
/// at most `ASCENT_MAX_THREADS`) into `*out`, to be freed with `ascent_predictor_free`. The
/// predictor keeps its own reference to the weights. `ASCENT_STATUS_GPU` when
/// `ASCENT_BACKEND_GPU` finds no adapter. On failure `*out` is NULL.
///
/// # Safety
/// `model` is NULL or a live model; `out` is NULL or points to writable storage for a pointer.
#[no_mangle]
pub unsafe extern "C" fn ascent_predictor_new(
    model: *const AscentModel,
    backend: u32,
    threads: u32,
    out: *mut *mut AscentPredictor,
) -> AscentStatus {
    guard("ascent_predictor_new", || {
        let out = unsafe { args::output(out, "out")? };
        *out = std::ptr::null_mut();
        let m = unsafe { args::required(model, "model")? };
        let b = self::backend(backend)?;
        let engine = Engine::new(m.weights.clone(), b, options(threads)?)?;
        let out_empty = Predictions::empty(&m.weights.config);
        let p = AscentPredictor {
            state: Mutex::new(State {
                engine,
                histories: Vec::new(),
                out: out_empty,
            }),
        };
        *out = Box::into_raw(Box::new(p));
        Ok(())
    })
}

/// Frees a predictor. NULL is ignored.
///
/// # Safety
/// `predictor` is NULL or a predictor not freed yet, which no other thread is using.
#[no_mangle]
pub unsafe extern "C" fn ascent_predictor_free(predictor: *mut AscentPredictor) {
    if !predictor.is_null() {
        // SAFETY: made by Box::into_raw in ascent_predictor_new, not freed yet.
        let _ = std::panic::catch_unwind(|| drop(unsafe { Box::from_raw(predictor) }));
    }
}

/// Forecasts `batch` aircraft. `histories` holds `batch * T * 3` floats (`histories_len`):
/// aircraft by aircraft, T points each, oldest first, `hist_dt_s` apart, x y z in km in the
/// model's scene frame (`ascent_model_config`). Writes `batch * K * F * 3` floats into
/// `points` (`points_len`): per aircraft, per mode (in the model's order), per step, x y z km;
/// and `batch * K` probabilities into `probabilities` (`probabilities_len`), each aircraft's
/// summing to 1. `batch` is at most `ASCENT_MAX_BATCH`; a batch of 0 writes nothing, and a
/// buffer of length 0 may be NULL. The buffers may not overlap.
///
/// `ASCENT_STATUS_SIZE` when a length is not the one the batch needs; `ASCENT_STATUS_INPUT` for
/// a non-finite history point, or a forecast that is not finite (a history far outside the
/// range the model works in), naming the aircraft: then nothing is written. No output is ever
/// NaN or infinite. On the CPU backend a call at the batch size of the call before allocates
/// nothing.
///
/// # Safety
/// Each buffer is NULL or points to its length of floats (readable for `histories`, writable
/// for the others); `predictor` is NULL or a live predictor.
#[no_mangle]
pub unsafe extern "C" fn ascent_predict(
    predictor: *mut AscentPredictor,
    histories: *const f32,
    histories_len: usize,
    batch: usize,
    points: *mut f32,
    points_len: usize,
    probabilities: *mut f32,
    probabilities_len: usize,
) -> AscentStatus {
    guard("ascent_predict", || {
        let p = unsafe { args::required(predictor, "predictor")? };
        p.with(|s| {
            let c = &s.engine.weights.config;
            let (t, k, f) = (c.hist_len, c.modes, c.fut_len);
            if batch > ASCENT_MAX_BATCH {
                return Err(Failure::size(format!(
                    "`batch` is {batch}; at most {ASCENT_MAX_BATCH} aircraft a call (docs/LIMITS.md): split it"
                )));
            }
            let input = unsafe {
                args::buffer(histories, histories_len, batch * t * 3, ("histories", "histories_len"), || {
                    format!("a batch of {batch} aircraft of this model ({t} points of x, y, z each)")
                })?
            };
            let points = unsafe {
                args::buffer_mut(points, points_len, batch * k * f * 3, ("points", "points_len"), || {
                    format!("a batch of {batch} aircraft of this model ({k} modes of {f} points of x, y, z each)")
                })?
            };
            let probabilities = unsafe {
                args::buffer_mut(probabilities, probabilities_len, batch * k, ("probabilities", "probabilities_len"), || {
                    format!("a batch of {batch} aircraft of this model ({k} modes each)")
                })?
            };
            args::disjoint(&[
                args::span("histories", input),
                args::span("points", points),
                args::span("probabilities", probabilities),
            ])?;
            if batch == 0 {
                return Ok(());
            }
            // The histories into the kept ones: no allocation at the batch size of the last call.
            s.histories.truncate(batch);
            while s.histories.len() < batch {
                s.histories.push(History::new(vec![[0.0; 3]; t]));
            }
            for (h, src) in s.histories.iter_mut().zip(input.chunks_exact(t * 3)) {
                for (p, q) in h.points.iter_mut().zip(src.chunks_exact(3)) {
                    *p = [q[0], q[1], q[2]];
                }
            }
            forecast(s)?;
            let per = k * f;
            if let Some(a) = (0..batch).find(|&a| {
                let pos = &s.out.positions[a * per..(a + 1) * per];
                let prob = &s.out.probabilities[a * k..(a + 1) * k];
                !pos.iter().flatten().chain(prob).all(|v| v.is_finite())
            }) {
                return Err(Failure::new(
                    AscentStatus::Input,
                    format!("aircraft at batch index {a}: its forecast is not finite: the history is far outside the range the model works in"),
                ));
            }
            for (dst, src) in points.chunks_exact_mut(3).zip(&s.out.positions) {
                dst.copy_from_slice(src);
            }
            probabilities.copy_from_slice(&s.out.probabilities);
            Ok(())
        })
    })
}

/// The forward pass of the kept histories into the kept forecasts.
fn forecast(s: &mut State) -> Result<()> {
    let e = &mut s.engine;
    if let Predictor::Cpu(cpu) = &mut e.predictor {
        cpu.predict_into(&s.histories, &mut s.out)?;
        return Ok(());
    }
    s.out = match e.auto {
        true => {
            e.predictor
                .predict_or_fall_back(&e.weights, &e.opts, &s.histories)?
                .0
        }
        false => e.predictor.predict(&s.histories)?,
    };
    Ok(())
}

/// Writes the backend now running into `*backend` (`ASCENT_BACKEND_CPU`, `_GPU` or
/// `_REFERENCE`: what `ASCENT_BACKEND_AUTO` chose, or moved to after a GPU failure).
///
/// # Safety
/// `predictor` is NULL or a live predictor; `backend` is NULL or points to a writable `uint32_t`.
#[no_mangle]
pub unsafe extern "C" fn ascent_predictor_backend(
    predictor: *const AscentPredictor,
    backend: *mut u32,
) -> AscentStatus {
    guard("ascent_predictor_backend", || {
        let p = unsafe { args::required(predictor, "predictor")? };
        let out = unsafe { args::output(backend, "backend")? };
        *out = p.with(|s| Ok(s.engine.backend_code() as u32))?;
        Ok(())
    })
}

/// Copies what runs into `buf` (`len` bytes, NUL-terminated): `"cpu: native f32, N threads,
/// ISA"`, `"gpu: ADAPTER (API), ... path"` or `"reference: f64"`. `*needed` (when `needed` is
/// not NULL) gets the text's length without its NUL; a `buf` too small gets what fits and
/// `ASCENT_STATUS_SIZE`.
///
/// # Safety
/// `predictor` is NULL or a live predictor; `buf` is NULL or points to `len` writable bytes;
/// `needed` is NULL or points to a writable `size_t`.
#[no_mangle]
pub unsafe extern "C" fn ascent_predictor_describe(
    predictor: *const AscentPredictor,
    buf: *mut c_char,
    len: usize,
    needed: *mut usize,
) -> AscentStatus {
    guard("ascent_predictor_describe", || {
        let p = unsafe { args::required(predictor, "predictor")? };
        let text = p.with(|s| Ok(s.engine.predictor.describe()))?;
        unsafe { args::write_text(&text, buf, len, needed, "buf") }
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_limits_are_the_library_s() {
        assert_eq!(ASCENT_MAX_BATCH, ascent::gpu::MAX_BATCH);
        assert_eq!(ASCENT_MAX_THREADS as usize, ascent::native::MAX_THREADS);
    }
}
