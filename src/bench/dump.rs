//! `ascent bench --dump-io FILE`: one batch's inputs and outputs as safetensors, so another
//! implementation (the PyTorch and ONNX Runtime peers of `training/bench_peers.py`) can be fed
//! the identical histories and checked against our forecasts.
//!
//! Tensors (F32): `history` B × T_h × 3 (km, scene frame), `positions` B × K × T_f × 3 (km),
//! `probabilities` B × K. Metadata `ascent.bench.ran` names what produced the outputs.

use std::collections::HashMap;
use std::path::Path;

use safetensors::tensor::{Dtype, TensorView};

use crate::error::{Error, Result};
use crate::forecast::{History, Predictions};

/// Serializes `histories` and their `predictions` (see the module doc); `ran` names the backend.
pub fn to_bytes(histories: &[History], predictions: &Predictions, ran: &str) -> Result<Vec<u8>> {
    let b = histories.len();
    let t = histories.first().map_or(0, |h| h.points.len());
    let (k, tf) = (predictions.modes, predictions.fut_len);
    let history: Vec<f32> = histories
        .iter()
        .flat_map(|h| h.points.iter().flatten().copied())
        .collect();
    let positions: Vec<f32> = predictions.positions.iter().flatten().copied().collect();
    let tensors: [(&str, Vec<usize>, &[f32]); 3] = [
        ("history", vec![b, t, 3], &history),
        ("positions", vec![b, k, tf, 3], &positions),
        ("probabilities", vec![b, k], &predictions.probabilities),
    ];
    let views = tensors
        .iter()
        .map(|(name, shape, data)| {
            TensorView::new(Dtype::F32, shape.clone(), bytemuck::cast_slice(data))
                .map(|v| (name.to_string(), v))
                .map_err(|e| Error::weights("<io dump>", format!("{name}: {e}")))
        })
        .collect::<Result<Vec<_>>>()?;
    let meta = HashMap::from([("ascent.bench.ran".to_string(), ran.to_string())]);
    safetensors::serialize(views, Some(meta))
        .map_err(|e| Error::weights("<io dump>", e.to_string()))
}

/// Writes [`to_bytes`] to `path`.
pub fn write(
    path: &Path,
    histories: &[History],
    predictions: &Predictions,
    ran: &str,
) -> Result<()> {
    let bytes = to_bytes(histories, predictions, ran)?;
    crate::files::write_atomically(path, &bytes)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Config;

    #[test]
    fn round_trips_shapes_and_values() {
        let c = Config::default();
        let hs = crate::bench::random_tracks(&c, 2, 7);
        let mut p = Predictions::empty(&c);
        p.positions = (0..2 * c.modes * c.fut_len)
            .map(|i| [i as f32, 0.5, -1.0])
            .collect();
        p.probabilities = vec![0.2; 2 * c.modes];
        let bytes = to_bytes(&hs, &p, "test").unwrap();
        let st = safetensors::SafeTensors::deserialize(&bytes).unwrap();
        let h = st.tensor("history").unwrap();
        assert_eq!(h.shape(), &[2, c.hist_len, 3]);
        let first = f32::from_le_bytes(h.data()[..4].try_into().unwrap());
        assert_eq!(first, hs[0].points[0][0]);
        assert_eq!(
            st.tensor("positions").unwrap().shape(),
            &[2, c.modes, c.fut_len, 3]
        );
        assert_eq!(st.tensor("probabilities").unwrap().shape(), &[2, c.modes]);
    }
}
