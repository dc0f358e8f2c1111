//! `--backend` on the command line, and the [`Predictor`] it builds (said on stderr).

use ascent::{History, Predictions, Predictor, PredictorOptions, Weights};

/// Which implementation runs the forward pass.
#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum Backend {
    /// The WGSL engine on a GPU adapter, software ones (llvmpipe, lavapipe, SwiftShader) included.
    Gpu,
    /// The native f32 CPU backend (all cores).
    Cpu,
    /// The f64 CPU reference (slow; the numerical oracle).
    Reference,
    /// The faster of a hardware GPU (when one exists) and the native CPU backend, timed on a
    /// forward pass at start-up (under a second); the CPU backend when there is no GPU.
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

/// `ASCENT_AUTO_SOFTWARE=1`: `--backend auto` also measures a software adapter (llvmpipe,
/// lavapipe) against the CPU backend when there is no hardware one (for tests, and to see it lose).
pub const AUTO_SOFTWARE_ENV: &str = "ASCENT_AUTO_SOFTWARE";

/// Builds the predictor and says on stderr which backend runs (and, for `auto`, what it measured
/// or why the GPU was passed over).
pub fn open(
    weights: &Weights,
    backend: Backend,
    opts: &PredictorOptions,
) -> anyhow::Result<Predictor> {
    Ok(open_reporting(weights, backend, opts)?.0)
}

/// [`open`], with `auto`'s line (the measurement, or why the GPU was passed over) for `watch`'s
/// status; `None` for the other backends.
pub fn open_reporting(
    weights: &Weights,
    backend: Backend,
    opts: &PredictorOptions,
) -> anyhow::Result<(Predictor, Option<String>)> {
    let (p, line) = match backend {
        Backend::Auto => {
            let mut opts = opts.clone();
            opts.auto.software |= std::env::var_os(AUTO_SOFTWARE_ENV).is_some_and(|v| v == "1");
            let (p, report) = Predictor::choose(weights, &opts)?;
            let line = report.line();
            match (&report.measured, &line) {
                (Some(_), Some(line)) => eprintln!("backend auto: {line}"),
                (_, Some(line)) => {
                    eprintln!("backend auto: {line}; running the native CPU backend")
                }
                _ => {}
            }
            (p, line)
        }
        b => (Predictor::new(weights, b.into(), opts)?, None),
    };
    eprintln!("backend: {}", p.describe());
    Ok((p, line))
}

/// Forecasts `histories` with `p`, which `open` built for `backend`. Under `auto` a GPU failure
/// on this batch (a device limit, say) moves `p` to the native CPU backend, said on stderr,
/// instead of failing the command; an explicit `--backend gpu` fails with the GPU's error.
pub fn predict(
    p: &mut Predictor,
    backend: Backend,
    weights: &Weights,
    opts: &PredictorOptions,
    histories: &[History],
) -> anyhow::Result<Predictions> {
    if backend != Backend::Auto {
        return Ok(p.predict(histories)?);
    }
    let (predictions, why) = p.predict_or_fall_back(weights, opts, histories)?;
    if let Some(why) = why {
        eprintln!("backend auto: {why}; running the native CPU backend");
        eprintln!("backend: {}", p.describe());
    }
    Ok(predictions)
}
