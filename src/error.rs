//! The crate's error type: every message names the file and line, the tensor, or the device, and
//! says what to do about it.

use std::path::PathBuf;

/// Everything that can go wrong in `ascent`.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// A file could not be read or written.
    ///
    /// The cause is part of the message and deliberately not a `source()`: a printer that walks
    /// the chain (anyhow's `{:#}`) would print it twice.
    #[error("{path}: {cause}")]
    Io {
        path: PathBuf,
        cause: std::io::Error,
    },
    /// A text input (scene file, CSV) is malformed at a given line.
    #[error("{path}:{line}: {msg}")]
    Parse {
        path: PathBuf,
        line: usize,
        msg: String,
    },
    /// A weights file does not fit the model: missing, unknown or misshapen tensor, bad dtype,
    /// non-finite values, bad config.
    #[error("{origin}: {msg}")]
    Weights { origin: String, msg: String },
    /// A config is inconsistent (e.g. `d_model` not divisible by `n_heads`).
    #[error("invalid config: {0}")]
    Config(String),
    /// An aircraft's history cannot be fed to the model.
    #[error("aircraft at batch index {index}: {msg}")]
    Input { index: usize, msg: String },
    /// A network address could not be resolved, bound or served (`--http`).
    #[error("{addr}: {msg}")]
    Net { addr: String, msg: String },
    /// The GPU path failed: no adapter, device lost, validation error.
    #[error("{0} (use `--backend cpu` to run the native CPU backend instead)")]
    Gpu(String),
}

/// Shorthand used throughout the crate.
pub type Result<T, E = Error> = std::result::Result<T, E>;

/// The message of a caught panic (what `std::panic::catch_unwind` returns): the bindings turn
/// a panic into an error at their boundary instead of letting it unwind into the caller.
pub fn panic_message(payload: &(dyn std::any::Any + Send)) -> String {
    payload
        .downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| payload.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "a panic without a message".to_string())
}

impl Error {
    pub(crate) fn io(path: impl Into<PathBuf>, cause: std::io::Error) -> Self {
        Error::Io {
            path: path.into(),
            cause,
        }
    }

    pub(crate) fn parse(path: impl Into<PathBuf>, line: usize, msg: impl Into<String>) -> Self {
        Error::Parse {
            path: path.into(),
            line,
            msg: msg.into(),
        }
    }

    pub(crate) fn weights(origin: impl Into<String>, msg: impl Into<String>) -> Self {
        Error::Weights {
            origin: origin.into(),
            msg: msg.into(),
        }
    }
}
