//! Freeing a predictor or a session ends its CPU backend's threads before it returns: a program
//! (or a library unloaded after it) is left with none of them running, and Valgrind sees no
//! thread's memory as lost at exit. Its own test binary, so that no other test's threads count.

use std::ptr::{null, null_mut};

use ascent_capi::error::AscentStatus as S;
use ascent_capi::model::*;
use ascent_capi::predictor::*;
use ascent_capi::session::*;

mod common;

/// This process's threads whose name starts `ascent-cpu` (the pool's and the pair helper).
fn cpu_threads() -> usize {
    std::fs::read_dir("/proc/self/task")
        .unwrap()
        .filter_map(|t| std::fs::read_to_string(t.ok()?.path().join("comm")).ok())
        .filter(|name| name.starts_with("ascent-cpu"))
        .count()
}

/// The count once it is `n` (a new thread names itself once it runs), or after 10 s.
fn settles_at(n: usize) -> usize {
    let until = std::time::Instant::now() + std::time::Duration::from_secs(10);
    while cpu_threads() != n && std::time::Instant::now() < until {
        std::thread::sleep(std::time::Duration::from_millis(5));
    }
    cpu_threads()
}

#[test]
fn freeing_ends_the_cpu_threads() {
    let m = common::model();
    assert_eq!(cpu_threads(), 0);
    let mut p = null_mut();
    let s = unsafe { ascent_predictor_new(m, AscentBackend::Cpu as u32, 3, &mut p) };
    assert_eq!(s, S::Ok, "{}", common::last());
    let hist = [0.3f32; 33 * 40];
    let (mut points, mut probs) = ([0f32; 180 * 40], [0f32; 5 * 40]);
    let s = unsafe {
        ascent_predict(
            p,
            hist.as_ptr(),
            hist.len(),
            40,
            points.as_mut_ptr(),
            points.len(),
            probs.as_mut_ptr(),
            probs.len(),
        )
    };
    assert_eq!(s, S::Ok, "{}", common::last());
    assert_eq!(settles_at(4), 4, "3 workers and the pair's helper");
    unsafe { ascent_predictor_free(p) };
    // No wait: the free has joined them.
    assert_eq!(cpu_threads(), 0, "every thread ended by the free");

    let o = AscentSessionOptions {
        backend: AscentBackend::Cpu as u32,
        threads: 2,
        ..Default::default()
    };
    let mut s = null_mut();
    assert_eq!(
        unsafe { ascent_session_new(m, null(), &o, &mut s) },
        S::Ok,
        "{}",
        common::last()
    );
    assert_eq!(settles_at(3), 3);
    unsafe {
        ascent_session_free(s);
        ascent_model_free(m);
    }
    assert_eq!(cpu_threads(), 0);
}
