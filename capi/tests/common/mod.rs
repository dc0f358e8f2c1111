//! What the C ABI's tests share: the last error as a string, an embedded model, a session's
//! step and update.
#![allow(dead_code)]

use std::ffi::CStr;
use std::ptr::null_mut;

use ascent_capi::error::{ascent_last_error, AscentStatus};
use ascent_capi::model::{ascent_model_embedded, AscentModel};
use ascent_capi::session::{
    ascent_session_step, ascent_session_update, AscentSession, AscentUpdate,
};

/// This thread's last error.
pub fn last() -> String {
    // SAFETY: a NUL-terminated string owned by this thread.
    unsafe { CStr::from_ptr(ascent_last_error()) }
        .to_string_lossy()
        .into_owned()
}

/// The default embedded model, to be freed with `ascent_model_free`.
pub fn model() -> *mut AscentModel {
    let mut m = null_mut();
    let s = unsafe { ascent_model_embedded(c"h11-k5".as_ptr(), &mut m) };
    assert_eq!(s, AscentStatus::Ok, "{}", last());
    m
}

/// One `ascent_session_step`: whether an update ran.
pub fn step(s: *mut AscentSession) -> bool {
    let mut ran = false;
    let st = unsafe { ascent_session_step(s, &mut ran) };
    assert_eq!(st, AscentStatus::Ok, "{}", last());
    ran
}

/// The latest update's counts.
pub fn update(s: *const AscentSession) -> AscentUpdate {
    let mut u = std::mem::MaybeUninit::<AscentUpdate>::uninit();
    let st = unsafe { ascent_session_update(s, u.as_mut_ptr()) };
    assert_eq!(st, AscentStatus::Ok, "{}", last());
    // SAFETY: written by the call that succeeded.
    unsafe { u.assume_init() }
}
