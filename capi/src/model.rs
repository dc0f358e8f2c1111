//! `AscentModel`: a model's weights, validated, and its shape. One of the models embedded in
//! the library by name, a safetensors file by path, or safetensors bytes from the caller's
//! memory (docs/MODEL.md fixes the layout).

use std::ffi::c_char;
use std::sync::Arc;

use ascent::weights::Embedded;
use ascent::Weights;

use crate::args::{self, ASCENT_MAX_STRING_BYTES};
use crate::error::{guard, AscentStatus, Failure, Result};

/// The longest model name `ascent_model_embedded` reads, bytes.
pub const ASCENT_MAX_MODEL_NAME_BYTES: usize = 64;
/// The largest safetensors file or buffer a model is read from, bytes (512 MiB).
pub const ASCENT_MAX_WEIGHTS_BYTES: usize = 536870912;

/// A model: its weights and config, immutable once made. Opaque. Any number of threads may use
/// one at once; predictors and sessions made from it keep what they need, so it may be freed
/// (`ascent_model_free`) as soon as they are made.
pub struct AscentModel {
    pub(crate) weights: Arc<Weights>,
}

/// A scene frame: the local tangent plane the model's positions are in (km; x along
/// `x_bearing_deg`, clockwise from true north, y to its left, z above mean sea level), at a
/// field's runway threshold (docs/DATA.md).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct AscentScene {
    /// The origin, degrees (WGS 84): latitude -90 to 90, longitude -180 to 180.
    pub origin_lat_deg: f64,
    pub origin_lon_deg: f64,
    /// The bearing of the x axis, degrees clockwise from true north, 0 to below 360.
    pub x_bearing_deg: f64,
}

impl AscentScene {
    pub(crate) fn of(s: &ascent::Scene) -> AscentScene {
        AscentScene {
            origin_lat_deg: s.origin_lat_deg,
            origin_lon_deg: s.origin_lon_deg,
            x_bearing_deg: s.x_bearing_deg,
        }
    }

    /// The library's scene, checked (a place on Earth, a bearing).
    pub(crate) fn to_scene(self, name: &str) -> Result<ascent::Scene> {
        let s = ascent::Scene {
            name: name.to_string(),
            origin_lat_deg: self.origin_lat_deg,
            origin_lon_deg: self.origin_lon_deg,
            x_bearing_deg: self.x_bearing_deg,
        };
        s.validate()
            .map_err(|e| Failure::argument(format!("`scene`: {e}")))?;
        Ok(s)
    }
}

/// A model's shape (docs/MODEL.md).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct AscentModelConfig {
    /// T: points per history, oldest first, `hist_dt_s` apart; the last is the current
    /// position.
    pub hist_len: usize,
    pub hist_dt_s: f64,
    /// F: steps per forecast trajectory; step j is `(j + 1) * fut_dt_s` after the last history
    /// point.
    pub fut_len: usize,
    pub fut_dt_s: f64,
    /// K: trajectories (modes) per aircraft, with a probability each.
    pub modes: usize,
    /// The frame the model was trained in (its histories and forecasts are in a scene frame).
    pub scene: AscentScene,
}

fn publish(weights: Weights, out: &mut *mut AscentModel) {
    let m = AscentModel {
        weights: Arc::new(weights),
    };
    *out = Box::into_raw(Box::new(m));
}

/// Makes the embedded model `name` (`"h11-k5"`, the default generalist; every name by
/// `ascent_model_embedded_name`) into `*out`, to be freed with `ascent_model_free`.
/// `ASCENT_STATUS_UNKNOWN_MODEL` for a name this library does not embed. On failure `*out` is
/// NULL.
///
/// # Safety
/// `name` is NULL or NUL-terminated (read up to `ASCENT_MAX_MODEL_NAME_BYTES`); `out` is NULL or
/// points to writable storage for a pointer.
#[no_mangle]
pub unsafe extern "C" fn ascent_model_embedded(
    name: *const c_char,
    out: *mut *mut AscentModel,
) -> AscentStatus {
    guard("ascent_model_embedded", || {
        let out = unsafe { args::output(out, "out")? };
        *out = std::ptr::null_mut();
        let name = unsafe { args::string(name, "name", ASCENT_MAX_MODEL_NAME_BYTES)? };
        let e: Embedded = name
            .parse()
            .map_err(|m: String| Failure::new(AscentStatus::UnknownModel, m))?;
        let w = e.load().ok_or_else(|| {
            Failure::new(
                AscentStatus::Weights,
                format!("the embedded model `{name}` ({}) does not load", e.file()),
            )
        })?;
        publish(w, out);
        Ok(())
    })
}

/// Reads the safetensors file at `path` (at most `ASCENT_MAX_WEIGHTS_BYTES`) as a model into
/// `*out`, to be freed with `ascent_model_free`. `ASCENT_STATUS_IO` when the file cannot be
/// read, `ASCENT_STATUS_WEIGHTS` when it is not an ASCENT model; the message names the file and
/// the tensor. On failure `*out` is NULL.
///
/// # Safety
/// `path` is NULL or NUL-terminated (read up to 4096 bytes); `out` is NULL or points to writable
/// storage for a pointer.
#[no_mangle]
pub unsafe extern "C" fn ascent_model_load(
    path: *const c_char,
    out: *mut *mut AscentModel,
) -> AscentStatus {
    guard("ascent_model_load", || {
        let out = unsafe { args::output(out, "out")? };
        *out = std::ptr::null_mut();
        let path = unsafe { args::string(path, "path", ASCENT_MAX_STRING_BYTES)? };
        publish(Weights::load(path)?, out);
        Ok(())
    })
}

/// Reads `len` bytes of safetensors at `bytes` (at most `ASCENT_MAX_WEIGHTS_BYTES`) as a model
/// into `*out`, to be freed with `ascent_model_free`. The bytes are copied: the caller may free
/// them once this returns. `ASCENT_STATUS_WEIGHTS` when they are not an ASCENT model. On
/// failure `*out` is NULL.
///
/// # Safety
/// `bytes` is NULL or points to `len` readable bytes; `out` is NULL or points to writable
/// storage for a pointer.
#[no_mangle]
pub unsafe extern "C" fn ascent_model_from_memory(
    bytes: *const u8,
    len: usize,
    out: *mut *mut AscentModel,
) -> AscentStatus {
    guard("ascent_model_from_memory", || {
        let out = unsafe { args::output(out, "out")? };
        *out = std::ptr::null_mut();
        if len > ASCENT_MAX_WEIGHTS_BYTES {
            return Err(Failure::size(format!(
                "`len` is {len} bytes; at most {ASCENT_MAX_WEIGHTS_BYTES} (docs/LIMITS.md)"
            )));
        }
        if len == 0 {
            return Err(Failure::new(
                AscentStatus::Weights,
                "`bytes` is empty: not a safetensors file",
            ));
        }
        let b = unsafe { args::buffer(bytes, len, len, ("bytes", "len"), String::new)? };
        publish(Weights::from_bytes(b, "the weights in memory")?, out);
        Ok(())
    })
}

/// Frees a model made by `ascent_model_embedded`, `ascent_model_load` or
/// `ascent_model_from_memory`. NULL is ignored. The predictors and sessions made from it stay
/// valid.
///
/// # Safety
/// `model` is NULL or a model not freed yet, which no other thread is using.
#[no_mangle]
pub unsafe extern "C" fn ascent_model_free(model: *mut AscentModel) {
    if !model.is_null() {
        // SAFETY: made by Box::into_raw in `publish`, not freed yet (the caller's contract).
        let _ = std::panic::catch_unwind(|| drop(unsafe { Box::from_raw(model) }));
    }
}

/// Writes the model's shape and scene into `*out`.
///
/// # Safety
/// `model` is NULL or a live model; `out` is NULL or points to a writable `AscentModelConfig`.
#[no_mangle]
pub unsafe extern "C" fn ascent_model_config(
    model: *const AscentModel,
    out: *mut AscentModelConfig,
) -> AscentStatus {
    guard("ascent_model_config", || {
        let m = unsafe { args::required(model, "model")? };
        let out = unsafe { args::output(out, "out")? };
        let c = &m.weights.config;
        *out = AscentModelConfig {
            hist_len: c.hist_len,
            hist_dt_s: c.hist_dt_s,
            fut_len: c.fut_len,
            fut_dt_s: c.fut_dt_s,
            modes: c.modes,
            scene: AscentScene::of(&c.scene),
        };
        Ok(())
    })
}

/// The embedded models' names, NUL-terminated, in the order of `Embedded::ALL`.
const NAMES: [&std::ffi::CStr; 6] = [
    c"h11-k5",
    c"h16-k5",
    c"h40-k20",
    c"kbtp-h11-k5",
    c"kbtp-h16-k5",
    c"kbtp-h40-k20",
];

/// The name of embedded model `index` (0 is `"h11-k5"`, the default), a static string; NULL
/// when `index` is past the last (so a loop from 0 lists them all).
#[no_mangle]
pub extern "C" fn ascent_model_embedded_name(index: usize) -> *const c_char {
    NAMES.get(index).map_or(std::ptr::null(), |n| n.as_ptr())
}

/// Reads a scene file (the JSON `ascent scene` writes and `watch --scene` takes:
/// `{"name", "origin_lat_deg", "origin_lon_deg", "x_bearing_deg", ...}`) into `*out`.
/// `ASCENT_STATUS_IO` or `ASCENT_STATUS_PARSE` naming the file and line.
///
/// # Safety
/// `path` is NULL or NUL-terminated (read up to 4096 bytes); `out` is NULL or points to a
/// writable `AscentScene`.
#[no_mangle]
pub unsafe extern "C" fn ascent_scene_read(
    path: *const c_char,
    out: *mut AscentScene,
) -> AscentStatus {
    guard("ascent_scene_read", || {
        let out = unsafe { args::output(out, "out")? };
        let path = unsafe { args::string(path, "path", ASCENT_MAX_STRING_BYTES)? };
        let s = ascent::data::scene_json::read(std::path::Path::new(path))?;
        *out = AscentScene::of(&s);
        Ok(())
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_names_are_the_embedded_models_in_order() {
        let names: Vec<&str> = NAMES.iter().map(|n| n.to_str().unwrap()).collect();
        let models: Vec<&str> = Embedded::ALL.iter().map(|m| m.name()).collect();
        assert_eq!(names, models);
        assert!(ascent_model_embedded_name(NAMES.len()).is_null());
    }

    #[test]
    fn the_weights_limit_is_the_library_s() {
        assert_eq!(
            ASCENT_MAX_WEIGHTS_BYTES as u64,
            ascent::files::MAX_WEIGHTS_FILE_BYTES
        );
    }
}
