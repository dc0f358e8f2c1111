//! At a steady batch size the native CPU backend allocates nothing per call: a counting global
//! allocator watches `predict_into` after warm-up calls, for a one-chunk batch (the two-core
//! pair), a few chunks and many chunks. Its own test binary, so no other test allocates meanwhile.
//! The one exception is inside the `gemm` crate, which allocates its packing buffers on every
//! product (BENCHMARKS.md: well under 1 % of the time); those are not counted.

use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};

use ascent::native::{CpuEngine, CpuOptions};
use ascent::{Config, Predictions, Weights};

struct Counting;

static ALLOCATIONS: AtomicUsize = AtomicUsize::new(0);

// SAFETY: forwards to the system allocator; only counts.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        count();
        System.alloc(layout)
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        System.dealloc(ptr, layout)
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        count();
        System.realloc(ptr, layout, new_size)
    }
}

/// Counts an allocation unless the `gemm` crate makes it (its packing buffers, every call).
fn count() {
    if !ascent::native::matmul::in_gemm() {
        ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

#[test]
fn steady_batches_allocate_nothing() {
    let cfg = Config::default();
    let w = Weights::random(&cfg, 3).unwrap();
    for threads in [1, 2, 3] {
        let opts = CpuOptions {
            threads: Some(threads),
            ..Default::default()
        };
        let mut e = CpuEngine::new(&w, &opts).unwrap();
        for batch in [1, 3, 40, 333] {
            let hs = ascent::bench::random_tracks(&cfg, batch, 9);
            let mut out = Predictions::empty(&cfg);
            for _ in 0..3 {
                e.predict_into(&hs, &mut out).unwrap();
            }
            let before = ALLOCATIONS.load(Ordering::SeqCst);
            for _ in 0..5 {
                e.predict_into(&hs, &mut out).unwrap();
            }
            let n = ALLOCATIONS.load(Ordering::SeqCst) - before;
            assert_eq!(
                n, 0,
                "{threads} threads, B={batch}: {n} allocations in 5 steady calls"
            );
        }
    }
}
