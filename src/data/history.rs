//! Picks, for one frame of a scene file, the history of every aircraft that can be predicted, and
//! the reason for every one that cannot.

use crate::config::Config;
use crate::data::envelope::Envelope;
use crate::data::scene_file::SceneFile;
use crate::error::{Error, Result};
use crate::forecast::History;

/// An aircraft left out of a prediction, and why.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Skipped {
    pub id: String,
    pub reason: String,
    /// The line of the file the reason is about (the offending sample, or the aircraft's last).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub line: Option<usize>,
}

/// The aircraft to predict at `frame`.
#[derive(Clone, Debug)]
pub struct Selection {
    pub frame: i64,
    /// (id, history) of every aircraft with a full history, in id order.
    pub aircraft: Vec<(String, History)>,
    /// Every other aircraft of the file, with the reason.
    pub skipped: Vec<Skipped>,
    /// For each of `aircraft`, the line of its sample at `frame` (for messages).
    pub lines: Vec<usize>,
}

/// Frames between history samples, from `hist_dt_s` at one frame per second.
pub fn frame_step(config: &Config) -> Result<i64> {
    let step = config.hist_dt_s.round();
    if (config.hist_dt_s - step).abs() > 1e-9 || step < 1.0 {
        return Err(Error::Config(format!(
            "hist_dt_s = {} is not a whole number of 1 s frames",
            config.hist_dt_s
        )));
    }
    Ok(step as i64)
}

/// Why no aircraft can be predicted at `frame`, which no row of `scene` has: outside the file's
/// frames, or inside them where no aircraft reported (a quiet second of a day's recording), with
/// the nearest frames before and after that have a position, so the user can pick one.
fn no_positions_at(scene: &SceneFile, frame: i64, last: i64) -> String {
    let frames = || scene.rows.iter().map(|r| r.frame);
    let first = frames().min().unwrap_or(last);
    if frame < first || frame > last {
        return format!("frame {frame} is not in the file (its frames run from {first} to {last})");
    }
    // Inside the range and not a row's frame, so strictly between first and last, which have
    // rows: both exist.
    let before = frames().filter(|&f| f < frame).max().unwrap_or(first);
    let after = frames().filter(|&f| f > frame).min().unwrap_or(last);
    format!(
        "no aircraft has a position at frame {frame}: the nearest frames that have are {before} \
         (before) and {after} (after); the file's frames run from {first} to {last}"
    )
}

/// Histories at `frame` (default: the file's last frame) inside the default [`Envelope`]; see
/// [`select_histories_in`].
pub fn select_histories(
    scene: &SceneFile,
    config: &Config,
    frame: Option<i64>,
) -> Result<Selection> {
    select_histories_in(scene, config, frame, &Envelope::default())
}

/// Histories at `frame` (default: the file's last frame). Samples are `hist_dt_s` apart, ending at
/// `frame`; an aircraft needs all of them, each inside `envelope`.
pub fn select_histories_in(
    scene: &SceneFile,
    config: &Config,
    frame: Option<i64>,
    envelope: &Envelope,
) -> Result<Selection> {
    envelope.validate()?;
    let step = frame_step(config)?;
    let last = scene
        .last_frame()
        .ok_or_else(|| Error::parse(&scene.path, 1, "the file has no data rows"))?;
    let frame = frame.unwrap_or(last);
    if !scene.rows.iter().any(|r| r.frame == frame) {
        return Err(Error::parse(
            &scene.path,
            1,
            no_positions_at(scene, frame, last),
        ));
    }
    let t = config.hist_len as i64;
    let needed: Vec<i64> = (0..t).map(|i| frame - step * (t - 1 - i)).collect();
    let mut aircraft = Vec::new();
    let mut skipped = Vec::new();
    let mut lines = Vec::new();
    for (id, track) in scene.track_rows() {
        let last_line = track.values().next_back().map(|r| r.line);
        let skip = |reason: String| Skipped {
            id: id.to_string(),
            reason,
            line: last_line,
        };
        if !track.contains_key(&frame) {
            let before = track.range(..frame).next_back().map(|(f, _)| *f);
            skipped.push(skip(match before {
                Some(f) => format!("not seen at frame {frame} (last seen at frame {f})"),
                None => format!(
                    "not seen at frame {frame} (first seen at frame {})",
                    track.keys().next().copied().unwrap_or(frame)
                ),
            }));
            continue;
        }
        let missing: Vec<i64> = needed
            .iter()
            .copied()
            .filter(|f| !track.contains_key(f))
            .collect();
        if missing.is_empty() {
            let points: Vec<[f64; 3]> = needed.iter().map(|f| track[f].pos).collect();
            if let Some((i, why)) = envelope.check_history(&points, config.hist_dt_s) {
                let row = track[&needed[i]];
                skipped.push(Skipped {
                    id: id.to_string(),
                    reason: format!(
                        "outside the plausibility envelope at frame {}: {why}",
                        row.frame
                    ),
                    line: Some(row.line),
                });
                continue;
            }
            let points = points.iter().map(|p| p.map(|v| v as f32)).collect();
            aircraft.push((id.to_string(), History::new(points)));
            lines.push(track[&frame].line);
            continue;
        }
        let first = *track.keys().next().expect("non-empty track");
        let reason = if first > needed[0] {
            format!(
                "history too short: tracked since frame {first}, needs frames {} to {frame} every {step}",
                needed[0]
            )
        } else {
            let list: Vec<String> = missing.iter().map(|f| f.to_string()).collect();
            format!("gap in history: frame(s) {} missing", list.join(", "))
        };
        skipped.push(skip(reason));
    }
    Ok(Selection {
        frame,
        aircraft,
        skipped,
        lines,
    })
}
