//! `libascent`: the C ABI of `ascent` (issue 44). The Rust crate knows nothing of C; this one
//! converts at the boundary, as `bindings/python` does for Python. `include/ascent.h` is
//! generated from it by cbindgen (`scripts/c-header.sh`) and never edited by hand; docs/C.md is
//! the guide.
//!
//! - [`model`]: models (embedded by name, a safetensors file or buffer) and their shape;
//! - [`predictor`]: a model on a backend, and `ascent_predict` on the caller's buffers;
//! - [`session`]: the live session of `ascent watch` over the reports an app pushes;
//! - [`error`]: the status codes, the last error of each thread, panics caught.
//!
//! Every function checks its pointers and sizes (against the limits in `docs/LIMITS.md`)
//! before it reads or writes through them, returns an [`error::AscentStatus`], and lets no
//! panic cross into the caller.

mod args;
pub mod error;
pub mod model;
pub mod predictor;
pub mod session;

pub use args::ASCENT_MAX_STRING_BYTES;

use std::ffi::c_char;

/// The version of this header and library: `ASCENT_VERSION_MAJOR.MINOR.PATCH` (the crate's).
/// A program checks at run time that the library it loaded is the one it was built against
/// with `ascent_version()`.
pub const ASCENT_VERSION_MAJOR: u32 = 0;
pub const ASCENT_VERSION_MINOR: u32 = 1;
pub const ASCENT_VERSION_PATCH: u32 = 0;
/// `ASCENT_VERSION_MAJOR * 10000 + ASCENT_VERSION_MINOR * 100 + ASCENT_VERSION_PATCH`.
pub const ASCENT_VERSION_NUMBER: u32 = 100;

/// The library's version as `ASCENT_VERSION_MAJOR * 10000 + MINOR * 100 + PATCH`, to compare
/// with the header's `ASCENT_VERSION_NUMBER`.
#[no_mangle]
pub extern "C" fn ascent_version() -> u32 {
    ASCENT_VERSION_MAJOR * 10000 + ASCENT_VERSION_MINOR * 100 + ASCENT_VERSION_PATCH
}

/// The library's version as text (`"0.1.0"`), a static string.
#[no_mangle]
pub extern "C" fn ascent_version_string() -> *const c_char {
    VERSION.as_ptr()
}

const VERSION: &std::ffi::CStr = c"0.1.0";

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_version_constants_are_the_crate_s() {
        let v = format!("{ASCENT_VERSION_MAJOR}.{ASCENT_VERSION_MINOR}.{ASCENT_VERSION_PATCH}");
        assert_eq!(v, env!("CARGO_PKG_VERSION"));
        assert_eq!(VERSION.to_str().unwrap(), v);
        // The header's ASCENT_VERSION, which cbindgen.toml writes (scripts/c-header.sh --check
        // keeps the header what the toml and the sources make).
        let header = include_str!("../../include/ascent.h");
        assert!(
            header.contains(&format!("#define ASCENT_VERSION \"{v}\"")),
            "include/ascent.h has no ASCENT_VERSION \"{v}\""
        );
        assert_eq!(ascent_version(), ASCENT_VERSION_NUMBER);
    }
}
