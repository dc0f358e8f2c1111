//! An encounter set as one geodetic track CSV (`time_s,id,lat,lon,alt_ft`, what `ascent convert`
//! and `ascent eval --alerts` read): encounter `k` (from 0) flies seconds `270·k … 270·k + 180`,
//! 180 s and a 90 s gap before the next, its aircraft `e{k:06}a` (ownship) and `e{k:06}b`
//! (intruder), at the scene's field elevation plus their height above ground. Written through
//! [`AtomicFile`]: the file appears whole or not at all.

use std::io::Write;
use std::path::Path;

use super::pair::SECONDS;
use super::{Encounter, Generator, Stats};
use crate::config::Scene;
use crate::error::{Error, Result};
use crate::files::{AtomicFile, Durability};
use crate::geo::{Projection, FT_KM};

/// The most encounters one set may have (`ascent simulate --encounters`).
pub const MAX_ENCOUNTERS: usize = 100_000;
/// The gap after each encounter, s.
pub const GAP_S: usize = 90;
/// The period of encounters in the file, s.
pub const PERIOD_S: usize = SECONDS + GAP_S;

/// Where a set flies.
#[derive(Clone, Debug)]
pub struct Placement {
    /// The scene frame: its origin is the encounters' centre (the terminal model's runway).
    pub scene: Scene,
    /// The ground the models' heights are above, ft MSL.
    pub field_ft: f64,
}

/// What [`write`] wrote.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Summary {
    pub encounters: usize,
    pub rows: usize,
    /// Encounters closer than 1,500 ft and 450 ft at closest approach.
    pub losses: usize,
    pub stats: Stats,
}

/// The CSV rows of encounter `k`, appended to `out`; returns how many.
pub fn rows(e: &Encounter, k: usize, place: &Placement, out: &mut String) -> usize {
    use std::fmt::Write as _;
    let proj = Projection::new(&place.scene);
    let t0 = k * PERIOD_S;
    let mut n = 0;
    for s in 0..=SECONDS {
        for (i, (first, points)) in e.tracks.iter().enumerate() {
            let Some(p) = s.checked_sub(*first).and_then(|j| points.get(j)) else {
                continue;
            };
            let scene = [p[0] * FT_KM, p[1] * FT_KM, (place.field_ft + p[2]) * FT_KM];
            let (lat, lon, alt) = proj.to_geodetic(scene);
            let tag = if i == 0 { 'a' } else { 'b' };
            let _ = writeln!(out, "{},e{k:06}{tag},{lat:.7},{lon:.7},{alt:.1}", t0 + s);
            n += 1;
        }
    }
    n
}

/// Writes `count` encounters of `generator` (seed `seed`) to `path`.
pub fn write(
    path: &Path,
    generator: &Generator,
    count: usize,
    seed: u64,
    place: &Placement,
) -> Result<Summary> {
    if !(1..=MAX_ENCOUNTERS).contains(&count) {
        return Err(Error::Config(format!(
            "{count} encounters: give 1 to {MAX_ENCOUNTERS} (docs/LIMITS.md)"
        )));
    }
    place.scene.validate()?;
    crate::data::scene_json::check_elevation(place.field_ft)?;
    let mut file = AtomicFile::create(path)?;
    let mut summary = Summary::default();
    let mut text = String::from(crate::output::record::HEADER);
    for k in 0..count {
        let e = generator.encounter(seed, k as u64, &mut summary.stats)?;
        summary.rows += rows(&e, k, place, &mut text);
        summary.losses += usize::from(e.loses(1500.0, 450.0));
        summary.encounters += 1;
        if text.len() > 1 << 20 || k + 1 == count {
            file.write_all(text.as_bytes())
                .map_err(|e| Error::io(path, e))?;
            text.clear();
        }
    }
    file.commit(Durability::Synced)?;
    Ok(summary)
}
