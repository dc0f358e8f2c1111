//! Which family of kernels runs the forward pass: the one shaped for Mesa's CPU drivers or the
//! one shaped for GPUs (docs/GPU.md). The planner picks by adapter; an engine option or the
//! environment variable [`KERNELS_ENV`] forces either on any adapter.
//!
//! - [`Kernels::Cpu`]: weights in PyTorch layout (out × in); each invocation owns output columns
//!   and reads its own weight row, shared by a block of 12 activation rows. On a SIMD CPU
//!   driver the load instructions are what costs, and a broadcast activation read is one load.
//!   One aircraft per workgroup.
//! - [`Kernels::Gpu`]: weights transposed at load (in × out), so the invocations of a
//!   workgroup read neighbouring words of one weight row (coalesced); each invocation owns a
//!   register block of 8 rows × 4 columns (a remainder of up to 4 rows as 4 × 4); as many aircraft per workgroup as the adapter's
//!   workgroup memory holds (up to [`GPU_MAX_TILE`]), their token rows going through each
//!   linear together, so one weight read serves all of them; attention projects the tile's
//!   aircraft together too.

use super::env_choice::EnvChoice;
use crate::error::{Error, Result};

/// The environment variable that forces a family when the engine option is
/// [`KernelChoice::Auto`]: `cpu` or `gpu` (anything else is an error, not a silent default).
pub const KERNELS_ENV: &str = "ASCENT_KERNELS";

/// Most aircraft per workgroup the GPU family plans for: beyond this the token rows of a tile
/// exceed what one workgroup's invocations cover in a few passes, and a batch of a few hundred
/// aircraft would leave most of a GPU's multiprocessors idle.
pub const GPU_MAX_TILE: usize = 8;

/// Invocations per workgroup of the GPU family unless told otherwise (capped by the adapter):
/// a linear over a tile of 3 aircraft at D = 128 is 5 row blocks (33 rows: four of 8, one of 4)
/// × 32 column blocks = 160 register blocks, all in one pass of the invocations.
pub const GPU_WORKGROUP_SIZE: u32 = 256;

/// Rows of the GPU family's register blocks in its linear (`BLOCK_ROWS`, a pipeline override of
/// `shaders/linear_gpu.wgsl`). Eight on GPUs: each weight read serves 8 rows, which halves the
/// weight traffic through L1 that bounds 4-row blocks there (docs/GPU.md; a bound, not yet a
/// measurement: the device check measures both). Four on CPU adapters, where the 32
/// accumulators cost more than the loads they save (measured on lavapipe: BENCHMARKS.md).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum BlockRows {
    Four,
    #[default]
    Eight,
}

/// The environment variable that picks [`BlockRows`] when the engine option does not: `4` or `8`.
pub const BLOCK_ROWS_ENV: &str = "ASCENT_BLOCK_ROWS";

impl BlockRows {
    /// 4 or 8.
    pub fn rows(self) -> u32 {
        match self {
            BlockRows::Four => 4,
            BlockRows::Eight => 8,
        }
    }

    /// The height an adapter gets unless told: four on CPU adapters, eight elsewhere.
    pub fn for_adapter(info: &wgpu::AdapterInfo) -> BlockRows {
        match info.device_type {
            wgpu::DeviceType::Cpu => BlockRows::Four,
            _ => BlockRows::Eight,
        }
    }

    /// The option if given, else [`BLOCK_ROWS_ENV`] (`env`, if set), else the adapter's
    /// ([`for_adapter`](Self::for_adapter)).
    pub fn resolve(
        option: Option<BlockRows>,
        env: Option<&str>,
        info: &wgpu::AdapterInfo,
    ) -> Result<BlockRows> {
        EnvChoice {
            var: BLOCK_ROWS_ENV,
            what: "register block height",
            choices: &[("4", BlockRows::Four), ("8", BlockRows::Eight)],
        }
        .resolve(option, env, BlockRows::for_adapter(info))
    }
}

/// A kernel family.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Kernels {
    /// Shaped for Mesa's CPU drivers (llvmpipe, lavapipe, SwiftShader).
    Cpu,
    /// Shaped for GPUs.
    Gpu,
}

impl Kernels {
    /// `cpu` or `gpu`.
    pub fn label(self) -> &'static str {
        match self {
            Kernels::Cpu => "cpu",
            Kernels::Gpu => "gpu",
        }
    }

    /// Parses `cpu` or `gpu`.
    pub fn parse(s: &str) -> Result<Kernels> {
        match s.trim().to_ascii_lowercase().as_str() {
            "cpu" => Ok(Kernels::Cpu),
            "gpu" => Ok(Kernels::Gpu),
            other => Err(Error::Gpu(format!(
                "unknown kernel family `{other}`: expected cpu or gpu"
            ))),
        }
    }

    /// The family an adapter gets by default: CPU adapters keep the CPU-shaped kernels.
    pub fn for_adapter(info: &wgpu::AdapterInfo) -> Kernels {
        match info.device_type {
            wgpu::DeviceType::Cpu => Kernels::Cpu,
            _ => Kernels::Gpu,
        }
    }
}

impl std::fmt::Display for Kernels {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.label())
    }
}

/// How the engine picks its kernel family.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum KernelChoice {
    /// [`KERNELS_ENV`] when it is set, else by adapter ([`Kernels::for_adapter`]).
    #[default]
    Auto,
    /// This family on any adapter, whatever the environment says.
    Force(Kernels),
}

impl KernelChoice {
    /// The family for an adapter; `env` is the value of [`KERNELS_ENV`] if set.
    pub fn resolve(self, info: &wgpu::AdapterInfo, env: Option<&str>) -> Result<Kernels> {
        match (self, env) {
            (KernelChoice::Force(k), _) => Ok(k),
            (KernelChoice::Auto, Some(v)) if !v.trim().is_empty() => {
                Kernels::parse(v).map_err(|e| Error::Gpu(format!("{KERNELS_ENV}={v}: {e}")))
            }
            (KernelChoice::Auto, _) => Ok(Kernels::for_adapter(info)),
        }
    }

    /// [`resolve`](Self::resolve) with this process's environment.
    pub fn resolve_env(self, info: &wgpu::AdapterInfo) -> Result<Kernels> {
        let env = std::env::var(KERNELS_ENV).ok();
        self.resolve(info, env.as_deref())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn info(device_type: wgpu::DeviceType) -> wgpu::AdapterInfo {
        wgpu::AdapterInfo::new(device_type, wgpu::Backend::Vulkan)
    }

    #[test]
    fn block_rows_resolve_from_option_then_environment_then_adapter() {
        let (cpu, gpu) = (
            info(wgpu::DeviceType::Cpu),
            info(wgpu::DeviceType::DiscreteGpu),
        );
        assert_eq!(
            BlockRows::resolve(None, None, &gpu).unwrap(),
            BlockRows::Eight
        );
        assert_eq!(
            BlockRows::resolve(None, None, &cpu).unwrap(),
            BlockRows::Four
        );
        assert_eq!(
            BlockRows::resolve(None, Some(""), &cpu).unwrap(),
            BlockRows::Four
        );
        assert_eq!(
            BlockRows::resolve(None, Some(" 4 "), &gpu).unwrap(),
            BlockRows::Four
        );
        assert_eq!(
            BlockRows::resolve(None, Some("8"), &cpu).unwrap(),
            BlockRows::Eight
        );
        assert_eq!(
            BlockRows::resolve(Some(BlockRows::Eight), Some("4"), &cpu).unwrap(),
            BlockRows::Eight
        );
        let err = BlockRows::resolve(None, Some("16"), &gpu)
            .unwrap_err()
            .to_string();
        assert!(err.contains("ASCENT_BLOCK_ROWS=16"), "{err}");
    }

    #[test]
    fn the_adapter_picks_unless_forced() {
        let cpu = info(wgpu::DeviceType::Cpu);
        let gpu = info(wgpu::DeviceType::DiscreteGpu);
        let auto = KernelChoice::Auto;
        assert_eq!(auto.resolve(&cpu, None).unwrap(), Kernels::Cpu);
        assert_eq!(auto.resolve(&gpu, None).unwrap(), Kernels::Gpu);
        assert_eq!(
            auto.resolve(&info(wgpu::DeviceType::IntegratedGpu), None)
                .unwrap(),
            Kernels::Gpu
        );
        assert_eq!(auto.resolve(&cpu, Some("gpu")).unwrap(), Kernels::Gpu);
        assert_eq!(auto.resolve(&gpu, Some(" CPU ")).unwrap(), Kernels::Cpu);
        assert_eq!(auto.resolve(&gpu, Some("")).unwrap(), Kernels::Gpu);
        // An explicit choice wins over the environment.
        let forced = KernelChoice::Force(Kernels::Cpu);
        assert_eq!(forced.resolve(&gpu, Some("gpu")).unwrap(), Kernels::Cpu);
        let err = auto.resolve(&gpu, Some("fast")).unwrap_err().to_string();
        assert!(
            err.contains("ASCENT_KERNELS=fast") && err.contains("cpu or gpu"),
            "{err}"
        );
    }
}
