//! Which field an aircraft belongs to: the nearest whose radius holds it, with hysteresis at the
//! borders so that a track does not flap between two fields.
//!
//! Fields are found through a grid of 1° cells, each listing the fields whose disk can reach it,
//! so that a report costs a few distance computations whatever the number of fields.

use std::collections::HashMap;

use crate::error::{Error, Result};
use crate::geo::Projection;

/// Grid cell size, degrees.
const CELL_DEG: f64 = 1.0;
/// Kilometres per degree of latitude, rounded down (so that a disk's cells are never too few).
const KM_PER_DEG: f64 = 110.5;
/// The most hysteresis, km (docs/LIMITS.md).
pub const MAX_HYSTERESIS_KM: f64 = 50.0;

/// One field as the router sees it.
#[derive(Clone, Debug)]
pub struct Place {
    pub proj: Projection,
    pub radius_km: f64,
}

/// The fields' disks and the grid that finds them.
#[derive(Clone, Debug)]
pub struct Router {
    places: Vec<Place>,
    /// Cell (lat index, lon index) → fields whose disk may reach it.
    grid: HashMap<(i32, i32), Vec<u32>>,
    hysteresis_km: f64,
}

/// What a track's last full routing found, so that the next reports skip the distances to
/// every field of their cell: while the aircraft stays in the same cell and within `safe_km` of
/// `at`, no field's decision can change (each distance moves by at most as much as the aircraft).
/// The default holds nothing.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct RouteMemo {
    cell: (i32, i32),
    at: [f64; 3],
    safe_km: f64,
    field: u32,
}

/// Kept off every margin of a [`RouteMemo`], km (1 mm): far above the rounding of distances
/// between ECEF points (about 1e-12 km), so a memo never keeps what a full routing would change.
const MEMO_SLACK_KM: f64 = 1e-6;

fn cell(lat: f64, lon: f64) -> (i32, i32) {
    let lon = (lon + 180.0).rem_euclid(360.0) - 180.0;
    (
        (lat / CELL_DEG).floor() as i32,
        (lon / CELL_DEG).floor() as i32,
    )
}

/// Longitude cells around the globe.
const LON_CELLS: i32 = (360.0 / CELL_DEG) as i32;

impl Router {
    /// A router over `places` (origins are `origins[i]`, degrees), keeping an aircraft on its
    /// field until another is `hysteresis_km` nearer.
    pub fn new(places: Vec<Place>, origins: &[[f64; 2]], hysteresis_km: f64) -> Result<Router> {
        if !(0.0..=MAX_HYSTERESIS_KM).contains(&hysteresis_km) {
            return Err(Error::Config(format!(
                "field hysteresis {hysteresis_km} km must be within 0 to {MAX_HYSTERESIS_KM} km (docs/LIMITS.md)"
            )));
        }
        let mut grid: HashMap<(i32, i32), Vec<u32>> = HashMap::new();
        for (i, (p, [lat, lon])) in places.iter().zip(origins).enumerate() {
            let dlat = p.radius_km / KM_PER_DEG;
            let (lo, hi) = (cell(lat - dlat, *lon).0, cell(lat + dlat, *lon).0);
            // The widest the disk gets in longitude, at its latitude nearest a pole.
            let widest = (lat.abs() + dlat).min(90.0);
            let cos = widest.to_radians().cos();
            let lon_cells = if cos * KM_PER_DEG * 360.0 <= 2.0 * p.radius_km || widest >= 89.0 {
                LON_CELLS
            } else {
                (((p.radius_km / (KM_PER_DEG * cos)) / CELL_DEG).ceil() as i32 * 2 + 2)
                    .min(LON_CELLS)
            };
            let (_, c0) = cell(*lat, *lon);
            for a in lo..=hi {
                for k in 0..lon_cells {
                    let b = if lon_cells == LON_CELLS {
                        k - LON_CELLS / 2
                    } else {
                        c0 - lon_cells / 2 + k
                    };
                    let b = (b + LON_CELLS / 2).rem_euclid(LON_CELLS) - LON_CELLS / 2;
                    grid.entry((a, b)).or_default().push(i as u32);
                }
            }
        }
        Ok(Router {
            places,
            grid,
            hysteresis_km,
        })
    }

    pub fn len(&self) -> usize {
        self.places.len()
    }

    pub fn is_empty(&self) -> bool {
        self.places.is_empty()
    }

    /// The projection of field `i`.
    pub fn proj(&self, i: u32) -> &Projection {
        &self.places[i as usize].proj
    }

    /// The field a position at (`lat`, `lon`) belongs to, if any: `current` while its disk holds
    /// the position and no other field is nearer by more than the hysteresis, else the nearest
    /// field whose disk holds it (ties to the lower index).
    pub fn route(&self, lat: f64, lon: f64, current: Option<u32>) -> Option<u32> {
        self.route_ecef(lat, lon, crate::geo::ecef(lat, lon), current)
    }

    /// [`Router::route`] with the position's [`crate::geo::ecef`] coordinates `p` computed once
    /// by the caller (the tracker projects the same point next).
    pub fn route_ecef(&self, lat: f64, lon: f64, p: [f64; 3], current: Option<u32>) -> Option<u32> {
        self.route_memo(lat, lon, p, current, &mut RouteMemo::default())
    }

    /// [`Router::route_ecef`] for a track that keeps `memo` from one report to the next: the
    /// same answer, without the distances while the aircraft is far from every border that could
    /// change it. `memo` is only valid with this router (reset it when the fields change).
    pub fn route_memo(
        &self,
        lat: f64,
        lon: f64,
        p: [f64; 3],
        current: Option<u32>,
        memo: &mut RouteMemo,
    ) -> Option<u32> {
        let c = cell(lat, lon);
        if current == Some(memo.field) && memo.cell == c && memo.safe_km > 0.0 {
            let d = [0, 1, 2].map(|i| p[i] - memo.at[i]);
            if (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt() < memo.safe_km {
                return current;
            }
        }
        *memo = RouteMemo::default();
        if self.places.len() == 1 {
            // One field: exactly the single-scene tracker's test.
            let f = &self.places[0];
            return (f.proj.distance_ecef_km(p) <= f.radius_km).then_some(0);
        }
        let held = current.and_then(|c| {
            let f = self.places.get(c as usize)?;
            let d = f.proj.distance_ecef_km(p);
            (d <= f.radius_km).then_some((c, d))
        });
        let mut best: Option<(u32, f64)> = None;
        // While the held field stays: the least of its margin to its own border and, for every
        // other field, the larger of its margin to its disk and half its margin to the
        // hysteresis (the held distance grows as the other shrinks).
        let mut safe = held.map_or(0.0, |(h, dc)| self.places[h as usize].radius_km - dc);
        for &i in self.grid.get(&c).map_or(&[][..], |v| v) {
            if Some(i) == current {
                continue;
            }
            let f = &self.places[i as usize];
            let d = f.proj.distance_ecef_km(p);
            if d <= f.radius_km && best.is_none_or(|(_, b)| d < b) {
                best = Some((i, d));
            }
            if let Some((_, dc)) = held {
                safe = safe.min((d - f.radius_km).max((d - (dc - self.hysteresis_km)) / 2.0));
            }
        }
        let field = match (held, best) {
            (Some((c, dc)), Some((i, d))) => Some(if d < dc - self.hysteresis_km { i } else { c }),
            (Some((c, _)), None) => Some(c),
            (None, b) => b.map(|(i, _)| i),
        };
        if let (Some(f), Some((h, _))) = (field, held) {
            if f == h && safe > MEMO_SLACK_KM {
                *memo = RouteMemo {
                    cell: c,
                    at: p,
                    safe_km: safe - MEMO_SLACK_KM,
                    field: f,
                };
            }
        }
        field
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::Scene;
    use crate::rng::Rng;

    fn router(origins: &[[f64; 2]], radius_km: f64, h: f64) -> Router {
        let places = origins
            .iter()
            .map(|&[lat, lon]| Place {
                proj: Projection::new(&Scene {
                    name: "f".into(),
                    origin_lat_deg: lat,
                    origin_lon_deg: lon,
                    x_bearing_deg: 0.0,
                }),
                radius_km,
            })
            .collect();
        Router::new(places, origins, h).unwrap()
    }

    /// The grid finds what a scan of every field finds, at random places (polar and date-line
    /// fields included).
    #[test]
    fn the_grid_agrees_with_a_scan_of_every_field() {
        let mut rng = Rng::new(7);
        let mut origins: Vec<[f64; 2]> = (0..300)
            .map(|_| [rng.range(-80.0, 80.0), rng.range(-180.0, 180.0)])
            .collect();
        origins.extend([[89.5, 10.0], [-88.0, -170.0], [10.0, 179.9], [10.2, -179.9]]);
        for radius in [5.0, 50.0, 400.0] {
            let r = router(&origins, radius, 0.0);
            for _ in 0..20_000 {
                let o = origins[rng.below(origins.len())];
                let lat = (o[0] + rng.range(-5.0, 5.0)).clamp(-90.0, 90.0);
                let lon = o[1] + rng.range(-8.0, 8.0);
                let scan = (0..origins.len())
                    .map(|i| (i as u32, r.places[i].proj.distance_km(lat, lon)))
                    .filter(|&(_, d)| d <= radius)
                    .min_by(|a, b| a.1.total_cmp(&b.1))
                    .map(|x| x.0);
                assert_eq!(
                    r.route(lat, lon, None),
                    scan,
                    "({lat}, {lon}) radius {radius}"
                );
            }
        }
    }

    #[test]
    fn a_track_crossing_the_border_switches_once_past_the_hysteresis() {
        // Two fields 40 km apart on a meridian; an aircraft flies from one to the other.
        let r = router(&[[47.0, 8.0], [47.36, 8.0]], 30.0, 2.0);
        let mut field = None;
        let mut switches = vec![];
        for k in 0..=400 {
            // There and back, with a wobble across the middle.
            let f = k as f64 / 400.0;
            let lat = 47.0 + 0.36 * f + 0.004 * (k as f64).sin();
            let now = r.route(lat, 8.0, field);
            if now != field {
                switches.push((k, now));
            }
            field = now;
        }
        assert_eq!(switches.len(), 2, "{switches:?}");
        assert_eq!(switches[0], (0, Some(0)));
        // Past the middle by at least half the hysteresis (1 km, 0.009° of latitude).
        let (k, to) = switches[1];
        assert_eq!(to, Some(1));
        assert!(
            47.0 + 0.36 * k as f64 / 400.0 > 47.18 + 0.009 - 0.004,
            "{k}"
        );
    }

    /// A memo never changes an answer: aircraft wander through a dense region (fields a few km
    /// apart, disks overlapping, across cell borders), each routed with its memo and without,
    /// the same field at every report; and the memo does skip most of the distances.
    #[test]
    fn a_memo_gives_what_a_full_routing_gives() {
        let mut rng = Rng::new(11);
        let origins: Vec<[f64; 2]> = (0..120)
            .map(|_| [rng.range(49.6, 50.4), rng.range(7.6, 8.4)])
            .collect();
        let (mut reports, mut remembered) = (0, 0);
        for (radius, h) in [(10.0, 0.0), (25.0, 2.0), (40.0, 0.3)] {
            let r = router(&origins, radius, h);
            for _ in 0..60 {
                let (mut lat, mut lon) = (rng.range(49.4, 50.6), rng.range(7.4, 8.6));
                let (heading, speed_deg) = (rng.range(0.0, 6.3), rng.range(0.0002, 0.004));
                let (mut with, mut without, mut memo) = (None, None, RouteMemo::default());
                for k in 0..400 {
                    // Along a heading that turns now and then, sometimes jumping.
                    let turn = heading + 0.02 * k as f64;
                    let step = if k % 97 == 96 { 50.0 } else { 1.0 } * speed_deg;
                    lat += step * turn.cos();
                    lon += step * turn.sin() / 0.64;
                    let p = crate::geo::ecef(lat, lon);
                    let before = memo;
                    with = r.route_memo(lat, lon, p, with, &mut memo);
                    without = r.route_ecef(lat, lon, p, without);
                    assert_eq!(with, without, "({lat}, {lon}), radius {radius}, step {k}");
                    reports += 1;
                    remembered += usize::from(before == memo && before.safe_km > 0.0);
                }
            }
        }
        assert!(
            remembered * 2 > reports,
            "{remembered} of {reports} from the memo"
        );
    }
}
