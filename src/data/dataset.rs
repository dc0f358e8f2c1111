//! A data set: a folder of TrajAir scene files, usually with `train/` and `test/` subfolders.
//! Every `*.txt` below the folder is a scene file; they are taken in sorted path order so that
//! every tool (and the Python trainer) sees the same sequence.

use std::path::{Path, PathBuf};

use crate::error::{Error, Result};

/// The scene files of `dir` (recursively, sorted by path). A file path is returned as is, so a
/// single scene file is a data set of one.
pub fn scene_files(dir: &Path) -> Result<Vec<PathBuf>> {
    if dir.is_file() {
        return Ok(vec![dir.to_path_buf()]);
    }
    let mut out = Vec::new();
    collect(dir, &mut out)?;
    out.sort();
    if out.is_empty() {
        return Err(Error::io(
            dir,
            std::io::Error::new(
                std::io::ErrorKind::NotFound,
                "no *.txt scene files in this folder or below it",
            ),
        ));
    }
    Ok(out)
}

fn collect(dir: &Path, out: &mut Vec<PathBuf>) -> Result<()> {
    let entries = std::fs::read_dir(dir).map_err(|e| Error::io(dir, e))?;
    for entry in entries {
        let path = entry.map_err(|e| Error::io(dir, e))?.path();
        if path.is_dir() {
            collect(&path, out)?;
        } else if path.extension().is_some_and(|e| e == "txt") {
            out.push(path);
        }
    }
    Ok(())
}
