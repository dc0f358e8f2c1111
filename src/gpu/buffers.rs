//! The engine's buffers: the plan as the uniform array the shaders read, the per-call buffers
//! that grow with the batch, and the bind group of the binding convention over any set of them
//! (one function for the engine and the op-test harness).

use super::context::Context;
use super::pipeline::{MAX_STAGES, PARAMS_SIZE};
use super::stage::Stage;
use crate::error::{Error, Result};

/// The plan as the fixed-size uniform array of `shaders/common.wgsl`.
pub(crate) fn plan_bytes(stages: &[Stage]) -> Result<Vec<u8>> {
    if stages.len() > MAX_STAGES {
        return Err(Error::Gpu(format!(
            "the plan has {} entries, the engine holds at most {MAX_STAGES}",
            stages.len()
        )));
    }
    let mut all = vec![Stage::default(); MAX_STAGES];
    all[..stages.len()].copy_from_slice(stages);
    Ok(bytemuck::cast_slice(&all).to_vec())
}

/// The buffers of group 0, by binding (`shaders/common.wgsl`).
pub(crate) struct Bound<'a> {
    pub history: &'a wgpu::Buffer,
    pub weights: &'a wgpu::Buffer,
    pub plan: &'a wgpu::Buffer,
    /// Bound `PARAMS_SIZE` bytes at a time, at the dynamic offset of each dispatch.
    pub params: &'a wgpu::Buffer,
    pub out: &'a wgpu::Buffer,
    pub taps: &'a wgpu::Buffer,
    /// The staged path's activation memory.
    pub scratch: Option<&'a wgpu::Buffer>,
}

fn whole(binding: u32, b: &wgpu::Buffer) -> wgpu::BindGroupEntry<'_> {
    wgpu::BindGroupEntry {
        binding,
        resource: b.as_entire_binding(),
    }
}

/// The bind group of `b` for `layout`.
pub(crate) fn bind_group(
    ctx: &Context,
    layout: &wgpu::BindGroupLayout,
    label: &str,
    b: &Bound,
) -> Result<wgpu::BindGroup> {
    let mut entries = vec![
        whole(0, b.history),
        whole(1, b.weights),
        whole(2, b.plan),
        wgpu::BindGroupEntry {
            binding: 3,
            resource: wgpu::BindingResource::Buffer(wgpu::BufferBinding {
                buffer: b.params,
                offset: 0,
                size: wgpu::BufferSize::new(PARAMS_SIZE),
            }),
        },
        whole(4, b.out),
        whole(5, b.taps),
    ];
    if let Some(s) = b.scratch {
        entries.push(whole(6, s));
    }
    ctx.checked(&format!("creating the bind group `{label}`"), || {
        ctx.device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some(label),
            layout,
            entries: &entries,
        })
    })
}

/// A buffer of `words` f32 (at least 4, as wgpu wants no empty bindings).
pub(crate) fn words_buffer(
    dev: &wgpu::Device,
    label: &str,
    words: usize,
    usage: wgpu::BufferUsages,
) -> wgpu::Buffer {
    dev.create_buffer(&wgpu::BufferDescriptor {
        label: Some(label),
        size: words.max(4) as u64 * 4,
        usage,
        mapped_at_creation: false,
    })
}

/// A buffer holding `bytes`.
pub(crate) fn init_buffer(
    dev: &wgpu::Device,
    label: &str,
    bytes: &[u8],
    usage: wgpu::BufferUsages,
) -> wgpu::Buffer {
    use wgpu::util::DeviceExt;
    dev.create_buffer_init(&wgpu::util::BufferInitDescriptor {
        label: Some(label),
        contents: bytes,
        usage,
    })
}

/// Words of each per-call buffer for a capacity of aircraft.
pub(crate) struct IoSizes {
    pub capacity: usize,
    pub history_words: usize,
    /// Positions, the alignment gap, probabilities.
    pub out_words: usize,
    pub tap_words: usize,
    /// The staged path's activation memory, none on the fused path.
    pub scratch_words: Option<usize>,
}

/// The per-call buffers, sized for `capacity` aircraft and reused by every smaller batch.
pub(crate) struct Io {
    pub capacity: usize,
    pub history: wgpu::Buffer,
    /// What a host may bind or draw from: see [`OutputView`](super::OutputView).
    pub out: wgpu::Buffer,
    pub readback: wgpu::Buffer,
    pub taps: wgpu::Buffer,
    // Read only by the blocking predict (native).
    #[cfg_attr(target_arch = "wasm32", allow(dead_code))]
    pub taps_readback: wgpu::Buffer,
    pub scratch: Option<wgpu::Buffer>,
}

impl Io {
    pub(crate) fn new(ctx: &Context, s: &IoSizes) -> Result<Io> {
        use wgpu::BufferUsages as U;
        let dev = &ctx.device;
        ctx.checked("allocating the per-call buffers", || Io {
            capacity: s.capacity,
            history: words_buffer(dev, "histories", s.history_words, U::STORAGE | U::COPY_DST),
            out: words_buffer(
                dev,
                "trajectories and probabilities",
                s.out_words,
                U::STORAGE | U::VERTEX | U::COPY_SRC | U::COPY_DST,
            ),
            readback: words_buffer(dev, "readback", s.out_words, U::MAP_READ | U::COPY_DST),
            taps: words_buffer(
                dev,
                "taps",
                s.tap_words,
                U::STORAGE | U::COPY_SRC | U::COPY_DST,
            ),
            taps_readback: words_buffer(
                dev,
                "taps readback",
                s.tap_words,
                U::MAP_READ | U::COPY_DST,
            ),
            scratch: s
                .scratch_words
                .map(|w| words_buffer(dev, "activations (staged path)", w, U::STORAGE)),
        })
    }
}
