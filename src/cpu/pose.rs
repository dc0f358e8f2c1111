//! Spec step 6: the pose embedding of the current position and orientation.

use super::linear::linear;
use super::normalize::Frame;
use crate::weights::Weights;

/// The 7 pose features e = (p_x, p_y, p_z, sγ, cγ, sθ, cθ).
pub fn pose_features(p: [f64; 3], f: Frame) -> [f64; 7] {
    [p[0], p[1], p[2], f.sg, f.cg, f.st, f.ct]
}

/// P = W_p2·ReLU(W_p1·e + b_p1) + b_p2.
pub fn pose(p: [f64; 3], f: Frame, w: &Weights) -> Vec<f64> {
    let e = pose_features(p, f);
    let hidden = linear(
        &e,
        1,
        w.get("pose.linear1.weight"),
        w.get("pose.linear1.bias"),
        true,
    );
    linear(
        &hidden,
        1,
        w.get("pose.linear2.weight"),
        w.get("pose.linear2.bias"),
        false,
    )
}
