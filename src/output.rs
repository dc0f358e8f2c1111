//! Forecast output: JSON (config, frame, per aircraft its modes by probability, skipped aircraft
//! with reasons) and CSV (one row per aircraft, mode and step), written atomically.

use std::io::Write;
use std::path::Path;

use serde_json::{json, Value};

use crate::config::Config;
use crate::data::Selection;
use crate::error::{Error, Result};
use crate::forecast::Predictions;

/// The JSON document of one prediction run. `predictions` holds one entry per
/// `selection.aircraft`, in the same order.
pub fn to_json(
    config: &Config,
    selection: &Selection,
    predictions: &Predictions,
    backend: &str,
) -> Value {
    let aircraft: Vec<Value> = selection
        .aircraft
        .iter()
        .enumerate()
        .map(|(b, (id, history))| {
            let modes: Vec<Value> = predictions
                .ranked(b)
                .into_iter()
                .map(|m| {
                    let points: Vec<Value> = predictions
                        .trajectory(b, m)
                        .iter()
                        .enumerate()
                        .map(|(j, p)| json!([predictions.time_s(j), p[0], p[1], p[2]]))
                        .collect();
                    json!({"mode": m, "probability": predictions.probability(b, m), "points": points})
                })
                .collect();
            json!({
                "id": id,
                "position": history.points.last(),
                "modes": modes,
            })
        })
        .collect();
    json!({
        "config": config,
        "frame": selection.frame,
        "backend": backend,
        "aircraft": aircraft,
        "skipped": selection.skipped,
    })
}

/// CSV with header `id,rank,mode,probability,step,t_s,x_km,y_km,z_km`; rank 0 is the most probable.
pub fn to_csv(selection: &Selection, predictions: &Predictions) -> String {
    let mut s = String::from("id,rank,mode,probability,step,t_s,x_km,y_km,z_km\n");
    for (b, (id, _)) in selection.aircraft.iter().enumerate() {
        for (rank, m) in predictions.ranked(b).into_iter().enumerate() {
            let prob = predictions.probability(b, m);
            for (j, p) in predictions.trajectory(b, m).iter().enumerate() {
                s.push_str(&format!(
                    "{id},{rank},{m},{prob},{j},{},{},{},{}\n",
                    predictions.time_s(j),
                    p[0],
                    p[1],
                    p[2]
                ));
            }
        }
    }
    s
}

/// Writes `bytes` to `path` through a temporary file in the same folder, so a failure never
/// leaves a partial output file.
pub fn write_atomically(path: &Path, bytes: &[u8]) -> Result<()> {
    let dir = path
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    let name = path.file_name().ok_or_else(|| {
        Error::io(
            path,
            std::io::Error::new(std::io::ErrorKind::InvalidInput, "not a file path"),
        )
    })?;
    let tmp = dir.join(format!(
        ".{}.tmp{}",
        name.to_string_lossy(),
        std::process::id()
    ));
    let result = std::fs::File::create(&tmp)
        .and_then(|mut f| f.write_all(bytes).and_then(|_| f.sync_all()))
        .and_then(|_| std::fs::rename(&tmp, path));
    if let Err(e) = result {
        let _ = std::fs::remove_file(&tmp);
        return Err(Error::io(path, e));
    }
    Ok(())
}
