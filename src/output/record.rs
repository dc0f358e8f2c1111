//! `ascent watch --record BASE.csv`: the airborne positions a field hears, as the geodetic CSV
//! (`time_s,id,lat,lon,alt_ft`) that `ascent convert` and `scripts/new-airport.sh` read, one file
//! per UTC day of feed time (`BASE-YYYY-MM-DD.csv`, then `BASE-YYYY-MM-DD.1.csv`, ... when a file
//! reaches its size limit), the oldest files removed when all of them together pass the disk
//! limit. Each update's rows go out in one write of whole lines, so a killed process leaves
//! whole rows; a torn last line (or header) left by a crash or a full disk is cut off when the
//! file is opened again, and said. A write that fails (a full disk, the folder gone) costs that
//! update's rows, counted and warned about, never the forecasts: the recorder tries again at the
//! next update.

use std::io::{Read, Seek, SeekFrom, Write};
use std::path::{Path, PathBuf};

use crate::data::report::Position;
use crate::error::{Error, Result};

/// The CSV header every file starts with.
pub const HEADER: &str = "time_s,id,lat,lon,alt_ft\n";

/// Limits of the record flags (docs/LIMITS.md), MB.
pub const MAX_FILE_MB: u64 = 100_000;
pub const MAX_TOTAL_MB: u64 = 10_000_000;

/// How big the recording may grow.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RecordLimits {
    /// One file at most, bytes: the next rows start a new file.
    pub file_bytes: u64,
    /// Every file of the recording together at most, bytes: the oldest are removed.
    pub total_bytes: u64,
}

impl RecordLimits {
    /// From megabytes (10^6 bytes), checked against [`MAX_FILE_MB`] and [`MAX_TOTAL_MB`]; the
    /// total must hold at least two files.
    pub fn from_mb(file_mb: u64, total_mb: u64) -> Result<RecordLimits> {
        if !(1..=MAX_FILE_MB).contains(&file_mb) {
            return Err(Error::Config(format!(
                "--record-file-mb {file_mb}: it must be between 1 and {MAX_FILE_MB}"
            )));
        }
        if !(2 * file_mb..=MAX_TOTAL_MB).contains(&total_mb) {
            return Err(Error::Config(format!(
                "--record-total-mb {total_mb}: it must be between twice --record-file-mb ({}) and {MAX_TOTAL_MB}",
                2 * file_mb
            )));
        }
        Ok(RecordLimits {
            file_bytes: file_mb * 1_000_000,
            total_bytes: total_mb * 1_000_000,
        })
    }
}

/// What the recorder has done (the status block of every update).
#[derive(Clone, Debug, Default, serde::Serialize)]
pub struct RecordStats {
    pub rows: u64,
    pub bytes: u64,
    /// The file written last.
    pub file: Option<PathBuf>,
    pub files_removed: u64,
    /// Torn last lines cut off (or torn headers written again) when a file was opened again.
    pub torn_lines_repaired: u64,
    /// Writes that failed, and the rows they lost.
    pub write_errors: u64,
    pub rows_lost: u64,
    /// The latest failure, with the file.
    pub last_error: Option<String>,
}

/// How much of a file's end `repair` reads to find its last whole line: rows are under 100
/// bytes, so a longer stretch without a newline is not this recorder's.
const TAIL_BYTES: u64 = 64 * 1024;

/// One file of the recording: its day, its index within the day, its path.
#[derive(Clone, Debug, PartialEq, Eq, PartialOrd, Ord)]
struct Part {
    day: String,
    index: u32,
    path: PathBuf,
}

/// Writes the recording.
pub struct Recorder {
    dir: PathBuf,
    stem: String,
    limits: RecordLimits,
    /// The file open now, its part and its size.
    open: Option<(std::fs::File, Part, u64)>,
    /// Whether the last write failed (one warning per run of failures).
    failing: bool,
    pub stats: RecordStats,
}

impl Recorder {
    /// A recorder for `base` (`DIR/STEM.csv`); nothing is created until the first rows.
    pub fn new(base: &Path, limits: RecordLimits) -> Result<Recorder> {
        let stem = base
            .file_name()
            .and_then(|n| n.to_str())
            .and_then(|n| n.strip_suffix(".csv"))
            .filter(|s| !s.is_empty())
            .ok_or_else(|| {
                Error::Config(format!(
                    "--record {}: name a file ending in .csv (the days go into its name)",
                    base.display()
                ))
            })?
            .to_string();
        let dir = match base.parent() {
            Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
            _ => PathBuf::from("."),
        };
        if !dir.is_dir() {
            return Err(Error::io(
                &dir,
                std::io::Error::new(std::io::ErrorKind::NotFound, "--record: no such folder"),
            ));
        }
        Ok(Recorder {
            dir,
            stem,
            limits,
            open: None,
            failing: false,
            stats: RecordStats::default(),
        })
    }

    /// The path of a part.
    fn path(&self, day: &str, index: u32) -> PathBuf {
        let name = match index {
            0 => format!("{}-{day}.csv", self.stem),
            i => format!("{}-{day}.{i}.csv", self.stem),
        };
        self.dir.join(name)
    }

    /// Every part of this recording in the folder, oldest first.
    fn parts(&self) -> Result<Vec<Part>> {
        let mut v = Vec::new();
        let entries = std::fs::read_dir(&self.dir).map_err(|e| Error::io(&self.dir, e))?;
        for e in entries.flatten() {
            let name = e.file_name();
            let Some(rest) = name
                .to_str()
                .and_then(|n| n.strip_prefix(&self.stem))
                .and_then(|n| n.strip_prefix('-'))
                .and_then(|n| n.strip_suffix(".csv"))
            else {
                continue;
            };
            let (day, index) = match rest.split_once('.') {
                Some((d, i)) => match i.parse::<u32>() {
                    Ok(i) if i > 0 => (d, i),
                    _ => continue,
                },
                None => (rest, 0),
            };
            let is_day = day.len() == 10
                && day.bytes().enumerate().all(|(k, c)| {
                    if k == 4 || k == 7 {
                        c == b'-'
                    } else {
                        c.is_ascii_digit()
                    }
                });
            if is_day {
                v.push(Part {
                    day: day.to_string(),
                    index,
                    path: e.path(),
                });
            }
        }
        v.sort();
        Ok(v)
    }

    /// Writes `positions` (one update's), each day's rows in one write (split only where they
    /// would not fit one file). A failure loses those rows, counted in [`RecordStats`] and warned
    /// about once per run of failures; the next update tries again.
    pub fn write(&mut self, positions: &[Position]) {
        // Room for rows in a fresh file: a chunk never needs more than one.
        let room = (self.limits.file_bytes - HEADER.len() as u64) as usize;
        let mut k = 0;
        while k < positions.len() {
            let day = day_of(positions[k].time_s);
            let mut chunk = String::new();
            let mut rows = 0;
            while k < positions.len() && day_of(positions[k].time_s) == day {
                let p = &positions[k];
                if [p.time_s, p.lat_deg, p.lon_deg, p.alt_ft]
                    .iter()
                    .all(|v| v.is_finite())
                {
                    let line = format!(
                        "{:.3},{},{:.7},{:.7},{:.0}\n",
                        p.time_s, p.icao, p.lat_deg, p.lon_deg, p.alt_ft
                    );
                    if chunk.len() + line.len() > room {
                        self.write_or_count(&day, &chunk, rows);
                        chunk.clear();
                        rows = 0;
                    }
                    chunk.push_str(&line);
                    rows += 1;
                }
                k += 1;
            }
            self.write_or_count(&day, &chunk, rows);
        }
    }

    fn write_or_count(&mut self, day: &str, chunk: &str, rows: u64) {
        match self.write_chunk(day, chunk.as_bytes(), rows) {
            Ok(()) => {
                if self.failing && rows > 0 {
                    self.failing = false;
                    eprintln!(
                        "note: --record: writing again ({} rows lost so far)",
                        self.stats.rows_lost
                    );
                }
            }
            Err(e) => {
                // Reopened (and repaired) at the next write.
                self.open = None;
                self.stats.write_errors += 1;
                self.stats.rows_lost += rows;
                let msg = e.to_string();
                if !self.failing {
                    eprintln!("warning: --record: {msg}: this update's rows are lost (the forecasts go on; the next update tries again)");
                }
                self.failing = true;
                self.stats.last_error = Some(msg);
            }
        }
    }

    fn write_chunk(&mut self, day: &str, chunk: &[u8], rows: u64) -> Result<()> {
        if chunk.is_empty() {
            return Ok(());
        }
        let full = |size: u64| size + chunk.len() as u64 > self.limits.file_bytes;
        let stale = match &self.open {
            Some((file, part, size)) => part.day != day || full(*size) || moved(file, &part.path),
            None => true,
        };
        if stale {
            self.open_part(day, chunk.len() as u64)?;
        }
        let (file, part, size) = self.open.as_mut().expect("opened above");
        if let Err(e) = file.write_all(chunk).and_then(|_| file.flush()) {
            // Whatever part of the chunk went out goes again (or is lost, and counted) whole.
            let _ = file.set_len(*size);
            return Err(Error::io(&part.path, e));
        }
        *size += chunk.len() as u64;
        self.stats.rows += rows;
        self.stats.bytes += chunk.len() as u64;
        self.stats.file = Some(part.path.clone());
        Ok(())
    }

    /// Opens the part of `day` that has room for `need` more bytes: the latest one of the day
    /// (repaired if its last line is torn) or the next.
    fn open_part(&mut self, day: &str, need: u64) -> Result<()> {
        self.open = None;
        let latest = self
            .parts()?
            .into_iter()
            .filter(|p| p.day == day)
            .max_by_key(|p| p.index);
        let mut index = latest.as_ref().map_or(0, |p| p.index);
        if let Some(p) = &latest {
            let size = self.repair(&p.path)?;
            if size + need <= self.limits.file_bytes {
                let file = std::fs::OpenOptions::new()
                    .append(true)
                    .open(&p.path)
                    .map_err(|e| Error::io(&p.path, e))?;
                self.open = Some((file, p.clone(), size));
                return self.enforce_total();
            }
            index += 1;
        }
        let path = self.path(day, index);
        let mut file = std::fs::OpenOptions::new()
            .append(true)
            .create_new(true)
            .open(&path)
            .map_err(|e| Error::io(&path, e))?;
        file.write_all(HEADER.as_bytes())
            .map_err(|e| Error::io(&path, e))?;
        let part = Part {
            day: day.to_string(),
            index,
            path,
        };
        self.open = Some((file, part, HEADER.len() as u64));
        self.enforce_total()
    }

    /// Cuts a torn last line off `path` (and checks its header, writing a torn one again);
    /// returns its size after. Reads the header and the last [`TAIL_BYTES`] only: a full part is
    /// reopened at every rotation.
    fn repair(&mut self, path: &Path) -> Result<u64> {
        let io = |e| Error::io(path, e);
        let mut f = std::fs::OpenOptions::new()
            .read(true)
            .write(true)
            .open(path)
            .map_err(io)?;
        let len = f.metadata().map_err(io)?.len();
        let mut head = vec![0u8; HEADER.len().min(len as usize)];
        f.read_exact(&mut head).map_err(io)?;
        let not_ours = |why: &str| {
            Error::io(
                path,
                std::io::Error::new(
                    std::io::ErrorKind::InvalidData,
                    format!("--record: this file is not a recording ({why}); move it away",),
                ),
            )
        };
        if len < HEADER.len() as u64 {
            if !HEADER.as_bytes().starts_with(&head) {
                return Err(not_ours(&format!(
                    "it does not start with `{}`",
                    HEADER.trim_end()
                )));
            }
            // Created, then cut short by a crash or a full disk before its header was whole.
            f.set_len(0).map_err(io)?;
            f.seek(SeekFrom::Start(0)).map_err(io)?;
            f.write_all(HEADER.as_bytes()).map_err(io)?;
            self.stats.torn_lines_repaired += 1;
            eprintln!(
                "warning: {}: wrote again a torn header ({len} bytes) left by an earlier run",
                path.display()
            );
            return Ok(HEADER.len() as u64);
        }
        if head != HEADER.as_bytes() {
            return Err(not_ours(&format!(
                "it does not start with `{}`",
                HEADER.trim_end()
            )));
        }
        // The header's own newline is the earliest a whole line may end.
        let from = len.saturating_sub(TAIL_BYTES).max(HEADER.len() as u64 - 1);
        let mut tail = Vec::with_capacity((len - from) as usize);
        f.seek(SeekFrom::Start(from)).map_err(io)?;
        (&mut f)
            .take(len - from)
            .read_to_end(&mut tail)
            .map_err(io)?;
        let whole = match tail.iter().rposition(|&b| b == b'\n') {
            Some(i) => from + i as u64 + 1,
            None => {
                return Err(not_ours(&format!(
                    "no line ends in its last {TAIL_BYTES} bytes"
                )))
            }
        };
        if whole < len {
            f.set_len(whole).map_err(io)?;
            self.stats.torn_lines_repaired += 1;
            eprintln!(
                "warning: {}: cut off a torn last line ({} bytes) left by an earlier run",
                path.display(),
                len - whole
            );
        }
        Ok(whole)
    }

    /// Run when a part is opened (not at every write): removes the oldest parts until all of
    /// them, with the open one grown to its size limit, fit the total limit, so the writes until
    /// the next part cannot pass it.
    fn enforce_total(&mut self) -> Result<()> {
        let parts = self.parts()?;
        let sizes: Vec<u64> = parts
            .iter()
            .map(|p| std::fs::metadata(&p.path).map_or(0, |m| m.len()))
            .collect();
        let (current, room) = match &self.open {
            Some((_, p, size)) => (
                Some(p.path.clone()),
                self.limits.file_bytes.saturating_sub(*size),
            ),
            None => (None, 0),
        };
        let mut total: u64 = sizes.iter().sum::<u64>() + room;
        for (p, size) in parts.iter().zip(&sizes) {
            if total <= self.limits.total_bytes {
                break;
            }
            if Some(&p.path) == current.as_ref() {
                continue;
            }
            match std::fs::remove_file(&p.path) {
                // Removed by someone else since the listing: as good.
                Err(e) if e.kind() != std::io::ErrorKind::NotFound => {
                    return Err(Error::io(&p.path, e))
                }
                _ => {}
            }
            total -= size;
            self.stats.files_removed += 1;
        }
        Ok(())
    }
}

/// Whether the open file is no longer the one at `path` (deleted or renamed under the
/// recorder): its rows would go nowhere, and uncounted by the disk bound.
#[cfg(unix)]
fn moved(file: &std::fs::File, path: &Path) -> bool {
    use std::os::unix::fs::MetadataExt;
    match (file.metadata(), std::fs::metadata(path)) {
        (Ok(a), Ok(b)) => a.ino() != b.ino() || a.dev() != b.dev(),
        _ => true,
    }
}

#[cfg(not(unix))]
fn moved(_: &std::fs::File, path: &Path) -> bool {
    !path.exists()
}

/// The UTC day of a feed time, `YYYY-MM-DD`.
fn day_of(t_s: f64) -> String {
    crate::data::time::format(t_s).0.replace('/', "-")
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::data::report::Icao;

    /// `n` positions of distinct aircraft at `t`.
    fn update(t: f64, n: u32) -> Vec<Position> {
        (0..n)
            .map(|i| Position {
                icao: Icao(0xA00000 + i),
                time_s: t,
                lat_deg: 40.77 + 1e-5 * f64::from(i),
                lon_deg: -79.95,
                alt_ft: 2000.0,
            })
            .collect()
    }

    fn scratch(name: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("ascent-record-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        d
    }

    fn rows(p: &Path) -> usize {
        let t = std::fs::read_to_string(p).unwrap();
        assert!(t.starts_with(HEADER) && t.ends_with('\n'), "{p:?}");
        t.lines().count() - 1
    }

    const T0: f64 = 1_797_360_000.0; // 2026-12-15

    #[test]
    fn one_update_larger_than_a_file_is_split_at_rows() {
        let d = scratch("split");
        let mut r = Recorder::new(&d.join("f.csv"), RecordLimits::from_mb(1, 2).unwrap()).unwrap();
        r.write(&update(T0, 30_000)); // about 1.4 MB of rows
        let a = d.join("f-2026-12-15.csv");
        let b = d.join("f-2026-12-15.1.csv");
        assert_eq!(rows(&a) + rows(&b), 30_000);
        for p in [&a, &b] {
            assert!(std::fs::metadata(p).unwrap().len() <= 1_000_000, "{p:?}");
        }
        assert_eq!((r.stats.rows, r.stats.write_errors), (30_000, 0));
        std::fs::remove_dir_all(&d).unwrap();
    }

    #[test]
    fn a_part_deleted_under_the_recorder_is_started_again() {
        let d = scratch("deleted");
        let mut r = Recorder::new(&d.join("f.csv"), RecordLimits::from_mb(1, 10).unwrap()).unwrap();
        let day = d.join("f-2026-12-15.csv");
        r.write(&update(T0, 10));
        std::fs::remove_file(&day).unwrap();
        r.write(&update(T0 + 1.0, 7));
        assert_eq!(rows(&day), 7, "the rows went to the deleted file");
        // Renamed away: the same.
        std::fs::rename(&day, d.join("kept.csv")).unwrap();
        r.write(&update(T0 + 2.0, 3));
        assert_eq!(rows(&day), 3);
        assert_eq!(r.stats.rows, 20);
        std::fs::remove_dir_all(&d).unwrap();
    }
}
