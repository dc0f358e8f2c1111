//! Shared test helpers: realistic random tracks, small configs, one tolerance rule, scratch dirs.
#![allow(dead_code)]

use std::ops::Deref;
use std::path::{Path, PathBuf};

use ascent::Config;

pub mod cockpit_check;

// Not every test binary uses them (the same reason as the `dead_code` allowance above).
#[allow(unused_imports)]
pub use ascent::bench::{random_track, random_tracks};

/// A scratch directory for one test, `ascent-NAME-PID` under the system's temp dir: emptied when
/// created, removed when dropped. A failing (panicking) test keeps it and prints where, for a look.
/// Hold it for as long as the test uses its files (and until any child writing there has ended).
pub struct Scratch {
    path: PathBuf,
}

impl Scratch {
    /// `name` must be unique among the tests of one binary (they run in parallel).
    pub fn new(name: &str) -> Scratch {
        let path = std::env::temp_dir().join(format!("ascent-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&path);
        std::fs::create_dir_all(&path).unwrap_or_else(|e| panic!("create {}: {e}", path.display()));
        Scratch { path }
    }

    pub fn path(&self) -> &Path {
        &self.path
    }

    pub fn join(&self, p: impl AsRef<Path>) -> PathBuf {
        self.path.join(p)
    }
}

impl Deref for Scratch {
    type Target = Path;
    fn deref(&self) -> &Path {
        &self.path
    }
}

impl AsRef<Path> for Scratch {
    fn as_ref(&self) -> &Path {
        &self.path
    }
}

impl Drop for Scratch {
    fn drop(&mut self) {
        if std::thread::panicking() {
            eprintln!("scratch directory kept for a look: {}", self.path.display());
        } else {
            let _ = std::fs::remove_dir_all(&self.path);
        }
    }
}

/// Prints and returns a fixed seed, so a failure names the seed that reproduces it.
pub fn seed(name: &str, s: u64) -> u64 {
    eprintln!("{name}: seed {s}");
    s
}

/// A small config for fast tests; shapes differ from the default so layout bugs show.
pub fn small_config() -> Config {
    Config::small()
}

/// The parity matrix's other shapes: 4 tokens of history 5 s apart (the 0.2 Hz setting)...
#[allow(dead_code)]
pub fn short_history_config() -> Config {
    Config {
        hist_len: 4,
        hist_dt_s: 5.0,
        ..Config::default()
    }
}

/// ... and a model half as wide (D = 64).
#[allow(dead_code)]
pub fn narrow_config() -> Config {
    Config {
        d_model: 64,
        n_heads: 4,
        head_hidden: 128,
        ffn_dim: 128,
        ..Config::default()
    }
}

/// Relative and absolute tolerance: |a − e| ≤ abs + rel·|e|. NaN always fails.
#[derive(Clone, Copy, Debug)]
pub struct Tolerance {
    pub rel: f64,
    pub abs: f64,
}

impl Tolerance {
    /// Stage-by-stage comparison of f32 kernels against the f64 reference.
    pub const STAGE: Tolerance = Tolerance {
        rel: 1e-4,
        abs: 1e-5,
    };
    /// Final positions in km.
    pub const POSITION_KM: Tolerance = Tolerance {
        rel: 0.0,
        abs: 1e-4,
    };
    /// Exact up to f64 rounding.
    pub const EXACT: Tolerance = Tolerance {
        rel: 1e-12,
        abs: 1e-12,
    };

    /// Panics with the count of failures, the worst index, actual and expected.
    pub fn check(&self, what: &str, actual: &[f64], expected: &[f64]) {
        assert_eq!(actual.len(), expected.len(), "{what}: lengths differ");
        let mut fails = 0;
        let mut worst: Option<(usize, f64)> = None;
        for (i, (&a, &e)) in actual.iter().zip(expected).enumerate() {
            let err = (a - e).abs();
            let bound = self.abs + self.rel * e.abs();
            let excess = if a.is_nan() || e.is_nan() {
                f64::INFINITY
            } else {
                err / bound
            };
            if excess.is_nan() || excess > 1.0 {
                fails += 1;
            }
            if worst.is_none_or(|(_, w)| excess > w) {
                worst = Some((i, excess));
            }
        }
        if fails > 0 {
            let (i, _) = worst.unwrap();
            panic!(
                "{what}: {fails} of {} values out of tolerance {self:?}; worst at {i}: actual {} expected {}",
                actual.len(),
                actual[i],
                expected[i]
            );
        }
    }
}

/// A GPU engine for `weights`, or `None` (with a loud message) when this machine has no adapter.
/// With `ASCENT_REQUIRE_GPU=1` (CI) a missing adapter fails the test instead.
pub fn gpu_engine(
    weights: &ascent::Weights,
    opts: &ascent::gpu::EngineOptions,
) -> Option<ascent::gpu::Engine> {
    match ascent::gpu::Engine::new(weights, opts) {
        Ok(e) => {
            eprintln!(
                "GPU: {} ({:?}), path {}, {} kernels, tile {}, WG {}",
                e.adapter_info().name,
                e.adapter_info().backend,
                e.path(),
                e.kernels(),
                e.plan().tile,
                e.workgroup_size()
            );
            Some(e)
        }
        Err(err) => {
            let required = std::env::var("ASCENT_REQUIRE_GPU").is_ok_and(|v| v == "1");
            if required {
                panic!("ASCENT_REQUIRE_GPU=1 but no GPU engine could be built: {err}");
            }
            eprintln!("SKIPPED: no GPU adapter ({err}); set ASCENT_REQUIRE_GPU=1 to fail instead");
            None
        }
    }
}

/// Checks aircraft `check` of a backend's forecasts against the f64 reference: positions within
/// 1e-4 km, probabilities within 1e-5.
pub fn check_against_reference(
    w: &ascent::Weights,
    hs: &[ascent::History],
    got: &ascent::Predictions,
    check: &[usize],
) {
    let c = &w.config;
    let per = c.modes * c.fut_len;
    let f64s = |v: &[f32]| v.iter().map(|&x| x as f64).collect::<Vec<f64>>();
    for &b in check {
        let s = ascent::cpu::stages(w, &hs[b]);
        let pos: Vec<f64> = got.positions[b * per..(b + 1) * per]
            .iter()
            .flat_map(|p| f64s(p))
            .collect();
        let want: Vec<f64> = s.scene_traj.iter().flatten().copied().collect();
        Tolerance::POSITION_KM.check(&format!("aircraft {b}: positions (km)"), &pos, &want);
        let prob = f64s(&got.probabilities[b * c.modes..(b + 1) * c.modes]);
        Tolerance {
            rel: 0.0,
            abs: 1e-5,
        }
        .check(
            &format!("aircraft {b}: probabilities"),
            &prob,
            &s.probabilities,
        );
    }
}

/// `w` with the linear weight matrices rounded to f16 and back (round to nearest even): what
/// the f16 weight format stores, so the f64 reference of these weights is what an f16 kernel
/// must match to f32 accuracy.
#[allow(dead_code)]
pub fn linear_weights_rounded_to_f16(w: &ascent::Weights) -> ascent::Weights {
    let mut r = w.clone();
    let names: Vec<String> = w
        .tensors()
        .keys()
        .filter(|n| ascent::gpu::packed::is_linear_weight(n))
        .cloned()
        .collect();
    for n in names {
        for v in &mut r.get_mut(&n).data {
            *v = half::f16::from_f32(*v).to_f32();
        }
    }
    r
}

/// Runs this build's `ascent` with `args`, stdout and stderr captured; killed, and the test
/// failed, after `limit`. Both pipes are drained while it runs: a child writing more than a
/// pipe holds (64 KiB) would otherwise wait for a reader for ever.
pub fn ascent_bounded(args: &[&str], limit: std::time::Duration) -> std::process::Output {
    use std::io::Read;
    use std::process::{Command, Stdio};
    let mut child = Command::new(env!("CARGO_BIN_EXE_ascent"))
        .args(args)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let drain = |mut r: Box<dyn Read + Send>| {
        std::thread::spawn(move || {
            let mut v = Vec::new();
            let _ = r.read_to_end(&mut v);
            v
        })
    };
    let out = drain(Box::new(child.stdout.take().unwrap()));
    let err = drain(Box::new(child.stderr.take().unwrap()));
    let start = std::time::Instant::now();
    let status = loop {
        if let Some(status) = child.try_wait().unwrap() {
            break status;
        }
        if start.elapsed() > limit {
            let _ = child.kill();
            panic!("ascent {args:?} ran for over {limit:?}");
        }
        std::thread::sleep(std::time::Duration::from_millis(20));
    };
    std::process::Output {
        status,
        stdout: out.join().unwrap(),
        stderr: err.join().unwrap(),
    }
}
