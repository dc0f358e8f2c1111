//! Files the user names. Reading has a size limit: a path may name a device (`/dev/zero`), a pipe
//! or a file far larger than any track or weights file, and `std::fs::read` would read it until
//! memory runs out (docs/LIMITS.md lists the limits). Writing is atomic: a file appears whole or
//! not at all.

use std::io::{Read, Write};
use std::path::{Path, PathBuf};

use crate::error::{Error, Result};

/// The largest scene file or geodetic CSV read (about 20 M rows of TrajAir text).
pub const MAX_TRACK_FILE_BYTES: u64 = 1 << 30;
/// The largest weights file read (the parameter limit as f32, plus the header).
pub const MAX_WEIGHTS_FILE_BYTES: u64 = 512 << 20;

/// Opens a file the user named for reading, the one way every input is opened: a regular file
/// or a pipe (FIFO) is opened, anything else (a device such as `/dev/zero`, a directory, a
/// socket) is refused by name. A FIFO is opened without blocking, so one that has no writer
/// reads as empty instead of hanging in `open`; once open, reads block as usual.
pub fn open_input(path: &Path) -> Result<std::fs::File> {
    let refuse = |kind: &str| {
        Error::io(
            path,
            std::io::Error::new(
                std::io::ErrorKind::InvalidInput,
                format!("is {kind}, not a file: inputs are regular files or pipes"),
            ),
        )
    };
    let meta = std::fs::metadata(path).map_err(|e| Error::io(path, e))?;
    if let Some(kind) = not_a_file(&meta) {
        return Err(refuse(kind));
    }
    let file = open_nonblocking(path).map_err(|e| Error::io(path, e))?;
    // The path could have been replaced between the two looks: the open file decides.
    let meta = file.metadata().map_err(|e| Error::io(path, e))?;
    if let Some(kind) = not_a_file(&meta) {
        return Err(refuse(kind));
    }
    Ok(file)
}

/// What `meta` is when it is neither a regular file nor a FIFO.
fn not_a_file(meta: &std::fs::Metadata) -> Option<&'static str> {
    let t = meta.file_type();
    if t.is_file() {
        return None;
    }
    #[cfg(unix)]
    {
        use std::os::unix::fs::FileTypeExt;
        if t.is_fifo() {
            return None;
        }
        if t.is_char_device() || t.is_block_device() {
            return Some("a device");
        }
        if t.is_socket() {
            return Some("a socket");
        }
    }
    Some(if t.is_dir() {
        "a folder"
    } else {
        "not a regular file"
    })
}

#[cfg(unix)]
fn open_nonblocking(path: &Path) -> std::io::Result<std::fs::File> {
    use std::os::unix::fs::OpenOptionsExt;
    use std::os::unix::io::AsRawFd;
    let file = std::fs::OpenOptions::new()
        .read(true)
        .custom_flags(libc::O_NONBLOCK)
        .open(path)?;
    // Back to blocking reads: only the open must not wait for a writer.
    // SAFETY: fcntl on a descriptor this function owns, with flags it read from it.
    let fd = file.as_raw_fd();
    let flags = unsafe { libc::fcntl(fd, libc::F_GETFL) };
    if flags < 0 || unsafe { libc::fcntl(fd, libc::F_SETFL, flags & !libc::O_NONBLOCK) } < 0 {
        return Err(std::io::Error::last_os_error());
    }
    Ok(file)
}

#[cfg(not(unix))]
fn open_nonblocking(path: &Path) -> std::io::Result<std::fs::File> {
    std::fs::File::open(path)
}

/// Whether `a` and `b` name the same file, existing or not: the same inode when both exist
/// (through symlinks, `..` and hard links), else the same canonical folder and name.
pub fn same_file(a: &Path, b: &Path) -> bool {
    #[cfg(unix)]
    if let (Ok(x), Ok(y)) = (std::fs::metadata(a), std::fs::metadata(b)) {
        use std::os::unix::fs::MetadataExt;
        return x.dev() == y.dev() && x.ino() == y.ino();
    }
    let canon = |p: &Path| -> Option<PathBuf> {
        if let Ok(c) = p.canonicalize() {
            return Some(c);
        }
        let parent = p
            .parent()
            .filter(|q| !q.as_os_str().is_empty())
            .unwrap_or(Path::new("."));
        Some(parent.canonicalize().ok()?.join(p.file_name()?))
    };
    matches!((canon(a), canon(b)), (Some(x), Some(y)) if x == y)
}

/// Refuses outputs that would touch an input or each other, before anything is opened: each
/// `(flag, path)` of `outputs` against every input and every other output.
pub fn check_outputs(inputs: &[(&str, &Path)], outputs: &[(&str, &Path)]) -> Result<()> {
    for (i, (flag, out)) in outputs.iter().enumerate() {
        let others = inputs.iter().chain(&outputs[..i]);
        if let Some((other, _)) = others.clone().find(|(_, p)| same_file(out, p)) {
            let role = if inputs.iter().any(|(f, _)| f == other) {
                "the input"
            } else {
                "the output"
            };
            return Err(Error::io(
                *out,
                std::io::Error::new(
                    std::io::ErrorKind::InvalidInput,
                    format!("{flag} names the same file as {role} {other}: nothing was written"),
                ),
            ));
        }
    }
    Ok(())
}

/// The error of an input larger than `limit`.
fn too_large(path: &Path, limit: u64, what: &str) -> Error {
    Error::io(
        path,
        std::io::Error::new(
            std::io::ErrorKind::InvalidData,
            format!(
                "larger than the {} MiB limit of a {what} (docs/LIMITS.md)",
                limit >> 20
            ),
        ),
    )
}

/// The whole of `path` (opened by [`open_input`]), or an error naming it if it holds more than
/// `limit` bytes: a regular file by its size before anything is read, a pipe as it is read.
pub fn read_limited(path: &Path, limit: u64, what: &str) -> Result<Vec<u8>> {
    let file = open_input(path)?;
    let meta = file.metadata().map_err(|e| Error::io(path, e))?;
    if meta.is_file() && meta.len() > limit {
        return Err(too_large(path, limit, what));
    }
    let mut bytes = Vec::new();
    file.take(limit + 1)
        .read_to_end(&mut bytes)
        .map_err(|e| Error::io(path, e))?;
    if bytes.len() as u64 > limit {
        return Err(too_large(path, limit, what));
    }
    Ok(bytes)
}

/// Writes `bytes` to `path` so that it appears whole or not at all: through a temporary file in
/// the same folder, synced, then renamed over it. A symlink is written through to its target (the
/// link stays a link); a path that is not a regular file (a FIFO, `/dev/stdout`) is written in
/// place, since renaming over it would replace the device with a file; a replaced file keeps its
/// permissions.
pub fn write_atomically(path: &Path, bytes: &[u8]) -> Result<()> {
    replace(path, bytes, Durability::Synced)
}

/// Whether a replaced file reaches the disk before the rename.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Durability {
    /// Synced before it is renamed into place: after a crash the file is the old or the new one.
    Synced,
    /// Not synced: readers still see the old file or the new one whole, never a part, but a power
    /// loss may leave either. For a file rewritten every second (`watch --out-geojson`), where a
    /// sync per rewrite would cost more than the update itself.
    Unsynced,
}

/// [`write_atomically`] with a choice of [`Durability`].
pub fn replace(path: &Path, bytes: &[u8], durability: Durability) -> Result<()> {
    let target = resolve_link(path)?;
    if std::fs::metadata(&target).is_ok_and(|m| !m.is_file()) {
        return std::fs::OpenOptions::new()
            .write(true)
            .open(&target)
            .and_then(|mut f| f.write_all(bytes))
            .map_err(|e| Error::io(path, e));
    }
    let mut f = AtomicFile::create(path)?;
    f.write_all(bytes).map_err(|e| Error::io(path, e))?;
    f.commit(durability)
}

/// A file written in pieces that appears whole or not at all: written to a temporary file in
/// the target's folder and renamed over the target by [`AtomicFile::commit`]; dropped without
/// a commit (an error, a panic), the temporary file is removed and the target untouched. For
/// outputs too large to build in memory (`ascent simulate --region`'s SBS-1 log).
pub struct AtomicFile {
    path: PathBuf,
    target: PathBuf,
    tmp: PathBuf,
    file: Option<std::io::BufWriter<std::fs::File>>,
    permissions: Option<std::fs::Permissions>,
}

impl AtomicFile {
    /// Starts the file that will replace `path` (through a symlink, its target).
    pub fn create(path: &Path) -> Result<AtomicFile> {
        let target = resolve_link(path)?;
        let permissions = std::fs::metadata(&target).ok().map(|m| m.permissions());
        let dir = target
            .parent()
            .filter(|p| !p.as_os_str().is_empty())
            .unwrap_or(Path::new("."));
        let name = target.file_name().ok_or_else(|| {
            Error::io(
                path,
                std::io::Error::new(std::io::ErrorKind::InvalidInput, "not a file path"),
            )
        })?;
        let tmp = dir.join(format!(
            ".{}.tmp{}",
            name.to_string_lossy(),
            std::process::id()
        ));
        let file = std::fs::File::create(&tmp).map_err(|e| Error::io(path, e))?;
        Ok(AtomicFile {
            path: path.to_path_buf(),
            target,
            tmp,
            file: Some(std::io::BufWriter::with_capacity(1 << 20, file)),
            permissions,
        })
    }

    /// Flushes, syncs (with [`Durability::Synced`]) and renames the file into place.
    pub fn commit(mut self, durability: Durability) -> Result<()> {
        let w = self.file.take().expect("committed once");
        let result = w
            .into_inner()
            .map_err(|e| e.into_error())
            .and_then(|f| {
                if let Some(p) = &self.permissions {
                    f.set_permissions(p.clone())?;
                }
                match durability {
                    Durability::Synced => f.sync_all(),
                    Durability::Unsynced => Ok(()),
                }
            })
            .and_then(|_| std::fs::rename(&self.tmp, &self.target));
        result.map_err(|e| Error::io(&self.path, e))
    }
}

impl Write for AtomicFile {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        self.file.as_mut().expect("not committed").write(buf)
    }

    fn flush(&mut self) -> std::io::Result<()> {
        self.file.as_mut().expect("not committed").flush()
    }
}

impl Drop for AtomicFile {
    fn drop(&mut self) {
        // Not committed, or the commit failed: the target stays as it was.
        if self.file.take().is_some() || self.tmp.exists() {
            let _ = std::fs::remove_file(&self.tmp);
        }
    }
}

/// The file a path finally names, following symlinks (a dangling link names its target).
fn resolve_link(path: &Path) -> Result<PathBuf> {
    let mut p = path.to_path_buf();
    // A bound on the hops, as the kernel's (ELOOP).
    for _ in 0..40 {
        match std::fs::symlink_metadata(&p) {
            Ok(m) if m.file_type().is_symlink() => {
                let link = std::fs::read_link(&p).map_err(|e| Error::io(path, e))?;
                p = match p.parent() {
                    Some(dir) if link.is_relative() => dir.join(link),
                    _ => link,
                };
            }
            _ => return Ok(p),
        }
    }
    Err(Error::io(
        path,
        std::io::Error::other("too many levels of symbolic links"),
    ))
}

/// `bytes` as UTF-8 text, or an error naming `path` and the line of the first bad byte.
pub fn utf8<'a>(bytes: &'a [u8], path: &Path) -> Result<&'a str> {
    std::str::from_utf8(bytes).map_err(|e| {
        let line = bytes[..e.valid_up_to()]
            .iter()
            .filter(|&&b| b == b'\n')
            .count()
            + 1;
        Error::parse(path, line, "not UTF-8 text")
    })
}
