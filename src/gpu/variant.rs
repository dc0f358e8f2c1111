//! Which shader module the engine builds: the kernel family, the weight format and how the
//! reductions run ([`Variant`]), and for which WGSL compiler the text is written ([`Compiler`]).
//!
//! Subgroup reductions (`shaders/layer_norm_subgroup.wgsl`): one subgroup per row sums the row
//! with `subgroupAdd`, instead of eight lanes per row writing partial sums to workgroup memory
//! between four workgroup barriers. They need the device feature `subgroups`
//! ([`wgpu::Features::SUBGROUP`]); Mesa's lavapipe has it (subgroups of 8), llvmpipe's GL does
//! not. LayerNorm is the only op whose reduction spans invocations: softmax (over the K modes
//! and the attention scores) and max-pool reduce within one invocation, over at most a few
//! dozen values, so there is nothing there for a subgroup to share. Off by default.

use super::env_choice::EnvChoice;
use super::kernels::Kernels;
use super::packed::WeightFormat;
use crate::error::Result;

/// How the reductions across invocations (LayerNorm's sums) run.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Reductions {
    /// Partial sums in workgroup memory between workgroup barriers (the default; core WGSL).
    #[default]
    Workgroup,
    /// One subgroup per row, `subgroupAdd`; needs the device feature `subgroups`. The sums
    /// are taken in another order, so results move within f32 rounding (the same 1e-4 km
    /// tolerance against the f64 reference holds: tests/gpu_subgroup.rs).
    Subgroup,
}

/// The environment variable that picks the reductions when the engine option does not:
/// `workgroup` or `subgroup`.
pub const REDUCTIONS_ENV: &str = "ASCENT_REDUCTIONS";

impl Reductions {
    /// `workgroup` or `subgroup`.
    pub fn label(self) -> &'static str {
        match self {
            Reductions::Workgroup => "workgroup",
            Reductions::Subgroup => "subgroup",
        }
    }

    /// The option if given, else [`REDUCTIONS_ENV`] (`env`, if set), else workgroup.
    pub fn resolve(option: Option<Reductions>, env: Option<&str>) -> Result<Reductions> {
        EnvChoice {
            var: REDUCTIONS_ENV,
            what: "reductions",
            choices: &[
                ("workgroup", Reductions::Workgroup),
                ("subgroup", Reductions::Subgroup),
            ],
        }
        .resolve(option, env, Reductions::Workgroup)
    }

    /// The device features the reductions need.
    pub fn features(self) -> wgpu::Features {
        match self {
            Reductions::Workgroup => wgpu::Features::empty(),
            Reductions::Subgroup => wgpu::Features::SUBGROUP,
        }
    }
}

impl std::fmt::Display for Reductions {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.label())
    }
}

/// One build of the shader modules: everything that changes their text.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Variant {
    pub kernels: Kernels,
    pub weights: WeightFormat,
    pub reductions: Reductions,
}

impl Variant {
    /// Every variant the engine can build: f16 weights exist in the GPU family only; either
    /// family takes either reductions.
    pub const ALL: [Variant; 6] = {
        use Kernels::{Cpu, Gpu};
        use Reductions::{Subgroup, Workgroup};
        use WeightFormat::{F16, F32};
        [
            Variant::new(Cpu, F32, Workgroup),
            Variant::new(Gpu, F32, Workgroup),
            Variant::new(Gpu, F16, Workgroup),
            Variant::new(Cpu, F32, Subgroup),
            Variant::new(Gpu, F32, Subgroup),
            Variant::new(Gpu, F16, Subgroup),
        ]
    };

    pub const fn new(kernels: Kernels, weights: WeightFormat, reductions: Reductions) -> Variant {
        Variant {
            kernels,
            weights,
            reductions,
        }
    }

    /// The family with f32 weights and workgroup reductions (the default of each family).
    pub const fn family(kernels: Kernels) -> Variant {
        Variant::new(kernels, WeightFormat::F32, Reductions::Workgroup)
    }

    /// `cpu`, `gpu-f16`, `gpu-subgroup`, `gpu-f16-subgroup`, ...: the family, then what differs
    /// from its default.
    pub fn label(self) -> String {
        let mut s = self.kernels.label().to_string();
        if self.weights == WeightFormat::F16 {
            s.push_str("-f16");
        }
        if self.reductions == Reductions::Subgroup {
            s.push_str("-subgroup");
        }
        s
    }

    /// The device features its modules need.
    pub fn features(self) -> wgpu::Features {
        self.reductions.features()
    }
}

/// Which WGSL compiler reads the text. They disagree on one line: Chromium's Tint requires
/// `enable subgroups;` before a module uses subgroup built-ins, naga 30 rejects that directive
/// (not implemented) and takes the built-ins from the device feature alone.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Compiler {
    /// wgpu on native backends.
    Naga,
    /// A browser's WebGPU (wgpu on wasm hands the text over as it is).
    Browser,
}

impl Compiler {
    /// The compiler of this build's wgpu.
    pub const HOST: Compiler = if cfg!(target_arch = "wasm32") {
        Compiler::Browser
    } else {
        Compiler::Naga
    };
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reductions_resolve_from_option_then_environment() {
        assert_eq!(
            Reductions::resolve(None, Some(" Subgroup ")).unwrap(),
            Reductions::Subgroup
        );
        assert_eq!(
            Reductions::resolve(None, None).unwrap(),
            Reductions::Workgroup
        );
        assert_eq!(
            Reductions::resolve(None, Some("")).unwrap(),
            Reductions::Workgroup
        );
        assert_eq!(
            Reductions::resolve(Some(Reductions::Workgroup), Some("subgroup")).unwrap(),
            Reductions::Workgroup
        );
        let err = Reductions::resolve(None, Some("warp"))
            .unwrap_err()
            .to_string();
        assert!(err.contains("ASCENT_REDUCTIONS=warp"), "{err}");
    }

    #[test]
    fn every_variant_has_its_own_label() {
        let labels: std::collections::BTreeSet<String> =
            Variant::ALL.iter().map(|v| v.label()).collect();
        assert_eq!(labels.len(), Variant::ALL.len());
        assert_eq!(Variant::family(Kernels::Gpu).label(), "gpu");
        assert_eq!(Variant::ALL[5].label(), "gpu-f16-subgroup");
        assert!(Variant::ALL
            .iter()
            .all(|v| v.kernels == Kernels::Gpu || v.weights == WeightFormat::F32));
    }
}
