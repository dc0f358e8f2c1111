//! The WGSL registry. WGSL has no include, so a module is the op files concatenated in a fixed
//! order with an entry file; each op is still read, tested and reviewed from its own file.

use super::kernels::Kernels;
use super::packed::WeightFormat;
use super::variant::{Compiler, Reductions, Variant};

/// A WGSL source file of `shaders/`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Shader {
    Common,
    ActWorkgroup,
    ActStorage,
    Linear,
    LinearCpu,
    LinearGpu,
    LinearGpuF32,
    LinearGpuF16,
    LayerNorm,
    LayerNormWorkgroup,
    LayerNormSubgroup,
    Lanes,
    LanesSubgroup,
    Attention,
    Normalize,
    MaxPool,
    Modes,
    Integrate,
    Softmax,
    Plan,
    Forward,
    Staged,
}

impl Shader {
    /// The file's text, compiled into the binary.
    pub fn source(self) -> &'static str {
        match self {
            Shader::Common => include_str!("../../shaders/common.wgsl"),
            Shader::ActWorkgroup => include_str!("../../shaders/act_workgroup.wgsl"),
            Shader::ActStorage => include_str!("../../shaders/act_storage.wgsl"),
            Shader::Linear => include_str!("../../shaders/linear.wgsl"),
            Shader::LinearCpu => include_str!("../../shaders/linear_cpu.wgsl"),
            Shader::LinearGpu => include_str!("../../shaders/linear_gpu.wgsl"),
            Shader::LinearGpuF32 => include_str!("../../shaders/linear_gpu_f32.wgsl"),
            Shader::LinearGpuF16 => include_str!("../../shaders/linear_gpu_f16.wgsl"),
            Shader::LayerNorm => include_str!("../../shaders/layer_norm.wgsl"),
            Shader::LayerNormWorkgroup => include_str!("../../shaders/layer_norm_workgroup.wgsl"),
            Shader::LayerNormSubgroup => include_str!("../../shaders/layer_norm_subgroup.wgsl"),
            Shader::Lanes => include_str!("../../shaders/lanes.wgsl"),
            Shader::LanesSubgroup => include_str!("../../shaders/lanes_subgroup.wgsl"),
            Shader::Attention => include_str!("../../shaders/attention.wgsl"),
            Shader::Normalize => include_str!("../../shaders/normalize.wgsl"),
            Shader::MaxPool => include_str!("../../shaders/max_pool.wgsl"),
            Shader::Modes => include_str!("../../shaders/modes.wgsl"),
            Shader::Integrate => include_str!("../../shaders/integrate.wgsl"),
            Shader::Softmax => include_str!("../../shaders/softmax.wgsl"),
            Shader::Plan => include_str!("../../shaders/plan.wgsl"),
            Shader::Forward => include_str!("../../shaders/forward.wgsl"),
            Shader::Staged => include_str!("../../shaders/staged.wgsl"),
        }
    }

    /// The file name under `shaders/`.
    pub fn file(self) -> &'static str {
        match self {
            Shader::Common => "common.wgsl",
            Shader::ActWorkgroup => "act_workgroup.wgsl",
            Shader::ActStorage => "act_storage.wgsl",
            Shader::Linear => "linear.wgsl",
            Shader::LinearCpu => "linear_cpu.wgsl",
            Shader::LinearGpu => "linear_gpu.wgsl",
            Shader::LinearGpuF32 => "linear_gpu_f32.wgsl",
            Shader::LinearGpuF16 => "linear_gpu_f16.wgsl",
            Shader::LayerNorm => "layer_norm.wgsl",
            Shader::LayerNormWorkgroup => "layer_norm_workgroup.wgsl",
            Shader::LayerNormSubgroup => "layer_norm_subgroup.wgsl",
            Shader::Lanes => "lanes.wgsl",
            Shader::LanesSubgroup => "lanes_subgroup.wgsl",
            Shader::Attention => "attention.wgsl",
            Shader::Normalize => "normalize.wgsl",
            Shader::MaxPool => "max_pool.wgsl",
            Shader::Modes => "modes.wgsl",
            Shader::Integrate => "integrate.wgsl",
            Shader::Softmax => "softmax.wgsl",
            Shader::Plan => "plan.wgsl",
            Shader::Forward => "forward.wgsl",
            Shader::Staged => "staged.wgsl",
        }
    }
}

/// The op files, in the order both modules concatenate them, after the kernel family's own
/// files ([`family_files`]) and the reductions' ([`reduction_files`]).
pub const OPS: [Shader; 9] = [
    Shader::Linear,
    Shader::LayerNorm,
    Shader::Attention,
    Shader::Normalize,
    Shader::MaxPool,
    Shader::Modes,
    Shader::Integrate,
    Shader::Softmax,
    Shader::Plan,
];

/// The files that differ between the kernel families and weight formats: the linear core and
/// the weight reads (f16 weights exist in the GPU family only: `PackedWeights::build` refuses
/// them for the CPU family).
pub fn family_files(kernels: Kernels, weights: WeightFormat) -> Vec<Shader> {
    match (kernels, weights) {
        (Kernels::Cpu, _) => vec![Shader::LinearCpu],
        (Kernels::Gpu, WeightFormat::F32) => vec![Shader::LinearGpu, Shader::LinearGpuF32],
        (Kernels::Gpu, WeightFormat::F16) => vec![Shader::LinearGpu, Shader::LinearGpuF16],
    }
}

/// The files that differ between the reductions: what the entry points know of their lanes,
/// and LayerNorm's sums (after the op files: they use LayerNorm's arguments).
pub fn reduction_files(reductions: Reductions) -> (Shader, Shader) {
    match reductions {
        Reductions::Workgroup => (Shader::Lanes, Shader::LayerNormWorkgroup),
        Reductions::Subgroup => (Shader::LanesSubgroup, Shader::LayerNormSubgroup),
    }
}

/// The two shader modules of the engine (each in either kernel family).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Module {
    /// Activations in workgroup memory; entry points `forward` (one dispatch) and `run_plan`
    /// (op tests).
    Fused,
    /// Activations in a storage buffer; entry point `forward_stage` (one dispatch per stage).
    Staged,
}

impl Module {
    /// The files of the module in `variant`, in order.
    pub fn files(self, variant: Variant) -> Vec<Shader> {
        let (act, entry) = match self {
            Module::Fused => (Shader::ActWorkgroup, Shader::Forward),
            Module::Staged => (Shader::ActStorage, Shader::Staged),
        };
        let (lanes, layer_norm) = reduction_files(variant.reductions);
        let mut v = vec![Shader::Common, act, lanes];
        v.extend(family_files(variant.kernels, variant.weights));
        v.extend(OPS);
        v.push(layer_norm);
        v.push(entry);
        v
    }

    /// A short name, for labels and file names (`fused`, `staged`).
    pub fn label(self) -> &'static str {
        match self {
            Module::Fused => "fused",
            Module::Staged => "staged",
        }
    }

    /// The module's WGSL text in `variant`, for `compiler`.
    pub fn source(self, variant: Variant, compiler: Compiler) -> String {
        let enable = match (variant.reductions, compiler) {
            (Reductions::Subgroup, Compiler::Browser) => "enable subgroups;\n",
            _ => "",
        };
        let files: String = self
            .files(variant)
            .iter()
            .map(|s| format!("// ---- {} ----\n{}\n", s.file(), s.source()))
            .collect();
        format!("{enable}{files}")
    }
}
