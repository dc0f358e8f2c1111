//! Surface traffic, which the probe never pairs: aircraft parked or taxiing, whose positions a
//! feed without surface flags (an archive, a geodetic CSV) gives as if they flew.

/// An aircraft whose history moved slower than this, kt, along its track, is on the surface
/// (taxiing, parked, or a position of a field's ground traffic without its surface flag): it
/// is forecast and shown, but the probe never pairs it with other traffic. A glider flies above
/// 35 kt, circling or not; a hovering helicopter is slower and is not paired either
/// (docs/LIVE.md).
pub const MIN_AIRBORNE_KT: f64 = 30.0;

/// The speed along a track is measured over chords at least this long, s: a circle of a
/// thermalling glider (15-20 s) is followed, a parked transponder's few metres of position
/// noise a second are not taken for motion.
pub const CHORD_S: f64 = 3.0;

/// The horizontal speed along `points` ((time s, scene km), in time order), km/s: the length
/// of the chain of chords of at least [`CHORD_S`] from the first point, over its duration;
/// `None` when the points span less than one chord.
pub fn track_speed_km_s(points: &[(f64, [f64; 3])]) -> Option<f64> {
    let (&(t0, mut at), rest) = points.split_first()?;
    let (mut from_t, mut len, mut end) = (t0, 0.0, t0);
    for &(t, p) in rest {
        if t - from_t >= CHORD_S - 1e-9 {
            len += (p[0] - at[0]).hypot(p[1] - at[1]);
            (from_t, at, end) = (t, p, t);
        }
    }
    (end > t0).then(|| len / (end - t0))
}

/// Whether a history (points `hist_dt_s` apart) moved at [`MIN_AIRBORNE_KT`] or more along
/// its track; a history too short to tell is taken as airborne.
pub fn airborne(h: &crate::forecast::History, hist_dt_s: f64) -> bool {
    if h.points.is_empty() {
        return false;
    }
    let pts: Vec<(f64, [f64; 3])> = h
        .points
        .iter()
        .enumerate()
        .map(|(i, p)| (i as f64 * hist_dt_s, p.map(f64::from)))
        .collect();
    track_speed_km_s(&pts).is_none_or(|v| v >= MIN_AIRBORNE_KT * crate::data::envelope::KT_KM_S)
}

/// [`super::probe_bounded`] (within the default limits) over the airborne aircraft only:
/// `histories` are those of `predictions`' aircraft, and the alerts index into all of them.
pub fn probe_airborne(
    current: &[[f32; 3]],
    predictions: &crate::forecast::Predictions,
    histories: &[&crate::forecast::History],
    hist_dt_s: f64,
    opts: &super::ConflictOptions,
) -> crate::error::Result<super::Probe> {
    let limits = super::ProbeLimits::default();
    let flying: Vec<usize> = (0..histories.len())
        .filter(|&i| airborne(histories[i], hist_dt_s))
        .collect();
    if flying.len() == histories.len() {
        return super::probe_bounded(current, predictions, opts, limits);
    }
    let now: Vec<[f32; 3]> = flying.iter().map(|&i| current[i]).collect();
    let mut p = super::probe_bounded(&now, &predictions.select(&flying), opts, limits)?;
    // `flying` ascends, so the alerts' order (ties by index) is kept.
    for al in &mut p.alerts {
        (al.a, al.b) = (flying[al.a], flying[al.b]);
    }
    p.surface_aircraft = histories.len() - flying.len();
    Ok(p)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::forecast::History;

    /// Eleven points `dt` s apart along x at `speed_kt`.
    fn line_at(speed_kt: f64, dt: f64) -> History {
        let v = speed_kt * crate::data::envelope::KT_KM_S * dt;
        History::new(
            (0..11)
                .map(|i| [(0.3 + v * f64::from(i)) as f32, -1.2, 0.35])
                .collect(),
        )
    }

    fn line(speed_kt: f64) -> History {
        line_at(speed_kt, 1.0)
    }

    #[test]
    fn taxiing_is_surface_traffic_and_a_slow_or_circling_glider_is_not() {
        assert!(!airborne(&line(0.0), 1.0));
        assert!(!airborne(&line(20.0), 1.0));
        assert!(airborne(&line(36.0), 1.0));
        assert!(airborne(&line(120.0), 1.0));
        assert!(!airborne(&History::new(vec![]), 1.0));
        // Thermalling at 45 kt on a 16 s circle: 10 s of history end 95 m from where they
        // began (18 kt from end to end), but fly 230 m along the circle.
        let v = 45.0 * crate::data::envelope::KT_KM_S;
        let r = v * 16.0 / std::f64::consts::TAU;
        let circle = History::new(
            (0..11)
                .map(|i| {
                    let a = std::f64::consts::TAU * f64::from(i) / 16.0;
                    [(r * a.cos()) as f32, (r * a.sin()) as f32, 1.2]
                })
                .collect(),
        );
        assert!(airborne(&circle, 1.0));
        // The 0.2 Hz histories of h16-k5: five-second chords.
        assert!(airborne(&line_at(36.0, 5.0), 5.0));
        assert!(!airborne(&line_at(20.0, 5.0), 5.0));
        // Parked, with 10 m of position noise a sample: not motion.
        let mut rng = crate::rng::Rng::new(5);
        let parked = History::new(
            (0..11)
                .map(|_| {
                    [
                        (0.3 + rng.range(-0.01, 0.01)) as f32,
                        (-1.2 + rng.range(-0.01, 0.01)) as f32,
                        0.35,
                    ]
                })
                .collect(),
        );
        assert!(!airborne(&parked, 1.0));
    }
}
