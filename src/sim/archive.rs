//! Receivers that keep one position every few seconds: the state-vector archives that the
//! `traffic` package's real recordings come from hold one fix per aircraft every 5 s (every
//! calibration sample, checked: all 24 have 5 s between consecutive fixes), and `ascent convert`
//! turns such a recording into 1 Hz rows by linear interpolation. A model that learned only
//! 1 Hz tracks meets, on those recordings, histories that are straight between fixes and whose
//! last seconds already lean on the next fix. [`resample`] makes a share of the simulated
//! aircraft look the same: their measured track thinned to one report every
//! [`ARCHIVE_INTERVAL_S`] and interpolated back to whole seconds across gaps of at most
//! [`MAX_GAP_S`], as `ascent convert` does with a real recording.

use std::collections::BTreeMap;

use super::{derive_seed, Sample};
use crate::data::geodetic::MAX_GAP_S;
use crate::rng::Rng;

/// Seconds between two reports of an archive-sampled aircraft.
pub const ARCHIVE_INTERVAL_S: i64 = 5;

/// `samples` (one simulated hour, in frame order) with a share `share` (0 to 1) of the
/// aircraft replaced by what an archive of one report every [`ARCHIVE_INTERVAL_S`] holds of
/// them, resampled to whole seconds. Which aircraft, and the second of the interval they report
/// in, are drawn from `seed` and the id, so a data set stays the same for a seed.
///
/// A resampled aircraft keeps the truth and the wind of every second it was measured in; a
/// second between two reports that was a dropout is filled in (truth interpolated, the wind of
/// the report before); the seconds before its first report and after its last are dropped, and a
/// gap longer than [`MAX_GAP_S`] (missed reports) splits its track, as in a converted recording.
/// With `share` 0 the samples come back untouched.
pub fn resample(samples: Vec<Sample>, share: f64, seed: u64) -> Vec<Sample> {
    if share <= 0.0 {
        return samples;
    }
    let mut tracks: BTreeMap<u64, Vec<Sample>> = BTreeMap::new();
    for s in samples {
        tracks.entry(s.id).or_default().push(s);
    }
    let mut out = Vec::new();
    for (id, track) in tracks {
        let mut rng = Rng::new(derive_seed(&[seed, id]));
        if !rng.chance(share) {
            out.extend(track);
            continue;
        }
        let phase = rng.below(ARCHIVE_INTERVAL_S as usize) as i64;
        thin_and_interpolate(&track, phase, &mut out);
    }
    out.sort_by_key(|s| (s.frame, s.id));
    out
}

/// One aircraft's rows (frame order): its reports are the rows whose frame is `phase` modulo
/// the interval; every whole second from one report to the next (at most [`MAX_GAP_S`] apart)
/// is written interpolated between them.
fn thin_and_interpolate(track: &[Sample], phase: i64, out: &mut Vec<Sample>) {
    let reports: Vec<&Sample> = track
        .iter()
        .filter(|s| (s.frame - phase).rem_euclid(ARCHIVE_INTERVAL_S) == 0)
        .collect();
    let by_frame: BTreeMap<i64, &Sample> = track.iter().map(|s| (s.frame, s)).collect();
    for (k, a) in reports.iter().enumerate() {
        let next = reports
            .get(k + 1)
            .filter(|b| (b.frame - a.frame) as f64 <= MAX_GAP_S);
        let Some(b) = next else {
            // The last report of a piece stands alone at its own second.
            out.push((*a).clone());
            continue;
        };
        let span = (b.frame - a.frame) as f64;
        for f in a.frame..b.frame {
            let w = (f - a.frame) as f64 / span;
            let lerp = |p: [f64; 3], q: [f64; 3]| [0, 1, 2].map(|c| p[c] + w * (q[c] - p[c]));
            let here = by_frame.get(&f);
            out.push(Sample {
                frame: f,
                id: a.id,
                truth: here.map_or_else(|| lerp(a.truth, b.truth), |s| s.truth),
                measured: lerp(a.measured, b.measured),
                wind: here.map_or(a.wind, |s| s.wind),
            });
        }
    }
}
