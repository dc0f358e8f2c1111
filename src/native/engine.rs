//! [`CpuEngine`]: the native f32 backend. Built once from weights (repacked for the kernels, a
//! thread pool, one scratch per worker); `predict` splits the batch into chunks of aircraft and
//! runs each chunk's whole forward pass on one worker.

use std::sync::Mutex;
use std::time::{Duration, Instant};

use super::forward::{forward_chunk, Scratch};
use super::matmul::Team;
use super::packed::Packed;
use super::pair::Pair;
use super::simd::Isa;
use crate::error::{Error, Result};
use crate::forecast::{validate_histories, History, Predictions};
use crate::weights::Weights;

/// Aircraft per chunk unless told otherwise (measured: BENCHMARKS.md). Large enough that the
/// products see hundreds of rows, small enough that a chunk's activations stay in a core's cache.
pub const DEFAULT_CHUNK: usize = 32;
/// How long one-chunk batches run on one core once the pair's helper was late too often.
pub const PAIR_PAUSE: Duration = Duration::from_secs(1);
/// The share of late helpers (moving average) above which the pair pauses.
pub const MAX_LATE_RATE: f32 = 0.25;
/// A small batch is cut into this many chunks, so that up to this many cores share it...
pub const MIN_CHUNKS: usize = 8;
/// ...but no chunk is cut below this many aircraft (unless asked for): below it each product
/// streams all the weights for too few rows.
pub const MIN_CHUNK_AIRCRAFT: usize = 4;
/// The most worker threads [`CpuOptions::threads`] accepts.
pub const MAX_THREADS: usize = 256;
/// The largest chunk [`CpuOptions::chunk`] accepts.
pub const MAX_CHUNK: usize = 4096;

/// Counts of how the calls whose batch is one chunk ran (see [`crate::native::pair`]).
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct CpuStats {
    /// Split over two cores.
    pub paired_calls: u64,
    /// Of those, calls where the helper was late (the second core was busy elsewhere).
    pub late_calls: u64,
    /// On the calling thread alone (one thread, or the pair paused after a late call).
    pub single_core_calls: u64,
}

/// Options of [`CpuEngine::new`].
#[derive(Clone, Debug)]
pub struct CpuOptions {
    /// Worker threads (`None`: the available cores). 1 runs everything on the calling thread.
    pub threads: Option<usize>,
    /// Instruction set of the attention and layer-norm kernels (default: the best this processor
    /// has; the others are for tests and benchmarks).
    pub isa: Isa,
    /// Aircraft per chunk (`None`: [`DEFAULT_CHUNK`]). A batch of fewer than
    /// [`MIN_CHUNKS`] chunks is cut into [`MIN_CHUNKS`] smaller ones (see [`CpuEngine::chunk_for`]).
    pub chunk: Option<usize>,
}

impl Default for CpuOptions {
    fn default() -> Self {
        CpuOptions {
            threads: None,
            isa: Isa::Best,
            chunk: None,
        }
    }
}

/// The native CPU backend: the whole forward pass of every aircraft of a call as batched f32
/// matrix products, over all cores. Same inputs and outputs as [`crate::gpu::Engine`].
///
/// ```
/// use ascent::{native::{CpuEngine, CpuOptions}, Config, History, Weights};
/// let w = Weights::random(&Config::default(), 0).unwrap();
/// let mut engine = CpuEngine::new(&w, &CpuOptions::default()).unwrap();
/// let h = History::new((0..11).map(|i| [0.1 * i as f32, 0.02 * i as f32, 0.5]).collect());
/// let out = engine.predict(&[h]).unwrap();
/// assert_eq!(out.len(), 1);
/// ```
pub struct CpuEngine {
    packed: Packed,
    threads: usize,
    isa: Isa,
    chunk: usize,
    pool: Option<rayon::ThreadPool>,
    /// The second core of a one-chunk batch (threads ≥ 2).
    pair: Option<Pair>,
    /// The pair is not used before this time: its helper was late too often (the second core
    /// is busy with other work).
    pair_paused_until: Option<Instant>,
    /// Moving average of how often the helper was late (weight 1/16 per call).
    late_rate: f32,
    stats: CpuStats,
    /// One per pool worker, and the last for the calling thread.
    scratch: Vec<Mutex<Scratch>>,
    /// The pool's threads, joined when the engine is dropped: a program (or a C library
    /// unloaded after it) is left with none of them running.
    workers: Vec<std::thread::JoinHandle<()>>,
}

impl CpuEngine {
    /// Repacks the weights and starts the workers.
    pub fn new(weights: &Weights, opts: &CpuOptions) -> Result<CpuEngine> {
        let threads = match opts.threads {
            Some(0) => return Err(Error::Config("--threads must be at least 1".into())),
            Some(n) if n > MAX_THREADS => {
                return Err(Error::Config(format!(
                    "{n} threads asked for, at most {MAX_THREADS} are supported"
                )))
            }
            Some(n) => n,
            None => std::thread::available_parallelism().map_or(1, |n| n.get().min(MAX_THREADS)),
        };
        let chunk = opts.chunk.unwrap_or(DEFAULT_CHUNK);
        if chunk == 0 || chunk > MAX_CHUNK {
            return Err(Error::Config(format!(
                "chunk of {chunk} aircraft: it must be between 1 and {MAX_CHUNK}"
            )));
        }
        let mut workers = Vec::new();
        let pool = if threads > 1 {
            Some(
                rayon::ThreadPoolBuilder::new()
                    .num_threads(threads)
                    .thread_name(|i| format!("ascent-cpu-{i}"))
                    .spawn_handler(|t| {
                        let mut b = std::thread::Builder::new();
                        if let Some(name) = t.name() {
                            b = b.name(name.to_string());
                        }
                        if let Some(size) = t.stack_size() {
                            b = b.stack_size(size);
                        }
                        workers.push(b.spawn(|| t.run())?);
                        Ok(())
                    })
                    .build()
                    .map_err(|e| {
                        Error::Config(format!("cannot start {threads} CPU workers: {e}"))
                    })?,
            )
        } else {
            None
        };
        let pair = if threads > 1 {
            Some(
                Pair::new()
                    .map_err(|e| Error::Config(format!("cannot start a CPU helper thread: {e}")))?,
            )
        } else {
            None
        };
        Ok(CpuEngine {
            packed: Packed::new(weights),
            isa: opts.isa,
            pair,
            pair_paused_until: None,
            late_rate: 0.0,
            stats: CpuStats::default(),
            threads,
            chunk,
            pool,
            scratch: (0..=threads)
                .map(|_| Mutex::new(Scratch::default()))
                .collect(),
            workers,
        })
    }

    /// How the one-chunk calls ran so far.
    pub fn stats(&self) -> &CpuStats {
        &self.stats
    }

    /// The instruction set the attention and layer-norm kernels run here.
    pub fn isa(&self) -> super::simd::Resolved {
        self.isa.resolve()
    }

    /// Worker threads.
    pub fn threads(&self) -> usize {
        self.threads
    }

    /// The chunk size for `batch` aircraft: the configured chunk, cut so that a small batch still
    /// makes [`MIN_CHUNKS`] chunks of at least [`MIN_CHUNK_AIRCRAFT`]. It depends on the batch and the option only, never on the
    /// thread count, so the results do not either: the same chunks run the same products
    /// whichever worker takes them (`tests/native.rs` checks this bit for bit).
    pub fn chunk_for(&self, batch: usize) -> usize {
        self.chunk
            .min(batch.div_ceil(MIN_CHUNKS).max(MIN_CHUNK_AIRCRAFT))
            .max(1)
    }

    /// Forecasts for a batch (see [`CpuEngine::predict_into`]).
    pub fn predict(&mut self, histories: &[History]) -> Result<Predictions> {
        let mut out = Predictions::empty(&self.packed.config);
        self.predict_into(histories, &mut out)?;
        Ok(out)
    }

    /// Forecasts for a batch into `out`, reusing its storage: at a steady batch size a call
    /// allocates nothing. Histories are validated first; an invalid one is an error naming its
    /// index.
    pub fn predict_into(&mut self, histories: &[History], out: &mut Predictions) -> Result<()> {
        let c = &self.packed.config;
        validate_histories(c, histories)?;
        let (k, tf) = (c.modes, c.fut_len);
        *out = Predictions {
            positions: std::mem::take(&mut out.positions),
            probabilities: std::mem::take(&mut out.probabilities),
            ..Predictions::empty(c)
        };
        out.positions.resize(histories.len() * k * tf, [0.0; 3]);
        out.probabilities.resize(histories.len() * k, 0.0);
        if histories.is_empty() {
            return Ok(());
        }
        let chunk = self.chunk_for(histories.len());
        let packed = &self.packed;
        let scratch = &self.scratch;
        let caller = self.threads;
        let isa = self.isa;
        let jobs = histories
            .chunks(chunk)
            .zip(out.positions.chunks_mut(chunk * k * tf))
            .zip(out.probabilities.chunks_mut(chunk * k));
        let run = |((hs, pos), prob): Job| {
            let slot = rayon::current_thread_index().map_or(caller, |i| i.min(caller));
            let mut s = scratch[slot].lock().unwrap_or_else(|p| p.into_inner());
            forward_chunk(packed, hs, pos, prob, &mut s, Team::Alone, isa);
        };
        match &self.pool {
            // The pool's workers each take the next chunk until none is left.
            Some(pool) if histories.len() > chunk => {
                let queue = Mutex::new(jobs);
                let take = || loop {
                    let job = queue.lock().unwrap_or_else(|p| p.into_inner()).next();
                    match job {
                        Some(j) => run(j),
                        None => break,
                    }
                };
                // A tree of joins rather than spawns: joins live on the stack, spawns allocate.
                pool.install(|| fan_out(pool.current_num_threads(), &take));
            }
            // One chunk: the caller runs it with the pair's helper taking half of each product,
            // unless the helper was late recently.
            _ => {
                let now = Instant::now();
                let paused = self.pair_paused_until.is_some_and(|t| now < t);
                match &self.pair {
                    Some(pair) if !paused => {
                        pair.session(|| {
                            for ((hs, pos), prob) in jobs {
                                let mut s =
                                    scratch[caller].lock().unwrap_or_else(|p| p.into_inner());
                                forward_chunk(packed, hs, pos, prob, &mut s, Team::Pair(pair), isa);
                            }
                        });
                        // A late helper now and then (1-2 % of calls on a quiet VM) costs less than
                        // the pair gains; one late in four means the second core is taken.
                        let late = pair.take_late();
                        self.late_rate += (late as u8 as f32 - self.late_rate) / 16.0;
                        if self.late_rate > MAX_LATE_RATE {
                            self.pair_paused_until = Some(now + PAIR_PAUSE);
                            self.late_rate = 0.0;
                        }
                        self.stats.paired_calls += 1;
                        self.stats.late_calls += late as u64;
                    }
                    _ => {
                        jobs.for_each(run);
                        self.stats.single_core_calls += 1;
                    }
                }
            }
        }
        Ok(())
    }
}

impl Drop for CpuEngine {
    /// Ends the pool and waits for its threads to exit (they are idle between calls).
    fn drop(&mut self) {
        drop(self.pool.take());
        for w in self.workers.drain(..) {
            let _ = w.join();
        }
    }
}

/// Runs `work` on `n` workers of the current pool through nested joins.
fn fan_out(n: usize, work: &(dyn Fn() + Sync)) {
    if n <= 1 {
        work();
    } else {
        let half = n / 2;
        rayon::join(|| fan_out(half, work), || fan_out(n - half, work));
    }
}

/// One chunk's histories and its slices of the output.
type Job<'a> = ((&'a [History], &'a mut [[f32; 3]]), &'a mut [f32]);
