//! Reading user files with a size limit: a path may name a device (`/dev/zero`), a pipe or a
//! file far larger than any track or weights file, and `std::fs::read` would read it until memory
//! runs out. docs/LIMITS.md lists the limits.

use std::io::Read;
use std::path::Path;

use crate::error::{Error, Result};

/// The largest scene file or geodetic CSV read (about 20 M rows of TrajAir text).
pub const MAX_TRACK_FILE_BYTES: u64 = 1 << 30;
/// The largest weights file read (the parameter limit as f32, plus the header).
pub const MAX_WEIGHTS_FILE_BYTES: u64 = 512 << 20;

/// The whole of `path`, or an error naming it if it holds more than `limit` bytes.
pub fn read_limited(path: &Path, limit: u64, what: &str) -> Result<Vec<u8>> {
    let file = std::fs::File::open(path).map_err(|e| Error::io(path, e))?;
    let mut bytes = Vec::new();
    file.take(limit + 1)
        .read_to_end(&mut bytes)
        .map_err(|e| Error::io(path, e))?;
    if bytes.len() as u64 > limit {
        return Err(Error::io(
            path,
            std::io::Error::new(
                std::io::ErrorKind::InvalidData,
                format!(
                    "larger than the {} MiB limit of a {what} (docs/LIMITS.md)",
                    limit >> 20
                ),
            ),
        ));
    }
    Ok(bytes)
}
