//! A runway by its designator: `16/34` (origin at the 16 end, x towards 34), `34/16` (the other
//! way) or `16` alone (the runway with that end, from it). Capitals or not; leading zeros do not
//! count (`8/26` is `08/26`).

use super::error::RunwayError;
use super::parse::MAX_END_LEN;
use super::{same_end, Field, Runway};

/// The longest designator looked at: two ends of [`MAX_END_LEN`] and the slash.
const MAX_ID_LEN: usize = 2 * MAX_END_LEN + 1;

/// The runway of `field` that `id` names, turned so that its first end is `id`'s first.
pub fn by_id(field: &Field, id: &str) -> Result<Runway, RunwayError> {
    let id = id.trim();
    let (from, to) = ends(id)?;
    let found = field.runways.iter().find_map(|r| {
        let oriented = if same_end(&r.ends[0], from) {
            r.clone()
        } else if same_end(&r.ends[1], from) {
            r.reversed()
        } else {
            return None;
        };
        to.is_none_or(|to| same_end(&oriented.ends[1], to))
            .then_some(oriented)
    });
    found.ok_or_else(|| RunwayError::UnknownRunway {
        code: field.code.clone(),
        id: id.to_string(),
        runways: field.runways.iter().map(Runway::id).collect(),
    })
}

/// The designator's first end and, where given, its second.
fn ends(id: &str) -> Result<(&str, Option<&str>), RunwayError> {
    let end_ok = |e: &str| {
        (1..=MAX_END_LEN).contains(&e.len()) && e.bytes().all(|b| b.is_ascii_alphanumeric())
    };
    let parsed = if id.len() > MAX_ID_LEN {
        None
    } else {
        match id.split_once('/') {
            Some((a, b)) => (end_ok(a) && end_ok(b)).then_some((a, Some(b))),
            None => end_ok(id).then_some((id, None)),
        }
    };
    parsed.ok_or_else(|| RunwayError::BadRunwayId {
        id: super::clip(id, MAX_ID_LEN),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn lfbo() -> Field {
        let text = format!(
            "{}\nLFBO,Toulouse,499,14L/32R,43.637402,1.357620,43.615601,1.380220,9843,ASP\nLFBO,Toulouse,499,14R/32L,43.644100,1.345930,43.618999,1.372100,11483,ASP\n",
            super::super::COLUMNS.join(",")
        );
        super::super::Database::parse(&text, "t").unwrap().fields()[0].clone()
    }

    #[test]
    fn a_designator_picks_the_runway_and_its_direction() {
        let f = lfbo();
        for (id, want) in [
            ("14R/32L", "14R/32L"),
            ("32l/14r", "32L/14R"),
            ("32R", "32R/14L"),
            ("14l", "14L/32R"),
            (" 14R ", "14R/32L"),
        ] {
            assert_eq!(by_id(&f, id).unwrap().id(), want, "{id}");
        }
        let fwd = by_id(&f, "14R").unwrap();
        let back = by_id(&f, "32L/14R").unwrap();
        assert_eq!(fwd.thresholds[0], back.thresholds[1]);
        assert_eq!(fwd.thresholds[1], back.thresholds[0]);
    }

    #[test]
    fn an_unknown_runway_lists_the_field_s_runways() {
        let f = lfbo();
        for id in ["09/27", "14R/32R", "14", "33"] {
            let e = by_id(&f, id).unwrap_err();
            assert_eq!(
                e.to_string(),
                format!("LFBO has no runway `{id}`; its runways: 14L/32R, 14R/32L")
            );
        }
    }

    #[test]
    fn a_malformed_designator_is_refused_before_any_lookup() {
        let f = lfbo();
        for id in [
            "",
            "/",
            "14R/",
            "/32L",
            "14R/32L/05",
            "1444",
            "14-R",
            "14R/32L0000000",
        ] {
            assert!(
                matches!(by_id(&f, id), Err(RunwayError::BadRunwayId { .. })),
                "{id}"
            );
        }
    }
}
