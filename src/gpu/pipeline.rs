//! The compute pipelines the engine builds, described without a device: the entry point, its
//! override constants (`WG`, `SMEM_VEC4S`) and the bind group layout of its module. The engine
//! builds every pipeline from a [`PipelineSpec`], and `examples/dump_wgsl.rs` writes the same
//! specs out for a second WGSL compiler (`tests/browser/`, Chromium's WebGPU), so what is checked
//! there is what runs here.

use super::kernels::{BlockRows, Kernels};
use super::params::Params;
use super::path::ExecPath;
use super::shaders::Module;
use super::stage::Stage;
use super::variant::{Compiler, Variant};

/// Plan entries the uniform plan buffer holds (WGSL `MAX_STAGES`).
pub const MAX_STAGES: usize = 256;
/// Bytes of the uniform `Params` (binding 3).
pub const PARAMS_SIZE: u64 = std::mem::size_of::<Params>() as u64;
/// Bytes of the uniform plan array (binding 2).
pub const PLAN_BYTES: u64 = (MAX_STAGES * std::mem::size_of::<Stage>()) as u64;

/// An entry point of one of the shader modules.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Entry {
    /// The fused forward pass, one dispatch (`shaders/forward.wgsl`).
    Forward,
    /// Op tests: a plan on one workgroup whose memory starts as `history` (`forward.wgsl`).
    RunPlan,
    /// The staged path, one plan entry per dispatch (`shaders/staged.wgsl`).
    ForwardStage,
}

impl Entry {
    /// The WGSL function name.
    pub fn name(self) -> &'static str {
        match self {
            Entry::Forward => "forward",
            Entry::RunPlan => "run_plan",
            Entry::ForwardStage => "forward_stage",
        }
    }

    /// The entry point of the forward pass on `path`.
    pub fn forward(path: ExecPath) -> Entry {
        match path {
            ExecPath::Fused => Entry::Forward,
            ExecPath::Staged => Entry::ForwardStage,
        }
    }

    /// The module that holds it.
    pub fn module(self) -> Module {
        match self {
            Entry::Forward | Entry::RunPlan => Module::Fused,
            Entry::ForwardStage => Module::Staged,
        }
    }
}

/// What a binding of group 0 is (the binding convention of `shaders/common.wgsl`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BindingKind {
    ReadOnlyStorage,
    Storage,
    /// At least `min_size` bytes; `dynamic_offset`: the offset is given per dispatch (the staged
    /// path's one `Params` per plan entry).
    Uniform {
        min_size: u64,
        dynamic_offset: bool,
    },
}

impl BindingKind {
    pub fn is_storage(self) -> bool {
        matches!(self, BindingKind::ReadOnlyStorage | BindingKind::Storage)
    }
}

/// One binding of group 0.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Binding {
    pub binding: u32,
    pub kind: BindingKind,
}

/// The bindings of `module`: history, weights, plan, params, out, taps, and on the staged path
/// the activation scratch buffer.
pub fn bindings(module: Module) -> Vec<Binding> {
    use BindingKind::*;
    let mut v = vec![
        Binding {
            binding: 0,
            kind: ReadOnlyStorage,
        },
        Binding {
            binding: 1,
            kind: ReadOnlyStorage,
        },
        Binding {
            binding: 2,
            kind: Uniform {
                min_size: PLAN_BYTES,
                dynamic_offset: false,
            },
        },
        Binding {
            binding: 3,
            kind: Uniform {
                min_size: PARAMS_SIZE,
                dynamic_offset: true,
            },
        },
        Binding {
            binding: 4,
            kind: Storage,
        },
        Binding {
            binding: 5,
            kind: Storage,
        },
    ];
    if module == Module::Staged {
        v.push(Binding {
            binding: 6,
            kind: Storage,
        });
    }
    v
}

/// Storage buffers `module` binds per shader stage (the device limit it needs): 4 fused, 5
/// staged.
pub fn storage_buffers(module: Module) -> u32 {
    bindings(module)
        .iter()
        .filter(|b| b.kind.is_storage())
        .count() as u32
}

/// One compute pipeline: an entry point and the values of its overrides.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct PipelineSpec {
    pub entry: Entry,
    /// The kernel family, weight format and reductions the module is built in.
    pub variant: Variant,
    /// `WG`: invocations per workgroup.
    pub workgroup_size: u32,
    /// `SMEM_VEC4S`: the workgroup memory in vec4s, on the fused module only (the staged module
    /// keeps activations in a storage buffer and has no such override).
    pub smem_vec4s: Option<u32>,
    /// `BLOCK_ROWS`: the register block height of the GPU family's linear (its modules only).
    pub block_rows: Option<u32>,
}

impl PipelineSpec {
    /// The pipeline of `entry` in `variant` (whose family and weight format must be those the
    /// weights were packed in: a mismatch reads garbage), for `act_words` words of activation
    /// memory per workgroup.
    pub fn new(
        entry: Entry,
        variant: Variant,
        workgroup_size: u32,
        act_words: usize,
    ) -> PipelineSpec {
        let smem_vec4s = (entry.module() == Module::Fused)
            .then(|| u32::try_from(act_words.div_ceil(4).max(1)).unwrap_or(u32::MAX));
        let block_rows = (variant.kernels == Kernels::Gpu).then(|| BlockRows::default().rows());
        PipelineSpec {
            entry,
            variant,
            workgroup_size,
            smem_vec4s,
            block_rows,
        }
    }

    /// The same pipeline with register blocks of `rows` rows (GPU family; the CPU family has
    /// no such override and ignores it).
    pub fn with_block_rows(mut self, rows: BlockRows) -> PipelineSpec {
        if self.block_rows.is_some() {
            self.block_rows = Some(rows.rows());
        }
        self
    }

    pub fn module(&self) -> Module {
        self.entry.module()
    }

    /// The WGSL text of its module in its variant, for `compiler`.
    pub fn source(&self, compiler: Compiler) -> String {
        self.module().source(self.variant, compiler)
    }

    /// The module's name with its variant (`fused-cpu`, `staged-gpu`, `fused-gpu-f16`,
    /// `fused-gpu-subgroup`, ...), for labels and the files `examples/dump_wgsl.rs` writes.
    pub fn module_label(&self) -> String {
        format!("{}-{}", self.module().label(), self.variant.label())
    }

    /// The pipeline-overridable constants, as WebGPU and wgpu take them.
    pub fn constants(&self) -> Vec<(&'static str, f64)> {
        let mut c = vec![("WG", self.workgroup_size as f64)];
        if let Some(n) = self.smem_vec4s {
            c.push(("SMEM_VEC4S", n as f64));
        }
        if let Some(n) = self.block_rows {
            c.push(("BLOCK_ROWS", n as f64));
        }
        c
    }

    /// Bytes of workgroup memory the pipeline declares (the device limit it needs).
    pub fn workgroup_storage_bytes(&self) -> u64 {
        self.smem_vec4s.map_or(0, |n| n as u64 * 16)
    }
}
