//! Writes TrajAir scene-file rows: `Frame ID x y z Headwind Crosswind`, space separated, km with
//! metre resolution (what ADS-B gives; it keeps 200 simulated hours to a few hundred MB). No header line, as in TrajAir's
//! files, so `numpy.loadtxt` reads them directly.

use std::fmt::Write;

/// Appends one row to `out`.
pub fn push_row(out: &mut String, frame: i64, id: &str, pos: [f64; 3], wind: [f64; 2]) {
    // Writing to a String cannot fail.
    let _ = writeln!(
        out,
        "{frame} {id} {:.4} {:.4} {:.4} {:.2} {:.2}",
        pos[0], pos[1], pos[2], wind[0], wind[1]
    );
}
