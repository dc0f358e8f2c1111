//! WGS-84 geodetic coordinates to the scene frame of a [`Scene`].
//!
//! A point (lat, lon) goes to Earth-centred Earth-fixed coordinates on the ellipsoid, then to the
//! local east-north-up tangent plane at the scene origin, then is rotated so that x points along
//! `x_bearing_deg` (clockwise from true north) and y 90° to its left:
//!
//! ```text
//! x =  e·sin β + n·cos β
//! y = −e·cos β + n·sin β
//! z = barometric altitude, km above mean sea level (as TrajAir stores it)
//! ```
//!
//! The horizontal projection is done at ellipsoid height 0 so that altitude never leaks into x and
//! y (at 2 km above the plane the difference would be 0.03 %, well below ADS-B noise).
//!
//! ```
//! use ascent::{geo::Projection, Scene};
//! let p = Projection::new(&Scene::kbtp());
//! let [x, y, _] = p.to_scene(40.774548, -79.959237, 1248.0);
//! assert!(x.abs() < 1e-9 && y.abs() < 1e-9);
//! ```

use crate::config::Scene;

/// WGS-84 semi-major axis, km.
const A_KM: f64 = 6378.137;
/// WGS-84 first eccentricity squared.
const E2: f64 = 6.694_379_990_14e-3;
/// Feet to kilometres.
pub const FT_KM: f64 = 0.0003048;

/// A scene frame, ready to project many points.
#[derive(Clone, Debug)]
pub struct Projection {
    origin_ecef: [f64; 3],
    sin_lat: f64,
    cos_lat: f64,
    sin_lon: f64,
    cos_lon: f64,
    sin_b: f64,
    cos_b: f64,
}

/// Earth-centred Earth-fixed coordinates, km, of a point on the ellipsoid's surface: what
/// [`Projection::to_scene_ecef`] and [`Projection::distance_ecef_km`] take, so that a caller
/// projecting one position into several frames converts it once.
pub fn ecef(lat_deg: f64, lon_deg: f64) -> [f64; 3] {
    let (sl, cl) = lat_deg.to_radians().sin_cos();
    let (so, co) = lon_deg.to_radians().sin_cos();
    let n = A_KM / (1.0 - E2 * sl * sl).sqrt();
    [n * cl * co, n * cl * so, n * (1.0 - E2) * sl]
}

/// The mean Earth radius (IUGG), km: the sphere [`great_circle_km`] measures on.
const MEAN_RADIUS_KM: f64 = 6371.0088;

/// Great-circle distance, km, between two (latitude, longitude) points in degrees, on the mean
/// sphere (within 0.5 % of the ellipsoid's geodesic): the haversine, which unlike a distance in
/// a tangent plane never folds back (two antipodal points are 20,015 km apart, not 0).
pub fn great_circle_km(a: [f64; 2], b: [f64; 2]) -> f64 {
    let (la, lb) = (a[0].to_radians(), b[0].to_radians());
    let dlat = lb - la;
    let dlon = (b[1] - a[1]).to_radians();
    let h = (dlat / 2.0).sin().powi(2) + la.cos() * lb.cos() * (dlon / 2.0).sin().powi(2);
    // atan2 rather than asin: better conditioned where h nears 1 (near the antipode).
    let h = h.clamp(0.0, 1.0);
    2.0 * MEAN_RADIUS_KM * h.sqrt().atan2((1.0 - h).sqrt())
}

impl Projection {
    /// The projection onto `scene`'s frame.
    pub fn new(scene: &Scene) -> Self {
        let (sin_lat, cos_lat) = scene.origin_lat_deg.to_radians().sin_cos();
        let (sin_lon, cos_lon) = scene.origin_lon_deg.to_radians().sin_cos();
        let (sin_b, cos_b) = scene.x_bearing_deg.to_radians().sin_cos();
        Projection {
            origin_ecef: ecef(scene.origin_lat_deg, scene.origin_lon_deg),
            sin_lat,
            cos_lat,
            sin_lon,
            cos_lon,
            sin_b,
            cos_b,
        }
    }

    /// (x, y, z) km in the scene frame of a point at `lat_deg`, `lon_deg` (degrees, WGS-84) and
    /// barometric altitude `alt_ft` (feet above mean sea level).
    pub fn to_scene(&self, lat_deg: f64, lon_deg: f64, alt_ft: f64) -> [f64; 3] {
        self.to_scene_ecef(ecef(lat_deg, lon_deg), alt_ft)
    }

    /// [`Projection::to_scene`] of a point given by its [`ecef`] coordinates (the same bits).
    pub fn to_scene_ecef(&self, p: [f64; 3], alt_ft: f64) -> [f64; 3] {
        let d = [
            p[0] - self.origin_ecef[0],
            p[1] - self.origin_ecef[1],
            p[2] - self.origin_ecef[2],
        ];
        let e = -self.sin_lon * d[0] + self.cos_lon * d[1];
        let n = -self.sin_lat * self.cos_lon * d[0] - self.sin_lat * self.sin_lon * d[1]
            + self.cos_lat * d[2];
        [
            e * self.sin_b + n * self.cos_b,
            -e * self.cos_b + n * self.sin_b,
            alt_ft * FT_KM,
        ]
    }

    /// Straight-line distance, km, from the scene origin to (`lat_deg`, `lon_deg`) on the
    /// ellipsoid: what decides whether the flat scene frame can hold a point at all.
    pub fn distance_km(&self, lat_deg: f64, lon_deg: f64) -> f64 {
        self.distance_ecef_km(ecef(lat_deg, lon_deg))
    }

    /// [`Projection::distance_km`] of a point given by its [`ecef`] coordinates (the same bits).
    pub fn distance_ecef_km(&self, p: [f64; 3]) -> f64 {
        let d = [0, 1, 2].map(|i| p[i] - self.origin_ecef[i]);
        (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt()
    }

    /// The inverse of [`Projection::to_scene`]: (latitude, longitude, altitude ft) of a scene
    /// point, in closed form: the point of the ellipsoid's surface whose east and north offsets
    /// from the origin are the scene point's (a quadratic along the origin's up axis), then its
    /// geodetic latitude and longitude.
    pub fn to_geodetic(&self, p: [f64; 3]) -> (f64, f64, f64) {
        // Back through the rotation: x = e·sin β + n·cos β, y = −e·cos β + n·sin β.
        let e = p[0] * self.sin_b - p[1] * self.cos_b;
        let n = p[0] * self.cos_b + p[1] * self.sin_b;
        let east = [-self.sin_lon, self.cos_lon, 0.0];
        let north = [
            -self.sin_lat * self.cos_lon,
            -self.sin_lat * self.sin_lon,
            self.cos_lat,
        ];
        let up = [
            self.cos_lat * self.cos_lon,
            self.cos_lat * self.sin_lon,
            self.sin_lat,
        ];
        let q = [0, 1, 2].map(|i| self.origin_ecef[i] + e * east[i] + n * north[i]);
        // (X² + Y²)/a² + Z²/b² = 1 for X = q + u·up: A u² + B u + C = 0, the root near 0.
        let w = [1.0, 1.0, 1.0 / (1.0 - E2)];
        let dot = |a: [f64; 3], b: [f64; 3]| (0..3).map(|i| w[i] * a[i] * b[i]).sum::<f64>();
        let (qa, qb, qc) = (dot(up, up), 2.0 * dot(q, up), dot(q, q) - A_KM * A_KM);
        let disc = (qb * qb - 4.0 * qa * qc).max(0.0).sqrt();
        let u = -2.0 * qc / (qb + disc.copysign(qb));
        let x = [0, 1, 2].map(|i| q[i] + u * up[i]);
        let lon = x[1].atan2(x[0]).to_degrees();
        // On the surface, tan φ = Z / ((1 − e²)·√(X² + Y²)).
        let lat = x[2].atan2((1.0 - E2) * x[0].hypot(x[1])).to_degrees();
        (lat, lon, p[2] / FT_KM)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn great_circle_distances_of_known_pairs_and_the_antipode() {
        // One degree of latitude, a quarter of a meridian, the antipode; a runway at KBTP.
        let deg = MEAN_RADIUS_KM.to_radians();
        assert!((great_circle_km([0.0, 0.0], [1.0, 0.0]) - deg).abs() < 1e-9);
        assert!((great_circle_km([0.0, 0.0], [90.0, 0.0]) - 90.0 * deg).abs() < 1e-6);
        assert!((great_circle_km([0.0, 0.0], [0.0, 179.997]) - 179.997 * deg).abs() < 1e-6);
        // Exactly antipodal: within 10 m (the rounding of the trigonometry, magnified there).
        assert!((great_circle_km([10.0, 20.0], [-10.0, -160.0]) - 180.0 * deg).abs() < 0.01);
        let d = great_circle_km([40.774548, -79.959237], [40.778, -79.946]);
        assert!((d - 1.18).abs() < 0.02, "{d}");
    }

    #[test]
    fn to_geodetic_inverts_to_scene() {
        for scene in [
            Scene::kbtp(),
            Scene {
                name: "far north".into(),
                origin_lat_deg: 64.8,
                origin_lon_deg: -147.9,
                x_bearing_deg: 200.0,
            },
            Scene {
                name: "date line".into(),
                origin_lat_deg: -17.7,
                origin_lon_deg: 179.99,
                x_bearing_deg: 10.0,
            },
        ] {
            let p = Projection::new(&scene);
            for xyz in [[0.0, 0.0, 0.3], [12.5, -7.0, 1.2], [-40.0, 30.0, 3.0]] {
                let (lat, lon, alt) = p.to_geodetic(xyz);
                let back = p.to_scene(lat, lon, alt);
                for c in 0..3 {
                    assert!(
                        (back[c] - xyz[c]).abs() < 1e-6,
                        "{}: {xyz:?} -> {back:?}",
                        scene.name
                    );
                }
            }
        }
    }
}
