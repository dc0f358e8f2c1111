//! The roofline of a plan, without a device (docs/GPU.md): for every plan entry the work its
//! kernel does per call at a batch size, counted from the entry's own arguments and the kernel
//! family's loop shape, and the time bound that work sets on a GPU described by [`Gpu`].
//! `ascent bench --explain` prints these numbers, so the document is regenerated from the code
//! that plans the dispatch rather than kept by hand.
//!
//! What is counted, per workgroup, then times the workgroups of the call:
//! - `flops`: 2 per multiply-add the kernel executes (padding rows and columns included, since
//!   the hardware does them), plus a few per element for the elementwise ops (stated below);
//! - `global_bytes`: the bytes the kernel's loads move from global memory into the SM (weights,
//!   bias, histories), repeats within a workgroup included, in whole 32-byte sectors: what the
//!   L1 caches must serve. The CPU family's weight loads are uncoalesced (each invocation reads
//!   its own weight row, so a warp's 16-byte reads touch 32 different sectors: twice the bytes
//!   used); the GPU family's are coalesced (a warp reads 512 consecutive bytes);
//! - `l2_bytes`: the distinct global bytes each workgroup reads (its repeats served by L1,
//!   since the row blocks that repeat a weight read run at the same time in one workgroup):
//!   what the L2 must serve;
//! - `dram_bytes`: the distinct bytes of the whole call (every weight once, as all workgroups
//!   share the weights through an L2 that holds them, plus the histories in and forecasts out);
//! - `smem_bytes`: workgroup-memory bytes read and written by single invocations, and
//!   `smem_broadcast_bytes`: bytes read by a whole warp from one address (both families'
//!   activation reads in the linears), which the hardware serves once per warp.
//!
//! The L1 and the shared memory are one SRAM per SM on NVIDIA GPUs, so their bytes share one
//! bound: (global_bytes + smem_bytes + smem_broadcast_bytes / 32) / shared-memory bandwidth.

use super::kernels::Kernels;
use super::packed::{PackedWeights, WeightFormat};
use super::plan::Plan;
use super::stage::{
    AttentionArgs, IntegrateArgs, LayerNormArgs, LinearArgs, MaxPoolArgs, ModesArgs, NormalizeArgs,
    Op, SoftmaxArgs, Stage, LINEAR_ACCUMULATE, NONE,
};
use crate::config::Config;

/// A GPU's figures for the bounds. Each is named with its source in [`Gpu::source`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Gpu {
    pub name: &'static str,
    /// Multiprocessors (SMs): a call of fewer workgroups uses that many.
    pub sms: u32,
    /// FP32 FLOP/s (non-tensor), whole chip.
    pub fp32_flops: f64,
    /// DRAM bytes/s.
    pub dram_bytes_s: f64,
    /// L2 bytes/s to the SMs.
    pub l2_bytes_s: f64,
    /// Workgroup (shared) memory bytes/s, whole chip.
    pub smem_bytes_s: f64,
    pub source: &'static str,
}

/// NVIDIA H100 SXM5.
pub const H100: Gpu = Gpu {
    name: "NVIDIA H100 SXM5",
    sms: 132,
    fp32_flops: 67e12,
    dram_bytes_s: 3.35e12,
    l2_bytes_s: 7e12,
    smem_bytes_s: 33.4e12,
    source: "NVIDIA H100 datasheet (FP32 67 TFLOP/s, HBM3 3.35 TB/s, 132 SMs); shared memory \
             128 B/clock/SM x 132 SMs x 1.98 GHz boost = 33.4 TB/s (derived); L2 about 7 TB/s \
             (a published estimate, not a datasheet figure)",
};

/// A typical laptop GPU: NVIDIA GeForce RTX 4060 Laptop.
pub const LAPTOP: Gpu = Gpu {
    name: "NVIDIA RTX 4060 Laptop",
    sms: 24,
    fp32_flops: 14.6e12,
    dram_bytes_s: 256e9,
    l2_bytes_s: 1.5e12,
    smem_bytes_s: 7.3e12,
    source: "NVIDIA's specifications (3,072 FP32 lanes at up to 2.37 GHz: 14.6 TFLOP/s; 128-bit \
             GDDR6 at 16 Gbps: 256 GB/s; 24 SMs); shared memory 128 B/clock/SM x 24 x 2.37 GHz = \
             7.3 TB/s (derived); L2 1.5 TB/s (an assumption, about 6x its DRAM)",
};

/// The work of one kernel (a plan entry, or a group of them) in one call.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Cost {
    pub flops: f64,
    pub global_bytes: f64,
    pub l2_bytes: f64,
    pub dram_bytes: f64,
    pub smem_bytes: f64,
    pub smem_broadcast_bytes: f64,
}

impl std::ops::AddAssign for Cost {
    fn add_assign(&mut self, o: Cost) {
        self.flops += o.flops;
        self.global_bytes += o.global_bytes;
        self.l2_bytes += o.l2_bytes;
        self.dram_bytes += o.dram_bytes;
        self.smem_bytes += o.smem_bytes;
        self.smem_broadcast_bytes += o.smem_broadcast_bytes;
    }
}

/// Lanes of a warp: a broadcast read serves this many at once.
const WARP: f64 = 32.0;

/// What bounds a kernel on a [`Gpu`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Limiter {
    Compute,
    Dram,
    L2,
    WorkgroupMemory,
}

impl std::fmt::Display for Limiter {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Limiter::Compute => "FP32",
            Limiter::Dram => "DRAM",
            Limiter::L2 => "L2",
            Limiter::WorkgroupMemory => "L1/shared",
        })
    }
}

impl Cost {
    /// The time bound on `gpu` when `workgroups` workgroups run it: each resource's time at
    /// its peak, of the SMs in use (a call of 1 workgroup has one SM's share), the largest of
    /// them, and which one it is. A bound, not a prediction: latency, barriers and occupancy
    /// come on top.
    pub fn bound_s(&self, gpu: &Gpu, workgroups: usize) -> (f64, Limiter) {
        let share = (workgroups as f64 / gpu.sms as f64).min(1.0);
        let dram_share = share.max(0.1); // one SM still pulls a fair part of DRAM bandwidth
        [
            (self.flops / (gpu.fp32_flops * share), Limiter::Compute),
            (
                self.dram_bytes / (gpu.dram_bytes_s * dram_share),
                Limiter::Dram,
            ),
            (self.l2_bytes / (gpu.l2_bytes_s * share), Limiter::L2),
            (
                (self.global_bytes + self.smem_bytes + self.smem_broadcast_bytes / WARP)
                    / (gpu.smem_bytes_s * share),
                Limiter::WorkgroupMemory,
            ),
        ]
        .into_iter()
        .fold(
            (0.0, Limiter::Compute),
            |a, b| if b.0 > a.0 { b } else { a },
        )
    }
}

const F: f64 = 4.0; // bytes per f32

/// One linear over `rows` rows (`LinearArgs`), per workgroup, in `kernels`' loop shape, with
/// `wb` bytes per stored weight (4, or 2 for f16).
fn linear(k: Kernels, wb: f64, rows: usize, inp: usize, out: usize, bias: bool, acc: bool) -> Cost {
    let (r, i, o) = (rows as f64, inp as f64, out as f64);
    let (exec_rows, blocks, global_per_block, smem_x) = match k {
        Kernels::Cpu => {
            // Blocks of 12 rows (a short tail of at most 4 takes the 4-row loop); each
            // invocation reads its weight row once per block and an x word per multiply-add.
            let mut exec = 0usize;
            let mut r0 = 0;
            while r0 < rows {
                exec += if rows - r0 <= 4 { 4 } else { 12 };
                r0 += 12;
            }
            let blocks = rows.div_ceil(12) as f64;
            // Uncoalesced: 16 bytes used of each 32-byte sector.
            (
                exec as f64,
                blocks,
                2.0 * o * i * F,
                exec as f64 * i * o * F,
            )
        }
        Kernels::Gpu => {
            // 8 × 4 register blocks (a remainder of up to 4 rows: one 4 × 4 block): per block
            // the 4 columns' weights are read once for all its rows, and each row's x once per
            // column group.
            let quads = rows.div_ceil(4);
            let blocks = quads.div_ceil(2) as f64;
            let cols = (out.div_ceil(4) * 4) as f64;
            let q = quads as f64;
            (
                q * 4.0,
                blocks,
                cols * i * wb,
                q * (cols / 4.0) * 4.0 * i * F,
            )
        }
    };
    let cols = match k {
        Kernels::Cpu => o,
        Kernels::Gpu => (out.div_ceil(4) * 4) as f64,
    };
    let bias_bytes = if bias { o * F } else { 0.0 };
    let stores = r * o * F * if acc { 2.0 } else { 1.0 };
    Cost {
        flops: 2.0 * exec_rows * i * cols,
        global_bytes: blocks * (global_per_block + bias_bytes),
        l2_bytes: o * i * wb + bias_bytes,
        dram_bytes: o * i * wb + bias_bytes,
        smem_bytes: stores,
        smem_broadcast_bytes: smem_x,
    }
}

/// The cost of plan entry `s` per workgroup of `tile` aircraft, weights counted once.
fn stage_cost(s: &Stage, c: &Config, k: Kernels, wb: f64, tile: usize) -> Cost {
    let a = tile as f64;
    match s.op() {
        Some(Op::Linear) => {
            let l: LinearArgs = s.args().expect("linear args");
            linear(
                k,
                wb,
                l.rows as usize,
                l.in_dim as usize,
                l.out_dim as usize,
                l.b_off != NONE,
                l.flags & LINEAR_ACCUMULATE != 0,
            )
        }
        Some(Op::Attention) => {
            let at: AttentionArgs = s.args().expect("attention args");
            let (t, d, dh, hp, ap) = (
                at.t as usize,
                at.d as usize,
                at.dh as usize,
                at.hp as usize,
                at.ap as usize,
            );
            let (heads, gw) = (d / dh, hp * dh);
            let mut cost = Cost::default();
            let mut a0 = 0;
            while a0 < tile {
                let rows = ap.min(tile - a0) * t;
                for _ in 0..heads / hp {
                    for _ in 0..3 {
                        cost += linear(k, wb, rows, d, gw, true, false);
                    }
                    cost += linear(k, wb, rows, gw, d, true, true);
                }
                a0 += ap;
            }
            // Every pass re-reads its column ranges; the distinct weights are the matrices once.
            let w = (4 * d * d) as f64 * wb + (4 * d) as f64 * F;
            cost.l2_bytes = w;
            cost.dram_bytes = w;
            // Scores and the weighted sum: t·t·dh multiply-adds per head and aircraft each, two
            // workgroup-memory words each; the softmax about 5 operations and 3 words per score.
            let core = a * heads as f64 * (t * t * dh) as f64;
            let scores = a * heads as f64 * (t * t) as f64;
            cost.flops += 4.0 * core + 5.0 * scores;
            cost.smem_bytes += 4.0 * core * F + 3.0 * scores * F;
            cost
        }
        Some(Op::LayerNorm) => {
            let l: LayerNormArgs = s.args().expect("layer norm args");
            let n = (l.rows * l.d) as f64;
            // Mean and variance (3 per element), normalise and scale (4 per element); x read
            // twice, y written once; gamma and beta read per row.
            Cost {
                flops: 7.0 * n,
                global_bytes: 2.0 * n * F,
                l2_bytes: 2.0 * l.d as f64 * F,
                dram_bytes: 2.0 * l.d as f64 * F,
                smem_bytes: 3.0 * n * F,
                smem_broadcast_bytes: 0.0,
            }
        }
        Some(Op::Normalize) => {
            let nz: NormalizeArgs = s.args().expect("normalize args");
            let (t, d) = (c.hist_len as f64, nz.d as f64);
            // The history read from global memory, the frame (a few dozen operations per
            // token), then the input and time-index linears (4 multiply-adds per channel).
            Cost {
                flops: a * t * (40.0 + 10.0 * d),
                global_bytes: a * t * (3.0 + 6.0 * d) * F,
                l2_bytes: a * t * 3.0 * F + 6.0 * d * F,
                dram_bytes: 6.0 * d * F,
                smem_bytes: a * t * d * F,
                smem_broadcast_bytes: 0.0,
            }
        }
        Some(Op::MaxPool) => {
            let m: MaxPoolArgs = s.args().expect("max pool args");
            let n = a * (m.t * m.d) as f64;
            Cost {
                flops: n,
                smem_bytes: n * F + a * m.d as f64 * F,
                ..Cost::default()
            }
        }
        Some(Op::Modes) => {
            let m: ModesArgs = s.args().expect("modes args");
            let n = a * (m.k * m.d) as f64;
            Cost {
                flops: n,
                global_bytes: n * F,
                l2_bytes: (m.k * m.d) as f64 * F,
                dram_bytes: (m.k * m.d) as f64 * F,
                smem_bytes: 2.0 * n * F,
                smem_broadcast_bytes: 0.0,
            }
        }
        Some(Op::Integrate) => {
            let ig: IntegrateArgs = s.args().expect("integrate args");
            let n = a * (ig.k * ig.fut_len) as f64;
            // Trigonometry and the step, about 30 operations per mode and step; positions out.
            Cost {
                flops: 30.0 * n,
                global_bytes: 0.0,
                l2_bytes: 0.0,
                dram_bytes: 0.0,
                smem_bytes: 5.0 * n * F,
                smem_broadcast_bytes: 0.0,
            }
        }
        Some(Op::Softmax) => {
            let sm: SoftmaxArgs = s.args().expect("softmax args");
            let n = a * sm.k as f64;
            Cost {
                flops: 5.0 * n,
                smem_bytes: 2.0 * n * F,
                ..Cost::default()
            }
        }
        Some(Op::Tap) | None => Cost::default(),
    }
}

/// The name of the kernel group entry `s` belongs to in the report (layers merged).
fn group(s: &Stage, w: &PackedWeights) -> String {
    match s.op() {
        Some(Op::Linear) => {
            let l: LinearArgs = s.args().expect("linear args");
            let word = match w.format() {
                WeightFormat::F16 => l.w_off / 2,
                WeightFormat::F32 => l.w_off,
            };
            let name = w.tensor_at(word).unwrap_or("?");
            let name = name.trim_end_matches(".weight");
            let name = match name.strip_prefix("encoder.layers.") {
                Some(rest) => rest.split_once('.').map_or(rest, |(_, r)| r),
                None => name,
            };
            let name = match name.strip_prefix("decoder.") {
                Some(rest) => match rest.split_once('.') {
                    Some((_, layer)) => return format!("linear heads.{layer}"),
                    None => rest,
                },
                None => name,
            };
            format!("linear {name}")
        }
        Some(Op::Attention) => "attention".into(),
        Some(Op::LayerNorm) => "layer norm".into(),
        Some(Op::Normalize) => "tokens (normalize)".into(),
        Some(Op::MaxPool) => "max-pool".into(),
        Some(Op::Modes) => "modes".into(),
        Some(Op::Integrate) => "integrate".into(),
        Some(Op::Softmax) => "softmax".into(),
        Some(Op::Tap) | None => "tap".into(),
    }
}

/// One row of the report: a kernel group at a batch size.
#[derive(Clone, Debug, PartialEq)]
pub struct Row {
    pub kernel: String,
    /// Plan entries in the group.
    pub entries: usize,
    pub cost: Cost,
}

/// The plan's kernels grouped (the same kind of entry over all layers), in plan order, for a
/// call of `batch` aircraft, and the whole call. Histories in and forecasts out are added to
/// the whole call's DRAM bytes.
pub fn explain(
    plan: &Plan,
    packed: &PackedWeights,
    c: &Config,
    batch: usize,
) -> (Vec<Row>, Cost, usize) {
    let k = packed.kernels();
    let wb = match packed.format() {
        WeightFormat::F32 => F,
        WeightFormat::F16 => 2.0,
    };
    let workgroups = batch.div_ceil(plan.tile);
    let wgs = workgroups as f64;
    let mut rows: Vec<Row> = Vec::new();
    let mut total = Cost::default();
    for s in &plan.stages {
        if s.op() == Some(Op::Tap) {
            continue;
        }
        let per = stage_cost(s, c, k, wb, plan.tile);
        let call = Cost {
            flops: per.flops * wgs,
            global_bytes: per.global_bytes * wgs,
            l2_bytes: per.l2_bytes * wgs,
            dram_bytes: per.dram_bytes,
            smem_bytes: per.smem_bytes * wgs,
            smem_broadcast_bytes: per.smem_broadcast_bytes * wgs,
        };
        total += call;
        let name = group(s, packed);
        match rows.iter_mut().find(|r| r.kernel == name) {
            Some(r) => {
                r.entries += 1;
                r.cost += call;
            }
            None => rows.push(Row {
                kernel: name,
                entries: 1,
                cost: call,
            }),
        }
    }
    let io = batch as f64 * (c.hist_len * 3 + c.modes * c.fut_len * 3 + c.modes) as f64 * F;
    total.dram_bytes += io;
    (rows, total, workgroups)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::gpu::path::{select, PathChoice};
    use crate::Weights;

    fn plan_for(k: Kernels, bytes: usize) -> (Plan, PackedWeights, Config) {
        let c = Config::default();
        let w = Weights::random(&c, 1).unwrap();
        let p = PackedWeights::for_kernels(&w, k);
        let (_, plan) = select(&c, &p, PathChoice::Auto, None, bytes / 4).unwrap();
        (plan, p, c)
    }

    #[test]
    fn the_linears_and_attention_count_the_model_flops_and_weights() {
        let c = Config::default();
        for k in [Kernels::Cpu, Kernels::Gpu] {
            let (plan, p, _) = plan_for(k, 49152);
            let (rows, total, wgs) = explain(&plan, &p, &c, 4096);
            assert_eq!(wgs, 4096usize.div_ceil(plan.tile));
            // Executed FLOPs include the padding rows, so they are at least the model's count
            // (bench::flops leaves out the elementwise ops, which add a little). The CPU
            // family runs the heads' 5 rows as a block of 12 (the clamped rows are computed
            // and dropped): 64 % more; the GPU family's blocks over a tile (rows rounded up to 4)
            // waste little. Both run the heads' first layer once per aircraft (the folded count).
            let model = crate::bench::flops::flops_per_aircraft_folded(&c) as f64 * 4096.0;
            let ratio = total.flops / model;
            let range = match k {
                Kernels::Cpu => 1.5..1.8,
                Kernels::Gpu => 1.0..1.2,
            };
            assert!(range.contains(&ratio), "{k}: {ratio}");
            // Every weight read once from DRAM per call: the packed size, near enough (biases
            // and the few tensors the elementwise ops read are in it too).
            let weights = p.data.len() as f64 * 4.0;
            let w_read = total.dram_bytes - 4096.0 * (11.0 * 3.0 + 5.0 * 12.0 * 3.0 + 5.0) * 4.0;
            assert!(
                (w_read / weights - 1.0).abs() < 0.1,
                "{k}: {w_read} of {weights}"
            );
            assert!(rows.iter().any(|r| r.kernel == "linear ffn.linear1"));
            assert!(rows.iter().any(|r| r.kernel == "linear heads.linear3"));
            assert!(rows.iter().any(|r| r.kernel == "attention"));
        }
    }

    #[test]
    fn the_gpu_family_reads_less_l2_per_aircraft_than_the_cpu_family() {
        let c = Config::default();
        let (pc, wc, _) = plan_for(Kernels::Cpu, 49152);
        let (pg, wg, _) = plan_for(Kernels::Gpu, 49152);
        let (_, cpu, _) = explain(&pc, &wc, &c, 4096);
        let (_, gpu, _) = explain(&pg, &wg, &c, 4096);
        assert!(pg.tile > 1);
        assert!(
            gpu.l2_bytes < cpu.l2_bytes / 2.0,
            "{} vs {}",
            gpu.l2_bytes,
            cpu.l2_bytes
        );
        assert!(
            gpu.smem_broadcast_bytes < cpu.smem_broadcast_bytes,
            "register blocks read x less often"
        );
        assert!(
            gpu.global_bytes < cpu.global_bytes,
            "coalesced and shared by the tile"
        );
        let (t_cpu, _) = cpu.bound_s(&H100, 4096);
        let (t_gpu, _) = gpu.bound_s(&H100, 4096usize.div_ceil(pg.tile));
        assert!(t_gpu < t_cpu);
    }

    #[test]
    fn gpu_register_blocks_are_8_rows_with_a_4_row_remainder() {
        // 33 rows (a tile of 3 at T = 11): four 8-row blocks and one 4-row block, 36 rows
        // computed; each block reads the whole 128 × 128 weight matrix once.
        let w = 128.0 * 128.0 * 4.0;
        for (rows, blocks, exec) in [
            (33, 5.0, 36.0),
            (32, 4.0, 32.0),
            (37, 5.0, 40.0),
            (11, 2.0, 12.0),
        ] {
            let c = linear(Kernels::Gpu, 4.0, rows, 128, 128, false, false);
            assert_eq!(c.global_bytes, blocks * w, "{rows} rows");
            assert_eq!(c.flops, 2.0 * exec * 128.0 * 128.0, "{rows} rows");
        }
    }

    #[test]
    fn f16_weights_halve_the_weight_bytes_and_nothing_else() {
        let c = Config::default();
        let w = Weights::random(&c, 1).unwrap();
        let (p32, p16) = (
            PackedWeights::for_kernels(&w, Kernels::Gpu),
            PackedWeights::build(&w, Kernels::Gpu, WeightFormat::F16).unwrap(),
        );
        let plan = |p: &PackedWeights| select(&c, p, PathChoice::Auto, None, 49152 / 4).unwrap().1;
        let (_, a, _) = explain(&plan(&p32), &p32, &c, 4096);
        let (_, b, _) = explain(&plan(&p16), &p16, &c, 4096);
        assert_eq!(a.flops, b.flops);
        assert_eq!(a.smem_broadcast_bytes, b.smem_broadcast_bytes);
        let r = b.l2_bytes / a.l2_bytes;
        assert!((0.5..0.55).contains(&r), "{r}");
    }

    #[test]
    fn one_workgroup_has_one_multiprocessor() {
        let cost = Cost {
            flops: 1e9,
            ..Cost::default()
        };
        let (one, lim) = cost.bound_s(&H100, 1);
        let (all, _) = cost.bound_s(&H100, 1000);
        assert_eq!(lim, Limiter::Compute);
        assert!((one / all - 132.0).abs() < 1e-6);
    }
}
