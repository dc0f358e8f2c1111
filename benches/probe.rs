//! The conflict probe alone, on forecasts of aircraft circling one field: every aircraft's box
//! overlaps most others', the probe's worst case short of spoofing (the watch bench's traffic;
//! `cargo bench --bench watch` gives it beside the forward pass). SIMULATED paths, no model:
//! each of K = 5 modes turns at its own rate from the aircraft's heading.
//! Run: `cargo bench --bench probe`.

use ascent::conflict::{probe_bounded, ConflictOptions, ProbeLimits};
use ascent::forecast::Predictions;
use ascent::rng::Rng;
use divan::Bencher;

const AIRCRAFT: [usize; 4] = [50, 200, 1000, 5000];
const MODES: usize = 5;
const FUT_LEN: usize = 12;

fn main() {
    divan::main();
}

/// `n` aircraft within 30 km of the origin at 300-1,500 m, 45-75 m/s, each mode a steady turn.
fn traffic(n: usize) -> (Vec<[f32; 3]>, Predictions) {
    let mut rng = Rng::new(5);
    let mut p = Predictions {
        modes: MODES,
        fut_len: FUT_LEN,
        fut_dt_s: 10.0,
        positions: Vec::with_capacity(n * MODES * FUT_LEN),
        probabilities: Vec::with_capacity(n * MODES),
    };
    let mut now = Vec::with_capacity(n);
    for _ in 0..n {
        let (r, phase) = (
            30.0 * rng.uniform().sqrt(),
            rng.range(0.0, std::f64::consts::TAU),
        );
        let start = [r * phase.cos(), r * phase.sin(), rng.range(0.3, 1.5)];
        now.push(start.map(|v| v as f32));
        let (speed, heading) = (
            rng.range(0.045, 0.075),
            rng.range(0.0, std::f64::consts::TAU),
        );
        for m in 0..MODES {
            let turn = (m as f64 - 2.0) * 0.08;
            let (mut q, mut h) = (start, heading);
            for _ in 0..FUT_LEN {
                h += turn;
                q = [
                    q[0] + 10.0 * speed * h.cos(),
                    q[1] + 10.0 * speed * h.sin(),
                    q[2],
                ];
                p.positions.push(q.map(|v| v as f32));
            }
            p.probabilities.push([0.4, 0.25, 0.15, 0.12, 0.08][m]);
        }
    }
    (now, p)
}

#[divan::bench(args = AIRCRAFT, sample_count = 10)]
fn probe(b: Bencher, n: usize) {
    let (now, p) = traffic(n);
    let opts = ConflictOptions::default();
    b.bench(|| probe_bounded(&now, &p, &opts, ProbeLimits::default()).unwrap());
}
