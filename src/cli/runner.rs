//! `--backend` on the command line, and the [`Predictor`] it builds (said on stderr).

use ascent::{Predictor, PredictorOptions, Weights};

/// Which implementation runs the forward pass.
#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum Backend {
    /// The WGSL engine on a GPU adapter, software ones (llvmpipe, lavapipe, SwiftShader) included.
    Gpu,
    /// The native f32 CPU backend (all cores).
    Cpu,
    /// The f64 CPU reference (slow; the numerical oracle).
    Reference,
    /// A hardware GPU when one exists, otherwise the native CPU backend.
    Auto,
}

impl From<Backend> for ascent::Backend {
    fn from(b: Backend) -> ascent::Backend {
        match b {
            Backend::Gpu => ascent::Backend::Gpu,
            Backend::Cpu => ascent::Backend::Cpu,
            Backend::Reference => ascent::Backend::Reference,
            Backend::Auto => ascent::Backend::Auto,
        }
    }
}

/// Builds the predictor and says on stderr which backend runs (and, for `auto`, why the GPU was
/// passed over).
pub fn open(
    weights: &Weights,
    backend: Backend,
    opts: &PredictorOptions,
) -> anyhow::Result<Predictor> {
    let p = match backend {
        Backend::Auto => {
            let (p, why) = Predictor::auto(weights, opts)?;
            if let Some(why) = why {
                eprintln!("backend auto: {why}; running the native CPU backend");
            }
            p
        }
        b => Predictor::new(weights, b.into(), opts)?,
    };
    eprintln!("backend: {}", p.describe());
    Ok(p)
}
