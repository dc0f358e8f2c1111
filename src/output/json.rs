//! The JSON document of `ascent predict --format json` (and of each `ascent watch` update's
//! forecasts): config, frame, per aircraft its modes by probability, skipped aircraft.

use serde::ser::{SerializeMap, SerializeSeq};
use serde::{Serialize, Serializer};
use serde_json::Value;

use crate::config::Config;
use crate::data::Selection;
use crate::forecast::Predictions;

/// One aircraft's forecast, serialized straight from the predictions (no JSON tree in
/// between): `{"id", "position", "modes": [{"mode", "probability", "points": [[t_s, x, y, z],
/// ...]}]}`, modes most probable first; `b` is its index in `predictions`. Numbers print in their
/// shortest form (an f32 as the f32 it is: `0.58`, not `0.5799999833106995`).
#[derive(Clone, Copy)]
pub struct AircraftForecast<'a> {
    pub id: &'a str,
    pub position: Option<&'a [f32; 3]>,
    pub b: usize,
    pub predictions: &'a Predictions,
}

impl AircraftForecast<'_> {
    /// The three fields of the object, for writers that add their own (`watch`'s callsign and
    /// velocity).
    pub(crate) fn serialize_fields<M: SerializeMap>(&self, map: &mut M) -> Result<(), M::Error> {
        map.serialize_entry("id", self.id)?;
        map.serialize_entry("position", &self.position)?;
        map.serialize_entry(
            "modes",
            &Modes {
                p: self.predictions,
                b: self.b,
            },
        )
    }
}

impl Serialize for AircraftForecast<'_> {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let mut map = s.serialize_map(Some(3))?;
        self.serialize_fields(&mut map)?;
        map.end()
    }
}

impl AircraftForecast<'_> {
    /// Appends `"modes":[...]` to `out`, the bytes the [`Serialize`] impl writes, without
    /// serde's per-number calls: at 20,000 aircraft a `watch` line holds five million numbers
    /// (docs/SCALE.md). `times` are the forecast steps' times of `self.predictions`.
    pub(crate) fn write_modes(&self, out: &mut Vec<u8>, times: &StepTimes) {
        let p = self.predictions;
        let mut floats = zmij::Buffer::new();
        let mut ints = itoa::Buffer::new();
        let mut push_f32 = |out: &mut Vec<u8>, v: f32| match v.is_finite() {
            true => out.extend_from_slice(floats.format_finite(v).as_bytes()),
            // As serde_json writes a non-finite number.
            false => out.extend_from_slice(b"null"),
        };
        out.extend_from_slice(b"\"modes\":[");
        for (i, m) in p.ranked(self.b).into_iter().enumerate() {
            if i > 0 {
                out.push(b',');
            }
            out.extend_from_slice(b"{\"mode\":");
            // itoa: the integer formatter serde_json itself calls.
            out.extend_from_slice(ints.format(m).as_bytes());
            out.extend_from_slice(b",\"probability\":");
            push_f32(out, p.probability(self.b, m));
            out.extend_from_slice(b",\"points\":[");
            for (j, q) in p.trajectory(self.b, m).iter().enumerate() {
                if j > 0 {
                    out.push(b',');
                }
                out.extend_from_slice(&times.0[j]);
                push_f32(out, q[0]);
                out.push(b',');
                push_f32(out, q[1]);
                out.push(b',');
                push_f32(out, q[2]);
                out.push(b']');
            }
            out.extend_from_slice(b"]}");
        }
        out.push(b']');
    }
}

/// Each forecast step's point as far as its time (`[10.0,`), formatted once: the same at
/// every aircraft and mode of a document.
pub(crate) struct StepTimes(Vec<Vec<u8>>);

impl StepTimes {
    pub(crate) fn new(p: &Predictions) -> Self {
        StepTimes(
            (0..p.fut_len)
                .map(|j| {
                    let mut t = b"[".to_vec();
                    serde_json::to_writer(&mut t, &p.time_s(j)).expect("a number serializes");
                    t.push(b',');
                    t
                })
                .collect(),
        )
    }
}

/// Aircraft `b`'s modes, most probable first.
struct Modes<'a> {
    p: &'a Predictions,
    b: usize,
}

impl Serialize for Modes<'_> {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let ranked = self.p.ranked(self.b);
        let mut seq = s.serialize_seq(Some(ranked.len()))?;
        for m in ranked {
            seq.serialize_element(&Mode {
                p: self.p,
                b: self.b,
                m,
            })?;
        }
        seq.end()
    }
}

/// One mode: `{"mode", "probability", "points": [[t_s, x, y, z], ...]}`.
struct Mode<'a> {
    p: &'a Predictions,
    b: usize,
    m: usize,
}

impl Serialize for Mode<'_> {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let mut map = s.serialize_map(Some(3))?;
        map.serialize_entry("mode", &self.m)?;
        map.serialize_entry("probability", &self.p.probability(self.b, self.m))?;
        map.serialize_entry("points", &Points(self))?;
        map.end()
    }
}

struct Points<'a>(&'a Mode<'a>);

impl Serialize for Points<'_> {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let Mode { p, b, m } = *self.0;
        let path = p.trajectory(b, m);
        let mut seq = s.serialize_seq(Some(path.len()))?;
        for (j, q) in path.iter().enumerate() {
            seq.serialize_element(&(p.time_s(j), q[0], q[1], q[2]))?;
        }
        seq.end()
    }
}

/// The document of one prediction run (`ascent predict --format json`).
#[derive(Serialize)]
struct Run<'a> {
    config: &'a Config,
    frame: i64,
    backend: &'a str,
    aircraft: Vec<AircraftForecast<'a>>,
    skipped: &'a [crate::data::Skipped],
}

/// The JSON document of one prediction run. `predictions` holds one entry per
/// `selection.aircraft`, in the same order. A tree (for [`to_pretty_json`] and the web page's
/// document), made by reading back the typed writer's text, so its numbers keep their shortest
/// form: a tree built from f32s would print them as the f64s they widen to.
pub fn to_json(
    config: &Config,
    selection: &Selection,
    predictions: &Predictions,
    backend: &str,
) -> Value {
    let aircraft = selection
        .aircraft
        .iter()
        .enumerate()
        .map(|(b, (id, history))| AircraftForecast {
            id,
            position: history.points.last(),
            b,
            predictions,
        })
        .collect();
    let run = Run {
        config,
        frame: selection.frame,
        backend,
        aircraft,
        skipped: &selection.skipped,
    };
    let text = serde_json::to_string(&run).expect("forecasts serialize");
    serde_json::from_str(&text).expect("serde_json reads what it wrote")
}

/// Pretty JSON with every array of plain numbers (a point, a position) kept on one line, so a
/// forecast reads as one line per point.
pub fn to_pretty_json(v: &Value) -> String {
    let pretty = serde_json::to_string_pretty(v).expect("JSON values serialize");
    let mut out = String::with_capacity(pretty.len());
    let mut rest = pretty.as_str();
    while let Some(i) = rest.find('[') {
        out.push_str(&rest[..i]);
        rest = &rest[i..];
        let end = rest.find(']').unwrap_or(rest.len() - 1);
        let inner = &rest[1..end];
        // Only arrays the pretty printer broke over lines: a raw newline never occurs inside a
        // JSON string, so text that merely looks like an array is left alone.
        let numeric = inner.contains('\n')
            && inner
                .chars()
                .all(|c| c.is_ascii_digit() || " \n,.-+eE".contains(c));
        if numeric {
            let items: Vec<&str> = inner.split(',').map(str::trim).collect();
            out.push('[');
            out.push_str(&items.join(", "));
            out.push(']');
            rest = &rest[end + 1..];
        } else {
            out.push('[');
            rest = &rest[1..];
        }
    }
    out.push_str(rest);
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    #[test]
    fn number_arrays_stay_on_one_line_and_the_json_is_unchanged() {
        let v =
            json!({"a": [[10.0, -1.5, 2e-7, 3], [20.0, 1, 2, 3]], "s": ["x", "[1,2]"], "e": []});
        let text = to_pretty_json(&v);
        assert!(text.contains("[10.0, -1.5, 2e-7, 3]"), "{text}");
        assert!(text.contains("\"x\""));
        let back: Value = serde_json::from_str(&text).unwrap();
        assert_eq!(back, v);
    }
}
