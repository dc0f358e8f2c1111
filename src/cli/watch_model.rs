//! The model a watch runs, named in each update's `status.model`, and its live reload
//! (docs/LIVE.md, "New weights, live"): `--weights F` is looked at every `--weights-poll-s` and
//! read again when it was replaced (an atomic rename: another inode, length or time) or on
//! SIGHUP, always between two updates. A file that does not load, whose model has another shape
//! (the tracker's histories are of one shape) or that does not fit the scene the running model
//! fits, leaves the running model in place, said on stderr and in the status. Tracks and tiers
//! are the session's, so a reload keeps them; the next update runs the new model.

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};

use serde::Serialize;
use sha2::{Digest, Sha256};

use ascent::Weights;

/// What names a model: where it came from, its file's SHA-256, when it was loaded and the real
/// fields it trained at.
#[derive(Clone, Debug, Serialize)]
pub struct ModelInfo {
    /// The `--weights` path, or `embedded NAME`.
    pub name: String,
    pub sha256: String,
    /// Wall-clock time it was loaded, s since the epoch.
    pub loaded_at_s: f64,
    /// The fields whose recordings trained it (empty: only its config's scene).
    pub fields: Vec<String>,
}

impl ModelInfo {
    pub fn new(name: String, bytes: &[u8], w: &Weights) -> ModelInfo {
        let loaded_at_s = std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .map_or(0.0, |d| d.as_secs_f64());
        ModelInfo {
            name,
            sha256: hex(&Sha256::digest(bytes)),
            loaded_at_s,
            fields: w.fields.iter().map(|s| s.name.clone()).collect(),
        }
    }
}

fn hex(bytes: &[u8]) -> String {
    bytes.iter().map(|b| format!("{b:02x}")).collect()
}

/// `status.model`: the model in use and what its reloads did.
#[derive(Clone, Debug, Serialize)]
pub struct ModelStatus {
    #[serde(flatten)]
    pub info: ModelInfo,
    /// Reloads taken since the start.
    pub reloads: u64,
    /// Reloads refused (the running model kept), and why the last one was.
    pub refused: u64,
    pub last_refused: Option<String>,
}

impl ModelStatus {
    pub fn new(info: ModelInfo) -> ModelStatus {
        ModelStatus {
            info,
            reloads: 0,
            refused: 0,
            last_refused: None,
        }
    }
}

/// Set by the SIGHUP handler, taken by [`Reloader::due`].
static HANGUP: AtomicBool = AtomicBool::new(false);

#[cfg(unix)]
extern "C" fn on_hangup(_: libc::c_int) {
    // Only an atomic store: what a signal handler may do.
    HANGUP.store(true, Ordering::SeqCst);
}

/// From now on SIGHUP asks for a reload instead of ending the process.
pub fn catch_hangup() {
    #[cfg(unix)]
    // SAFETY: the handler only stores to an atomic, which is async-signal-safe.
    unsafe {
        libc::signal(
            libc::SIGHUP,
            on_hangup as extern "C" fn(libc::c_int) as libc::sighandler_t,
        );
    }
}

/// What tells a file was replaced: its length, modification time and (on unix) inode.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Stamp {
    len: u64,
    modified: Option<std::time::SystemTime>,
    inode: u64,
}

/// The file's stamp, if it can be read.
pub fn stamp(path: &Path) -> Option<Stamp> {
    let m = std::fs::metadata(path).ok()?;
    #[cfg(unix)]
    let inode = std::os::unix::fs::MetadataExt::ino(&m);
    #[cfg(not(unix))]
    let inode = 0;
    Some(Stamp {
        len: m.len(),
        modified: m.modified().ok(),
        inode,
    })
}

/// When to read the weights file again.
pub struct Reloader {
    path: Option<PathBuf>,
    last: Option<Stamp>,
    looked: web_time::Instant,
    poll_s: f64,
}

impl Reloader {
    /// Watches `path` (none: an embedded model, which only SIGHUP names, to no effect) every
    /// `poll_s` of wall-clock time.
    pub fn new(path: Option<&Path>, poll_s: f64) -> anyhow::Result<Reloader> {
        let range = super::watch_fields::POLL_S_RANGE;
        anyhow::ensure!(
            (range.0..=range.1).contains(&poll_s),
            "--weights-poll-s {poll_s}: it must be between {} and {} s",
            range.0,
            range.1
        );
        Ok(Reloader {
            path: path.map(Path::to_path_buf),
            last: path.and_then(stamp),
            looked: web_time::Instant::now(),
            poll_s,
        })
    }

    pub fn path(&self) -> Option<&Path> {
        self.path.as_deref()
    }

    /// A look, when one is due (every `poll_s`, or at once after a SIGHUP): whether a SIGHUP
    /// came and whether the file changed since the last look (a missing file is no change: a
    /// rename in progress, or a mistake the next look sees mended).
    pub fn tick(&mut self) -> Option<Tick> {
        let hangup = HANGUP.swap(false, Ordering::SeqCst);
        if !hangup && self.looked.elapsed().as_secs_f64() < self.poll_s {
            return None;
        }
        self.looked = web_time::Instant::now();
        let mut changed = false;
        if let Some(s) = self.path.as_deref().and_then(stamp) {
            if self.last.as_ref() != Some(&s) {
                self.last = Some(s);
                changed = true;
            }
        }
        Some(Tick { hangup, changed })
    }
}

/// One look of the [`Reloader`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Tick {
    /// A SIGHUP came: every weights file is read again.
    pub hangup: bool,
    /// The `--weights` file was replaced.
    pub changed: bool,
}

/// Reads `path` as the watch's model if it may replace `running`: the same shape, and (where
/// `scene` is given and the running model fits it) fitting the scene.
pub fn candidate(
    path: &Path,
    running: &Weights,
    scene: Option<&ascent::Scene>,
) -> anyhow::Result<(Weights, ModelInfo)> {
    let bytes =
        ascent::files::read_limited(path, ascent::files::MAX_WEIGHTS_FILE_BYTES, "weights file")?;
    let w = Weights::from_bytes(&bytes, &path.display().to_string())?;
    let (a, b) = (&running.config, &w.config);
    anyhow::ensure!(
        super::watch_fields::same_shape(a, b),
        "{}: its model reads {} × {} s of history and forecasts {} modes of {} × {} s, the running one {} × {} s and {} of {} × {} s: a reload keeps the shape",
        path.display(),
        b.hist_len, b.hist_dt_s, b.modes, b.fut_len, b.fut_dt_s,
        a.hist_len, a.hist_dt_s, a.modes, a.fut_len, a.fut_dt_s
    );
    if let Some(s) = scene {
        use ascent::weights::fields::mismatch;
        if mismatch(s, &a.scene, &running.fields).is_none() {
            if let Some(why) = mismatch(s, &b.scene, &w.fields) {
                anyhow::bail!("{}: {why}", path.display());
            }
        }
    }
    let info = ModelInfo::new(path.display().to_string(), &bytes, &w);
    Ok((w, info))
}

/// The watch's first model (`--weights F` or `--model NAME`) and its identity, from one read.
pub fn load(model: &super::ModelArgs) -> anyhow::Result<(Weights, ModelInfo)> {
    Ok(match &model.weights {
        Some(p) => {
            let bytes = ascent::files::read_limited(
                p,
                ascent::files::MAX_WEIGHTS_FILE_BYTES,
                "weights file",
            )?;
            let w = Weights::from_bytes(&bytes, &p.display().to_string())?;
            let info = ModelInfo::new(p.display().to_string(), &bytes, &w);
            (w, info)
        }
        None => {
            let w = model.load()?;
            let m = model.model.unwrap_or(ascent::weights::Embedded::H11K5);
            let info = ModelInfo::new(format!("embedded {}", m.name()), m.bytes(), &w);
            (w, info)
        }
    })
}
