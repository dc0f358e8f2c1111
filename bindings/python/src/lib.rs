//! `ascent._ascent`: the extension module behind the Python package `ascent`
//! (`python/ascent/`). The Rust crate `ascent` knows nothing of Python; this crate converts at
//! the boundary (numpy arrays in and out, one Python exception type per kind of error) and
//! releases the GIL around every forward pass. The pandas side (column names, datetimes, the
//! DataFrame of forecasts) is in `python/ascent/__init__.py`.

mod errors;
mod eval;
mod predictor;
mod tracks;

use std::path::PathBuf;

use numpy::PyReadonlyArray1;
use pyo3::prelude::*;

use errors::{guard, Failure};
use predictor::PyPredictor;
use tracks::{Columns, EnvelopeArgs};

/// Scores `predictor` (or, when it is `None`, the constant-velocity baseline) on `data`;
/// returns the JSON of `ascent eval --json`.
#[allow(clippy::too_many_arguments)]
fn evaluate(
    py: Python<'_>,
    predictor: Option<&PyPredictor>,
    data: DataArg,
    scene_json: Option<String>,
    protocol: &str,
    calibration: bool,
    stride: usize,
    batch: usize,
    envelope: EnvelopeArgs,
    top_k: Option<usize>,
) -> PyResult<String> {
    let protocol = protocol.to_string();
    let run = move |model: Option<(&mut predictor::Engine, &ascent::Weights, &str)>| {
        let model_scene = model
            .as_ref()
            .map_or_else(ascent::Scene::kbtp, |(_, w, _)| w.config.scene.clone());
        let (scene, _) = tracks::scene(&model_scene, &[], scene_json.as_deref())?;
        let data = match data {
            DataArg::Path(p) => eval::Data::Path(p),
            DataArg::Rows(cols) => eval::Data::Rows(tracks::convert(&cols.borrow(), &scene)?.scene),
        };
        let o = eval::Options {
            protocol: eval::protocol(&protocol)?,
            calibration,
            stride,
            batch,
            envelope: tracks::envelope(envelope)?,
            top_k,
        };
        let v = eval::evaluate(model, &data, &scene, &o)?;
        serde_json::to_string(&v).map_err(|e| Failure::Value(format!("to JSON: {e}")))
    };
    match predictor {
        Some(p) => {
            let label = p.label.clone();
            p.with_engine(py, move |e, w| run(Some((e, w, &label))))
        }
        None => py.detach(move || guard(move || run(None))),
    }
}

/// Owned copies of the sample columns (evaluation reads them once; no borrow of numpy crosses
/// into the released-GIL section).
struct OwnedColumns {
    time_s: Vec<f64>,
    code: Vec<i64>,
    ids: Vec<String>,
    lat: Vec<f64>,
    lon: Vec<f64>,
    alt_ft: Vec<f64>,
}

impl OwnedColumns {
    fn borrow(&self) -> Columns<'_> {
        Columns {
            time_s: &self.time_s,
            code: &self.code,
            lat: &self.lat,
            lon: &self.lon,
            alt_ft: &self.alt_ft,
            ids: self.ids.clone(),
        }
    }
}

enum DataArg {
    Path(PathBuf),
    Rows(OwnedColumns),
}

/// `evaluate` over a data set folder (every `*.txt` below it) or one track file of any format.
#[pyfunction]
#[pyo3(signature = (predictor, path, scene_json=None, protocol="agent", calibration=false, stride=1, batch=1024, envelope=(None, None, None, None), top_k=None))]
#[allow(clippy::too_many_arguments)]
fn evaluate_path(
    py: Python<'_>,
    predictor: Option<PyRef<'_, PyPredictor>>,
    path: PathBuf,
    scene_json: Option<String>,
    protocol: &str,
    calibration: bool,
    stride: usize,
    batch: usize,
    envelope: EnvelopeArgs,
    top_k: Option<usize>,
) -> PyResult<String> {
    evaluate(
        py,
        predictor.as_deref(),
        DataArg::Path(path),
        scene_json,
        protocol,
        calibration,
        stride,
        batch,
        envelope,
        top_k,
    )
}

/// `evaluate` over geodetic rows (the columns `predict_samples` takes).
#[pyfunction]
#[pyo3(signature = (predictor, time_s, code, ids, lat, lon, alt_ft, scene_json=None, protocol="agent", calibration=false, stride=1, batch=1024, envelope=(None, None, None, None), top_k=None))]
#[allow(clippy::too_many_arguments)]
fn evaluate_samples<'py>(
    py: Python<'py>,
    predictor: Option<PyRef<'py, PyPredictor>>,
    time_s: PyReadonlyArray1<'py, f64>,
    code: PyReadonlyArray1<'py, i64>,
    ids: Vec<String>,
    lat: PyReadonlyArray1<'py, f64>,
    lon: PyReadonlyArray1<'py, f64>,
    alt_ft: PyReadonlyArray1<'py, f64>,
    scene_json: Option<String>,
    protocol: &str,
    calibration: bool,
    stride: usize,
    batch: usize,
    envelope: EnvelopeArgs,
    top_k: Option<usize>,
) -> PyResult<String> {
    let c = Columns::from_arrays(&time_s, &code, &lat, &lon, &alt_ft, ids)?;
    let owned = OwnedColumns {
        time_s: c.time_s.to_vec(),
        code: c.code.to_vec(),
        ids: c.ids,
        lat: c.lat.to_vec(),
        lon: c.lon.to_vec(),
        alt_ft: c.alt_ft.to_vec(),
    };
    evaluate(
        py,
        predictor.as_deref(),
        DataArg::Rows(owned),
        scene_json,
        protocol,
        calibration,
        stride,
        batch,
        envelope,
        top_k,
    )
}

/// The names of the models embedded in this build.
#[pyfunction]
fn embedded_models() -> Vec<&'static str> {
    ascent::weights::Embedded::ALL
        .iter()
        .map(|m| m.name())
        .collect()
}

#[pymodule]
fn _ascent(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyPredictor>()?;
    m.add_function(wrap_pyfunction!(evaluate_path, m)?)?;
    m.add_function(wrap_pyfunction!(evaluate_samples, m)?)?;
    m.add_function(wrap_pyfunction!(embedded_models, m)?)?;
    m.add("MAX_BATCH", predictor::MAX_BATCH)?;
    m.add("MAX_SAMPLES", tracks::MAX_SAMPLES)?;
    m.add("MAX_EVAL_BATCH", eval::MAX_BATCH)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    // Whether this is a debug build (the dev profile): benchmarks refuse to run on one.
    m.add("DEBUG_ASSERTIONS", cfg!(debug_assertions))?;
    Ok(())
}
