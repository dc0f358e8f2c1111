//! `ascent._ascent.Predictor`: the weights, the backend that runs them, and the two forecast
//! entry points (`predict_array` on scene-frame arrays, `predict_samples` on geodetic columns).
//! Every forward pass runs with the GIL released, behind a mutex: two Python threads may call
//! the same predictor, and one waits for the other without holding the interpreter.

use std::path::PathBuf;
use std::sync::{Arc, Mutex};

use numpy::ndarray::{Array2, Array4};
use numpy::{
    IntoPyArray, PyArray2, PyArray4, PyReadonlyArray1, PyReadonlyArray3, PyUntypedArrayMethods,
};
use pyo3::prelude::*;

use ascent::native::CpuOptions;
use ascent::weights::Embedded;
use ascent::{Backend, History, Predictions, Predictor, PredictorOptions, Weights};

use crate::errors::{guard, Failure, Result};
use crate::tracks::{self, Columns, EnvelopeArgs};

/// The most aircraft one `predict_array` call takes (docs/LIMITS.md: `gpu::MAX_BATCH`, the most
/// one `Predictor::predict` call takes on any backend).
pub const MAX_BATCH: usize = ascent::gpu::MAX_BATCH;

/// The engine and what a fall back from the GPU needs.
pub struct Engine {
    pub predictor: Predictor,
    /// Whether `backend="auto"` built it (only then does a GPU failure fall back to the CPU).
    auto: bool,
    opts: PredictorOptions,
    /// Why `auto` did not take the GPU, or why it left it.
    pub fallback: Option<String>,
}

impl Engine {
    /// Forecasts `histories` (already checked against the model's shape).
    pub fn predict(&mut self, weights: &Weights, histories: &[History]) -> Result<Predictions> {
        if !self.auto {
            return Ok(self.predictor.predict(histories)?);
        }
        let (p, why) = self
            .predictor
            .predict_or_fall_back(weights, &self.opts, histories)?;
        if why.is_some() {
            self.fallback = why;
        }
        Ok(p)
    }
}

/// What `predict_array` returns: points `[B, K, F, 3]` and probabilities `[B, K]`.
type Forecasts<'py> = (Bound<'py, PyArray4<f32>>, Bound<'py, PyArray2<f32>>);

#[pyclass(module = "ascent._ascent", name = "Predictor", frozen)]
pub struct PyPredictor {
    pub weights: Arc<Weights>,
    pub engine: Mutex<Engine>,
    /// How `ascent eval` names the model: a path, `embedded weights NAME`.
    pub label: String,
}

/// The weights of `model` (an embedded model's name) or `weights` (a file), default h11-k5.
fn load_weights(model: Option<&str>, weights: Option<PathBuf>) -> Result<(Weights, String)> {
    match (model, weights) {
        (Some(_), Some(_)) => Err(Failure::Value(
            "give model= or weights=, not both".to_string(),
        )),
        (None, Some(p)) => Ok((Weights::load(&p)?, p.display().to_string())),
        (m, None) => {
            let e: Embedded = m.unwrap_or("h11-k5").parse().map_err(Failure::Value)?;
            let w = e.load().ok_or_else(|| {
                Failure::Value(format!(
                    "this build embeds no model `{}` ({}): pass weights=PATH",
                    e.name(),
                    e.file()
                ))
            })?;
            let label = match m {
                Some(_) => format!("embedded weights {}", e.name()),
                None => "embedded weights".to_string(),
            };
            Ok((w, label))
        }
    }
}

impl PyPredictor {
    /// Runs `f` on the engine with the GIL released.
    pub fn with_engine<T: Send>(
        &self,
        py: Python<'_>,
        f: impl FnOnce(&mut Engine, &Weights) -> Result<T> + Send,
    ) -> PyResult<T> {
        py.detach(|| {
            guard(|| {
                let mut e = self.engine.lock().map_err(|_| {
                    Failure::Value("a previous call panicked: make a new Predictor".into())
                })?;
                f(&mut e, &self.weights)
            })
        })
    }
}

#[pymethods]
impl PyPredictor {
    #[new]
    #[pyo3(signature = (model=None, weights=None, backend="auto", threads=None))]
    fn new(
        py: Python<'_>,
        model: Option<&str>,
        weights: Option<PathBuf>,
        backend: &str,
        threads: Option<usize>,
    ) -> PyResult<Self> {
        let model = model.map(str::to_string);
        let backend = backend.to_string();
        py.detach(move || {
            guard(move || {
                let b: Backend = backend.parse()?;
                if let Some(t) = threads {
                    if !(1..=ascent::native::MAX_THREADS).contains(&t) {
                        return Err(Failure::Value(format!(
                            "threads={t}: it must be between 1 and {} (docs/LIMITS.md)",
                            ascent::native::MAX_THREADS
                        )));
                    }
                }
                let (w, label) = load_weights(model.as_deref(), weights)?;
                let opts = PredictorOptions {
                    cpu: CpuOptions {
                        threads,
                        ..Default::default()
                    },
                    ..Default::default()
                };
                let (predictor, fallback) = match b {
                    Backend::Auto => Predictor::auto(&w, &opts)?,
                    b => (Predictor::new(&w, b, &opts)?, None),
                };
                Ok(PyPredictor {
                    weights: Arc::new(w),
                    engine: Mutex::new(Engine {
                        predictor,
                        auto: b == Backend::Auto,
                        opts,
                        fallback,
                    }),
                    label,
                })
            })
        })
    }

    /// What runs: `cpu: native f32, N threads, ISA`, `gpu: ADAPTER (API), PATH path` or
    /// `reference: f64`.
    fn describe(&self, py: Python<'_>) -> PyResult<String> {
        self.with_engine(py, |e, _| Ok(e.predictor.describe()))
    }

    /// `gpu`, `cpu` or `reference`: the backend now running.
    #[getter]
    fn backend(&self, py: Python<'_>) -> PyResult<&'static str> {
        self.with_engine(py, |e, _| {
            Ok(match e.predictor.backend() {
                Backend::Gpu => "gpu",
                Backend::Cpu => "cpu",
                Backend::Reference => "reference",
                Backend::Auto => "auto",
            })
        })
    }

    /// Why `backend="auto"` runs on the CPU, if it does.
    #[getter]
    fn fallback(&self, py: Python<'_>) -> PyResult<Option<String>> {
        self.with_engine(py, |e, _| Ok(e.fallback.clone()))
    }

    /// The model's config as JSON (docs/MODEL.md).
    fn config_json(&self) -> PyResult<String> {
        guard(|| {
            serde_json::to_string(&self.weights.config)
                .map_err(|e| Failure::Value(format!("config to JSON: {e}")))
        })
    }

    /// The real fields the model trained at (its weights' `ascent.fields`) as JSON.
    fn fields_json(&self) -> PyResult<String> {
        guard(|| {
            serde_json::to_string(&self.weights.fields)
                .map_err(|e| Failure::Value(format!("fields to JSON: {e}")))
        })
    }

    /// The weights file's other metadata (training provenance, calibration) as JSON.
    fn metadata_json(&self) -> PyResult<String> {
        guard(|| {
            serde_json::to_string(&self.weights.metadata)
                .map_err(|e| Failure::Value(format!("metadata to JSON: {e}")))
        })
    }

    #[getter]
    fn label(&self) -> String {
        self.label.clone()
    }

    /// Forecasts for `histories`, float32 `[B, T, 3]` km in the scene frame, C-contiguous:
    /// `(points [B, K, F, 3], probabilities [B, K])`, modes in the model's order.
    fn predict_array<'py>(
        &self,
        py: Python<'py>,
        histories: PyReadonlyArray3<'py, f32>,
    ) -> PyResult<Forecasts<'py>> {
        let c = &self.weights.config;
        let shape = histories.shape().to_vec();
        let (b, t) = (shape[0], shape[1]);
        if t != c.hist_len || shape[2] != 3 {
            return Err(Failure::Value(format!(
                "histories has shape {shape:?}; this model takes [B, {}, 3] (B aircraft, {} points {} s apart, x y z km)",
                c.hist_len, c.hist_len, c.hist_dt_s
            ))
            .into());
        }
        if b > MAX_BATCH {
            return Err(Failure::Value(format!(
                "{b} aircraft in one call; at most {MAX_BATCH} (docs/LIMITS.md): split the batch"
            ))
            .into());
        }
        let (k, f) = (c.modes, c.fut_len);
        let flat = histories.as_slice().map_err(|_| {
            Failure::Value("histories must be C-contiguous (numpy.ascontiguousarray)".into())
        })?;
        let hs: Vec<History> = flat
            .chunks_exact(t * 3)
            .map(|h| History::new(h.chunks_exact(3).map(|p| [p[0], p[1], p[2]]).collect()))
            .collect();
        let p = if hs.is_empty() {
            Predictions::empty(c)
        } else {
            self.with_engine(py, |e, w| {
                let p = e.predict(w, &hs)?;
                if let Some(&a) = p.non_finite().first() {
                    return Err(ascent::Error::Input {
                        index: a,
                        msg: "its forecast is not finite: the history is far outside the range the model works in".into(),
                    }
                    .into());
                }
                Ok(p)
            })?
        };
        let points = Array4::from_shape_vec((b, k, f, 3), p.positions.into_flattened())
            .map_err(|e| Failure::Value(format!("forecast shape: {e}")))?;
        let probs = Array2::from_shape_vec((b, k), p.probabilities)
            .map_err(|e| Failure::Value(format!("probability shape: {e}")))?;
        Ok((points.into_pyarray(py), probs.into_pyarray(py)))
    }

    /// Forecasts from geodetic samples (one row each, as `predict_tracks` passes them): see
    /// `tracks::predict`.
    #[pyo3(signature = (time_s, code, ids, lat, lon, alt_ft, scene_json=None, at_s=None, envelope=(None, None, None, None)))]
    #[allow(clippy::too_many_arguments)]
    fn predict_samples<'py>(
        &self,
        py: Python<'py>,
        time_s: PyReadonlyArray1<'py, f64>,
        code: PyReadonlyArray1<'py, i64>,
        ids: Vec<String>,
        lat: PyReadonlyArray1<'py, f64>,
        lon: PyReadonlyArray1<'py, f64>,
        alt_ft: PyReadonlyArray1<'py, f64>,
        scene_json: Option<String>,
        at_s: Option<f64>,
        envelope: EnvelopeArgs,
    ) -> PyResult<Bound<'py, pyo3::types::PyDict>> {
        let cols = Columns::from_arrays(&time_s, &code, &lat, &lon, &alt_ft, ids)?;
        let out = self.with_engine(py, |e, w| {
            tracks::predict(e, w, &cols, scene_json.as_deref(), at_s, envelope)
        })?;
        out.into_dict(py)
    }
}
