//! Simulated traffic as an SBS-1 log (what `ascent watch --sbs-file` replays): for every
//! simulated second of every aircraft, an airborne position (MSG 3) at a jittered sub-second time
//! most of the time, velocity messages (MSG 4) interleaved, the callsign (MSG 1) every few
//! seconds, and a few garbage lines, in time order. **Simulated**, like everything `sim` writes.

use crate::config::Scene;
use crate::data::time;
use crate::geo::{Projection, FT_KM};
use crate::rng::Rng;

use super::{derive_seed, Sample};

/// Share of simulated seconds that get a position message (the rest are dropouts, on top of the
/// measurement model's own).
pub(crate) const POSITION_RATE: f64 = 0.9;
pub(crate) const VELOCITY_RATE: f64 = 0.5;
pub(crate) const CALLSIGN_EVERY_S: i64 = 8;
/// Share of lines that are garbage (truncated, corrupted or foreign).
pub(crate) const GARBAGE_RATE: f64 = 0.003;

/// The instant simulated logs start at: 2026-06-01 12:00:00 UTC.
pub const START_S: f64 = 1_780_315_200.0;
/// The most hours one simulated log holds (it is built in memory: about 4 MB per hour).
pub const MAX_HOURS: f64 = 48.0;

/// The 24-bit address of simulated aircraft `id` (a hash: ids are sparse and large).
pub fn icao_of(id: u64) -> u32 {
    (derive_seed(&[id, 0x5b5]) & 0xff_ffff) as u32
}

/// The SBS-1 text of `samples` (frames are seconds after `start_s`, seconds since the epoch),
/// projected from `scene`.
pub fn sbs_log(samples: &[Sample], scene: &Scene, start_s: f64, seed: u64) -> String {
    let proj = Projection::new(scene);
    let mut rng = Rng::new(derive_seed(&[seed, 0x5b51]));
    let mut by_id: std::collections::BTreeMap<u64, Vec<&Sample>> = Default::default();
    for s in samples {
        by_id.entry(s.id).or_default().push(s);
    }
    let mut lines: Vec<(f64, String)> = Vec::new();
    for (id, track) in by_id {
        let hex = format!("{:06X}", icao_of(id));
        let callsign = format!("N{}S", id % 100_000);
        for (i, s) in track.iter().enumerate() {
            let next = track.get(i + 1).filter(|n| n.frame == s.frame + 1);
            let at = |u: f64| match next {
                Some(n) => [0, 1, 2].map(|c| s.measured[c] + u * (n.measured[c] - s.measured[c])),
                None => s.measured,
            };
            let base = start_s + s.frame as f64;
            if rng.chance(POSITION_RATE) {
                let u = rng.range(0.0, 0.95);
                let p = at(u);
                let (lat, lon, alt_ft) = proj.to_geodetic(p);
                lines.push((base + u, position_line(&hex, base + u, lat, lon, alt_ft)));
            }
            if let (Some(n), true) = (next, rng.chance(VELOCITY_RATE)) {
                let u = rng.range(0.0, 0.95);
                let (dx, dy, dz) = (
                    n.measured[0] - s.measured[0],
                    n.measured[1] - s.measured[1],
                    n.measured[2] - s.measured[2],
                );
                let (e, nn) = rotate_to_en(scene, dx, dy);
                let gs_kt = e.hypot(nn) * 3600.0 / 1.852;
                let track_deg = e.atan2(nn).to_degrees().rem_euclid(360.0);
                let vr_fpm = dz / FT_KM * 60.0;
                let line = velocity_line(&hex, base + u, gs_kt, track_deg, vr_fpm);
                lines.push((base + u, line));
            }
            if s.frame % CALLSIGN_EVERY_S == (id as i64) % CALLSIGN_EVERY_S {
                lines.push((base + 0.5, callsign_line(&hex, base + 0.5, &callsign)));
            }
        }
    }
    lines.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut out = String::with_capacity(lines.len() * 110);
    for (_, l) in lines {
        push_line(&mut out, &l, &mut rng);
    }
    out
}

/// Appends `line` and its newline, after a garbage line (truncated, corrupted or foreign) at
/// [`GARBAGE_RATE`].
pub(crate) fn push_line(out: &mut String, line: &str, rng: &mut Rng) {
    if rng.chance(GARBAGE_RATE) {
        out.push_str(match rng.below(3) {
            0 => &line[..line.len() / 2],
            1 => "MSG,3,1,1,ZZZZZZ,1,,,,,,,,,,,,,,,,",
            _ => "\u{1}\u{2}garbage",
        });
        out.push('\n');
    }
    out.push_str(line);
    out.push('\n');
}

/// An airborne position (MSG 3), the altitude in 25 ft steps (without its newline; the C
/// ABI's tests write logs with it too).
pub fn position_line(hex: &str, t: f64, lat: f64, lon: f64, alt_ft: f64) -> String {
    let f = format!(
        ",,{:.0},,,{lat:.5},{lon:.5},,,0,0,0,0",
        (alt_ft / 25.0).round() * 25.0
    );
    msg(3, hex, t, &f)
}

/// An airborne velocity (MSG 4).
pub(crate) fn velocity_line(hex: &str, t: f64, gs_kt: f64, track_deg: f64, vr_fpm: f64) -> String {
    let f = format!(",,,{gs_kt:.0},{track_deg:.0},,,{vr_fpm:.0},,,,,0");
    msg(4, hex, t, &f)
}

/// An identification (MSG 1), without its newline.
pub fn callsign_line(hex: &str, t: f64, callsign: &str) -> String {
    msg(1, hex, t, &format!(",{callsign},,,,,,,,,,,0"))
}

/// A scene-frame displacement as (east, north) km.
fn rotate_to_en(scene: &Scene, dx: f64, dy: f64) -> (f64, f64) {
    let (s, c) = scene.x_bearing_deg.to_radians().sin_cos();
    (dx * s - dy * c, dx * c + dy * s)
}

/// One MSG line; `fields` holds the fields from the callsign on, with a leading comma.
fn msg(kind: u8, hex: &str, t: f64, fields: &str) -> String {
    let (d, h) = time::format(t);
    let line = format!("MSG,{kind},1,1,{hex},1,{d},{h},{d},{h}{fields}");
    debug_assert_eq!(line.split(',').count(), 22, "{line}");
    line
}
