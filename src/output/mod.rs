//! Forecast output, one module per format: JSON ([`json`]), CSV ([`csv`]), GeoJSON
//! ([`geojson`]), JSON lines of `watch` ([`jsonl`]), its recording ([`record`]), the cockpit
//! formats ([`gdl90`], [`flarm`], from [`traffic`]), the live map's events ([`map_feed`]) and
//! dump1090's `aircraft.json` ([`aircraft_json`]); and what every format shares: no aircraft
//! whose forecast is not finite.

pub mod aircraft_json;
pub mod csv;
pub mod flarm;
pub mod gdl90;
pub mod geojson;
pub mod json;
pub mod jsonl;
pub mod map_feed;
#[cfg(not(target_arch = "wasm32"))]
pub mod record;
pub mod traffic;

pub use self::csv::to_csv;
pub use geojson::feature_collection;
pub use json::{to_json, to_pretty_json, AircraftForecast};

use crate::data::{Selection, Skipped};
use crate::forecast::Predictions;

/// Moves every aircraft whose forecast overflowed to the skipped list, with the reason: no output
/// coordinate or probability is ever NaN or infinite.
pub fn without_non_finite(
    mut selection: Selection,
    predictions: Predictions,
) -> (Selection, Predictions) {
    let bad = predictions.non_finite();
    if bad.is_empty() {
        return (selection, predictions);
    }
    let keep: Vec<usize> = (0..selection.aircraft.len())
        .filter(|a| !bad.contains(a))
        .collect();
    for &a in &bad {
        let (id, h) = &selection.aircraft[a];
        let at = h.points.last().copied().unwrap_or_default();
        selection.skipped.push(Skipped {
            id: id.clone(),
            reason: format!(
                "its forecast is not finite: the history (last point {at:?} km) is far outside the range the model works in"
            ),
            line: selection.lines.get(a).copied(),
        });
    }
    let kept = predictions.select(&keep);
    keep_only(&mut selection.aircraft, &bad);
    keep_only(&mut selection.lines, &bad);
    (selection, kept)
}

/// Removes the entries at the indices `bad` from `v`.
fn keep_only<T>(v: &mut Vec<T>, bad: &[usize]) {
    let all = std::mem::take(v);
    *v = all
        .into_iter()
        .enumerate()
        .filter(|(a, _)| !bad.contains(a))
        .map(|(_, x)| x)
        .collect();
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::Config;

    #[test]
    fn non_finite_forecasts_move_to_skipped_with_their_line() {
        let c = Config::default();
        let per = c.modes * c.fut_len;
        let mut p = Predictions::empty(&c);
        for a in 0..3 {
            p.positions
                .extend((0..per).map(|j| [a as f32, j as f32, 0.5]));
            p.probabilities.extend(std::iter::repeat_n(0.2, c.modes));
        }
        p.positions[per + 4][2] = f32::INFINITY;
        let h = crate::forecast::History::new(vec![[1.0, 2.0, 0.5]; c.hist_len]);
        let selection = Selection {
            frame: 7,
            aircraft: ["a", "b", "c"]
                .map(|id| (id.to_string(), h.clone()))
                .to_vec(),
            skipped: Vec::new(),
            lines: vec![10, 20, 30],
        };
        let (s, kept) = without_non_finite(selection, p);
        let ids: Vec<&str> = s.aircraft.iter().map(|(id, _)| id.as_str()).collect();
        assert_eq!(ids, ["a", "c"]);
        assert_eq!(s.lines, [10, 30]);
        assert_eq!(kept.len(), 2);
        assert_eq!(kept.trajectory(1, 0)[0], [2.0, 0.0, 0.5]);
        assert_eq!(s.skipped.len(), 1);
        assert_eq!(
            (s.skipped[0].id.as_str(), s.skipped[0].line),
            ("b", Some(20))
        );
        assert!(s.skipped[0].reason.contains("not finite"));
    }
}
