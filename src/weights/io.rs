//! Reading and writing weights as safetensors, with the config under `ascent.config`.

use std::collections::{BTreeMap, HashMap};
use std::path::Path;

use safetensors::tensor::{Dtype, TensorView};
use safetensors::SafeTensors;

use super::fields::FIELDS_KEY;
use super::{layout, Tensor, Weights};
use crate::config::Config;
use crate::error::{Error, Result};

/// Metadata key holding the config JSON.
pub const CONFIG_KEY: &str = "ascent.config";

impl Weights {
    /// Loads and validates a weights file. Errors name the file and the offending tensor.
    pub fn load(path: impl AsRef<Path>) -> Result<Weights> {
        let path = path.as_ref();
        let bytes =
            crate::files::read_limited(path, crate::files::MAX_WEIGHTS_FILE_BYTES, "weights file")?;
        Weights::from_bytes(&bytes, &path.display().to_string())
    }

    /// Parses and validates safetensors bytes; `origin` names them in errors.
    pub fn from_bytes(bytes: &[u8], origin: &str) -> Result<Weights> {
        let err = |m: String| Error::weights(origin, m);
        let (_, meta) = SafeTensors::read_metadata(bytes)
            .map_err(|e| err(format!("not a safetensors file: {e}")))?;
        let json = meta
            .metadata()
            .as_ref()
            .and_then(|m| m.get(CONFIG_KEY))
            .ok_or_else(|| {
                err(format!(
                    "metadata key `{CONFIG_KEY}` with the model config is missing"
                ))
            })?;
        let config: Config = serde_json::from_str(json).map_err(|e| {
            err(format!(
                "metadata `{CONFIG_KEY}` is not a valid config: {e}"
            ))
        })?;
        config.validate().map_err(|e| err(e.to_string()))?;
        let fields = match meta.metadata().as_ref().and_then(|m| m.get(FIELDS_KEY)) {
            Some(json) => super::fields::parse(json).map_err(err)?,
            None => Vec::new(),
        };
        let metadata: BTreeMap<String, String> = meta
            .metadata()
            .iter()
            .flatten()
            .filter(|(k, _)| *k != CONFIG_KEY && *k != FIELDS_KEY)
            .map(|(k, v)| (k.clone(), v.clone()))
            .collect();
        let st = SafeTensors::deserialize(bytes)
            .map_err(|e| err(format!("not a safetensors file: {e}")))?;

        let expected = layout(&config);
        let known: HashMap<&str, ()> = expected.iter().map(|(n, _)| (n.as_str(), ())).collect();
        let mut unknown: Vec<String> = st
            .names()
            .into_iter()
            .filter(|n| !known.contains_key(*n))
            .map(|n| n.to_string())
            .collect();
        if !unknown.is_empty() {
            unknown.sort();
            return Err(err(format!("unknown tensor(s): {}", unknown.join(", "))));
        }
        let mut tensors = BTreeMap::new();
        for (name, shape) in expected {
            let view = st.tensor(&name).map_err(|_| {
                err(format!(
                    "tensor `{name}` is missing (expected shape {shape:?})"
                ))
            })?;
            if view.shape() != shape.as_slice() {
                return Err(err(format!(
                    "tensor `{name}` has shape {:?}, expected {shape:?}",
                    view.shape()
                )));
            }
            let data = decode(&view).map_err(|m| err(format!("tensor `{name}`: {m}")))?;
            if let Some(i) = data.iter().position(|v| !v.is_finite()) {
                return Err(err(format!(
                    "tensor `{name}` has a non-finite value ({}) at flat index {i}",
                    data[i]
                )));
            }
            tensors.insert(name, Tensor { shape, data });
        }
        Ok(Weights {
            config,
            fields,
            metadata,
            tensors,
        })
    }

    /// Serializes as F32 safetensors with the config, the fields (and `extra` metadata) attached.
    pub fn to_bytes(&self, extra: &BTreeMap<String, String>) -> Result<Vec<u8>> {
        let mut meta: HashMap<String, String> = extra.clone().into_iter().collect();
        meta.insert(
            CONFIG_KEY.into(),
            serde_json::to_string(&self.config).expect("config serializes"),
        );
        if !self.fields.is_empty() {
            meta.insert(FIELDS_KEY.into(), super::fields::to_json(&self.fields)?);
        }
        let raw: Vec<(String, Vec<usize>, Vec<u8>)> = self
            .tensors
            .iter()
            .map(|(n, t)| {
                (
                    n.clone(),
                    t.shape.clone(),
                    bytemuck::cast_slice(&t.data).to_vec(),
                )
            })
            .collect();
        let views: Vec<(String, TensorView)> = raw
            .iter()
            .map(|(n, s, b)| {
                let v = TensorView::new(Dtype::F32, s.clone(), b).expect("consistent tensor");
                (n.clone(), v)
            })
            .collect();
        safetensors::serialize(views, Some(meta))
            .map_err(|e| Error::weights("<writer>", e.to_string()))
    }

    /// Writes the weights to `path` (see [`Weights::to_bytes`]).
    pub fn save(&self, path: impl AsRef<Path>, extra: &BTreeMap<String, String>) -> Result<()> {
        let path = path.as_ref();
        let bytes = self.to_bytes(extra)?;
        crate::files::write_atomically(path, &bytes)
    }
}

fn decode(view: &TensorView) -> std::result::Result<Vec<f32>, String> {
    let b = view.data();
    match view.dtype() {
        Dtype::F32 => Ok(b
            .chunks_exact(4)
            .map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]]))
            .collect()),
        Dtype::F16 => Ok(b
            .chunks_exact(2)
            .map(|c| half::f16::from_le_bytes([c[0], c[1]]).to_f32())
            .collect()),
        Dtype::BF16 => Ok(b
            .chunks_exact(2)
            .map(|c| half::bf16::from_le_bytes([c[0], c[1]]).to_f32())
            .collect()),
        other => Err(format!(
            "dtype {other:?} is not supported (use F32, F16 or BF16)"
        )),
    }
}
