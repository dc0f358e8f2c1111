//! Every way a caller can get an argument wrong gives a status and a message that names it,
//! never a crash: NULL pointers, wrong sizes, an unknown model name, bad safetensors bytes and
//! files, values out of range, calls out of order.

use std::ffi::{c_char, CStr};
use std::ptr::{null, null_mut};

use ascent_capi::error::AscentStatus as S;
use ascent_capi::model::*;
use ascent_capi::predictor::*;
use ascent_capi::session::*;

mod common;
use common::{last, model};

/// Asserts `status` and that the last error contains each of `words`.
fn fails(status: S, want: S, words: &[&str]) {
    let msg = last();
    assert_eq!(status, want, "{msg}");
    for w in words {
        assert!(msg.contains(w), "`{w}` not in: {msg}");
    }
}

fn cpu(m: *const AscentModel) -> *mut AscentPredictor {
    let mut p = null_mut();
    let s = unsafe { ascent_predictor_new(m, AscentBackend::Cpu as u32, 1, &mut p) };
    assert_eq!(s, S::Ok, "{}", last());
    p
}

#[test]
fn a_null_pointer_is_named() {
    let mut m = null_mut();
    fails(
        unsafe { ascent_model_embedded(null(), &mut m) },
        S::NullPointer,
        &["ascent_model_embedded", "`name` is NULL"],
    );
    assert!(m.is_null());
    fails(
        unsafe { ascent_model_embedded(c"h11-k5".as_ptr(), null_mut()) },
        S::NullPointer,
        &["`out` is NULL"],
    );
    fails(
        unsafe { ascent_model_load(null(), &mut m) },
        S::NullPointer,
        &["ascent_model_load", "`path`"],
    );
    fails(
        unsafe { ascent_predictor_new(null(), 1, 0, &mut null_mut()) },
        S::NullPointer,
        &["`model` is NULL"],
    );
    let mut out = [0f32; 5 * 12 * 3];
    let mut probs = [0f32; 5];
    fails(
        unsafe {
            ascent_predict(
                null_mut(),
                null(),
                33,
                1,
                out.as_mut_ptr(),
                out.len(),
                probs.as_mut_ptr(),
                5,
            )
        },
        S::NullPointer,
        &["ascent_predict", "`predictor` is NULL"],
    );
    let m = model();
    let p = cpu(m);
    fails(
        unsafe {
            ascent_predict(
                p,
                null(),
                33,
                1,
                out.as_mut_ptr(),
                out.len(),
                probs.as_mut_ptr(),
                5,
            )
        },
        S::NullPointer,
        &["`histories` is NULL"],
    );
    fails(
        unsafe { ascent_model_config(m, null_mut()) },
        S::NullPointer,
        &["ascent_model_config", "`out`"],
    );
    fails(
        unsafe { ascent_session_step(null_mut(), &mut false) },
        S::NullPointer,
        &["ascent_session_step", "`session`"],
    );
    // The free functions take NULL.
    unsafe {
        ascent_predictor_free(p);
        ascent_model_free(m);
        ascent_model_free(null_mut());
        ascent_predictor_free(null_mut());
        ascent_session_free(null_mut());
    }
}

#[test]
fn a_wrong_size_says_what_the_batch_needs_and_writes_nothing() {
    let m = model();
    let p = cpu(m);
    let hist = vec![0.5f32; 2 * 11 * 3];
    let mut points = vec![7f32; 2 * 5 * 12 * 3];
    let mut probs = vec![7f32; 2 * 5];
    let call =
        |hl: usize, b: usize, pl: usize, ql: usize, points: &mut [f32], probs: &mut [f32]| unsafe {
            ascent_predict(
                p,
                hist.as_ptr(),
                hl,
                b,
                points.as_mut_ptr(),
                pl,
                probs.as_mut_ptr(),
                ql,
            )
        };
    fails(
        call(65, 2, 360, 10, &mut points, &mut probs),
        S::Size,
        &["`histories_len` is 65", "needs 66", "11 points"],
    );
    fails(
        call(66, 2, 359, 10, &mut points, &mut probs),
        S::Size,
        &["`points_len` is 359", "needs 360"],
    );
    fails(
        call(66, 2, 360, 5, &mut points, &mut probs),
        S::Size,
        &["`probabilities_len`", "needs 10"],
    );
    fails(
        call(66, ASCENT_MAX_BATCH + 1, 360, 10, &mut points, &mut probs),
        S::Size,
        &["`batch` is 1048577", "at most 1048576"],
    );
    assert!(points.iter().chain(&probs).all(|&v| v == 7.0));
    assert_eq!(call(66, 2, 360, 10, &mut points, &mut probs), S::Ok);
    // A batch of 0 takes NULL buffers and writes nothing.
    let s = unsafe { ascent_predict(p, null(), 0, 0, null_mut(), 0, null_mut(), 0) };
    assert_eq!(s, S::Ok);
    unsafe {
        ascent_predictor_free(p);
        ascent_model_free(m);
    }
}

#[test]
fn overlapping_and_misaligned_buffers_are_refused() {
    let m = model();
    let p = cpu(m);
    let mut buf = vec![0.25f32; 33 + 60 * 3 + 5];
    let base = buf.as_mut_ptr();
    let s = unsafe { ascent_predict(p, base, 33, 1, base.add(32), 180, base.add(33 + 180), 5) };
    fails(s, S::Argument, &["`histories` and `points` overlap"]);
    let bytes = vec![0u32; 64];
    let odd = unsafe { bytes.as_ptr().cast::<u8>().add(1).cast::<f32>() };
    let s = unsafe { ascent_predict(p, odd, 33, 1, base.add(40), 180, base.add(33 + 180), 5) };
    fails(s, S::Argument, &["`histories`", "not aligned"]);
    unsafe {
        ascent_predictor_free(p);
        ascent_model_free(m);
    }
}

#[test]
fn an_unknown_model_name_lists_the_models() {
    let mut m = null_mut();
    fails(
        unsafe { ascent_model_embedded(c"h12-k5".as_ptr(), &mut m) },
        S::UnknownModel,
        &["no embedded model `h12-k5`", "h11-k5", "kbtp-h40-k20"],
    );
    assert!(m.is_null());
    // A name without its NUL within the limit is not read past it.
    let long = [b'a'; ASCENT_MAX_MODEL_NAME_BYTES + 10];
    fails(
        unsafe { ascent_model_embedded(long.as_ptr().cast::<c_char>(), &mut m) },
        S::Argument,
        &["`name` has no NUL within 64 bytes"],
    );
    fails(
        unsafe { ascent_model_embedded(c"h\xffk".as_ptr(), &mut m) },
        S::Argument,
        &["not UTF-8"],
    );
}

#[test]
fn bad_safetensors_bytes_and_files_are_weights_errors() {
    let mut m = null_mut();
    let junk = b"not a safetensors file at all";
    fails(
        unsafe { ascent_model_from_memory(junk.as_ptr(), junk.len(), &mut m) },
        S::Weights,
        &[
            "ascent_model_from_memory",
            "the weights in memory",
            "not a safetensors file",
        ],
    );
    assert!(m.is_null());
    fails(
        unsafe { ascent_model_from_memory(null(), 0, &mut m) },
        S::Weights,
        &["empty"],
    );
    fails(
        unsafe { ascent_model_from_memory(null(), 10, &mut m) },
        S::NullPointer,
        &["`bytes` is NULL"],
    );
    fails(
        unsafe { ascent_model_from_memory(junk.as_ptr(), ASCENT_MAX_WEIGHTS_BYTES + 1, &mut m) },
        S::Size,
        &["at most 536870912"],
    );
    // A safetensors header that is no ASCENT model: no config in its metadata.
    let header = br#"{"x":{"dtype":"F32","shape":[1],"data_offsets":[0,4]}}"#;
    let mut st = (header.len() as u64).to_le_bytes().to_vec();
    st.extend_from_slice(header);
    st.extend_from_slice(&1f32.to_le_bytes());
    fails(
        unsafe { ascent_model_from_memory(st.as_ptr(), st.len(), &mut m) },
        S::Weights,
        &["`ascent.config`", "missing"],
    );
    let dir = std::env::temp_dir().join(format!("ascent-capi-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let bad = dir.join("bad.safetensors");
    std::fs::write(&bad, junk).unwrap();
    let path = std::ffi::CString::new(bad.to_str().unwrap()).unwrap();
    fails(
        unsafe { ascent_model_load(path.as_ptr(), &mut m) },
        S::Weights,
        &["bad.safetensors", "not a safetensors file"],
    );
    let missing = std::ffi::CString::new(dir.join("none.safetensors").to_str().unwrap()).unwrap();
    fails(
        unsafe { ascent_model_load(missing.as_ptr(), &mut m) },
        S::Io,
        &["none.safetensors"],
    );
    std::fs::remove_dir_all(&dir).unwrap();
    // The real file loads, and its config is the embedded model's.
    let file = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../weights/ascent-general-h11-k5.safetensors"
    );
    let file = std::ffi::CString::new(file).unwrap();
    assert_eq!(
        unsafe { ascent_model_load(file.as_ptr(), &mut m) },
        S::Ok,
        "{}",
        last()
    );
    let mut c = AscentModelConfig::default();
    assert_eq!(unsafe { ascent_model_config(m, &mut c) }, S::Ok);
    assert_eq!((c.hist_len, c.fut_len, c.modes), (11, 12, 5));
    assert_eq!((c.hist_dt_s, c.fut_dt_s), (1.0, 10.0));
    unsafe { ascent_model_free(m) };
}

#[test]
fn a_non_finite_history_names_the_aircraft_and_writes_nothing() {
    let m = model();
    let p = cpu(m);
    let mut hist = vec![0.5f32; 3 * 33];
    hist[33 + 7] = f32::NAN;
    let mut points = vec![7f32; 3 * 180];
    let mut probs = vec![7f32; 15];
    let s = unsafe {
        ascent_predict(
            p,
            hist.as_ptr(),
            99,
            3,
            points.as_mut_ptr(),
            540,
            probs.as_mut_ptr(),
            15,
        )
    };
    fails(s, S::Input, &["batch index 1", "not finite"]);
    // Far outside the model's range: the forecast overflows, and is refused rather than NaN.
    let far: Vec<f32> = (0..99).map(|i| 3e37 * (i % 7) as f32).collect();
    let s = unsafe {
        ascent_predict(
            p,
            far.as_ptr(),
            99,
            3,
            points.as_mut_ptr(),
            540,
            probs.as_mut_ptr(),
            15,
        )
    };
    if s != S::Ok {
        fails(s, S::Input, &["not finite"]);
    } else {
        assert!(points.iter().chain(&probs).all(|v| v.is_finite()));
    }
    unsafe {
        ascent_predictor_free(p);
        ascent_model_free(m);
    }
}

#[test]
fn bad_backends_threads_and_options_are_named() {
    let m = model();
    let mut p = null_mut();
    fails(
        unsafe { ascent_predictor_new(m, 9, 0, &mut p) },
        S::Argument,
        &["`backend` is 9", "ASCENT_BACKEND_AUTO"],
    );
    fails(
        unsafe { ascent_predictor_new(m, 1, ASCENT_MAX_THREADS + 1, &mut p) },
        S::Argument,
        &["`threads` is 257"],
    );
    assert!(p.is_null());
    let mut o = AscentSessionOptions {
        every_s: 0.01,
        ..Default::default()
    };
    let mut s = null_mut();
    fails(
        unsafe { ascent_session_new(m, null(), &o, &mut s) },
        S::Config,
        &["`options->every_s` is 0.01 s"],
    );
    o.every_s = 1.0;
    o.warning_within_s = 5.0;
    fails(
        unsafe { ascent_session_new(m, null(), &o, &mut s) },
        S::Config,
        &[
            "`options->warning_within_s` is 5 s",
            "forecast step of 10 s",
        ],
    );
    o.warning_within_s = f64::NAN;
    fails(
        unsafe { ascent_session_new(m, null(), &o, &mut s) },
        S::Argument,
        &["`options->warning_within_s` is NaN"],
    );
    let scene = AscentScene {
        origin_lat_deg: 91.0,
        ..Default::default()
    };
    fails(
        unsafe { ascent_session_new(m, &scene, null(), &mut s) },
        S::Argument,
        &["`scene`", "not a place on Earth"],
    );
    assert!(s.is_null());
    unsafe { ascent_model_free(m) };
}

#[test]
fn session_calls_out_of_order_and_bad_reports_fail_and_the_session_goes_on() {
    let m = model();
    let mut s = null_mut();
    let o = AscentSessionOptions {
        backend: AscentBackend::Cpu as u32,
        ..Default::default()
    };
    assert_eq!(
        unsafe { ascent_session_new(m, null(), &o, &mut s) },
        S::Ok,
        "{}",
        last()
    );
    unsafe { ascent_model_free(m) };
    let mut u = std::mem::MaybeUninit::<AscentUpdate>::uninit();
    fails(
        unsafe { ascent_session_update(s, u.as_mut_ptr()) },
        S::State,
        &["no update has run yet"],
    );
    let mut ran = true;
    assert_eq!(unsafe { ascent_session_step(s, &mut ran) }, S::Ok);
    assert!(!ran, "no report, no update");
    let r = AscentReport {
        address: 0xa0beef,
        fields: ASCENT_REPORT_POSITION | ASCENT_REPORT_ALTITUDE,
        time_s: 1.8e9,
        lat_deg: 40.8,
        lon_deg: -79.95,
        alt_ft: 2500.0,
        ..Default::default()
    };
    let bad = |f: fn(&mut AscentReport), words: &[&str]| {
        let mut b = r;
        f(&mut b);
        fails(
            unsafe { ascent_session_push_report(s, &b) },
            S::Argument,
            words,
        );
    };
    bad(
        |b| b.lat_deg = 95.0,
        &["`report->lat_deg`", "not a place on Earth"],
    );
    bad(|b| b.alt_ft = f64::INFINITY, &["`report->alt_ft` is inf"]);
    bad(|b| b.address = 1 << 25, &["`report->address` is 0x2000000"]);
    bad(|b| b.time_s = -1.0, &["`report->time_s` is -1"]);
    bad(|b| b.fields = 16, &["`report->fields` is 0x10"]);
    bad(
        |b| {
            b.fields = ASCENT_REPORT_CALLSIGN;
            b.callsign = [b'N' as c_char; 9];
        },
        &["`report->callsign` has no NUL"],
    );
    bad(
        |b| {
            b.fields = ASCENT_REPORT_CALLSIGN;
            b.callsign[..3].copy_from_slice(&[b'N' as c_char, b'-' as c_char, 0]);
        },
        &["`report->callsign` `N-`"],
    );
    assert_eq!(unsafe { ascent_session_push_report(s, &r) }, S::Ok);
    let line = "MSG,3,garbage";
    fails(
        unsafe { ascent_session_push_sbs(s, line.as_ptr().cast(), line.len()) },
        S::Parse,
        &["ascent_session_push_sbs", "line 9", "MSG with 3 fields"],
    );
    let long = vec![b'M'; ASCENT_MAX_SBS_LINE_BYTES + 3];
    fails(
        unsafe { ascent_session_push_sbs(s, long.as_ptr().cast(), long.len()) },
        S::Parse,
        &["line 10: longer than 512 bytes"],
    );
    fails(
        unsafe { ascent_session_push_sbs(s, null(), 4) },
        S::NullPointer,
        &["`line` is NULL"],
    );
    let later = AscentReport {
        time_s: 1.8e9 + 5.0,
        ..r
    };
    assert_eq!(unsafe { ascent_session_push_report(s, &later) }, S::Ok);
    let mut updates = 0;
    while common::step(s) {
        updates += 1;
    }
    assert_eq!(updates, 5, "the updates at 1.8e9 to 1.8e9 + 4 s");
    let u = common::update(s);
    assert_eq!((u.messages, u.malformed, u.tracked), (11, 9, 1));
    assert!(!u.ended);
    let mut a = std::mem::MaybeUninit::<AscentAircraft>::uninit();
    fails(
        unsafe { ascent_session_aircraft(s, 0, a.as_mut_ptr()) },
        S::Argument,
        &["`index` is 0; the update has 0 aircraft"],
    );
    assert_eq!(unsafe { ascent_session_finish(s) }, S::Ok);
    fails(
        unsafe { ascent_session_push_report(s, &r) },
        S::State,
        &["ascent_session_finish was called"],
    );
    assert!(common::step(s));
    assert!(common::update(s).ended);
    assert!(!common::step(s), "nothing after the last update");
    unsafe { ascent_session_free(s) };
}

#[test]
fn the_last_error_is_each_thread_s_own() {
    let mut m = null_mut();
    unsafe { ascent_model_embedded(c"nope".as_ptr(), &mut m) };
    let other = std::thread::spawn(|| {
        let before = last();
        unsafe { ascent_model_embedded(null(), &mut null_mut()) };
        (before, last())
    })
    .join()
    .unwrap();
    assert_eq!(other.0, "", "a new thread starts with no error");
    assert!(other.1.contains("`name` is NULL"));
    assert!(last().contains("no embedded model `nope`"), "{}", last());
}

#[test]
fn text_outputs_say_the_length_they_need() {
    let m = model();
    let p = cpu(m);
    let mut needed = 0usize;
    let s = unsafe { ascent_predictor_describe(p, null_mut(), 0, &mut needed) };
    fails(s, S::Size, &["`len` is 0"]);
    assert!(needed > 10);
    let mut buf = vec![0 as c_char; needed + 1];
    let s = unsafe { ascent_predictor_describe(p, buf.as_mut_ptr(), buf.len(), null_mut()) };
    assert_eq!(s, S::Ok);
    let text = unsafe { CStr::from_ptr(buf.as_ptr()) }.to_str().unwrap();
    assert!(text.starts_with("cpu: native f32, 1 threads"), "{text}");
    let mut b = 99u32;
    assert_eq!(unsafe { ascent_predictor_backend(p, &mut b) }, S::Ok);
    assert_eq!(b, AscentBackend::Cpu as u32);
    unsafe {
        ascent_predictor_free(p);
        ascent_model_free(m);
    }
}
