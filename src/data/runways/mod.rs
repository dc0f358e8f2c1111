//! The runway database that ships with ascent (`scenes/runways.csv`, embedded in the binary): the
//! fields of OurAirports' data (public domain) with a 4-character ICAO-style code, each with its
//! elevation and its runways' end idents, end coordinates and length. `ascent scene --icao CODE
//! [--runway-id 16/34]` builds a scene from it; `scripts/build-runways.py` rebuilds it from the
//! `ourairports` Python package (docs/DATA.md, "Scene files").
//!
//! A runway is taken in one direction: `16/34` (or `16`) puts the origin at the 16 end, x towards
//! 34; `34/16` the other way. Without a designator a field gives its longest runway in the order
//! the database lists it (the source's lower-numbered end first).
//!
//! ```
//! use ascent::data::runways::Database;
//!
//! let db = Database::embedded().unwrap();
//! let lfbo = db.field("lfbo").unwrap();
//! let r = lfbo.runway(Some("32L")).unwrap();
//! assert_eq!(r.id(), "32L/14R");
//! assert_eq!(lfbo.elevation_ft, Some(499.0));
//! ```

mod error;
mod hint;
mod parse;
mod select;

use std::sync::OnceLock;

pub use error::RunwayError;
pub use parse::{parse, COLUMNS};

/// The database's text, as `scripts/build-runways.py` wrote it.
const EMBEDDED: &str = include_str!("../../../scenes/runways.csv");
/// The embedded database's name in errors.
pub const EMBEDDED_ORIGIN: &str = "scenes/runways.csv (embedded)";

/// The largest database read, bytes (the shipped one is about 1.2 MB).
pub const MAX_BYTES: usize = 4 << 20;
/// The most rows (runways) a database may have (the shipped one has about 13,000).
pub const MAX_ROWS: usize = 100_000;
/// The most runways one field may have (the most in the shipped database is 8).
pub const MAX_RUNWAYS_PER_FIELD: usize = 32;
/// The longest field code looked up, characters.
pub const MAX_CODE_LEN: usize = 8;

/// A field: its code, name, elevation and runways.
#[derive(Clone, Debug, PartialEq)]
pub struct Field {
    /// OurAirports' `ident`: the ICAO code where there is one, in capitals.
    pub code: String,
    pub name: String,
    /// Field elevation, ft MSL, where the source gives one.
    pub elevation_ft: Option<f64>,
    /// In the database's order; never empty.
    pub runways: Vec<Runway>,
}

/// A runway, from its first end to its second.
#[derive(Clone, Debug, PartialEq)]
pub struct Runway {
    /// The end idents, `["16", "34"]`: the first is the origin of a scene built from it.
    pub ends: [String; 2],
    /// (latitude, longitude) of the two ends, degrees (the runway ends, not displaced
    /// thresholds).
    pub thresholds: [[f64; 2]; 2],
    /// The length the source states, ft (the ends' distance may differ by displaced
    /// thresholds and the source's rounding).
    pub length_ft: f64,
    /// The source's surface code (`ASP`, `CON`, `GRS`, ...), possibly empty.
    pub surface: String,
}

impl Runway {
    /// `16/34`: the ends in this runway's direction.
    pub fn id(&self) -> String {
        format!("{}/{}", self.ends[0], self.ends[1])
    }

    /// The same runway the other way: origin at the second end.
    pub fn reversed(&self) -> Runway {
        let [a, b] = self.ends.clone();
        Runway {
            ends: [b, a],
            thresholds: [self.thresholds[1], self.thresholds[0]],
            ..self.clone()
        }
    }
}

/// Whether two end idents name the same end: capitals alike, and leading zeros do not count
/// (`8` is `08`).
pub(crate) fn same_end(a: &str, b: &str) -> bool {
    let bare = |s: &str| s.trim_start_matches('0').to_ascii_uppercase();
    bare(a) == bare(b)
}

/// `s` for a message: its first `max` characters, and `…` where there were more (a flag's value
/// can be of any length).
pub(crate) fn clip(s: &str, max: usize) -> String {
    match s.char_indices().nth(max) {
        Some((i, _)) => format!("{}…", &s[..i]),
        None => s.to_string(),
    }
}

/// A parsed database: fields sorted by code.
#[derive(Clone, Debug, PartialEq)]
pub struct Database {
    fields: Vec<Field>,
}

impl Database {
    /// Parses the text of a database; `origin` names it in errors.
    pub fn parse(text: &str, origin: &str) -> Result<Database, RunwayError> {
        Ok(Database {
            fields: parse(text, origin)?,
        })
    }

    /// The database embedded in the binary, parsed once (about 13,000 rows).
    pub fn embedded() -> Result<&'static Database, RunwayError> {
        static DB: OnceLock<Result<Database, RunwayError>> = OnceLock::new();
        DB.get_or_init(|| Database::parse(EMBEDDED, EMBEDDED_ORIGIN))
            .as_ref()
            .map_err(Clone::clone)
    }

    /// Every field, sorted by code.
    pub fn fields(&self) -> &[Field] {
        &self.fields
    }

    /// The field of `code`, in any case; an unknown code's error names the codes one edit away.
    pub fn field(&self, code: &str) -> Result<&Field, RunwayError> {
        let code = code.trim();
        if !(2..=MAX_CODE_LEN).contains(&code.len())
            || !code.bytes().all(|b| b.is_ascii_alphanumeric())
        {
            return Err(RunwayError::BadCode {
                code: clip(code, MAX_CODE_LEN),
            });
        }
        let code = code.to_ascii_uppercase();
        match self.fields.binary_search_by(|f| f.code.as_str().cmp(&code)) {
            Ok(i) => Ok(&self.fields[i]),
            Err(_) => Err(RunwayError::UnknownField {
                closest: hint::closest(&self.fields, &code),
                code,
                fields: self.fields.len(),
            }),
        }
    }
}

impl Field {
    /// The runway `id` names (`16/34`, `34/16`, `16`; any case, `8` for `08`) in that direction,
    /// or without one the longest (the first of equals) as the database lists it.
    pub fn runway(&self, id: Option<&str>) -> Result<Runway, RunwayError> {
        match id {
            Some(id) => select::by_id(self, id),
            None => Ok(self.longest().clone()),
        }
    }

    /// The longest runway by its stated length; the first of equal ones.
    pub fn longest(&self) -> &Runway {
        self.runways
            .iter()
            .reduce(|best, r| {
                if r.length_ft > best.length_ft {
                    r
                } else {
                    best
                }
            })
            .expect("the parser gives every field a runway")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_embedded_database_parses_and_has_the_shipped_fields() {
        let db = Database::embedded().unwrap();
        assert!(db.fields().len() > 5000, "{}", db.fields().len());
        for code in ["LFBO", "KBTP", "KLAX"] {
            assert_eq!(db.field(code).unwrap().code, code);
        }
    }

    #[test]
    fn the_longest_runway_is_the_default_and_the_first_of_equals() {
        let text = format!(
            "{}\nXX,x,,01/19,0,0,0.01,0,3000,\nXX,x,,05/23,0,0,0.01,0.01,4000,\nXX,x,,09/27,0,0,0,0.01,4000,\n",
            COLUMNS.join(",")
        );
        let db = Database::parse(&text, "t").unwrap();
        let f = db.field("xx").unwrap();
        assert_eq!(f.runway(None).unwrap().id(), "05/23");
        assert_eq!(f.elevation_ft, None);
    }

    #[test]
    fn codes_are_checked_before_they_are_looked_up() {
        let db = Database::embedded().unwrap();
        for bad in ["", "L", "LFBO-1", "ABCDEFGHIJ", "LF O"] {
            assert!(
                matches!(db.field(bad), Err(RunwayError::BadCode { .. })),
                "{bad}"
            );
        }
    }
}
