//! Surface traffic, which the probe never pairs: aircraft parked or taxiing, whose positions a
//! feed without surface flags (an archive, a geodetic CSV) gives as if they flew.

/// An aircraft whose history moved slower than this, kt, is on the surface (taxiing, parked,
/// or a position of a field's ground traffic without its surface flag): it is forecast and
/// shown, but the probe never pairs it with other traffic. A glider flies above 35 kt; a
/// hovering helicopter is slower and is not paired either (docs/LIVE.md).
pub const MIN_AIRBORNE_KT: f64 = 30.0;

/// Whether a history moved at [`MIN_AIRBORNE_KT`] or more, from its first point to its last.
pub fn airborne(h: &crate::forecast::History, hist_dt_s: f64) -> bool {
    let (Some(a), Some(b)) = (h.points.first(), h.points.last()) else {
        return false;
    };
    let span = hist_dt_s * (h.points.len().max(2) - 1) as f64;
    let d = f64::from(b[0] - a[0]).hypot(f64::from(b[1] - a[1]));
    d >= MIN_AIRBORNE_KT * crate::data::envelope::KT_KM_S * span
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

    fn line(speed_kt: f64) -> History {
        let v = speed_kt * crate::data::envelope::KT_KM_S;
        History::new(
            (0..11)
                .map(|i| [(0.3 + v * f64::from(i)) as f32, -1.2, 0.35])
                .collect(),
        )
    }

    #[test]
    fn taxiing_is_surface_traffic_and_a_slow_glider_is_not() {
        assert!(!airborne(&line(0.0), 1.0));
        assert!(!airborne(&line(20.0), 1.0));
        assert!(airborne(&line(36.0), 1.0));
        assert!(airborne(&line(120.0), 1.0));
        assert!(!airborne(&History::new(vec![]), 1.0));
    }
}
