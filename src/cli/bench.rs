//! `ascent bench`: end-to-end `predict` latency (upload, forward, readback) per batch size, on the
//! GPU engine, the native CPU backend or the f64 reference, as a table that has the same columns
//! every run, or as JSON.
//! Without `--weights` the weights are random with the default config: the same shapes and cost as
//! the trained model, so the timings hold for it.

use std::path::PathBuf;
use std::time::Duration;

use anyhow::Context;
use ascent::bench::{self, RepPolicy, Summary};
use ascent::gpu::{AdapterChoice, EngineOptions, PathChoice};
use ascent::native::CpuOptions;
use ascent::{Config, Predictor, PredictorOptions, Weights};

/// Seed of the random weights when no `--weights` is given.
const RANDOM_WEIGHTS_SEED: u64 = 0;

#[derive(clap::Args, Debug)]
pub struct Args {
    /// Where the forward pass runs.
    #[arg(long, value_enum, default_value = "auto")]
    backend: super::Backend,
    /// Batch sizes (aircraft per call), comma-separated.
    #[arg(long, value_delimiter = ',', default_value = "1,8,32,256,1024,4096")]
    batch: Vec<usize>,
    /// Print JSON instead of the table.
    #[arg(long)]
    json: bool,
    /// Weights file (safetensors); default: random weights with the default config.
    #[arg(long, conflicts_with = "model")]
    weights: Option<PathBuf>,
    /// An embedded model instead of random weights (h11-k5, h16-k5, h40-k20, kbtp-h11-k5, kbtp-h16-k5,
    /// kbtp-h40-k20).
    #[arg(long, value_name = "NAME")]
    model: Option<ascent::weights::Embedded>,
    /// At least this many timed calls per batch size.
    #[arg(long, default_value_t = 10)]
    reps: usize,
    /// Untimed calls per batch size first.
    #[arg(long, default_value_t = 3)]
    warmup: usize,
    /// At least this many seconds of timed calls per batch size (unless --max-time-s is hit).
    #[arg(long, default_value_t = 1.0)]
    min_time_s: f64,
    /// Stop a batch size after this many seconds once 3 calls are timed.
    #[arg(long, default_value_t = 20.0)]
    max_time_s: f64,
    /// CI mode: batches 1 and 32, 3 calls each after 1 warm-up, no minimum time.
    #[arg(long)]
    quick: bool,
    /// Seed of the simulated input histories.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// CPU backend: worker threads (default: every core).
    #[arg(long)]
    threads: Option<usize>,
    /// CPU backend: instruction set of the attention and layer-norm kernels (for comparisons;
    /// the products always take the best).
    #[arg(long, value_enum, default_value = "best")]
    isa: IsaArg,
    /// CPU backend: aircraft per chunk (default: the engine's).
    #[arg(long)]
    chunk: Option<usize>,
    /// CPU backend: seconds spent measuring the gemm crate's ceiling before the batches (0: skip).
    #[arg(long, default_value_t = 2.0)]
    ceiling_s: f64,
    /// GPU: take the first adapter whose name contains this (see WGPU_BACKEND for the backend).
    #[arg(long)]
    adapter: Option<String>,
    /// GPU: aircraft per workgroup on the fused path.
    #[arg(long)]
    tile: Option<usize>,
    /// GPU: invocations per workgroup (default: the engine's choice for the adapter).
    #[arg(long)]
    workgroup_size: Option<u32>,
    /// GPU: force the staged (one dispatch per op) path.
    #[arg(long)]
    staged: bool,
    /// GPU profiling: run only the first N plan entries (0: an empty dispatch); forecasts are
    /// then meaningless.
    #[arg(long)]
    stages: Option<usize>,
    /// Write the first batch size's inputs and outputs here (safetensors: `history`,
    /// `positions`, `probabilities`), for checking other implementations against ours.
    #[arg(long)]
    dump_io: Option<PathBuf>,
    /// Write the weights used here (the random ones when no --weights), for the peers' script.
    #[arg(long)]
    save_weights: Option<PathBuf>,
    /// Print the roofline of both kernel families at each --batch (docs/GPU.md) from the
    /// planner, without a device, and exit.
    #[arg(long)]
    explain: bool,
    /// --explain: the workgroup memory planned for, in KiB (48: NVIDIA GPUs through Vulkan;
    /// 16: WebGPU's minimum), at most 1024.
    #[arg(long, default_value_t = 48, value_parser = clap::value_parser!(u32).range(1..=1024))]
    explain_workgroup_kib: u32,
}

/// `--isa`.
#[derive(clap::ValueEnum, Clone, Copy, Debug)]
enum IsaArg {
    Best,
    Avx2,
    Portable,
}

impl From<IsaArg> for ascent::native::simd::Isa {
    fn from(a: IsaArg) -> Self {
        use ascent::native::simd::Isa;
        match a {
            IsaArg::Best => Isa::Best,
            IsaArg::Avx2 => Isa::Avx2,
            IsaArg::Portable => Isa::Portable,
        }
    }
}

/// What ran, for the header.
struct Setup {
    adapter: String,
    backend: String,
    detail: String,
    /// CPU backend: GFLOP/s of the GEMM crate on a large square product, same threads.
    ceiling_gflops: Option<f64>,
}

/// Dispatches and submissions of the last call (0 off the GPU).
fn counts(p: &Predictor) -> (u32, u32) {
    match p {
        Predictor::Gpu(e) => (e.stats().dispatches, e.stats().submissions),
        _ => (0, 0),
    }
}

fn open(a: &Args, w: &Weights) -> anyhow::Result<(Predictor, Setup)> {
    let opts = PredictorOptions {
        gpu: EngineOptions {
            adapter: AdapterChoice {
                backends: None,
                name: a.adapter.clone(),
            },
            path: if a.staged {
                PathChoice::Staged
            } else {
                PathChoice::Auto
            },
            tile: a.tile,
            workgroup_size: a.workgroup_size,
            max_stages: a.stages,
            ..EngineOptions::default()
        },
        cpu: CpuOptions {
            threads: a.threads,
            chunk: a.chunk,
            isa: a.isa.into(),
        },
        // `auto` times its candidates on the first batch size benchmarked.
        auto: ascent::predictor::AutoOptions {
            batch: a.batch.first().copied().unwrap_or(32),
            ..Default::default()
        },
    };
    let p = super::runner::open(w, a.backend, &opts)?;
    let setup = match &p {
        Predictor::Gpu(e) => {
            let st = e.stats();
            let plan = e.plan();
            let stages = match a.stages {
                Some(n) => format!(", PROFILING: first {n} plan entries only"),
                None => String::new(),
            };
            Setup {
                adapter: st.adapter.clone(),
                backend: st.backend.clone(),
                detail: format!(
                    "{} kernels{}, {} weights, {} reductions, {}, tile {}, workgroup size {}, {} plan entries ({} heads per attention group, {} aircraft per attention pass, FFN chunk {}, {} activation words){stages}",
                    st.kernels,
                    st.block_rows.map_or(String::new(), |b| format!(" ({}-row blocks)", b.rows())),
                    st.weights,
                    st.reductions,
                    st.path,
                    st.tile,
                    e.workgroup_size(),
                    plan.stages.len(),
                    plan.heads_per_group,
                    plan.attention_aircraft,
                    plan.ffn_chunk,
                    plan.act_words
                ),
                ceiling_gflops: None,
            }
        }
        Predictor::Cpu(e) => {
            let ceiling = (!a.quick && a.ceiling_s > 0.0).then(|| {
                let budget = Duration::from_secs_f64(a.ceiling_s.min(60.0));
                ascent::bench::ceiling::gemm_gflops(CEILING_N, e.threads(), budget)
            });
            Setup {
                adapter: format!("CPU ({})", cpu_model()),
                backend: "cpu (native f32)".into(),
                detail: format!(
                    "{} threads, {:?} attention and layer norm, chunk {} aircraft",
                    e.threads(),
                    e.isa(),
                    e.chunk_for(usize::MAX)
                ),
                ceiling_gflops: ceiling,
            }
        }
        Predictor::Reference(_) => Setup {
            adapter: format!("CPU ({})", cpu_model()),
            backend: "reference (f64)".into(),
            detail: format!(
                "{} threads",
                std::thread::available_parallelism().map_or(1, |n| n.get())
            ),
            ceiling_gflops: None,
        },
    };
    Ok((p, setup))
}

/// The largest batch `ascent bench` times (its inputs and outputs take about 60 MB).
const MAX_BATCH: usize = 65_536;

/// Side of the square product that measures the GEMM ceiling.
const CEILING_N: usize = 1024;

/// The processor's name as /proc/cpuinfo gives it, or `unknown`.
fn cpu_model() -> String {
    std::fs::read_to_string("/proc/cpuinfo")
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with("model name"))
                .and_then(|l| l.split(':').nth(1))
                .map(|v| v.trim().to_string())
        })
        .unwrap_or_else(|| "unknown".into())
}

fn policy(a: &Args) -> RepPolicy {
    if a.quick {
        return RepPolicy {
            warmup: 1,
            min_reps: 3,
            min_time: Duration::ZERO,
            ..RepPolicy::default()
        };
    }
    RepPolicy {
        warmup: a.warmup,
        min_reps: a.reps.max(1),
        min_time: Duration::from_secs_f64(a.min_time_s.max(0.0)),
        max_time: Duration::from_secs_f64(a.max_time_s.max(0.0)),
        ..RepPolicy::default()
    }
}

/// One batch size's result with the engine's counts.
struct Row {
    summary: Summary,
    dispatches: u32,
    submissions: u32,
}

pub fn run(a: Args) -> anyhow::Result<()> {
    let (weights, origin) = match (&a.weights, a.model) {
        (Some(p), _) => (Weights::load(p)?, p.display().to_string()),
        (None, Some(m)) => (
            super::ModelArgs {
                weights: None,
                model: Some(m),
            }
            .load()?,
            format!("embedded {} ({})", m.name(), m.file()),
        ),
        (None, None) => (
            Weights::random(&Config::default(), RANDOM_WEIGHTS_SEED)?,
            format!("RANDOM (default config, seed {RANDOM_WEIGHTS_SEED})"),
        ),
    };
    if let Some(p) = &a.save_weights {
        weights.save(p, &Default::default())?;
    }
    let batches = if a.quick {
        vec![1, 32]
    } else {
        a.batch.clone()
    };
    for &b in &batches {
        anyhow::ensure!(
            b > 0 && b <= MAX_BATCH,
            "batch size {b}: it must be between 1 and {MAX_BATCH} (docs/LIMITS.md)"
        );
    }
    if a.explain {
        return super::explain::print(&weights, &origin, &batches, a.explain_workgroup_kib);
    }
    let (mut runner, setup) = open(&a, &weights)?;
    let pol = policy(&a);
    let flops = bench::flops_per_aircraft(&weights.config);
    let mut rows = Vec::new();
    for (i, &b) in batches.iter().enumerate() {
        let hs = bench::random_tracks(&weights.config, b, a.seed);
        if i == 0 {
            if let Some(p) = &a.dump_io {
                let pred = runner.predict(&hs)?;
                let ran = format!("{} ({})", setup.adapter, setup.backend);
                bench::dump::write(p, &hs, &pred, &ran)
                    .with_context(|| format!("writing the I/O dump {}", p.display()))?;
            }
        }
        let samples = bench::measure(&pol, || runner.predict(&hs).map(|_| ()))?;
        let (dispatches, submissions) = counts(&runner);
        if let Predictor::Cpu(e) = &runner {
            let st = e.stats();
            if st.paired_calls + st.single_core_calls > 0 {
                eprintln!(
                    "B={b}: one-chunk calls so far: {} on two cores ({} with the helper late), {} on one",
                    st.paired_calls, st.late_calls, st.single_core_calls
                );
            }
        }
        let row = Row {
            summary: Summary::new(b, &samples),
            dispatches,
            submissions,
        };
        if !a.json {
            if i == 0 {
                print_header(&setup, &origin, flops);
            }
            print_row(&row, flops);
        }
        rows.push(row);
    }
    if a.json {
        println!(
            "{}",
            serde_json::to_string_pretty(&to_json(&setup, &origin, flops, &rows))?
        );
    }
    Ok(())
}

fn print_header(s: &Setup, origin: &str, flops: u64) {
    println!(
        "adapter: {} | backend: {} | {}",
        s.adapter, s.backend, s.detail
    );
    println!("weights: {origin} | {flops} FLOPs per aircraft | inputs: simulated tracks");
    if let Some(g) = s.ceiling_gflops {
        println!(
            "ceiling: gemm crate, {CEILING_N}³ f32 product on the same threads: {g:.1} GFLOP/s"
        );
    }
    println!("{}", header_line());
}

/// The column names; the same every run, so two runs' tables line up.
fn header_line() -> String {
    format!(
        "{:>6} {:>5} {:>11} {:>11} {:>11} {:>13} {:>10} {:>11} {:>9}",
        "batch",
        "reps",
        "min_ms",
        "median_ms",
        "p90_ms",
        "aircraft/s",
        "dispatches",
        "submissions",
        "GFLOP/s"
    )
}

fn print_row(r: &Row, flops: u64) {
    println!("{}", row_line(r, flops));
}

fn row_line(r: &Row, flops: u64) -> String {
    let s = &r.summary;
    format!(
        "{:>6} {:>5} {:>11.3} {:>11.3} {:>11.3} {:>13.0} {:>10} {:>11} {:>9.2}",
        s.batch,
        s.reps,
        s.min_ms,
        s.median_ms,
        s.p90_ms,
        s.aircraft_per_s(),
        r.dispatches,
        r.submissions,
        s.gflops(flops)
    )
}

fn to_json(s: &Setup, origin: &str, flops: u64, rows: &[Row]) -> serde_json::Value {
    let results: Vec<_> = rows
        .iter()
        .map(|r| {
            let m = &r.summary;
            serde_json::json!({
                "batch": m.batch,
                "reps": m.reps,
                "min_ms": m.min_ms,
                "median_ms": m.median_ms,
                "p90_ms": m.p90_ms,
                "aircraft_per_s": m.aircraft_per_s(),
                "dispatches": r.dispatches,
                "submissions": r.submissions,
                "gflops": m.gflops(flops),
            })
        })
        .collect();
    serde_json::json!({
        "adapter": s.adapter,
        "backend": s.backend,
        "detail": s.detail,
        "ceiling_gflops": s.ceiling_gflops,
        "ceiling_n": CEILING_N,
        "weights": origin,
        "flops_per_aircraft": flops,
        "results": results,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn table_rows_have_a_value_under_every_column() {
        let row = Row {
            summary: Summary::new(32, &[2.0, 3.0, 4.0]),
            dispatches: 1,
            submissions: 1,
        };
        let header = header_line();
        let line = row_line(&row, 10_000_000);
        assert_eq!(
            header.split_whitespace().count(),
            line.split_whitespace().count()
        );
        assert_eq!(
            header.len(),
            line.len(),
            "columns line up:\n{header}\n{line}"
        );
    }
}
