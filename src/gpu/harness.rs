//! The op-test harness: runs a hand-built plan on one workgroup with the engine's own device,
//! weights buffer, params, bind group and pipeline code, so an op test exercises what the
//! forward pass runs. Test-only API, hidden from the docs (integration tests in `tests/` call
//! it, so it cannot be `#[cfg(test)]`).

use super::buffers::{bind_group, init_buffer, plan_bytes, words_buffer, Bound};
use super::compile::build_pipeline;
use super::engine::Engine;
use super::output::OutputLayout;
use super::packed::{align4, PackedWeights};
use super::params::Params;
use super::path::ExecPath;
use super::pipeline::{Entry, PipelineSpec};
use super::readback::read_back;
use super::stage::Stage;
use crate::error::{Error, Result};
use crate::weights::Weights;

impl Engine {
    /// Op tests: runs `stages` on one workgroup whose activation memory starts as `memory`, and
    /// returns the memory afterwards and the first `out_words` of the output buffer (one
    /// aircraft, probabilities right after its positions). Fused path only; slow (allocates per
    /// call), for tests.
    #[doc(hidden)]
    pub fn run_plan(
        &self,
        stages: &[Stage],
        memory: &[f32],
        out_words: usize,
    ) -> Result<(Vec<f32>, Vec<f32>)> {
        if self.path() != ExecPath::Fused {
            return Err(Error::Gpu("run_plan needs the fused path".into()));
        }
        let ctx = &self.ctx;
        let dev = &ctx.device;
        let mut memory = memory.to_vec();
        memory.resize(align4(memory.len()), 0.0);
        let words = memory.len();
        let max_words = (ctx.limits.max_compute_workgroup_storage_size / 4) as usize;
        if words > max_words {
            return Err(Error::Gpu(format!(
                "op test memory of {words} words exceeds the {max_words} of workgroup memory"
            )));
        }
        if self.test_pipeline.get().is_none() {
            let built = ctx.checked("building the op-test pipeline", || {
                build_pipeline(
                    dev,
                    &PipelineSpec::new(Entry::RunPlan, self.variant(), self.wg, max_words)
                        .with_block_rows(self.stats().block_rows.unwrap_or_default()),
                )
            })?;
            let _ = self.test_pipeline.set(built);
        }
        let (pipeline, layout) = self.test_pipeline.get().expect("op-test pipeline built");
        let unaligned = OutputLayout::new(&self.config, 1, 4);
        let p = Params {
            batch: 1,
            tile: 1,
            n_wg: 1,
            wg_per_row: 1,
            act_words: words as u32,
            prob_off: (unaligned.probabilities_offset / 4) as u32,
            n_stages: stages.len() as u32,
            ..Params::for_config(&self.config)
        };
        use wgpu::BufferUsages as U;
        let mem_in = init_buffer(dev, "memory in", bytemuck::cast_slice(&memory), U::STORAGE);
        let plan = init_buffer(dev, "op plan", &plan_bytes(stages)?, U::UNIFORM);
        let params = init_buffer(dev, "op params", bytemuck::bytes_of(&p), U::UNIFORM);
        let out = init_buffer(
            dev,
            "op out",
            bytemuck::cast_slice(&vec![f32::NAN; out_words.max(4)]),
            U::STORAGE | U::COPY_SRC,
        );
        let mem_out = words_buffer(dev, "op memory out", words, U::STORAGE | U::COPY_SRC);
        let rb_mem = words_buffer(dev, "op memory readback", words, U::MAP_READ | U::COPY_DST);
        let rb_out = words_buffer(dev, "op out readback", out_words, U::MAP_READ | U::COPY_DST);
        // The harness binds the initial memory where the forward pass binds the histories, and
        // reads the final memory from where it writes the taps (`run_plan` in forward.wgsl).
        let bound = Bound {
            history: &mem_in,
            weights: &self.weights,
            plan: &plan,
            params: &params,
            out: &out,
            taps: &mem_out,
            scratch: None,
        };
        let group = bind_group(ctx, layout, "op test", &bound)?;
        ctx.checked("the op test", || {
            let mut enc = dev.create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("op test"),
            });
            {
                let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor {
                    label: None,
                    timestamp_writes: None,
                });
                pass.set_pipeline(pipeline);
                pass.set_bind_group(0, &group, &[0]);
                pass.dispatch_workgroups(1, 1, 1);
            }
            enc.copy_buffer_to_buffer(&mem_out, 0, &rb_mem, 0, words as u64 * 4);
            enc.copy_buffer_to_buffer(&out, 0, &rb_out, 0, out_words.max(4) as u64 * 4);
            ctx.queue.submit([enc.finish()]);
        })?;
        Ok((
            read_back(ctx, &rb_mem, words, self.readback_timeout)?,
            read_back(ctx, &rb_out, out_words, self.readback_timeout)?,
        ))
    }

    /// The packed weights' offset of tensor `name` in this engine's kernel family, for op
    /// tests that build their own plan.
    #[doc(hidden)]
    pub fn packed_offsets(&self, weights: &Weights) -> PackedWeights {
        PackedWeights::build(weights, self.kernels(), self.weight_format())
            .expect("the engine packed these weights the same way")
    }
}
