//! SBS-1 written second by second for many aircraft at once (the region generator, whose hours
//! of thousands of aircraft cannot be held in memory as [`super::sbs_log`] holds one field's):
//! each aircraft's fix of second `s` is written once its fix of `s + 1` is known (or it has
//! none), so that positions and velocities interpolate between seconds as `sbs_log`'s do.
//! Lines come out in time order, with the same messages and garbage. **Simulated.**

use std::collections::HashMap;
use std::io::Write;

use crate::rng::Rng;

use super::sbs_log::{
    callsign_line, icao_of, position_line, push_line, velocity_line, CALLSIGN_EVERY_S,
    POSITION_RATE, VELOCITY_RATE,
};

/// What the receiver got of one aircraft in one second: degrees and feet.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Fix {
    pub lat: f64,
    pub lon: f64,
    pub alt_ft: f64,
}

/// The stream: fixes of the second being filled, and those of the second before.
pub struct SbsStream<W: Write> {
    out: W,
    rng: Rng,
    start_s: f64,
    second: i64,
    prev: HashMap<u64, Fix>,
    cur: HashMap<u64, Fix>,
    lines: Vec<(f64, String)>,
    text: String,
    /// Lines written so far.
    pub written: u64,
    /// Aircraft in the last second finished.
    pub aircraft: usize,
}

impl<W: Write> SbsStream<W> {
    /// A stream whose second 0 is `start_s` (seconds since the epoch).
    pub fn new(out: W, start_s: f64, seed: u64) -> SbsStream<W> {
        SbsStream {
            out,
            rng: Rng::new(super::derive_seed(&[seed, 0x5b52])),
            start_s,
            second: 0,
            prev: HashMap::new(),
            cur: HashMap::new(),
            lines: Vec::new(),
            text: String::new(),
            written: 0,
            aircraft: 0,
        }
    }

    /// The fix of aircraft `key` in the current second.
    pub fn push(&mut self, key: u64, fix: Fix) {
        self.cur.insert(key, fix);
    }

    /// Ends the current second: writes the lines of the one before it.
    pub fn end_second(&mut self) -> std::io::Result<()> {
        let base = self.start_s + (self.second - 1) as f64;
        let mut keys: Vec<u64> = self.prev.keys().copied().collect();
        // A fixed order, so that a seed gives the same log on every run.
        keys.sort_unstable();
        for key in keys {
            let f = self.prev[&key];
            let next = self.cur.get(&key).copied();
            let hex = format!("{:06X}", icao_of(key));
            let at = |u: f64| match next {
                Some(n) => (
                    f.lat + u * (n.lat - f.lat),
                    f.lon + u * (n.lon - f.lon),
                    f.alt_ft + u * (n.alt_ft - f.alt_ft),
                ),
                None => (f.lat, f.lon, f.alt_ft),
            };
            if self.rng.chance(POSITION_RATE) {
                let u = self.rng.range(0.0, 0.95);
                let (lat, lon, alt) = at(u);
                self.lines
                    .push((base + u, position_line(&hex, base + u, lat, lon, alt)));
            }
            if let (Some(n), true) = (next, self.rng.chance(VELOCITY_RATE)) {
                let u = self.rng.range(0.0, 0.95);
                let north_km = (n.lat - f.lat).to_radians() * 6371.0;
                let east_km = (n.lon - f.lon).to_radians() * 6371.0 * f.lat.to_radians().cos();
                let gs_kt = east_km.hypot(north_km) * 3600.0 / 1.852;
                let track_deg = east_km.atan2(north_km).to_degrees().rem_euclid(360.0);
                let vr_fpm = (n.alt_ft - f.alt_ft) * 60.0;
                let line = velocity_line(&hex, base + u, gs_kt, track_deg, vr_fpm);
                self.lines.push((base + u, line));
            }
            if (self.second - 1).rem_euclid(CALLSIGN_EVERY_S)
                == (key as i64).rem_euclid(CALLSIGN_EVERY_S)
            {
                let callsign = format!("N{}R", key % 100_000);
                self.lines
                    .push((base + 0.5, callsign_line(&hex, base + 0.5, &callsign)));
            }
        }
        self.lines.sort_by(|a, b| a.0.total_cmp(&b.0));
        self.text.clear();
        for (_, l) in self.lines.drain(..) {
            push_line(&mut self.text, &l, &mut self.rng);
            self.written += 1;
        }
        self.out.write_all(self.text.as_bytes())?;
        self.aircraft = self.cur.len();
        self.prev = std::mem::take(&mut self.cur);
        self.second += 1;
        Ok(())
    }

    /// Ends the stream: the last second's fixes, then the writer.
    pub fn finish(mut self) -> std::io::Result<W> {
        self.end_second()?;
        self.end_second()?;
        Ok(self.out)
    }
}
