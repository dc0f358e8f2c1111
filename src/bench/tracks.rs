//! Simulated but realistic aircraft histories, for benchmarks and tests (no real data needed).

use crate::forecast::History;
use crate::rng::Rng;
use crate::Config;

/// A realistic track near KBTP: 60-120 kt, turning up to standard rate, climbing or descending
/// up to 900 fpm, with 10 m of position noise. Never zeros.
pub fn random_track(rng: &mut Rng, len: usize, dt_s: f64) -> History {
    let kt = 0.000514444;
    let mut x = rng.range(-5.0, 6.0);
    let mut y = rng.range(-5.0, 5.0);
    let mut z = rng.range(0.45, 1.8);
    let mut h = rng.range(-std::f64::consts::PI, std::f64::consts::PI);
    let v = rng.range(60.0, 120.0) * kt;
    let turn = rng.range(-3.0, 3.0).to_radians();
    let climb = rng.range(-900.0, 900.0) / 60.0 * 0.0003048;
    let points = (0..len)
        .map(|_| {
            let p = [
                (x + rng.normal() * 0.01) as f32,
                (y + rng.normal() * 0.01) as f32,
                z as f32,
            ];
            x += v * dt_s * h.cos();
            y += v * dt_s * h.sin();
            z += climb * dt_s;
            h += turn * dt_s;
            p
        })
        .collect();
    History::new(points)
}

/// `n` random tracks for `config`, fixed by `seed`.
pub fn random_tracks(config: &Config, n: usize, seed: u64) -> Vec<History> {
    let mut rng = Rng::new(seed);
    (0..n)
        .map(|_| random_track(&mut rng, config.hist_len, config.hist_dt_s))
        .collect()
}
