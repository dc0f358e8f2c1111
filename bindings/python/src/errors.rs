//! Every failure as a typed Python exception: one exception class per kind of [`ascent::Error`]
//! (defined in `python/ascent/errors.py`, so that they can derive from both `AscentError` and
//! `ValueError`), and panics caught before they reach the interpreter.

use std::panic::{catch_unwind, AssertUnwindSafe};

use pyo3::exceptions::{PyFileNotFoundError, PyOSError};
use pyo3::prelude::*;

pyo3::import_exception!(ascent.errors, AscentError);
pyo3::import_exception!(ascent.errors, InvalidRowError);
pyo3::import_exception!(ascent.errors, InputError);
pyo3::import_exception!(ascent.errors, ParseError);
pyo3::import_exception!(ascent.errors, WeightsError);
pyo3::import_exception!(ascent.errors, ConfigError);
pyo3::import_exception!(ascent.errors, GpuError);
pyo3::import_exception!(ascent.errors, InternalError);

/// What the binding's own Rust code returns: a library error, a bad input row, or a Python error.
#[derive(Debug)]
pub enum Failure {
    Ascent(ascent::Error),
    /// Row `position` (0-based, in the order the rows were given) is bad in `column`.
    Row {
        position: usize,
        column: &'static str,
        msg: String,
    },
    /// A bad argument (a shape, a limit).
    Value(String),
}

impl From<ascent::Error> for Failure {
    fn from(e: ascent::Error) -> Self {
        Failure::Ascent(e)
    }
}

pub type Result<T> = std::result::Result<T, Failure>;

/// The Python exception of a library error.
pub fn to_py(e: ascent::Error) -> PyErr {
    use ascent::Error as E;
    let msg = e.to_string();
    match e {
        E::Io { cause, .. } if cause.kind() == std::io::ErrorKind::NotFound => {
            PyFileNotFoundError::new_err(msg)
        }
        E::Io { .. } => PyOSError::new_err(msg),
        E::Parse { path, line, .. } => ParseError::new_err((msg, path.display().to_string(), line)),
        E::Weights { .. } => WeightsError::new_err(msg),
        E::Config(_) => ConfigError::new_err(msg),
        E::Input { index, .. } => InputError::new_err((msg, index)),
        E::Gpu(_) => GpuError::new_err(msg),
        // Kinds the bindings do not reach (the network errors of `--http`, say): the base class.
        #[allow(unreachable_patterns)]
        _ => AscentError::new_err(msg),
    }
}

impl From<Failure> for PyErr {
    fn from(f: Failure) -> PyErr {
        match f {
            Failure::Ascent(e) => to_py(e),
            Failure::Row {
                position,
                column,
                msg,
            } => InvalidRowError::new_err((msg, position, column)),
            Failure::Value(msg) => pyo3::exceptions::PyValueError::new_err(msg),
        }
    }
}

/// Runs `f`, turning a panic into `ascent.InternalError` with the panic's message: nothing
/// unwinds into the interpreter.
pub fn guard<T>(f: impl FnOnce() -> Result<T>) -> PyResult<T> {
    match catch_unwind(AssertUnwindSafe(f)) {
        Ok(r) => r.map_err(PyErr::from),
        Err(payload) => {
            let what = ascent::error::panic_message(&*payload);
            Err(InternalError::new_err(format!(
                "internal error in ascent (please report it): {what}"
            )))
        }
    }
}
