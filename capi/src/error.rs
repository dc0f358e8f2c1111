//! Errors at the boundary: every call returns an [`AscentStatus`], the message of this thread's
//! last failure is kept for [`ascent_last_error`], and a panic is caught before it could unwind
//! into the caller's frames.

use std::cell::RefCell;
use std::ffi::{c_char, CString};
use std::panic::{catch_unwind, AssertUnwindSafe};

/// What a call did: `ASCENT_STATUS_OK`, or the kind of its failure. Every function of this
/// header that can fail returns one; `ascent_last_error()` then gives the message, which names
/// the function, the argument or the file, and says what to do.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum AscentStatus {
    /// Done.
    Ok = 0,
    /// A pointer that must not be NULL was NULL.
    NullPointer = 1,
    /// A buffer's length is not the one the call needs, a count is above its documented limit,
    /// or a text output was cut short (its buffer too small; what fitted was written).
    Size = 2,
    /// Any other bad argument: a value out of its range, a string that is not UTF-8 or has no
    /// NUL within its limit, an unknown backend, an index past the end, overlapping or misaligned
    /// buffers.
    Argument = 3,
    /// No embedded model has this name (`ascent_model_embedded_name` lists them).
    UnknownModel = 4,
    /// A file could not be read.
    Io = 5,
    /// The bytes are not weights of an ASCENT model: not safetensors, a tensor missing or
    /// misshapen, a non-finite value, a bad config.
    Weights = 6,
    /// A text input is malformed: a scene file, an SBS-1 line (the session goes on without it).
    Parse = 7,
    /// A history the model cannot take (a non-finite point), or a forecast that came out
    /// non-finite (a history far outside the range the model works in); the message names the
    /// aircraft's index.
    Input = 8,
    /// Options that do not fit together or the model (a look-ahead shorter than the forecast
    /// step, say).
    Config = 9,
    /// The GPU backend failed: no adapter, a device lost or out of memory. `ASCENT_BACKEND_CPU`
    /// runs without one.
    Gpu = 10,
    /// The call is not valid in the handle's state now (an update's results asked for before
    /// the first update).
    State = 11,
    /// A bug in ascent (a panic, caught at the boundary), or a handle left unusable by one:
    /// free it and make a new one. Please report the message.
    Internal = 12,
}

/// A failure inside a call: its status and message (without the function's name, which
/// [`guard`] adds).
#[derive(Debug)]
pub struct Failure {
    pub status: AscentStatus,
    pub msg: String,
}

impl Failure {
    pub fn new(status: AscentStatus, msg: impl Into<String>) -> Failure {
        Failure {
            status,
            msg: msg.into(),
        }
    }

    pub fn argument(msg: impl Into<String>) -> Failure {
        Failure::new(AscentStatus::Argument, msg)
    }

    pub fn size(msg: impl Into<String>) -> Failure {
        Failure::new(AscentStatus::Size, msg)
    }
}

impl From<ascent::Error> for Failure {
    fn from(e: ascent::Error) -> Failure {
        use ascent::Error as E;
        let status = match &e {
            E::Io { .. } | E::Net { .. } => AscentStatus::Io,
            E::Parse { .. } => AscentStatus::Parse,
            E::Weights { .. } => AscentStatus::Weights,
            E::Config(_) => AscentStatus::Config,
            E::Input { .. } => AscentStatus::Input,
            E::Gpu(_) => AscentStatus::Gpu,
        };
        Failure::new(status, e.to_string())
    }
}

pub type Result<T> = std::result::Result<T, Failure>;

thread_local! {
    /// The message of this thread's last failed call.
    static LAST_ERROR: RefCell<CString> = RefCell::new(CString::default());
}

fn set_last_error(msg: String) {
    // A message never holds a NUL (it would cut the C string short).
    let c = CString::new(msg.replace('\0', "\\0")).unwrap_or_default();
    LAST_ERROR.with(|e| *e.borrow_mut() = c);
}

/// Runs the body of the C function `name`: its failure becomes a status and this thread's last
/// error (`name: message`), and a panic becomes [`AscentStatus::Internal`] with the panic's
/// message. Nothing unwinds out.
pub fn guard(name: &str, f: impl FnOnce() -> Result<()>) -> AscentStatus {
    let failure = match catch_unwind(AssertUnwindSafe(f)) {
        Ok(Ok(())) => return AscentStatus::Ok,
        Ok(Err(f)) => f,
        Err(payload) => Failure::new(
            AscentStatus::Internal,
            format!(
                "internal error in ascent (please report it): {}",
                ascent::error::panic_message(&*payload)
            ),
        ),
    };
    // Formatting the message cannot panic out either.
    let _ = catch_unwind(AssertUnwindSafe(|| {
        set_last_error(format!("{name}: {}", failure.msg))
    }));
    failure.status
}

/// The message of the last call that failed on this thread: NUL-terminated, never NULL (`""`
/// when none failed yet). It stays valid until the next call that fails on this thread; copy
/// it to keep it. A successful call leaves it as it was.
#[no_mangle]
pub extern "C" fn ascent_last_error() -> *const c_char {
    LAST_ERROR.with(|e| e.borrow().as_ptr())
}

/// The name of a status code as this header spells it (`"ASCENT_STATUS_SIZE"`): a static
/// string, never NULL (`"ASCENT_STATUS_UNKNOWN"` for a value that is no status).
#[no_mangle]
pub extern "C" fn ascent_status_name(status: i32) -> *const c_char {
    let name: &'static std::ffi::CStr = match status {
        0 => c"ASCENT_STATUS_OK",
        1 => c"ASCENT_STATUS_NULL_POINTER",
        2 => c"ASCENT_STATUS_SIZE",
        3 => c"ASCENT_STATUS_ARGUMENT",
        4 => c"ASCENT_STATUS_UNKNOWN_MODEL",
        5 => c"ASCENT_STATUS_IO",
        6 => c"ASCENT_STATUS_WEIGHTS",
        7 => c"ASCENT_STATUS_PARSE",
        8 => c"ASCENT_STATUS_INPUT",
        9 => c"ASCENT_STATUS_CONFIG",
        10 => c"ASCENT_STATUS_GPU",
        11 => c"ASCENT_STATUS_STATE",
        12 => c"ASCENT_STATUS_INTERNAL",
        _ => c"ASCENT_STATUS_UNKNOWN",
    };
    name.as_ptr()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn last() -> String {
        // SAFETY: ascent_last_error returns a NUL-terminated string owned by this thread.
        unsafe { std::ffi::CStr::from_ptr(ascent_last_error()) }
            .to_string_lossy()
            .into_owned()
    }

    #[test]
    fn a_panic_is_an_internal_error_with_its_message() {
        let s = guard("ascent_test", || panic!("boom {}", 7));
        assert_eq!(s, AscentStatus::Internal);
        assert!(
            last().starts_with("ascent_test: internal error"),
            "{}",
            last()
        );
        assert!(last().contains("boom 7"), "{}", last());
    }

    #[test]
    fn a_success_leaves_the_last_error_alone() {
        guard("ascent_a", || Err(Failure::argument("bad")));
        assert_eq!(guard("ascent_b", || Ok(())), AscentStatus::Ok);
        assert_eq!(last(), "ascent_a: bad");
    }

    #[test]
    fn every_status_has_its_header_name() {
        // The names cbindgen gives the variants: prefix_with_name, SCREAMING_SNAKE_CASE.
        let all = [
            (AscentStatus::Ok, "OK"),
            (AscentStatus::NullPointer, "NULL_POINTER"),
            (AscentStatus::Size, "SIZE"),
            (AscentStatus::Argument, "ARGUMENT"),
            (AscentStatus::UnknownModel, "UNKNOWN_MODEL"),
            (AscentStatus::Io, "IO"),
            (AscentStatus::Weights, "WEIGHTS"),
            (AscentStatus::Parse, "PARSE"),
            (AscentStatus::Input, "INPUT"),
            (AscentStatus::Config, "CONFIG"),
            (AscentStatus::Gpu, "GPU"),
            (AscentStatus::State, "STATE"),
            (AscentStatus::Internal, "INTERNAL"),
        ];
        for (s, name) in all {
            // SAFETY: a static NUL-terminated string.
            let got = unsafe { std::ffi::CStr::from_ptr(ascent_status_name(s as i32)) };
            assert_eq!(got.to_str().unwrap(), format!("ASCENT_STATUS_{name}"));
        }
    }
}
