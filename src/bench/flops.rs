//! The arithmetic cost of one aircraft's forward pass, from the config alone.
//!
//! A multiply-add counts as 2 FLOPs, so a linear layer from `in` to `out` features costs
//! `2·in·out` per row it is applied to (its bias, ReLU and residual add are not counted). With
//! T = `hist_len`, D = `d_model`, F = `ffn_dim`, G = `head_hidden`, K = `modes`,
//! T_f = `fut_len`, L = `n_layers`:
//!
//! ```text
//! tokens     T · (2·3·D + 2·1·D)                        input and time-index linears
//! per block  T · 2·D·3D                                 stacked q, k, v in-projection
//!          + 2·T²·D                                     QKᵀ: every head, T×T dots of length D/H
//!          + 2·T²·D                                     A·V
//!          + T · 2·D·D                                  out-projection
//!          + T · (2·D·F + 2·F·D)                        feed-forward
//! pose       2·7·D + 2·D·D
//! heads      K · (4 · (2·D·G + 2·G·G) + 2·G·(T_f + 2·T_f + 2·T_f + 1))
//! total      tokens + L · block + pose + heads
//! ```
//!
//! LayerNorm, softmax, max-pooling and the integration are O(T·D) or less and left out: they are
//! memory-bound elementwise work, and counting them would flatter the achieved GFLOP/s. The
//! default config costs 10,025,216 FLOPs per aircraft.

use crate::Config;

/// FLOPs of a linear layer `inp → out` over `rows` rows.
fn linear(rows: usize, inp: usize, out: usize) -> u64 {
    2 * (rows * inp * out) as u64
}

/// FLOPs of one aircraft's forward pass (see the module doc for the formula).
pub fn flops_per_aircraft(c: &Config) -> u64 {
    let (t, d, f, g, k, tf) = (
        c.hist_len,
        c.d_model,
        c.ffn_dim,
        c.head_hidden,
        c.modes,
        c.fut_len,
    );
    let tokens = linear(t, 3, d) + linear(t, 1, d);
    let attention_core = 2 * (2 * t * t * d) as u64;
    let block =
        linear(t, d, 3 * d) + attention_core + linear(t, d, d) + linear(t, d, f) + linear(t, f, d);
    let pose = linear(1, 7, d) + linear(1, d, d);
    let mlp = linear(1, d, g) + linear(1, g, g);
    let heads = k as u64 * (4 * mlp + linear(1, g, tf + 2 * tf + 2 * tf + 1));
    tokens + c.n_layers as u64 * block + pose + heads
}

/// FLOPs of one aircraft's forward pass as the native backend and the WGSL plan run it: the
/// heads' first layer once per aircraft instead of once per mode (`W₁·(A + Q_m) + b₁ =
/// W₁·A + (W₁·Q_m + b₁)`, the second term computed at load). 8,976,640 for the default config,
/// 10.5 % below [`flops_per_aircraft`].
pub fn flops_per_aircraft_folded(c: &Config) -> u64 {
    let saved = (c.modes.saturating_sub(1) * HEADS_N) as u64 * linear(1, c.d_model, c.head_hidden);
    flops_per_aircraft(c) - saved
}

const HEADS_N: usize = crate::weights::HEADS.len();

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn folding_the_mode_queries_saves_a_tenth() {
        let c = Config::default();
        assert_eq!(flops_per_aircraft_folded(&c), 8_976_640);
        let saved = 1.0 - flops_per_aircraft_folded(&c) as f64 / flops_per_aircraft(&c) as f64;
        assert!((saved - 0.105).abs() < 0.001, "{saved}");
    }

    #[test]
    fn default_config_matches_the_hand_count() {
        // Hand count of the module doc's formula for T=11, D=128, F=256, G=256, K=5, T_f=12.
        let tokens = 11 * (768 + 256);
        let block =
            11 * 2 * 128 * 384 + 2 * 2 * 121 * 128 + 11 * 2 * 128 * 128 + 11 * 4 * 128 * 256;
        let pose = 2 * 7 * 128 + 2 * 128 * 128;
        let heads = 5 * (4 * (2 * 128 * 256 + 2 * 256 * 256) + 2 * 256 * 61);
        let want: u64 = tokens + 2 * block + pose + heads;
        assert_eq!(want, 10_025_216);
        assert_eq!(flops_per_aircraft(&Config::default()), want);
    }

    #[test]
    fn scales_linearly_with_layers_and_modes() {
        let base = Config::default();
        let more = Config {
            n_layers: 3,
            ..base.clone()
        };
        let one_block = flops_per_aircraft(&more) - flops_per_aircraft(&base);
        assert_eq!(one_block, 2_945_536);
        let six = Config {
            modes: 6,
            ..base.clone()
        };
        assert_eq!(
            flops_per_aircraft(&six) - flops_per_aircraft(&base),
            817_664
        );
    }
}
