//! Spec steps 1-3 and the pose features of step 6 for a chunk of aircraft: the heading frame and
//! the local frame in f64 (a few dozen operations per aircraft, so the geometry costs nothing and
//! loses nothing), then the tokens in f32 straight into the encoder's residual stream.

use super::packed::Packed;
use crate::cpu::normalize::{heading_frame, Frame};
use crate::forecast::History;

/// One aircraft's position and frame, kept from the encoder to the integration.
#[derive(Clone, Copy, Debug)]
pub struct Pose {
    pub position: [f64; 3],
    pub frame: Frame,
}

/// Writes the tokens of `hs` into `x` (`hs.len() · T × D`) and their poses into `poses`, and the
/// pose features `(p, sγ, cγ, sθ, cθ)` into `features` (`hs.len() × 7`).
pub fn tokens(
    p: &Packed,
    hs: &[History],
    x: &mut [f32],
    poses: &mut [Pose],
    features: &mut [f32],
    hist: &mut Vec<[f64; 3]>,
) {
    let (t, d) = (p.config.hist_len, p.config.d_model);
    for (a, h) in hs.iter().enumerate() {
        hist.clear();
        hist.extend(h.points.iter().map(|q| q.map(|v| v as f64)));
        let pos = hist[t - 1];
        let f = heading_frame(hist);
        poses[a] = Pose {
            position: pos,
            frame: f,
        };
        let e = [pos[0], pos[1], pos[2], f.sg, f.cg, f.st, f.ct];
        for (dst, v) in features[a * 7..a * 7 + 7].iter_mut().zip(e) {
            *dst = v as f32;
        }
        for (i, q) in hist.iter().enumerate() {
            let (dx, dy, dz) = (q[0] - pos[0], q[1] - pos[1], q[2] - pos[2]);
            let u = [f.cg * dx + f.sg * dy, -f.sg * dx + f.cg * dy, dz];
            let l = [
                (f.ct * u[0] + f.st * u[2]) as f32,
                u[1] as f32,
                (-f.st * u[0] + f.ct * u[2]) as f32,
            ];
            let tau = i as f32 / (t - 1) as f32;
            let row = &mut x[(a * t + i) * d..(a * t + i + 1) * d];
            for (c, x) in row.iter_mut().enumerate() {
                let w = p.w_in[c];
                *x = w[0] * l[0] + w[1] * l[1] + w[2] * l[2] + p.w_time[c] * tau + p.b_tokens[c];
            }
        }
    }
}
