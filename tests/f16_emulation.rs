//! What storing the linear weights as f16 would cost in accuracy, measured without a GPU: the
//! f64 reference run with the linear weight matrices rounded to f16 (the `half` crate's
//! round-to-nearest-even, what an f16 upload would hold; accumulation stays f32/f64) against the
//! reference with the weights as shipped, on every embedded model. Mesa's CPU drivers offer
//! no `shader-f16`, so this fixes the tolerance a future f16 path (issue 14) is held to: it must
//! stay within F16_TOLERANCE_KM of the f32 forecasts, which the rounding alone stays well inside.
//! tests/gpu_f16.rs runs the kernel's f16 path against both references.

mod common;

use ascent::cpu;
use ascent::weights::Embedded;
use common::linear_weights_rounded_to_f16 as rounded;

/// The tolerance an f16-weights path is held to, in km over a 2-minute forecast.
const F16_TOLERANCE_KM: f64 = 0.02;

#[test]
fn f16_linear_weights_move_the_forecasts_by_little_and_not_by_nothing() {
    for m in Embedded::ALL {
        let w = m.load().expect("embedded model");
        let r = rounded(&w);
        let hs = ascent::bench::random_tracks(&w.config, 64, 3);
        let (a, b) = (
            cpu::forward(&w, &hs).unwrap(),
            cpu::forward(&r, &hs).unwrap(),
        );
        let mut max_km = 0.0f64;
        for (p, q) in a.positions.iter().zip(&b.positions) {
            for k in 0..3 {
                max_km = max_km.max((p[k] as f64 - q[k] as f64).abs());
            }
        }
        let max_prob = a
            .probabilities
            .iter()
            .zip(&b.probabilities)
            .map(|(p, q)| (p - q).abs() as f64)
            .fold(0.0, f64::max);
        eprintln!(
            "{}: f16 linear weights move positions by at most {max_km:.2e} km, probabilities by {max_prob:.2e}",
            m.name()
        );
        assert!(max_km > 1e-6, "{}: rounding changed nothing?", m.name());
        assert!(max_km < F16_TOLERANCE_KM, "{}: {max_km} km", m.name());
        assert!(max_prob < 0.02, "{}: {max_prob}", m.name());
    }
}
