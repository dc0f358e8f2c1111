//! ADS-B-like measurement: horizontal error as a first-order Gauss-Markov process (10-20 m
//! standard deviation, 5-20 s correlation time: ADS-B position errors drift rather than jump),
//! altitude reported in 25 ft steps, and dropouts from a two-state (Gilbert-Elliott) channel so
//! that missing samples come both alone and in bursts.

use crate::geo::FT_KM;
use crate::rng::Rng;

/// One aircraft's transponder and receiver path.
#[derive(Clone, Debug)]
pub struct Measurement {
    sigma_km: f64,
    rho: f64,
    err: [f64; 2],
    bad: bool,
    /// Altitude in 25 ft steps (ADS-B's pressure altitude); FLARM reports GNSS height to 1 m.
    quantized: bool,
}

/// Probability per second of entering and leaving the dropout state.
const P_DROP: f64 = 0.002;
const P_RECOVER: f64 = 0.5;

impl Measurement {
    /// A fresh error process drawn from `rng`.
    pub fn random(rng: &mut Rng) -> Self {
        let sigma_km = rng.range(0.010, 0.020);
        let tau_s = rng.range(5.0, 20.0);
        Measurement {
            sigma_km,
            rho: (-1.0 / tau_s).exp(),
            err: [sigma_km * rng.normal(), sigma_km * rng.normal()],
            bad: false,
            quantized: true,
        }
    }

    /// A FLARM device's path (gliders and towplanes): GNSS positions once a second with 3-8 m of
    /// error, heights to the metre, the same dropout channel.
    pub fn flarm(rng: &mut Rng) -> Self {
        let sigma_km = rng.range(0.003, 0.008);
        let tau_s = rng.range(3.0, 10.0);
        Measurement {
            sigma_km,
            rho: (-1.0 / tau_s).exp(),
            err: [sigma_km * rng.normal(), sigma_km * rng.normal()],
            bad: false,
            quantized: false,
        }
    }

    /// The report of the true position `p` (km) one second after the previous one, or `None`
    /// for a dropout. Advances the error process either way.
    pub fn measure(&mut self, p: [f64; 3], rng: &mut Rng) -> Option<[f64; 3]> {
        let k = self.sigma_km * (1.0 - self.rho * self.rho).sqrt();
        for e in &mut self.err {
            *e = self.rho * *e + k * rng.normal();
        }
        self.bad = if self.bad {
            !rng.chance(P_RECOVER)
        } else {
            rng.chance(P_DROP)
        };
        if self.bad {
            return None;
        }
        let z = if self.quantized {
            quantize_altitude(p[2])
        } else {
            (p[2] * 1000.0).round() / 1000.0
        };
        Some([p[0] + self.err[0], p[1] + self.err[1], z])
    }
}

/// Altitude in 25 ft steps, as Mode S/ADS-B reports it.
pub fn quantize_altitude(z_km: f64) -> f64 {
    (z_km / (25.0 * FT_KM)).round() * 25.0 * FT_KM
}
