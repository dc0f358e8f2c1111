//! Two independent tracks of an uncorrelated model made one encounter, as MIT LL pairs them
//! (`em-pairing-uncor-importancesampling`'s `initializeUncorrelatedEncounter`): each track is
//! turned about its point at the time of closest approach `t_ca` so that the ownship flies a
//! random heading there and the intruder one at an angle drawn in proportion to the relative speed
//! it gives (so head-on geometries are as frequent as they are in uniformly mixed traffic); the
//! intruder is put at the horizontal miss distance from the ownship, square to their relative
//! velocity (so `t_ca` is where the range stops closing), and shifted vertically to the vertical
//! miss distance.
//!
//! Drawn per encounter (this project's choice, so that about half the encounters lose
//! separation at 1,500 ft / 450 ft and half do not):
//!
//! * `t_ca` uniform in whole seconds 60 … 100 of a 180 s encounter;
//! * with probability ½ a loss of separation: the horizontal miss distance (HMD) uniform in
//!   [0, 1,500) ft and the vertical one (VMD) in [0, 450) ft; otherwise (HMD, VMD) uniform on the
//!   rest of [0, 3,000] × [0, 900] ft (HMD ≥ 1,500 with probability ⅔, else VMD ≥ 450);
//! * the side of the miss and the sign of the VMD each ½;
//! * where the ownship is at `t_ca`: uniform within [`PLACE_RADIUS_FT`] of the scene origin.
//!
//! The intruder's track comes from the same layer as the ownship's (its altitude layer preset to
//! the ownship's, with the ownship's presets). An encounter is drawn again when the range at any
//! second is smaller than at `t_ca` (a turn brought them closer elsewhere), when the intruder's
//! shifted altitude leaves the model's altitude scope, or when the two start within 1 NM and
//! 850 ft of each other (`initializeUncorrelatedEncounter`'s defaults).

use super::bn::Start;
use super::track::{Stats, Track, Uncorrelated};
use super::Encounter;
use crate::error::{Error, Result};
use crate::rng::Rng;

/// The encounter's length, s (points at 0 … 180).
pub const SECONDS: usize = 180;
/// The time of closest approach, s, drawn uniformly in whole seconds between these.
pub const TCA_S: (usize, usize) = (60, 100);
/// The loss-of-separation box and the whole box miss distances are drawn in, ft.
pub const LOSS_FT: (f64, f64) = (1500.0, 450.0);
pub const MAX_MISS_FT: (f64, f64) = (3000.0, 900.0);
/// Where the ownship may be at `t_ca`: within this of the scene origin, ft (1 NM).
pub const PLACE_RADIUS_FT: f64 = 6076.115;
/// Two aircraft may not start closer than this horizontally and vertically at once, ft.
pub const MIN_START_FT: (f64, f64) = (6076.115, 850.0);
/// Draws of an encounter before giving up with an error.
pub const MAX_TRIES: usize = 10_000;

/// Horizontal and vertical miss distances, ft, as the module documentation says.
pub fn draw_miss(rng: &mut Rng) -> (f64, f64) {
    let ((h, v), (hm, vm)) = (LOSS_FT, MAX_MISS_FT);
    if rng.chance(0.5) {
        return (rng.range(0.0, h), rng.range(0.0, v));
    }
    // The rest of the box: HMD ≥ h (area (hm − h)·vm) or HMD < h with VMD ≥ v (area h·(vm − v)).
    let wide = (hm - h) * vm;
    if rng.chance(wide / (wide + h * (vm - v))) {
        (rng.range(h, hm), rng.range(0.0, vm))
    } else {
        (rng.range(0.0, h), rng.range(v, vm))
    }
}

/// A track's horizontal velocity (ft/s, east and north) and vertical one (ft/s) from second `k`.
fn velocity(t: &Track, k: usize) -> ([f64; 2], f64) {
    let (a, b) = (t.points[k], t.points[k + 1]);
    ([b[0] - a[0], b[1] - a[1]], b[2] - a[2])
}

/// `t`'s points turned clockwise by `r` radians about its point at `k`, which goes to `to`.
fn turned(t: &Track, k: usize, r: f64, to: [f64; 3]) -> Vec<[f64; 3]> {
    let (s, c) = r.sin_cos();
    let o = t.points[k];
    t.points
        .iter()
        .map(|p| {
            let (e, n) = (p[0] - o[0], p[1] - o[1]);
            [
                to[0] + e * c + n * s,
                to[1] - e * s + n * c,
                to[2] + p[2] - o[2],
            ]
        })
        .collect()
}

/// The intruder's heading at `t_ca` relative to the ownship's, drawn with density proportional
/// to the relative speed (horizontal speeds `s1`, `s2`, vertical rates `d1`, `d2`, ft/s).
fn relative_heading(s1: f64, s2: f64, d1: f64, d2: f64, rng: &mut Rng) -> f64 {
    let dz = (d2 - d1).powi(2);
    let most = ((s1 + s2).powi(2) + dz).sqrt();
    let mut psi = 0.0;
    for _ in 0..1000 {
        psi = rng.range(-std::f64::consts::PI, std::f64::consts::PI);
        let rel = ((s2 * psi.cos() - s1).powi(2) + (s2 * psi.sin()).powi(2) + dz).sqrt();
        if rng.uniform() * most <= rel {
            break;
        }
    }
    psi
}

/// The pair of `own` and `int` at closest approach at `tca` with miss distances `hmd`, `vmd`
/// (intruder above the ownship for a positive `vmd`), or `None` when it breaks a rule of the
/// module documentation.
pub fn place(
    own: &Track,
    int: &Track,
    tca: usize,
    hmd: f64,
    vmd: f64,
    rng: &mut Rng,
) -> Option<Encounter> {
    let (u1, d1) = velocity(own, tca);
    let (u2, d2) = velocity(int, tca);
    let heading = |u: [f64; 2]| u[0].atan2(u[1]);
    let psi_own = rng.range(0.0, std::f64::consts::TAU);
    let psi_int = psi_own + relative_heading(u1[0].hypot(u1[1]), u2[0].hypot(u2[1]), d1, d2, rng);
    let r = PLACE_RADIUS_FT * rng.uniform().sqrt();
    let bearing = rng.range(0.0, std::f64::consts::TAU);
    let at = [r * bearing.sin(), r * bearing.cos(), own.points[tca][2]];
    let a = turned(own, tca, psi_own - heading(u1), at);
    let mut b = turned(int, tca, psi_int - heading(u2), at);
    // Relative velocity at t_ca after the turns, and the miss square to it.
    let vel = |p: &[[f64; 3]]| [p[tca + 1][0] - p[tca][0], p[tca + 1][1] - p[tca][1]];
    let (va, vb) = (vel(&a), vel(&b));
    let vr = [vb[0] - va[0], vb[1] - va[1]];
    let speed = vr[0].hypot(vr[1]);
    if speed < 1.0 {
        return None;
    }
    let side = if rng.chance(0.5) { 1.0 } else { -1.0 };
    let vmd = if rng.chance(0.5) { vmd } else { -vmd };
    let shift = [-vr[1] / speed * hmd * side, vr[0] / speed * hmd * side, vmd];
    for p in &mut b {
        for i in 0..3 {
            p[i] += shift[i];
        }
    }
    let range = |k: usize| (b[k][0] - a[k][0]).hypot(b[k][1] - a[k][1]);
    let closest = range(tca);
    let scope = int.limits.agl_ft;
    let start_apart = range(0) >= MIN_START_FT.0 || (b[0][2] - a[0][2]).abs() >= MIN_START_FT.1;
    if (0..a.len()).any(|k| range(k) < closest)
        || b.iter().any(|p| p[2] < scope.0 || p[2] > scope.1)
        || !start_apart
    {
        return None;
    }
    let vmd_ft = b[tca][2] - a[tca][2];
    Some(Encounter {
        tracks: [(0, a), (0, b)],
        tca_s: tca,
        hmd_ft: closest,
        vmd_ft,
    })
}

/// Encounters of two aircraft of one uncorrelated model.
#[derive(Clone, Debug)]
pub struct Pairs<'m> {
    pub sampler: Uncorrelated<'m>,
    /// The ownship's presets (the intruder adds the ownship's altitude layer).
    pub start: Start,
}

impl<'m> Pairs<'m> {
    /// Pairs from `sampler` with the initial variables labelled in `presets` set to their bins
    /// (from 0).
    pub fn new(sampler: Uncorrelated<'m>, presets: &[(&str, usize)]) -> Result<Pairs<'m>> {
        let net = &sampler.model.initial;
        let mut start = Start::none(net);
        for &(label, bin) in presets {
            let v = net.index(label).ok_or_else(|| {
                Error::Config(format!(
                    "{}: no variable `{label}` to preset",
                    sampler.model.origin.display()
                ))
            })?;
            start = start.with(net, v, bin)?;
        }
        Ok(Pairs { sampler, start })
    }

    /// One encounter, from at most [`MAX_TRIES`] pairs of tracks.
    pub fn encounter(&self, rng: &mut Rng, stats: &mut Stats) -> Result<Encounter> {
        let net = &self.sampler.model.initial;
        let layer = self.sampler.kin.altitude;
        for _ in 0..MAX_TRIES {
            let own = self.sampler.track(&self.start, SECONDS, rng, stats)?;
            let start = if self.start.can_set(net, layer) {
                self.start.clone().with(net, layer, own.initial[layer])?
            } else {
                self.start.clone()
            };
            let int = self.sampler.track(&start, SECONDS, rng, stats)?;
            let tca = TCA_S.0 + rng.below(TCA_S.1 - TCA_S.0 + 1);
            let (hmd, vmd) = draw_miss(rng);
            if let Some(e) = place(&own, &int, tca, hmd, vmd, rng) {
                return Ok(e);
            }
            stats.unplaced += 1;
        }
        Err(Error::Config(format!(
            "{}: no encounter placed in {MAX_TRIES} pairs of tracks",
            self.sampler.model.origin.display()
        )))
    }
}
