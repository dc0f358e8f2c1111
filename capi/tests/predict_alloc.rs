//! At a steady batch size `ascent_predict` on the CPU backend allocates nothing: a counting
//! global allocator watches the calls after warm-up ones. Its own test binary, so that no
//! other test allocates meanwhile; as in the main crate's `tests/native_alloc.rs`, the packing
//! buffers that the `gemm` crate allocates on every product are not counted.
//!
//! On one thread everything is counted. On two, the calling thread's allocations are (this
//! crate's code runs there): which worker takes which chunk is a race, and a worker's scratch
//! grows the first time it takes a larger chunk than before, a bounded growth that
//! `tests/native_alloc.rs` covers.

use std::alloc::{GlobalAlloc, Layout, System};
use std::ptr::null_mut;
use std::sync::atomic::{AtomicUsize, Ordering};

use ascent_capi::error::AscentStatus as S;
use ascent_capi::model::*;
use ascent_capi::predictor::*;

struct Counting;

static ALLOCATIONS: AtomicUsize = AtomicUsize::new(0);

// SAFETY: forwards to the system allocator; only counts.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        count();
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        count();
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

thread_local! {
    /// Whether this thread's allocations count when only the caller's do.
    static CALLER: std::cell::Cell<bool> = const { std::cell::Cell::new(false) };
}

/// Whether every thread's allocations count (else only the caller's).
static EVERY_THREAD: std::sync::atomic::AtomicBool = std::sync::atomic::AtomicBool::new(true);

fn count() {
    let counted = EVERY_THREAD.load(Ordering::Relaxed) || CALLER.with(|c| c.get());
    if counted && !ascent::native::matmul::in_gemm() {
        ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

#[test]
fn steady_batches_allocate_nothing() {
    let mut m = null_mut();
    assert_eq!(
        unsafe { ascent_model_embedded(c"h11-k5".as_ptr(), &mut m) },
        S::Ok
    );
    CALLER.with(|c| c.set(true));
    for threads in [1, 2] {
        EVERY_THREAD.store(threads == 1, Ordering::SeqCst);
        let mut p = null_mut();
        let s = unsafe { ascent_predictor_new(m, AscentBackend::Cpu as u32, threads, &mut p) };
        assert_eq!(s, S::Ok);
        for batch in [1usize, 7, 300] {
            let hist: Vec<f32> = (0..batch * 33)
                .map(|i| {
                    0.1 * (i / 3 % 11) as f32 + 0.01 * (i % 3) as f32 + 0.001 * (i / 33) as f32
                })
                .collect();
            let mut points = vec![0f32; batch * 180];
            let mut probs = vec![0f32; batch * 5];
            let mut call = || unsafe {
                ascent_predict(
                    p,
                    hist.as_ptr(),
                    hist.len(),
                    batch,
                    points.as_mut_ptr(),
                    points.len(),
                    probs.as_mut_ptr(),
                    probs.len(),
                )
            };
            // Warm-up: the workers' queues grow to what a call needs in the first few.
            for _ in 0..3 {
                assert_eq!(call(), S::Ok);
            }
            let before = ALLOCATIONS.load(Ordering::SeqCst);
            for _ in 0..4 {
                assert_eq!(call(), S::Ok);
            }
            let n = ALLOCATIONS.load(Ordering::SeqCst) - before;
            assert_eq!(
                n, 0,
                "{n} allocations in 4 calls of {batch} aircraft on {threads} threads"
            );
        }
        unsafe { ascent_predictor_free(p) };
    }
    unsafe { ascent_model_free(m) };
}
