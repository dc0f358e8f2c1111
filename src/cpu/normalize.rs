//! Spec steps 1-2: the heading frame (trig-free yaw and pitch from the last movement) and the
//! aircraft-centred local frame.

/// Cosine and sine of the yaw γ and the pitch θ of an aircraft.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Frame {
    pub cg: f64,
    pub sg: f64,
    pub ct: f64,
    pub st: f64,
}

impl Frame {
    /// The frame of an aircraft that has not moved: no rotation.
    pub const IDENTITY: Frame = Frame {
        cg: 1.0,
        sg: 0.0,
        ct: 1.0,
        st: 0.0,
    };
}

/// Horizontal movement below this (km) does not define a heading.
pub const MIN_HORIZONTAL_KM: f64 = 1e-6;

/// Yaw and pitch of the latest movement with a horizontal component (spec step 1).
pub fn heading_frame(history: &[[f64; 3]]) -> Frame {
    for i in (1..history.len()).rev() {
        let (a, b) = (history[i - 1], history[i]);
        let (dx, dy, dz) = (b[0] - a[0], b[1] - a[1], b[2] - a[2]);
        let h = dx.hypot(dy);
        if h >= MIN_HORIZONTAL_KM {
            let n = h.hypot(dz);
            return Frame {
                cg: dx / h,
                sg: dy / h,
                ct: h / n,
                st: dz / n,
            };
        }
    }
    Frame::IDENTITY
}

/// Each history point relative to the current one, rotated by −γ about z then −θ about y
/// (spec step 2).
pub fn to_local(history: &[[f64; 3]], f: Frame) -> Vec<[f64; 3]> {
    let p = *history.last().expect("non-empty history");
    history
        .iter()
        .map(|h| {
            let (dx, dy, dz) = (h[0] - p[0], h[1] - p[1], h[2] - p[2]);
            let u = [f.cg * dx + f.sg * dy, -f.sg * dx + f.cg * dy, dz];
            [f.ct * u[0] + f.st * u[2], u[1], -f.st * u[0] + f.ct * u[2]]
        })
        .collect()
}
