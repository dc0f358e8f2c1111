//! The region's frame: one tangent plane in which aircraft of different fields are compared
//! (the conflict probe) and written (every output's geodetic positions come back through it).
//!
//! Each field's forecasts are computed in its own runway frame, as the model was trained; they
//! are then carried into the region frame by a quadratic map per field, fitted by least squares
//! to the exact conversion (field frame → WGS-84 → region frame) on a disk around the field.
//! Quadratic because the two tangent planes differ by the Earth's curvature between them: an
//! affine map is off by tens of metres on a field of 50 km radius 700 km from the region's
//! centre, the quadratic by 2 mm (fitted out to 90 km; docs/SCALE.md), below the 6 cm that an
//! f32 kilometre resolves there. Altitude (z) is above mean sea level in both frames and passes
//! unchanged.

use crate::config::Scene;
use crate::error::{Error, Result};
use crate::geo::Projection;

/// How far beyond a field's radius its map is fitted, km: a two-minute forecast of an aircraft
/// at the radius ends up to this far outside it (300 m/s for 120 s is 36 km).
pub const FIT_MARGIN_KM: f64 = 40.0;
/// Points per side of the square grid the fit samples (those inside the disk are used).
const FIT_GRID: usize = 25;

/// `[1, x, y, x², xy, y²]`.
fn terms(x: f64, y: f64) -> [f64; 6] {
    [1.0, x, y, x * x, x * y, y * y]
}

/// One field's map into the region frame: region (x, y) = `c · terms(x, y)` per axis.
#[derive(Clone, Debug, PartialEq)]
pub struct FieldMap {
    c: [[f64; 6]; 2],
    /// The largest distance between the fitted and the exact conversion on the fitted disk, km.
    pub max_error_km: f64,
}

impl FieldMap {
    /// The identity: a field whose frame is the region's.
    pub fn identity() -> FieldMap {
        FieldMap {
            c: [
                [0.0, 1.0, 0.0, 0.0, 0.0, 0.0],
                [0.0, 0.0, 1.0, 0.0, 0.0, 0.0],
            ],
            max_error_km: 0.0,
        }
    }

    /// Fits the map of `field`'s frame into `region`'s on the disk of `radius_km` +
    /// [`FIT_MARGIN_KM`] around the field's origin.
    pub fn fit(field: &Projection, region: &Projection, radius_km: f64) -> Result<FieldMap> {
        let r = radius_km + FIT_MARGIN_KM;
        let mut samples = Vec::with_capacity(FIT_GRID * FIT_GRID);
        for i in 0..FIT_GRID {
            for j in 0..FIT_GRID {
                let s = |k: usize| r * (2.0 * k as f64 / (FIT_GRID - 1) as f64 - 1.0);
                let (x, y) = (s(i), s(j));
                if x.hypot(y) <= r {
                    let (lat, lon, _) = field.to_geodetic([x, y, 0.0]);
                    let q = region.to_scene(lat, lon, 0.0);
                    samples.push(([x, y], [q[0], q[1]]));
                }
            }
        }
        // Normal equations, scaled so that the quadratic terms are of order 1.
        let scale = 1.0 / r;
        let mut ata = [[0.0f64; 6]; 6];
        let mut atb = [[0.0f64; 6]; 2];
        for ([x, y], q) in &samples {
            let t = terms(x * scale, y * scale);
            for a in 0..6 {
                for b in 0..6 {
                    ata[a][b] += t[a] * t[b];
                }
                for axis in 0..2 {
                    atb[axis][a] += t[a] * q[axis];
                }
            }
        }
        let mut c = [[0.0; 6]; 2];
        for axis in 0..2 {
            let u = solve6(ata, atb[axis]).ok_or_else(|| {
                Error::Config("the region frame: a field's map could not be fitted".into())
            })?;
            // Back from the scaled terms: the coefficient of x^p y^q carries scale^(p+q).
            let powers = [0, 1, 1, 2, 2, 2];
            for k in 0..6 {
                c[axis][k] = u[k] * scale.powi(powers[k]);
            }
        }
        let mut map = FieldMap {
            c,
            max_error_km: 0.0,
        };
        map.max_error_km = samples
            .iter()
            .map(|(p, q)| {
                let m = map.apply([p[0], p[1]]);
                (m[0] - q[0]).hypot(m[1] - q[1])
            })
            .fold(0.0, f64::max);
        Ok(map)
    }

    /// The region frame's (x, y) of a field frame's (x, y), km.
    pub fn apply(&self, p: [f64; 2]) -> [f64; 2] {
        let t = terms(p[0], p[1]);
        let dot = |c: &[f64; 6]| c.iter().zip(&t).map(|(a, b)| a * b).sum::<f64>();
        [dot(&self.c[0]), dot(&self.c[1])]
    }

    /// A point of the field frame in the region frame (z unchanged).
    pub fn point(&self, p: [f32; 3]) -> [f32; 3] {
        let [x, y] = self.apply([f64::from(p[0]), f64::from(p[1])]);
        [x as f32, y as f32, p[2]]
    }
}

/// Gaussian elimination with partial pivoting on a 6×6 system; `None` if it is singular.
fn solve6(mut a: [[f64; 6]; 6], mut b: [f64; 6]) -> Option<[f64; 6]> {
    for col in 0..6 {
        let pivot = (col..6).max_by(|&i, &j| a[i][col].abs().total_cmp(&a[j][col].abs()))?;
        if a[pivot][col].abs() < 1e-12 {
            return None;
        }
        a.swap(col, pivot);
        b.swap(col, pivot);
        for row in col + 1..6 {
            let f = a[row][col] / a[col][col];
            let pivot_row = a[col];
            for (v, p) in a[row][col..].iter_mut().zip(&pivot_row[col..]) {
                *v -= f * p;
            }
            b[row] -= f * b[col];
        }
    }
    let mut x = [0.0; 6];
    for row in (0..6).rev() {
        let s: f64 = (row + 1..6).map(|k| a[row][k] * x[k]).sum();
        x[row] = (b[row] - s) / a[row][row];
    }
    Some(x)
}

/// The region's tangent plane: its origin is the middle of the fields' origins, x to true north.
pub fn region_scene(name: &str, origins: &[[f64; 2]]) -> Scene {
    // The mean of the origins' unit vectors: no trouble at the date line.
    let mut v = [0.0f64; 3];
    for [lat, lon] in origins {
        let (sl, cl) = lat.to_radians().sin_cos();
        let (so, co) = lon.to_radians().sin_cos();
        v[0] += cl * co;
        v[1] += cl * so;
        v[2] += sl;
    }
    let h = v[0].hypot(v[1]);
    Scene {
        name: name.to_string(),
        origin_lat_deg: v[2].atan2(h).to_degrees(),
        origin_lon_deg: if h > 0.0 {
            v[1].atan2(v[0]).to_degrees()
        } else {
            0.0
        },
        x_bearing_deg: 0.0,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_field_700_km_out_maps_within_millimetres() {
        let region = Projection::new(&Scene {
            name: "region".into(),
            origin_lat_deg: 47.0,
            origin_lon_deg: 8.0,
            x_bearing_deg: 0.0,
        });
        let scene = Scene {
            name: "far".into(),
            origin_lat_deg: 51.5,
            origin_lon_deg: 14.6,
            x_bearing_deg: 123.0,
        };
        let field = Projection::new(&scene);
        let map = FieldMap::fit(&field, &region, 50.0).unwrap();
        assert!(map.max_error_km < 3e-6, "{}", map.max_error_km);
        // Off the fitted grid too.
        for p in [[3.3, -41.0], [-77.7, 12.1], [0.0, 0.0]] {
            let (lat, lon, _) = field.to_geodetic([p[0], p[1], 0.0]);
            let q = region.to_scene(lat, lon, 0.0);
            let m = map.apply(p);
            assert!(
                (m[0] - q[0]).hypot(m[1] - q[1]) < 3e-6,
                "{p:?}: {m:?} vs {q:?}"
            );
        }
    }

    #[test]
    fn the_same_frame_maps_to_itself() {
        let p = Projection::new(&Scene::kbtp());
        let map = FieldMap::fit(&p, &p, 30.0).unwrap();
        for q in [[1.0, 2.0], [-60.0, 10.0]] {
            let m = map.apply(q);
            assert!((m[0] - q[0]).abs() < 1e-9 && (m[1] - q[1]).abs() < 1e-9);
        }
        assert_eq!(FieldMap::identity().apply([4.0, -5.0]), [4.0, -5.0]);
    }

    #[test]
    fn the_region_centre_straddles_the_date_line() {
        let s = region_scene("r", &[[-17.0, 179.5], [-18.0, -179.5]]);
        assert!((s.origin_lat_deg + 17.5).abs() < 0.01, "{s:?}");
        assert!(s.origin_lon_deg.abs() > 179.9, "{s:?}");
    }
}
