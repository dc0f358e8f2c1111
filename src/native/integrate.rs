//! Spec steps 9-11 for a chunk of aircraft, in f64 like the reference (a few hundred operations
//! per aircraft): integrate each mode's speed and (sin, cos) pairs in the local frame, rotate it
//! back to the scene, and the softmax of the score logits.

use super::normalize::Pose;
use super::packed::Packed;
use crate::cpu::integrate::{to_scene, unit_pair};

/// Writes `poses.len() · K · T_f` positions and `poses.len() · K` probabilities from the head
/// outputs (`poses.len() · K` rows of `p.head_width`).
pub fn integrate(
    p: &Packed,
    heads: &[f32],
    poses: &[Pose],
    positions: &mut [[f32; 3]],
    probabilities: &mut [f32],
) {
    let c = &p.config;
    let (k, tf, hw) = (c.modes, c.fut_len, p.head_width);
    let [cs, cy, cp, cscore] = p.head_cols;
    let step_km = c.speed_scale_km_s * c.fut_dt_s;
    for (a, pose) in poses.iter().enumerate() {
        let mut max = f64::NEG_INFINITY;
        for m in 0..k {
            let row = &heads[(a * k + m) * hw..(a * k + m + 1) * hw];
            let mut q = [0.0f64; 3];
            for j in 0..tf {
                let step = step_km * row[cs + j] as f64;
                let (cyw, syw) = unit_pair(row[cy + 2 * j] as f64, row[cy + 2 * j + 1] as f64);
                let (cpt, spt) = unit_pair(row[cp + 2 * j] as f64, row[cp + 2 * j + 1] as f64);
                q[0] += step * cpt * cyw;
                q[1] += step * cpt * syw;
                q[2] += step * spt;
                let s = to_scene(pose.position, pose.frame, q);
                positions[(a * k + m) * tf + j] = s.map(|v| v as f32);
            }
            max = max.max(row[cscore] as f64);
        }
        let logit = |m: usize| heads[(a * k + m) * hw + cscore] as f64;
        let sum: f64 = (0..k).map(|m| (logit(m) - max).exp()).sum();
        for (m, pr) in probabilities[a * k..(a + 1) * k].iter_mut().enumerate() {
            *pr = ((logit(m) - max).exp() / sum) as f32;
        }
    }
}
