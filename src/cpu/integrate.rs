//! Spec steps 9-10: integrate the predicted flight parameters in the local frame, then rotate and
//! shift back into the scene frame.

use super::normalize::Frame;

/// A (sin, cos) pair below this norm carries no direction; it reads as angle 0.
pub const MIN_PAIR_NORM: f64 = 1e-12;

/// (cos, sin) of an angle given as an unnormalized (a, b) = (sin, cos) pair.
pub fn unit_pair(a: f64, b: f64) -> (f64, f64) {
    let n = a.hypot(b);
    if n < MIN_PAIR_NORM {
        (1.0, 0.0)
    } else {
        (b / n, a / n)
    }
}

/// One mode's local trajectory: `speed` has T_f values, `yaw` and `pitch` 2·T_f interleaved
/// (sin, cos) pairs; q_j = q_{j−1} + σ·s_j·Δt·(cp·cy, cp·sy, sp).
pub fn integrate(speed: &[f64], yaw: &[f64], pitch: &[f64], sigma: f64, dt: f64) -> Vec<[f64; 3]> {
    let mut q = [0.0; 3];
    (0..speed.len())
        .map(|j| {
            let step = sigma * speed[j] * dt;
            let (cy, sy) = unit_pair(yaw[2 * j], yaw[2 * j + 1]);
            let (cp, sp) = unit_pair(pitch[2 * j], pitch[2 * j + 1]);
            q[0] += step * cp * cy;
            q[1] += step * cp * sy;
            q[2] += step * sp;
            q
        })
        .collect()
}

/// The inverse of the local frame: rotate by θ about y, then γ about z, then add the current
/// position `p`.
pub fn to_scene(p: [f64; 3], f: Frame, q: [f64; 3]) -> [f64; 3] {
    let u = [f.ct * q[0] - f.st * q[2], q[1], f.st * q[0] + f.ct * q[2]];
    [
        p[0] + f.cg * u[0] - f.sg * u[1],
        p[1] + f.sg * u[0] + f.cg * u[1],
        p[2] + u[2],
    ]
}
