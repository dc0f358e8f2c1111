//! A headless host app that already uses wgpu hands its own device to the engine and consumes the
//! forecasts on the GPU. Run with `cargo run --example host_app`; exits non-zero if a check
//! fails. `tests/gpu_host.rs` runs the same code on lavapipe and llvmpipe.
//!
//! The host opens its instance, adapter and device, builds the engine on that device
//! (`Engine::from_device`), and records into one encoder of its own: the engine's forward pass
//! (`Engine::encode`), a compute pass of its own that sums each aircraft's mode probabilities
//! straight from the engine's output buffer (bound at the documented probabilities offset), a
//! copy of the positions into its own vertex buffer, and the engine's readback copy. It submits
//! once, then checks what it got: every sum is 1, the positions in its vertex buffer equal the
//! forecasts of a separate engine's `predict` and the CPU reference (`ascent::cpu::forward`)
//! within 1e-4 km, and the engine's async readback agrees with both.

use ascent::gpu::{Engine, EngineOptions, OutputView};
use ascent::rng::Rng;
use ascent::{Config, History, Predictions, Weights};

/// The host's own shader: one invocation per aircraft adds up its `K` probabilities.
const SUM_PROBABILITIES: &str = r#"
@group(0) @binding(0) var<storage, read> probabilities: array<f32>;
@group(0) @binding(1) var<storage, read_write> sums: array<f32>;
override K: u32 = 1u;

@compute @workgroup_size(64)
fn sum_modes(@builtin(global_invocation_id) id: vec3<u32>) {
    let a = id.x;
    if (a >= arrayLength(&sums)) {
        return;
    }
    var s = 0.0;
    for (var m = 0u; m < K; m++) {
        s += probabilities[a * K + m];
    }
    sums[a] = s;
}
"#;

/// Aircraft in the example's batch: not a multiple of any tile or workgroup size.
pub const AIRCRAFT: usize = 37;
/// Largest allowed |Σ p - 1| per aircraft.
pub const SUM_TOLERANCE: f32 = 1e-5;
/// Largest allowed position difference, km.
pub const POSITION_TOLERANCE_KM: f64 = 1e-4;

/// Why the example failed.
#[derive(Debug)]
pub enum HostError {
    /// No adapter or device: nothing was checked.
    NoGpu(String),
    /// The engine or wgpu failed.
    Engine(String),
    /// A result was wrong.
    Mismatch(String),
}

impl std::fmt::Display for HostError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            HostError::NoGpu(e) => write!(f, "no GPU to run on: {e}"),
            HostError::Engine(e) => write!(f, "engine error: {e}"),
            HostError::Mismatch(e) => write!(f, "check failed: {e}"),
        }
    }
}

impl From<ascent::Error> for HostError {
    fn from(e: ascent::Error) -> Self {
        HostError::Engine(e.to_string())
    }
}

/// What the checks found.
#[derive(Debug)]
pub struct Report {
    pub adapter: String,
    pub aircraft: usize,
    /// Largest |Σ p - 1| over the aircraft.
    pub worst_sum_error: f32,
    /// Largest position difference from the separate engine, km.
    pub worst_vs_engine_km: f64,
    /// Largest position difference from the CPU reference, km.
    pub worst_vs_cpu_km: f64,
}

/// Realistic tracks: aircraft a few km from the field, 30 to 60 m/s, gently turning and climbing
/// or descending, sampled every `hist_dt_s` with a few metres of noise.
pub fn tracks(config: &Config, n: usize, seed: u64) -> Vec<History> {
    let mut rng = Rng::new(seed);
    (0..n)
        .map(|_| {
            let mut p = [
                (rng.uniform() - 0.5) * 10.0,
                (rng.uniform() - 0.5) * 10.0,
                0.3 + rng.uniform() * 1.2,
            ];
            let mut heading = rng.uniform() * std::f64::consts::TAU;
            let speed = 0.03 + rng.uniform() * 0.03;
            let turn = (rng.uniform() - 0.5) * 0.06;
            let climb = (rng.uniform() - 0.5) * 0.006;
            let dt = config.hist_dt_s;
            let points = (0..config.hist_len)
                .map(|_| {
                    let noisy = [
                        (p[0] + rng.normal() * 0.003) as f32,
                        (p[1] + rng.normal() * 0.003) as f32,
                        (p[2] + rng.normal() * 0.002) as f32,
                    ];
                    p[0] += speed * heading.cos() * dt;
                    p[1] += speed * heading.sin() * dt;
                    p[2] += climb * dt;
                    heading += turn * dt;
                    noisy
                })
                .collect();
            History::new(points)
        })
        .collect()
}

/// The host's device: its own instance and adapter, opened with the adapter's limits so the
/// engine can plan for all of the adapter's workgroup memory, and with those of the engine's
/// optional features the adapter offers (`ascent::gpu::OPTIONAL_FEATURES`: subgroups), so that
/// the engine may use them.
pub fn host_device() -> Result<(wgpu::Device, wgpu::Queue), HostError> {
    let instance =
        wgpu::Instance::new(wgpu::InstanceDescriptor::new_without_display_handle_from_env());
    let adapter = pollster::block_on(instance.request_adapter(&wgpu::RequestAdapterOptions {
        power_preference: wgpu::PowerPreference::HighPerformance,
        force_fallback_adapter: false,
        compatible_surface: None,
        apply_limit_buckets: false,
    }))
    .map_err(|e| HostError::NoGpu(e.to_string()))?;
    pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
        label: Some("host app"),
        required_features: adapter.features() & ascent::gpu::OPTIONAL_FEATURES,
        required_limits: adapter.limits(),
        experimental_features: wgpu::ExperimentalFeatures::default(),
        memory_hints: wgpu::MemoryHints::Performance,
        trace: wgpu::Trace::Off,
    }))
    .map_err(|e| HostError::NoGpu(e.to_string()))
}

/// The host's pipeline that sums probabilities, for `modes` modes per aircraft.
fn sum_pipeline(device: &wgpu::Device, modes: usize) -> wgpu::ComputePipeline {
    let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
        label: Some("host: sum probabilities"),
        source: wgpu::ShaderSource::Wgsl(SUM_PROBABILITIES.into()),
    });
    device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
        label: Some("host: sum probabilities"),
        layout: None,
        module: &module,
        entry_point: Some("sum_modes"),
        compilation_options: wgpu::PipelineCompilationOptions {
            constants: &[("K", modes as f64)],
            zero_initialize_workgroup_memory: true,
        },
        cache: None,
    })
}

fn buffer(
    device: &wgpu::Device,
    label: &str,
    bytes: u64,
    usage: wgpu::BufferUsages,
) -> wgpu::Buffer {
    device.create_buffer(&wgpu::BufferDescriptor {
        label: Some(label),
        size: bytes.max(4),
        usage,
        mapped_at_creation: false,
    })
}

/// The host's own results, read from its own buffers.
struct HostResults {
    sums: Vec<f32>,
    positions: Vec<f32>,
}

/// Records the host's passes after the engine's: the sums from the engine's probabilities, the
/// positions into the host's vertex buffer, and copies of both into the host's staging buffer.
fn record_host_passes(
    device: &wgpu::Device,
    enc: &mut wgpu::CommandEncoder,
    out: &OutputView,
) -> (wgpu::Buffer, u64, u64) {
    use wgpu::BufferUsages as U;
    let l = out.layout;
    let sums_bytes = l.aircraft as u64 * 4;
    let sums = buffer(device, "host: sums", sums_bytes, U::STORAGE | U::COPY_SRC);
    let vertices = buffer(
        device,
        "host: trajectory vertices",
        l.positions_bytes(),
        U::VERTEX | U::COPY_DST | U::COPY_SRC,
    );
    let staging = buffer(
        device,
        "host: staging",
        sums_bytes + l.positions_bytes(),
        U::MAP_READ | U::COPY_DST,
    );
    let pipeline = sum_pipeline(device, l.modes);
    let group = device.create_bind_group(&wgpu::BindGroupDescriptor {
        label: Some("host: sum probabilities"),
        layout: &pipeline.get_bind_group_layout(0),
        entries: &[
            wgpu::BindGroupEntry {
                binding: 0,
                // The probabilities region alone: its offset is aligned for exactly this.
                resource: wgpu::BindingResource::Buffer(wgpu::BufferBinding {
                    buffer: &out.buffer,
                    offset: l.probabilities_offset,
                    size: wgpu::BufferSize::new(l.probabilities_bytes()),
                }),
            },
            wgpu::BindGroupEntry {
                binding: 1,
                resource: sums.as_entire_binding(),
            },
        ],
    });
    {
        let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor {
            label: Some("host: sum probabilities"),
            timestamp_writes: None,
        });
        pass.set_pipeline(&pipeline);
        pass.set_bind_group(0, &group, &[]);
        pass.dispatch_workgroups((l.aircraft as u32).div_ceil(64), 1, 1);
    }
    enc.copy_buffer_to_buffer(&out.buffer, 0, &vertices, 0, l.positions_bytes());
    enc.copy_buffer_to_buffer(&sums, 0, &staging, 0, sums_bytes);
    enc.copy_buffer_to_buffer(&vertices, 0, &staging, sums_bytes, l.positions_bytes());
    (staging, sums_bytes, l.positions_bytes())
}

fn read_host(
    device: &wgpu::Device,
    staging: &wgpu::Buffer,
    sums_bytes: u64,
) -> Result<HostResults, HostError> {
    let slice = staging.slice(..);
    let (tx, rx) = std::sync::mpsc::channel();
    slice.map_async(wgpu::MapMode::Read, move |r| {
        let _ = tx.send(r);
    });
    device
        .poll(wgpu::PollType::wait_indefinitely())
        .map_err(|e| HostError::Engine(e.to_string()))?;
    rx.recv()
        .map_err(|e| HostError::Engine(e.to_string()))?
        .map_err(|e| HostError::Engine(e.to_string()))?;
    let view = slice
        .get_mapped_range()
        .map_err(|e| HostError::Engine(e.to_string()))?;
    let words: &[f32] = bytemuck::cast_slice(&view);
    let split = (sums_bytes / 4) as usize;
    let r = HostResults {
        sums: words[..split].to_vec(),
        positions: words[split..].to_vec(),
    };
    drop(view);
    staging.unmap();
    Ok(r)
}

/// Largest |a - b| over positions, as f64; NaN counts as infinitely far.
fn worst_km(got: &[f32], want: &Predictions) -> f64 {
    let want: Vec<f32> = want.positions.iter().flatten().copied().collect();
    if got.len() != want.len() {
        return f64::INFINITY;
    }
    got.iter()
        .zip(&want)
        .map(|(&a, &b)| {
            let d = (a as f64 - b as f64).abs();
            if d.is_nan() {
                f64::INFINITY
            } else {
                d
            }
        })
        .fold(0.0, f64::max)
}

/// The whole example: builds, encodes, submits once, checks.
pub fn run(weights: &Weights) -> Result<Report, HostError> {
    let (device, queue) = host_device()?;
    let opts = EngineOptions {
        // NaN in the output before every pass: a result the pass failed to write fails a check.
        poison_outputs: true,
        ..EngineOptions::default()
    };
    let mut engine = Engine::from_device(device.clone(), queue.clone(), weights, &opts)?;
    let histories = tracks(&weights.config, AIRCRAFT, 2026);

    let mut enc = device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
        label: Some("host frame"),
    });
    let out = engine.encode(&mut enc, &histories)?;
    let (staging, sums_bytes, _) = record_host_passes(&device, &mut enc, &out);
    engine.encode_readback(&mut enc, &out);
    queue.submit([enc.finish()]);

    let host = read_host(&device, &staging, sums_bytes)?;
    let async_read = engine.read_output(&out);
    device
        .poll(wgpu::PollType::wait_indefinitely())
        .map_err(|e| HostError::Engine(e.to_string()))?;
    let read = pollster::block_on(async_read)?;

    let worst_sum_error = host
        .sums
        .iter()
        .map(|s| {
            if s.is_nan() {
                f32::INFINITY
            } else {
                (s - 1.0).abs()
            }
        })
        .fold(0.0, f32::max);
    if host.sums.len() != AIRCRAFT || worst_sum_error > SUM_TOLERANCE {
        return Err(HostError::Mismatch(format!(
            "the host's sums of each aircraft's probabilities are off by up to {worst_sum_error} (tolerance {SUM_TOLERANCE}): {:?}",
            host.sums
        )));
    }
    let mut separate = Engine::new(weights, &EngineOptions::default())?;
    let reference_gpu = separate.predict(&histories)?;
    let reference_cpu = ascent::cpu::forward(weights, &histories)?;
    let worst_vs_engine_km = worst_km(&host.positions, &reference_gpu);
    let worst_vs_cpu_km = worst_km(&host.positions, &reference_cpu);
    for (what, worst) in [
        ("a separate engine's predict", worst_vs_engine_km),
        ("the CPU reference", worst_vs_cpu_km),
    ] {
        if worst > POSITION_TOLERANCE_KM {
            return Err(HostError::Mismatch(format!(
                "the positions in the host's vertex buffer differ from {what} by up to {worst} km (tolerance {POSITION_TOLERANCE_KM})"
            )));
        }
    }
    let read_positions: Vec<f32> = read.positions.iter().flatten().copied().collect();
    if read_positions != host.positions || read.probabilities.len() != AIRCRAFT * read.modes {
        return Err(HostError::Mismatch(
            "the engine's async readback differs from what the host read from its own buffers"
                .into(),
        ));
    }
    Ok(Report {
        adapter: engine.adapter_info().name.clone(),
        aircraft: AIRCRAFT,
        worst_sum_error,
        worst_vs_engine_km,
        worst_vs_cpu_km,
    })
}

/// Random weights of the default shape: the checks compare engines, so any weights will do.
pub fn example_weights() -> Weights {
    Weights::random(&Config::default(), 7).expect("random weights of the default config")
}

#[allow(dead_code)] // tests/gpu_host.rs includes this file for `run` and never calls `main`
fn main() {
    match run(&example_weights()) {
        Ok(r) => println!(
            "ok: {} aircraft on {}; |Σp - 1| ≤ {:.2e}; positions within {:.2e} km of a separate engine and {:.2e} km of the CPU reference",
            r.aircraft, r.adapter, r.worst_sum_error, r.worst_vs_engine_km, r.worst_vs_cpu_km
        ),
        Err(e) => {
            eprintln!("host_app: {e}");
            std::process::exit(1);
        }
    }
}
