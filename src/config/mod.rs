//! The model's configuration, stored as JSON in every weights file (see `docs/MODEL.md`).

pub mod tensors;

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};

/// The geodetic definition of a scene frame: a local tangent plane at `origin`, x along
/// `x_bearing_deg` (clockwise from true north), y to its left, z km above mean sea level.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Scene {
    pub name: String,
    pub origin_lat_deg: f64,
    pub origin_lon_deg: f64,
    pub x_bearing_deg: f64,
}

impl Scene {
    /// Pittsburgh-Butler Regional (KBTP), the TrajAir airport: origin at the runway 08 threshold,
    /// x towards the runway 26 threshold.
    pub fn kbtp() -> Self {
        Scene {
            name: "KBTP".into(),
            origin_lat_deg: 40.774548,
            origin_lon_deg: -79.959237,
            x_bearing_deg: 71.900_111_5,
        }
    }

    /// Checks that the origin is a place on Earth and the bearing finite.
    pub fn validate(&self) -> Result<()> {
        if !(self.origin_lat_deg.abs() <= 90.0 && self.origin_lon_deg.abs() <= 180.0) {
            return Err(Error::Config(format!(
                "scene `{}`: origin ({}, {}) is not a place on Earth",
                self.name, self.origin_lat_deg, self.origin_lon_deg
            )));
        }
        if !(0.0..360.0).contains(&self.x_bearing_deg) {
            return Err(Error::Config(format!(
                "scene `{}`: x_bearing_deg {} is not a bearing (0 to below 360, clockwise from true north)",
                self.name, self.x_bearing_deg
            )));
        }
        Ok(())
    }
}

/// Shapes and constants of one ASCENT network. Field names are those of `docs/MODEL.md`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Config {
    pub d_model: usize,
    pub n_layers: usize,
    pub n_heads: usize,
    pub ffn_dim: usize,
    pub head_hidden: usize,
    pub hist_len: usize,
    pub hist_dt_s: f64,
    pub fut_len: usize,
    pub fut_dt_s: f64,
    pub modes: usize,
    pub speed_scale_km_s: f64,
    pub ln_eps: f64,
    pub scene: Scene,
}

impl Default for Config {
    /// The paper's TrajAir setting: 11 s of history at 1 Hz, 12 steps of 10 s, K = 5.
    fn default() -> Self {
        Config {
            d_model: 128,
            n_layers: 2,
            n_heads: 8,
            ffn_dim: 256,
            head_hidden: 256,
            hist_len: 11,
            hist_dt_s: 1.0,
            fut_len: 12,
            fut_dt_s: 10.0,
            modes: 5,
            speed_scale_km_s: 0.1,
            ln_eps: 1e-5,
            scene: Scene::kbtp(),
        }
    }
}

/// Upper bounds of a config's fields (docs/LIMITS.md): far above any ASCENT model (the default
/// has D = 128, 2 layers, 695,101 parameters), low enough that nothing sized from them can exhaust
/// memory or overflow.
#[derive(Clone, Copy, Debug)]
pub struct Limits {
    pub d_model: usize,
    pub n_layers: usize,
    pub n_heads: usize,
    pub ffn_dim: usize,
    pub head_hidden: usize,
    pub hist_len: usize,
    pub fut_len: usize,
    pub modes: usize,
    /// Seconds between samples (history and forecast).
    pub dt_s: f64,
    pub speed_scale_km_s: f64,
    pub ln_eps: f64,
    /// The whole network: 100 M parameters, 400 MB as f32.
    pub parameters: usize,
}

/// The limits every config is checked against.
pub const LIMITS: Limits = Limits {
    d_model: 4096,
    n_layers: 64,
    n_heads: 256,
    ffn_dim: 16384,
    head_hidden: 16384,
    hist_len: 1024,
    fut_len: 1024,
    modes: 256,
    dt_s: 3600.0,
    speed_scale_km_s: 10.0,
    ln_eps: 1.0,
    parameters: 100_000_000,
};

impl Config {
    /// A small config for test fixtures and fast tests; its shapes differ from the default (and
    /// from each other) so that layout bugs show.
    pub fn small() -> Config {
        Config {
            d_model: 32,
            n_heads: 4,
            ffn_dim: 48,
            head_hidden: 40,
            modes: 3,
            ..Config::default()
        }
    }

    /// Width of one attention head.
    pub fn head_dim(&self) -> usize {
        self.d_model / self.n_heads
    }

    /// Checks the constraints the forward pass relies on, and the documented upper bounds
    /// ([`LIMITS`], docs/LIMITS.md) before anything is sized from the config: a hostile weights
    /// file cannot make the loader allocate or loop without bound.
    pub fn validate(&self) -> Result<()> {
        let bad = |m: String| Err(Error::Config(m));
        for (name, v, max) in [
            ("d_model", self.d_model, LIMITS.d_model),
            ("n_layers", self.n_layers, LIMITS.n_layers),
            ("n_heads", self.n_heads, LIMITS.n_heads),
            ("ffn_dim", self.ffn_dim, LIMITS.ffn_dim),
            ("head_hidden", self.head_hidden, LIMITS.head_hidden),
            ("hist_len", self.hist_len, LIMITS.hist_len),
            ("fut_len", self.fut_len, LIMITS.fut_len),
            ("modes", self.modes, LIMITS.modes),
        ] {
            if v > max {
                return bad(format!(
                    "{name} is {v}, above the limit of {max} (docs/LIMITS.md)"
                ));
            }
        }
        for (name, v, max) in [
            ("hist_dt_s", self.hist_dt_s, LIMITS.dt_s),
            ("fut_dt_s", self.fut_dt_s, LIMITS.dt_s),
            (
                "speed_scale_km_s",
                self.speed_scale_km_s,
                LIMITS.speed_scale_km_s,
            ),
            ("ln_eps", self.ln_eps, LIMITS.ln_eps),
        ] {
            if v > max {
                return bad(format!(
                    "{name} is {v}, above the limit of {max} (docs/LIMITS.md)"
                ));
            }
        }
        self.scene.validate()?;
        if self.d_model == 0 || self.n_heads == 0 || !self.d_model.is_multiple_of(self.n_heads) {
            return bad(format!(
                "d_model ({}) must be a positive multiple of n_heads ({})",
                self.d_model, self.n_heads
            ));
        }
        if self.hist_len < 2 {
            return bad(format!(
                "hist_len must be at least 2, got {}",
                self.hist_len
            ));
        }
        for (name, v) in [
            ("n_layers", self.n_layers),
            ("ffn_dim", self.ffn_dim),
            ("head_hidden", self.head_hidden),
            ("fut_len", self.fut_len),
            ("modes", self.modes),
        ] {
            if v == 0 {
                return bad(format!("{name} must be positive"));
            }
        }
        for (name, v) in [
            ("hist_dt_s", self.hist_dt_s),
            ("fut_dt_s", self.fut_dt_s),
            ("speed_scale_km_s", self.speed_scale_km_s),
            ("ln_eps", self.ln_eps),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return bad(format!("{name} must be positive and finite, got {v}"));
            }
        }
        // Each size is bounded above, so this product cannot overflow; the bound is the total.
        let params = self.parameter_count();
        if params > LIMITS.parameters {
            return bad(format!(
                "the config describes {params} parameters, above the limit of {} (docs/LIMITS.md)",
                LIMITS.parameters
            ));
        }
        Ok(())
    }

    /// Parameters of the network with this config.
    pub fn parameter_count(&self) -> usize {
        tensors::layout(self)
            .iter()
            .map(|(_, shape)| shape.iter().product::<usize>())
            .sum()
    }
}
