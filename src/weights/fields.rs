//! The real fields a model was trained at (metadata `ascent.fields`), and what a forecast in
//! another scene frame may be told about that.
//!
//! The config's `scene` is one frame (KBTP for every shipped model). A generalist was trained on
//! simulated traffic at many made-up fields and on real recordings at many airports, each in its
//! own runway frame: for it, a scene other than the config's is the use it was made for, and the
//! honest note is whether it ever saw that field, not that the frame is untested.

use crate::config::Scene;
use crate::error::{Error, Result};
use crate::geo::great_circle_km;

/// Metadata key: a JSON array of scenes (`name`, `origin_lat_deg`, `origin_lon_deg`,
/// `x_bearing_deg`), the real fields whose recordings trained the model.
pub const FIELDS_KEY: &str = "ascent.fields";

/// The most fields one weights file may list (docs/LIMITS.md).
pub const MAX_FIELDS: usize = 1024;

/// The longest field name accepted (an airport code or a short name).
pub const MAX_NAME_BYTES: usize = 64;

/// A scene is at a listed field when the names agree (ASCII case aside) and the origins are
/// within this distance: another runway's threshold of the same airport is a few km away.
pub const SAME_FIELD_KM: f64 = 10.0;

/// Parses the `ascent.fields` metadata, checking every entry against the limits above.
pub fn parse(json: &str) -> std::result::Result<Vec<Scene>, String> {
    let fields: Vec<Scene> = serde_json::from_str(json)
        .map_err(|e| format!("metadata `{FIELDS_KEY}` is not a list of scenes: {e}"))?;
    if fields.len() > MAX_FIELDS {
        return Err(format!(
            "metadata `{FIELDS_KEY}` lists {} fields, more than {MAX_FIELDS}",
            fields.len()
        ));
    }
    for (i, f) in fields.iter().enumerate() {
        if f.name.is_empty() || f.name.len() > MAX_NAME_BYTES {
            return Err(format!(
                "metadata `{FIELDS_KEY}`: field {i}: a name of {} bytes (1 to {MAX_NAME_BYTES})",
                f.name.len()
            ));
        }
        f.validate()
            .map_err(|e| format!("metadata `{FIELDS_KEY}`: field {i}: {e}"))?;
    }
    Ok(fields)
}

/// Whether `scene` is one of `fields` (same name, origin within [`SAME_FIELD_KM`]).
pub fn contains(fields: &[Scene], scene: &Scene) -> bool {
    fields.iter().any(|f| {
        f.name.eq_ignore_ascii_case(&scene.name)
            && great_circle_km(
                [f.origin_lat_deg, f.origin_lon_deg],
                [scene.origin_lat_deg, scene.origin_lon_deg],
            ) <= SAME_FIELD_KM
    })
}

/// A warning when forecasts in `data`'s frame are outside what the model was trained on, or
/// `None`: `model` is its config's scene, `fields` the real fields it was trained at.
pub fn mismatch(data: &Scene, model: &Scene, fields: &[Scene]) -> Option<String> {
    let same = (data.origin_lat_deg - model.origin_lat_deg).abs() < 1e-6
        && (data.origin_lon_deg - model.origin_lon_deg).abs() < 1e-6
        && (data.x_bearing_deg - model.x_bearing_deg).abs() < 1e-4;
    if same || contains(fields, data) {
        return None;
    }
    if fields.is_empty() {
        return Some(format!(
            "the scene `{}` ({}, {}, x at {}°) is not the one the model was trained on, `{}` ({}, {}, x at {}°): its forecasts there are untested",
            data.name, data.origin_lat_deg, data.origin_lon_deg, data.x_bearing_deg,
            model.name, model.origin_lat_deg, model.origin_lon_deg, model.x_bearing_deg
        ));
    }
    Some(format!(
        "the model was trained at {} real fields, each in its own runway frame, but not at `{}` ({}, {}) (`ascent model` lists them): expect what docs/EVAL.md's leave-one-field-out table measures at fields a model never saw, not its scores where it trained",
        fields.len(),
        data.name,
        data.origin_lat_deg,
        data.origin_lon_deg
    ))
}

/// `fields` as the metadata value (the inverse of [`parse`]).
pub fn to_json(fields: &[Scene]) -> Result<String> {
    serde_json::to_string(fields).map_err(|e| Error::Config(format!("{FIELDS_KEY}: {e}")))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scene(name: &str, lat: f64, lon: f64, bearing: f64) -> Scene {
        Scene {
            name: name.into(),
            origin_lat_deg: lat,
            origin_lon_deg: lon,
            x_bearing_deg: bearing,
        }
    }

    #[test]
    fn a_field_the_model_trained_at_needs_no_warning_and_another_gets_the_honest_one() {
        let kbtp = Scene::kbtp();
        let lfbo = scene("LFBO", 43.6451, 1.3449, 142.9);
        let fields = vec![
            scene("LFBO", 43.6190, 1.3700, 322.9),
            scene("EKRN", 55.07, 14.75, 290.0),
        ];
        // Another runway of the same airport, another case: the same field.
        assert_eq!(mismatch(&lfbo, &kbtp, &fields), None);
        assert_eq!(
            mismatch(&scene("lfbo", 43.6451, 1.3449, 142.9), &kbtp, &fields),
            None
        );
        // The config's own frame never warns.
        assert_eq!(mismatch(&kbtp, &kbtp, &[]), None);
        // Not among the fields: said so, with the count; a KBTP-only model keeps the old warning.
        let lfpg = scene("LFPG", 49.0097, 2.5479, 86.0);
        let w = mismatch(&lfpg, &kbtp, &fields).expect("a warning");
        assert!(w.contains("2 real fields") && w.contains("`LFPG`"), "{w}");
        let w = mismatch(&lfbo, &kbtp, &[]).expect("a warning");
        assert!(w.contains("untested") && w.contains("`KBTP`"), "{w}");
        // The same name 60 km away is not the field.
        assert!(mismatch(&scene("LFBO", 44.2, 1.3449, 0.0), &kbtp, &fields).is_some());
    }

    #[test]
    fn the_metadata_round_trips_and_bad_lists_are_refused_with_the_entry() {
        let fields = vec![
            scene("EBBR", 50.9, 4.48, 250.0),
            scene("YSSY", -33.95, 151.18, 160.0),
        ];
        assert_eq!(parse(&to_json(&fields).unwrap()).unwrap(), fields);
        assert!(parse("{}").unwrap_err().contains("not a list of scenes"));
        let far =
            r#"[{"name":"X","origin_lat_deg":95.0,"origin_lon_deg":0.0,"x_bearing_deg":0.0}]"#;
        assert!(parse(far).unwrap_err().contains("field 0"));
        let unnamed =
            r#"[{"name":"","origin_lat_deg":1.0,"origin_lon_deg":0.0,"x_bearing_deg":0.0}]"#;
        assert!(parse(unnamed).unwrap_err().contains("a name of 0 bytes"));
        let many = to_json(&vec![scene("A", 1.0, 1.0, 1.0); MAX_FIELDS + 1]).unwrap();
        assert!(parse(&many).unwrap_err().contains("more than"));
    }

    #[test]
    fn weights_carry_their_fields_through_a_file_and_a_bad_list_names_the_file() {
        use crate::config::Config;
        use crate::weights::Weights;
        use std::collections::BTreeMap;
        let mut w = Weights::random(&Config::default(), 3).unwrap();
        let plain = Weights::from_bytes(&w.to_bytes(&BTreeMap::new()).unwrap(), "plain").unwrap();
        assert!(plain.fields.is_empty());
        w.fields = vec![
            scene("EKRN", 55.06, 14.77, 293.7),
            scene("YSSY", -33.95, 151.18, 160.0),
        ];
        let back = Weights::from_bytes(&w.to_bytes(&BTreeMap::new()).unwrap(), "two").unwrap();
        assert_eq!(back, w);
        let bad = BTreeMap::from([(FIELDS_KEY.to_string(), "[1, 2]".to_string())]);
        let e = Weights::from_bytes(&plain.to_bytes(&bad).unwrap(), "bad.safetensors").unwrap_err();
        assert!(
            e.to_string().contains("bad.safetensors") && e.to_string().contains(FIELDS_KEY),
            "{e}"
        );
    }
}
