//! The conflict-probe and alert-tier flags that `watch` and `eval --alerts` share, so that an
//! evaluation runs the alert logic exactly as `watch` does with the same flags.

use anyhow::Context;
use ascent::conflict::tier::TierPolicy;
use ascent::conflict::ConflictOptions;
use ascent::geo::FT_KM;

#[derive(clap::Args, Debug, Clone)]
pub struct AlertArgs {
    /// Horizontal separation minimum of the conflict probe, ft.
    #[arg(long, default_value_t = 1500.0, allow_negative_numbers = true)]
    sep_horizontal_ft: f64,
    /// Vertical separation minimum of the conflict probe, ft.
    #[arg(long, default_value_t = 450.0, allow_negative_numbers = true)]
    sep_vertical_ft: f64,
    /// Alert when a first loss of separation within --alert-within-s is more likely than this
    /// (0 to 1).
    #[arg(long, default_value_t = ConflictOptions::default().threshold, allow_negative_numbers = true)]
    alert_threshold: f64,
    /// The look-ahead of that probability, s (up to 3600; the forecast's horizon, 120 s for the
    /// embedded models, at most counts).
    #[arg(long, default_value_t = ConflictOptions::default().within_s, allow_negative_numbers = true)]
    alert_within_s: f64,
    /// An alert is a caution at this probability or more (0 to 1) ...
    #[arg(long, default_value_t = TierPolicy::default().caution_probability, allow_negative_numbers = true)]
    caution_probability: f64,
    /// ... with its first loss of separation predicted within this many seconds.
    #[arg(long, default_value_t = TierPolicy::default().caution_s, allow_negative_numbers = true)]
    caution_within_s: f64,
    /// A warning at this probability or more (at least the caution's) ...
    #[arg(long, default_value_t = TierPolicy::default().warning_probability, allow_negative_numbers = true)]
    warning_probability: f64,
    /// ... within this many seconds (at most the caution's).
    #[arg(long, default_value_t = TierPolicy::default().warning_s, allow_negative_numbers = true)]
    warning_within_s: f64,
    /// A tier is held at least this long after its grade last held, s (0 to 600).
    #[arg(long, default_value_t = TierPolicy::default().hold_s, allow_negative_numbers = true)]
    alert_hold_s: f64,
    /// A pair inside the separation volume at every update for this long is flying together on
    /// purpose (aerotow, formation, one thermal): an advisory at most while it stays inside, s
    /// (0 to 3600; 0: never).
    #[arg(long, default_value_t = TierPolicy::default().together_s, allow_negative_numbers = true)]
    together_s: f64,
}

impl AlertArgs {
    /// The probe's minima and threshold, checked.
    pub fn conflict(&self) -> anyhow::Result<ConflictOptions> {
        let c = ConflictOptions {
            horizontal_km: self.sep_horizontal_ft * FT_KM,
            vertical_km: self.sep_vertical_ft * FT_KM,
            threshold: self.alert_threshold,
            within_s: self.alert_within_s,
        };
        c.validate()?;
        Ok(c)
    }

    /// The tiers' grades and hysteresis, checked.
    pub fn tiers(&self) -> anyhow::Result<TierPolicy> {
        let t = TierPolicy {
            caution_probability: self.caution_probability,
            caution_s: self.caution_within_s,
            warning_probability: self.warning_probability,
            warning_s: self.warning_within_s,
            hold_s: self.alert_hold_s,
            together_s: self.together_s,
            ..TierPolicy::default()
        };
        t.validate().context("the alert tiers")?;
        Ok(t)
    }
}
