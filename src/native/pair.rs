//! A second core for batches of one chunk (B = 1 is the common latency-critical call): a helper
//! thread that takes the right half of the output columns of every matrix product while the
//! calling thread takes the left half. Each core then streams half of the weights, which at the
//! default model's 2.8 MB means they stay in its L2 cache from call to call instead of coming
//! from L3 each time (BENCHMARKS.md).
//!
//! The products are ~10 µs each at B = 1, so the hand-over must cost far less than a thread
//! wake-up: during a call the helper spins on a sequence number; between calls it parks. The
//! caller publishes a task, does its own half, and spins until the helper is done, so the task
//! (which borrows the caller's buffers) never outlives the call that published it.

use std::cell::UnsafeCell;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::Arc;
use std::thread::JoinHandle;

/// A task for the helper: a borrowed closure with its lifetime erased (see [`Pair::run`]).
type Task = *const (dyn Fn() + Sync);

struct Shared {
    /// Bumped by the caller for each task; the helper runs the task when it sees a new value.
    seq: AtomicU64,
    /// The last `seq` the helper finished.
    done: AtomicU64,
    /// While set, the helper spins for the next task instead of parking.
    active: AtomicBool,
    /// Set by the helper while it is running (not parked).
    awake: AtomicBool,
    stop: AtomicBool,
    /// Set when a task panicked; the caller re-raises it.
    panicked: AtomicBool,
    /// Set when the caller had to yield waiting for the helper: the machine is busy and the
    /// helper lost its core (see [`Pair::take_late`]).
    late: AtomicBool,
    task: UnsafeCell<Option<Task>>,
}

// SAFETY: `task` is written by the caller only while the helper is idle (done == seq) and read by
// the helper only between seeing a new `seq` (Acquire) and publishing `done` (Release).
unsafe impl Sync for Shared {}
unsafe impl Send for Shared {}

/// The helper thread and its mailbox.
pub struct Pair {
    shared: Arc<Shared>,
    thread: Option<JoinHandle<()>>,
}

impl Pair {
    /// Starts the helper (parked until the first call).
    pub fn new() -> std::io::Result<Pair> {
        let shared = Arc::new(Shared {
            seq: AtomicU64::new(0),
            done: AtomicU64::new(0),
            active: AtomicBool::new(false),
            awake: AtomicBool::new(false),
            stop: AtomicBool::new(false),
            panicked: AtomicBool::new(false),
            late: AtomicBool::new(false),
            task: UnsafeCell::new(None),
        });
        let s = shared.clone();
        let thread = std::thread::Builder::new()
            .name("ascent-cpu-pair".into())
            .spawn(move || helper_loop(&s))?;
        Ok(Pair {
            shared,
            thread: Some(thread),
        })
    }

    /// Runs `f` with the helper awake: every [`Pair::run`] inside it is a cheap hand-over.
    /// The wake-up of a parked helper is waited for here, so that only a helper that loses its
    /// core during the call counts as late.
    pub fn session<R>(&self, f: impl FnOnce() -> R) -> R {
        let s = &self.shared;
        s.active.store(true, Ordering::SeqCst);
        if let Some(t) = &self.thread {
            t.thread().unpark();
        }
        let mut spins = 0;
        while !s.awake.load(Ordering::Acquire) {
            spin_or_yield(&mut spins);
        }
        let r = f();
        self.shared.active.store(false, Ordering::SeqCst);
        r
    }

    /// Runs `mine` here and `theirs` on the helper, and returns when both are done.
    pub fn run(&self, mine: impl FnOnce(), theirs: &(dyn Fn() + Sync)) {
        let s = &self.shared;
        let seq = s.seq.load(Ordering::Relaxed) + 1;
        // SAFETY: the helper is idle (the previous run waited for done == seq - 1), so nothing
        // reads the slot. The erased lifetime is sound because this function does not return
        // before the helper has finished with the task (the spin below), and a panic in `mine`
        // is caught and re-raised only after that wait.
        unsafe {
            let erased: Task = std::mem::transmute::<&(dyn Fn() + Sync), Task>(theirs);
            *s.task.get() = Some(erased);
        }
        s.seq.store(seq, Ordering::Release);
        if let Some(t) = &self.thread {
            t.thread().unpark();
        }
        let mine = std::panic::catch_unwind(std::panic::AssertUnwindSafe(mine));
        let mut spins = 0u32;
        while s.done.load(Ordering::Acquire) != seq {
            if spin_or_yield(&mut spins) {
                s.late.store(true, Ordering::Relaxed);
            }
        }
        if let Err(p) = mine {
            std::panic::resume_unwind(p);
        }
        if s.panicked.swap(false, Ordering::SeqCst) {
            panic!("the CPU backend's helper thread panicked in a matrix product");
        }
    }
}

impl Pair {
    /// Whether the helper was ever late since the last call (and clears it). A late helper means
    /// another process holds the second core: the engine then runs alone for a while, since
    /// waiting on a descheduled helper costs more than the second core gains.
    pub fn take_late(&self) -> bool {
        self.shared.late.swap(false, Ordering::Relaxed)
    }
}

impl Drop for Pair {
    fn drop(&mut self) {
        self.shared.stop.store(true, Ordering::SeqCst);
        if let Some(t) = self.thread.take() {
            t.thread().unpark();
            let _ = t.join();
        }
    }
}

/// How long the helper keeps spinning after a session before it parks: back-to-back calls then
/// find it awake (a wake-up from park costs tens of µs in a VM, a B = 1 call about 100 µs).
const LINGER: std::time::Duration = std::time::Duration::from_micros(500);

fn helper_loop(s: &Shared) {
    s.awake.store(true, Ordering::Release);
    let mut seen = 0;
    let mut idle_since: Option<std::time::Instant> = None;
    let mut spins = 0u32;
    loop {
        if s.stop.load(Ordering::SeqCst) {
            return;
        }
        let seq = s.seq.load(Ordering::Acquire);
        if seq != seen {
            // SAFETY: the caller wrote the slot before publishing `seq` (Release/Acquire) and
            // keeps the closure alive until `done` says it finished.
            let task = unsafe { (*s.task.get()).expect("a published task") };
            let ran =
                std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| unsafe { (*task)() }));
            if ran.is_err() {
                s.panicked.store(true, Ordering::SeqCst);
            }
            seen = seq;
            spins = 0;
            s.done.store(seq, Ordering::Release);
        } else if s.active.load(Ordering::Acquire) {
            idle_since = None;
            spin_or_yield(&mut spins);
        } else if idle_since
            .get_or_insert_with(std::time::Instant::now)
            .elapsed()
            < LINGER
        {
            spin_or_yield(&mut spins);
        } else {
            idle_since = None;
            s.awake.store(false, Ordering::Release);
            // A session that started meanwhile has unparked us already (park returns at once).
            if !s.active.load(Ordering::Acquire) {
                std::thread::park();
            }
            s.awake.store(true, Ordering::Release);
        }
    }
}

/// Spins a few microseconds, then yields the core on every further call: when the machine is
/// busy and the other thread of the pair lost its core, waiting for it by spinning alone would
/// cost a whole scheduler time slice (4 ms measured on a loaded machine, BENCHMARKS.md).
/// Returns whether it yielded.
fn spin_or_yield(spins: &mut u32) -> bool {
    const SPINS_BEFORE_YIELD: u32 = 1024;
    if *spins < SPINS_BEFORE_YIELD {
        *spins += 1;
        std::hint::spin_loop();
        false
    } else {
        std::thread::yield_now();
        true
    }
}
