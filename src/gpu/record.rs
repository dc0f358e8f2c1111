//! Recording the forward pass over a batch into one encoder. A batch larger than one dispatch
//! takes (see [`capacity`](super::capacity)) runs in parts through the same per-dispatch
//! buffers: for each part, a copy of its histories in, its dispatches, and a copy of its results
//! out, to the readback buffers (`predict`) or into one output buffer in the documented layout
//! (`encode`). wgpu orders the commands of an encoder, so the parts need no submission of their
//! own, and every part computes exactly what a call over just its aircraft would.

use super::buffers::{bind_group, Bound, Io, IoSizes};
use super::capacity::{largest_fitting, Capacity, MAX_BATCH};
use super::engine::Engine;
use super::output::{OutputLayout, OutputView};
use super::params::Params;
use super::path::ExecPath;
use super::pipeline::PARAMS_SIZE;
use super::readback::ReadAsync;
use super::split::{Parts, Placement};
use crate::error::{Error, Result};
use crate::forecast::History;
use crate::forecast::Predictions;

/// Where the results of a recorded pass go.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Sink {
    /// One buffer in the documented [`OutputLayout`], for a host to use on the GPU.
    View,
    /// The readback buffers, each part in its own layout, for the engine to read back.
    Readback,
}

/// Where the results of a pass recorded for the readback will be: part `k` in readback buffer
/// and offset `place.at(k)`, `words[i]` words to read from buffer `i`.
pub(super) struct PendingRead {
    pub parts: Parts,
    pub place: Placement,
    pub words: Vec<usize>,
}

impl Engine {
    /// Records the pass over `histories` (validated) with the results left in one buffer in the
    /// documented layout; nothing is recorded for an empty batch.
    pub(super) fn record_view(
        &mut self,
        enc: &mut wgpu::CommandEncoder,
        histories: &[&History],
    ) -> Result<OutputView> {
        self.record(enc, histories, Sink::View)?;
        let b = histories.len();
        let io = &self.io.as_ref().expect("buffers allocated").0;
        let buffer = match self.parts(b).count() {
            0 | 1 => &io.out,
            _ => self.view_out.get(0).expect("allocated by record"),
        };
        Ok(OutputView {
            buffer: buffer.clone(),
            layout: self.output_layout(b),
        })
    }

    /// Records the pass over `histories` (validated) with the results copied to the readback
    /// buffers.
    pub(super) fn record_read(
        &mut self,
        enc: &mut wgpu::CommandEncoder,
        histories: &[&History],
    ) -> Result<PendingRead> {
        self.record(enc, histories, Sink::Readback)?;
        let parts = self.parts(histories.len());
        let place = self.out_placement(&parts);
        let words = self
            .out_bytes(&parts, &place)
            .iter()
            .map(|&b| (b / 4) as usize)
            .collect();
        Ok(PendingRead {
            parts,
            place,
            words,
        })
    }

    fn parts(&self, batch: usize) -> Parts {
        Parts::new(batch, self.capacity.part)
    }

    fn out_placement(&self, parts: &Parts) -> Placement {
        let full = self.output_layout(parts.part).total_bytes();
        Placement::new(full, self.capacity.bounds.buffer_bytes)
    }

    fn out_bytes(&self, parts: &Parts, place: &Placement) -> Vec<u64> {
        place.buffer_bytes(parts, |r| self.output_layout(r.len()).total_bytes())
    }

    fn history_placement(&self, parts: &Parts) -> Placement {
        let full = self.capacity.shape.history_bytes(parts.part);
        Placement::new(full, self.capacity.bounds.buffer_bytes)
    }

    /// Makes the per-dispatch buffers hold one dispatch of `batch` (at most one part).
    fn ensure_io(&mut self, batch: usize) -> Result<()> {
        let cap = self.capacity.capacity(batch);
        if self.io.as_ref().is_some_and(|(io, _)| io.capacity >= cap) {
            return Ok(());
        }
        let shape = &self.capacity.shape;
        let n_wg = shape.workgroups(cap) as usize;
        let sizes = IoSizes {
            capacity: cap,
            history_words: (shape.history_bytes(cap) / 4) as usize,
            out_words: (self.output_layout(cap).total_bytes() / 4) as usize,
            tap_words: if self.taps {
                n_wg * self.plan.tap_words
            } else {
                1
            },
            scratch_words: (self.path == ExecPath::Staged).then_some(n_wg * self.plan.act_words),
            poison: self.poison,
        };
        // The old buffers go first, so that the largest allowed batch never holds two sets.
        self.io = None;
        let io = Io::new(&self.ctx, &sizes)?;
        let bound = Bound {
            history: &io.history,
            weights: &self.weights,
            plan: &self.plan_buf,
            params: &self.params,
            out: &io.out,
            taps: &io.taps,
            scratch: io.scratch.as_ref(),
        };
        let group = bind_group(&self.ctx, &self.layout, "forward", &bound)?;
        self.io = Some((io, group));
        Ok(())
    }

    /// The params of a dispatch over a part of `len` aircraft.
    fn part_params(&self, len: usize) -> Params {
        let n_wg = self.capacity.shape.workgroups(len) as u32;
        let grid_x = n_wg.clamp(1, self.ctx.limits.max_compute_workgroups_per_dimension);
        Params {
            batch: len as u32,
            tile: self.plan.tile as u32,
            n_wg,
            wg_per_row: grid_x,
            act_words: self.plan.act_words as u32,
            prob_off: (self.output_layout(len).probabilities_offset / 4) as u32,
            taps: self.taps as u32,
            tap_words: self.plan.tap_words as u32,
            n_stages: self.n_stages as u32,
            ..Params::for_config(&self.config)
        }
    }

    /// Makes the per-call buffers `sink` needs for `parts`: the histories of a split batch, the
    /// readbacks or the output buffer of a split view, the taps' readback.
    fn ensure_call_buffers(&mut self, parts: &Parts, sink: Sink) -> Result<()> {
        let max = self.capacity.bounds.buffer_bytes;
        if parts.count() > 1 {
            let place = self.history_placement(parts);
            let shape = &self.capacity.shape;
            let bytes = place.buffer_bytes(parts, |r| shape.history_bytes(r.len()));
            self.hist_in.ensure(&self.ctx, &bytes, max)?;
        }
        match sink {
            Sink::Readback => {
                let bytes = self.out_bytes(parts, &self.out_placement(parts));
                self.readback.ensure(&self.ctx, &bytes, max)?;
                if self.taps {
                    let wg = self.capacity.shape.workgroups(parts.batch);
                    let bytes = wg * self.plan.tap_words as u64 * 4;
                    self.taps_readback.ensure(&self.ctx, &[bytes], max)?;
                }
            }
            Sink::View => {
                let whole = self.output_layout(parts.batch).total_bytes();
                if whole > max {
                    let align = self.capacity.bounds.align;
                    let fits = largest_fitting(MAX_BATCH, |n| {
                        self.capacity.shape.output(n, align).total_bytes() <= max
                    });
                    return Err(Error::Gpu(format!(
                        "the results of {} aircraft take {whole} bytes, over the device's max_buffer_size of {max} bytes, so they cannot be one OutputView: encode at most {fits} aircraft per call (predict splits any batch)",
                        parts.batch
                    )));
                }
                if parts.count() > 1 {
                    self.view_out.ensure(&self.ctx, &[whole], max)?;
                }
                // For `encode_readback`.
                self.readback.ensure(&self.ctx, &[whole], max)?;
            }
        }
        Ok(())
    }

    /// Writes the inputs and params of `histories` (validated) and records the forward pass into
    /// `enc`, part by part, the results going to `sink`. Nothing is recorded for an empty batch.
    fn record(
        &mut self,
        enc: &mut wgpu::CommandEncoder,
        histories: &[&History],
        sink: Sink,
    ) -> Result<()> {
        let b = histories.len();
        Capacity::check_batch(b)?;
        self.ensure_io(b)?;
        let parts = self.parts(b);
        self.ensure_call_buffers(&parts, sink)?;
        self.host_in.clear();
        self.host_in.extend(
            histories
                .iter()
                .flat_map(|h| h.points.iter().flatten().copied()),
        );
        // An empty batch dispatches nothing: the shaders' tile clamp needs one aircraft.
        let n_dispatch = match (b, self.path) {
            (0, _) => 0,
            (_, ExecPath::Staged) => self.n_stages,
            _ => 1,
        };
        self.fill_params(&parts, n_dispatch);
        let call = Call {
            parts,
            n_dispatch,
            sink,
            history: self.history_placement(&parts),
            results: self.out_placement(&parts),
            whole: self.output_layout(b),
        };
        let workgroups = self.ctx.checked("recording the forward pass", || {
            if n_dispatch == 0 {
                return 0;
            }
            self.write_inputs(&call);
            let mut workgroups = 0;
            for k in 0..parts.count() {
                workgroups += self.record_part(enc, &call, k, workgroups);
            }
            workgroups
        })?;
        self.stats = super::engine::Stats {
            aircraft: b,
            dispatches: (parts.count() * n_dispatch) as u32,
            parts: parts.count() as u32,
            submissions: 0,
            readbacks: 0,
            workgroups: workgroups as u32,
            ..self.stats.clone()
        };
        Ok(())
    }

    /// Fills the params of `n_dispatch` dispatches per part. Every part but the last has the
    /// same params, so two sets cover any batch: a full part's (slot 0) and the last part's
    /// (slot 1).
    fn fill_params(&mut self, parts: &Parts, n_dispatch: usize) {
        let (stride, per_part) = (self.params_stride as usize, self.params_per_part);
        let mut bytes = std::mem::take(&mut self.params_host);
        bytes.clear();
        bytes.resize(stride * per_part * 2, 0);
        if let Some(last) = parts.count().checked_sub(1) {
            let lens = [parts.part.min(parts.batch), parts.range(last).len()];
            for (slot, len) in lens.into_iter().enumerate() {
                let p = self.part_params(len);
                for s in 0..n_dispatch {
                    let ps = Params {
                        stage: s as u32,
                        ..p
                    };
                    let at = (slot * per_part + s) * stride;
                    bytes[at..at + PARAMS_SIZE as usize].copy_from_slice(bytemuck::bytes_of(&ps));
                }
            }
        }
        self.params_host = bytes;
    }

    /// Queues the writes of the histories and params, which wgpu runs before the submission's
    /// commands: straight into the dispatch buffer for one part, else into the per-call buffers
    /// that each part is copied from.
    fn write_inputs(&self, call: &Call) {
        let (queue, io) = (&self.ctx.queue, &self.io.as_ref().expect("allocated").0);
        let parts = &call.parts;
        if parts.count() == 1 {
            queue.write_buffer(&io.history, 0, bytemuck::cast_slice(&self.host_in));
        } else {
            // One write per buffer: its parts' histories are consecutive.
            let word = |a: usize| a * self.capacity.shape.hist_len * 3;
            let per = call.history.per_buffer;
            for (i, first) in (0..parts.count()).step_by(per).enumerate() {
                let last = (first + per).min(parts.count()) - 1;
                let words = word(parts.range(first).start)..word(parts.range(last).end);
                let buf = self.hist_in.get(i).expect("allocated");
                queue.write_buffer(buf, 0, bytemuck::cast_slice(&self.host_in[words]));
            }
        }
        queue.write_buffer(&self.params, 0, &self.params_host);
    }

    /// Records part `k` of `call`, whose first workgroup is the call's `first_wg`: its histories
    /// in, NaN over its outputs when poisoning, its dispatches, its results and taps out.
    /// Returns its workgroups.
    fn record_part(
        &self,
        enc: &mut wgpu::CommandEncoder,
        call: &Call,
        k: usize,
        first_wg: u64,
    ) -> u64 {
        let (io, group) = self.io.as_ref().expect("allocated");
        let r = call.parts.range(k);
        let single = call.parts.count() == 1;
        let lay = self.output_layout(r.len());
        let n_wg = self.capacity.shape.workgroups(r.len());
        let taps = self.taps && call.sink == Sink::Readback;
        let tap_bytes = n_wg * self.plan.tap_words as u64 * 4;
        if !single {
            let (i, off) = call.history.at(k);
            let src = self.hist_in.get(i).expect("allocated");
            let bytes = self.capacity.shape.history_bytes(r.len());
            enc.copy_buffer_to_buffer(src, off, &io.history, 0, bytes);
        }
        if let Some(nan) = &io.poison {
            enc.copy_buffer_to_buffer(nan, 0, &io.out, 0, lay.total_bytes());
            if taps && tap_bytes > 0 {
                enc.copy_buffer_to_buffer(nan, 0, &io.taps, 0, tap_bytes);
            }
        }
        let grid_x = (n_wg as u32).clamp(1, self.ctx.limits.max_compute_workgroups_per_dimension);
        let grid_y = (n_wg as u32).div_ceil(grid_x);
        let slot = usize::from(k + 1 == call.parts.count());
        {
            let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor {
                label: Some("ascent forward"),
                timestamp_writes: None,
            });
            pass.set_pipeline(&self.pipeline);
            for s in 0..call.n_dispatch {
                let offset = (slot * self.params_per_part + s) as u64 * self.params_stride;
                pass.set_bind_group(0, group, &[offset as u32]);
                pass.dispatch_workgroups(grid_x, grid_y, 1);
            }
        }
        match call.sink {
            Sink::Readback => {
                let (i, off) = call.results.at(k);
                let dst = self.readback.get(i).expect("allocated");
                enc.copy_buffer_to_buffer(&io.out, 0, dst, off, lay.total_bytes());
            }
            Sink::View if !single => {
                let dst = self.view_out.get(0).expect("allocated");
                copy_into_view(enc, &io.out, &lay, dst, &call.whole, r.start);
            }
            Sink::View => {}
        }
        if taps && tap_bytes > 0 {
            let dst = self.taps_readback.get(0).expect("allocated");
            let at = first_wg * self.plan.tap_words as u64 * 4;
            enc.copy_buffer_to_buffer(&io.taps, 0, dst, at, tap_bytes);
        }
        n_wg
    }
}

/// What every part of a call shares.
struct Call {
    parts: Parts,
    /// Dispatches per part.
    n_dispatch: usize,
    sink: Sink,
    /// Where the parts' histories are in the per-call buffers (when there are several parts).
    history: Placement,
    /// Where the parts' results go in the readback buffers (`Sink::Readback`).
    results: Placement,
    /// The whole batch's layout (`Sink::View`).
    whole: OutputLayout,
}

/// Records the copy of one part's results (`src` in `part`'s layout) into the whole batch's
/// output buffer `dst` (in `whole`'s layout), the part's first aircraft being `first`.
fn copy_into_view(
    enc: &mut wgpu::CommandEncoder,
    src: &wgpu::Buffer,
    part: &OutputLayout,
    dst: &wgpu::Buffer,
    whole: &OutputLayout,
    first: usize,
) {
    let pos = whole.position_offset(first, 0, 0);
    enc.copy_buffer_to_buffer(src, 0, dst, pos, part.positions_bytes());
    let prob = whole.probability_offset(first, 0);
    let (at, bytes) = (part.probabilities_offset, part.probabilities_bytes());
    enc.copy_buffer_to_buffer(src, at, dst, prob, bytes);
}

/// Reading back what [`Engine::record_read`] recorded.
impl Engine {
    /// Starts reading readback buffer `i` of `pending`.
    pub(super) fn readback_of(&self, pending: &PendingRead, i: usize) -> ReadAsync {
        let buf = self.readback.get(i).expect("allocated by record");
        ReadAsync::start(buf.clone(), pending.words[i])
    }

    /// The forecasts of a pass recorded for the readback, from the words read back.
    pub(super) fn assemble_read(&self, pending: &PendingRead, words: &[Vec<f32>]) -> Predictions {
        let layout = |n| self.output_layout(n);
        let fut_dt_s = self.config.fut_dt_s;
        super::split::assemble(&pending.parts, &pending.place, words, layout, fut_dt_s)
    }
}
