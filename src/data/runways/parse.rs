//! The runway database's CSV: `#` comment lines (the source), a header naming the columns
//! [`COLUMNS`], then one row per runway, sorted by field code, the rows of a field together.
//! Every size is checked before it is stored: the text against [`MAX_BYTES`], the rows against
//! [`MAX_ROWS`], a field's runways against [`MAX_RUNWAYS_PER_FIELD`], each value against its
//! column's form.

use super::error::RunwayError;
use super::{Field, Runway, MAX_BYTES, MAX_CODE_LEN, MAX_ROWS, MAX_RUNWAYS_PER_FIELD};
use crate::data::scene_json::ELEVATION_FT;

/// The header row, in order.
pub const COLUMNS: [&str; 10] = [
    "code",
    "name",
    "elevation_ft",
    "runway",
    "lat1",
    "lon1",
    "lat2",
    "lon2",
    "length_ft",
    "surface",
];

/// The longest name and surface kept, characters (the build script cuts them to this).
const MAX_NAME_CHARS: usize = 128;
const MAX_SURFACE_CHARS: usize = 32;
/// The longest runway length a row may state, ft: the longest runways are about 18,000 ft.
const MAX_LENGTH_FT: f64 = 25_000.0;
/// The longest runway end ident: `16L`, `36W`.
pub(super) const MAX_END_LEN: usize = 3;

/// Parses a database; `origin` names it in errors (its file).
pub fn parse(text: &str, origin: &str) -> Result<Vec<Field>, RunwayError> {
    if text.len() > MAX_BYTES {
        return Err(RunwayError::TooBig {
            origin: origin.to_string(),
            msg: format!("{} bytes; the database is at most {MAX_BYTES}", text.len()),
        });
    }
    let bad = |line: u64, msg: String| RunwayError::Malformed {
        origin: origin.to_string(),
        line,
        msg,
    };
    let mut reader = csv::ReaderBuilder::new()
        .comment(Some(b'#'))
        .has_headers(true)
        .from_reader(text.as_bytes());
    let header = reader
        .headers()
        .map_err(|e| bad(error_line(&e), format!("no header: {e}")))?;
    if header.iter().ne(COLUMNS) {
        return Err(bad(
            header.position().map_or(1, |p| p.line()),
            format!(
                "the header is `{}`; expected `{}`",
                header.iter().collect::<Vec<_>>().join(","),
                COLUMNS.join(",")
            ),
        ));
    }
    let mut fields: Vec<Field> = Vec::new();
    for (n, record) in reader.records().enumerate() {
        let record = record.map_err(|e| bad(error_line(&e), csv_text(&e)))?;
        let line = record.position().map_or(0, |p| p.line());
        if n >= MAX_ROWS {
            return Err(RunwayError::TooBig {
                origin: origin.to_string(),
                msg: format!("more than {MAX_ROWS} rows"),
            });
        }
        let (field, runway) = row(&record).map_err(|msg| bad(line, msg))?;
        add(&mut fields, field, runway).map_err(|msg| bad(line, msg))?;
    }
    Ok(fields)
}

/// Adds a row's runway to its field, the last one or a new one after it.
fn add(fields: &mut Vec<Field>, field: Field, runway: Runway) -> Result<(), String> {
    match fields.last_mut() {
        Some(last) if last.code == field.code => {
            if last.name != field.name || last.elevation_ft != field.elevation_ft {
                return Err(format!(
                    "{}: another name or elevation than the field's earlier rows",
                    field.code
                ));
            }
            if last.runways.len() >= MAX_RUNWAYS_PER_FIELD {
                return Err(format!(
                    "{}: more than {MAX_RUNWAYS_PER_FIELD} runways",
                    field.code
                ));
            }
            if let Some(twin) = last.runways.iter().find(|r| {
                r.ends
                    .iter()
                    .any(|e| runway.ends.iter().any(|n| super::same_end(e, n)))
            }) {
                return Err(format!(
                    "{}: runway {} shares an end with {}",
                    field.code,
                    runway.id(),
                    twin.id()
                ));
            }
            last.runways.push(runway);
        }
        Some(last) if last.code > field.code => {
            return Err(format!(
                "{} after {}: the rows are sorted by code, a field's rows together",
                field.code, last.code
            ));
        }
        _ => fields.push(Field {
            runways: vec![runway],
            ..field
        }),
    }
    Ok(())
}

/// One row: its field (without runways) and its runway.
fn row(r: &csv::StringRecord) -> Result<(Field, Runway), String> {
    let col = |i: usize| r.get(i).unwrap_or("");
    let code = col(0);
    if !(2..=MAX_CODE_LEN).contains(&code.len())
        || !code
            .bytes()
            .all(|b| b.is_ascii_uppercase() || b.is_ascii_digit())
    {
        return Err(format!(
            "code `{code}`: 2 to {MAX_CODE_LEN} capital letters or digits"
        ));
    }
    let name = text(col(1), "name", MAX_NAME_CHARS)?;
    let elevation_ft = match col(2) {
        "" => None,
        v => Some(number(v, "elevation_ft", ELEVATION_FT)?),
    };
    let ends = ends(col(3))?;
    let deg = |i: usize, limit: f64| number(col(i), COLUMNS[i], (-limit, limit));
    let thresholds = [
        [deg(4, 90.0)?, deg(5, 180.0)?],
        [deg(6, 90.0)?, deg(7, 180.0)?],
    ];
    let length_ft = number(col(8), "length_ft", (0.0, MAX_LENGTH_FT))?;
    if length_ft == 0.0 {
        return Err("length_ft 0: a runway has a length".into());
    }
    let surface = text(col(9), "surface", MAX_SURFACE_CHARS)?;
    let field = Field {
        code: code.to_string(),
        name,
        elevation_ft,
        runways: Vec::new(),
    };
    Ok((
        field,
        Runway {
            ends,
            thresholds,
            length_ft,
            surface,
        },
    ))
}

/// A runway's two end idents, `16/34`: 1 to 3 capital letters or digits each, not the same.
fn ends(v: &str) -> Result<[String; 2], String> {
    let ok = |e: &str| {
        (1..=MAX_END_LEN).contains(&e.len())
            && e.bytes()
                .all(|b| b.is_ascii_uppercase() || b.is_ascii_digit())
    };
    match v.split_once('/') {
        Some((a, b)) if ok(a) && ok(b) && !super::same_end(a, b) => {
            Ok([a.to_string(), b.to_string()])
        }
        _ => Err(format!(
            "runway `{v}`: two different end idents, 1 to {MAX_END_LEN} capital letters or digits each (16/34)"
        )),
    }
}

fn number(v: &str, column: &str, (lo, hi): (f64, f64)) -> Result<f64, String> {
    match v.parse::<f64>() {
        Ok(x) if (lo..=hi).contains(&x) => Ok(x),
        _ => Err(format!("{column} `{v}`: a number from {lo} to {hi}")),
    }
}

fn text(v: &str, column: &str, max_chars: usize) -> Result<String, String> {
    if v.chars().nth(max_chars).is_some() {
        return Err(format!("{column}: more than {max_chars} characters"));
    }
    Ok(v.to_string())
}

/// A CSV error's message, without the reader's own position (the line is the error's prefix).
fn csv_text(e: &csv::Error) -> String {
    match e.kind() {
        csv::ErrorKind::UnequalLengths { len, .. } => {
            format!("{len} columns; expected {}", COLUMNS.len())
        }
        csv::ErrorKind::Utf8 { .. } => "not UTF-8".into(),
        _ => e.to_string(),
    }
}

/// The line a CSV error is at (1 where the reader gives none).
fn error_line(e: &csv::Error) -> u64 {
    e.position().map_or(1, |p| p.line())
}

#[cfg(test)]
mod tests {
    use super::*;

    const HEAD: &str =
        "# a comment line\ncode,name,elevation_ft,runway,lat1,lon1,lat2,lon2,length_ft,surface\n";
    const LFBO: &str = "LFBO,Toulouse-Blagnac Airport,499,14R/32L,43.644100,1.345930,43.618999,1.372100,11483,ASP\n";

    fn err(rows: &str) -> String {
        parse(&format!("{HEAD}{rows}"), "test.csv")
            .unwrap_err()
            .to_string()
    }

    #[test]
    fn a_good_row_parses_with_its_values() {
        let fields = parse(&format!("{HEAD}{LFBO}"), "test.csv").unwrap();
        assert_eq!(fields.len(), 1);
        let f = &fields[0];
        assert_eq!(
            (f.code.as_str(), f.name.as_str(), f.elevation_ft),
            ("LFBO", "Toulouse-Blagnac Airport", Some(499.0))
        );
        let r = &f.runways[0];
        assert_eq!(r.ends, ["14R".to_string(), "32L".to_string()]);
        assert_eq!(r.thresholds, [[43.6441, 1.34593], [43.618999, 1.3721]]);
        assert_eq!((r.length_ft, r.surface.as_str()), (11483.0, "ASP"));
    }

    #[test]
    fn malformed_rows_are_refused_with_their_line() {
        for (rows, says) in [
            (
                "LFBO,x,499,14R/32L,43.6,1.3,43.6\n",
                "7 columns; expected 10",
            ),
            (
                "lfbo,x,499,14R/32L,43.6,1.3,43.61,1.37,11483,ASP\n",
                "code `lfbo`",
            ),
            (
                "LFBOXXXXX,x,499,14R/32L,43.6,1.3,43.61,1.37,11483,ASP\n",
                "code",
            ),
            (
                "LFBO,x,99999,14R/32L,43.6,1.3,43.61,1.37,11483,ASP\n",
                "elevation_ft `99999`",
            ),
            (
                "LFBO,x,499,14R,43.6,1.3,43.61,1.37,11483,ASP\n",
                "runway `14R`",
            ),
            (
                "LFBO,x,499,14R/14R,43.6,1.3,43.61,1.37,11483,ASP\n",
                "runway `14R/14R`",
            ),
            (
                "LFBO,x,499,1444/32,43.6,1.3,43.61,1.37,11483,ASP\n",
                "runway `1444/32`",
            ),
            (
                "LFBO,x,499,14R/32L,93.6,1.3,43.61,1.37,11483,ASP\n",
                "lat1 `93.6`",
            ),
            (
                "LFBO,x,499,14R/32L,43.6,1.3,43.61,NaN,11483,ASP\n",
                "lon2 `NaN`",
            ),
            (
                "LFBO,x,499,14R/32L,43.6,1.3,43.61,1.37,0,ASP\n",
                "length_ft 0",
            ),
            (
                "LFBO,x,499,14R/32L,43.6,1.3,43.61,1.37,,ASP\n",
                "length_ft ``",
            ),
            (
                "LFBO,x,499,14R/32L,43.6,1.3,43.61,1.37,1e9,ASP\n",
                "length_ft `1e9`",
            ),
        ] {
            let e = err(rows);
            assert!(e.contains(says), "{rows}: {e}");
            assert!(e.starts_with("test.csv:3:"), "{rows}: {e}");
        }
    }

    #[test]
    fn a_field_s_rows_agree_stay_together_and_share_no_end() {
        let e = err(&format!(
            "{LFBO}LFBO,y,499,14L/32R,43.6,1.3,43.61,1.37,9843,ASP\n"
        ));
        assert!(
            e.contains("test.csv:4:") && e.contains("another name"),
            "{e}"
        );
        let e = err(&format!(
            "{LFBO}LFBO,Toulouse-Blagnac Airport,499,32L/14L,43.6,1.3,43.61,1.37,9843,ASP\n"
        ));
        assert!(e.contains("shares an end with 14R/32L"), "{e}");
        let e = err(&format!(
            "{LFBO}KBTP,x,1248,08/26,40.77,-79.95,40.78,-79.94,4005,ASP\n"
        ));
        assert!(e.contains("KBTP after LFBO"), "{e}");
        // Leading zeros do not make two ends different.
        let e = err("KBTP,x,1248,8/08,40.77,-79.95,40.78,-79.94,4005,ASP\n");
        assert!(e.contains("runway `8/08`"), "{e}");
    }

    #[test]
    fn the_header_and_the_limits_are_checked() {
        let e = parse("code,name\nLFBO,x\n", "test.csv")
            .unwrap_err()
            .to_string();
        assert!(
            e.starts_with("test.csv:1:") && e.contains("expected `code,name,elevation_ft"),
            "{e}"
        );
        let big = " ".repeat(MAX_BYTES + 1);
        assert!(matches!(parse(&big, "t"), Err(RunwayError::TooBig { .. })));
        let long_name = "n".repeat(MAX_NAME_CHARS + 1);
        let e = err(&format!(
            "LFBO,{long_name},499,14R/32L,43.6,1.3,43.61,1.37,11483,ASP\n"
        ));
        assert!(e.contains("name: more than 128"), "{e}");
        let many: String = (0..=MAX_RUNWAYS_PER_FIELD)
            .map(|i| format!("LFBO,x,499,{i}A/{i}B,43.6,1.3,43.61,1.37,1000,ASP\n"))
            .collect();
        assert!(err(&many).contains("more than 32 runways"));
    }

    #[test]
    fn rows_past_the_limit_are_refused_before_they_are_kept() {
        let row = "AA,x,1,1/2,0,0,0.01,0,1000,\n";
        let text = format!("{HEAD}{}", row.repeat(MAX_ROWS + 1));
        // One field of MAX_ROWS + 1 runways would stop at the runway limit: give each its code.
        let text: String = text
            .lines()
            .enumerate()
            .map(|(i, l)| match i {
                0 | 1 => format!("{l}\n"),
                _ => format!("{}{}\n", code_of(i), &l[2..]),
            })
            .collect();
        assert!(matches!(parse(&text, "t"), Err(RunwayError::TooBig { .. })));
    }

    /// The `i`th code of a sorted run of 2- to 4-letter codes.
    fn code_of(i: usize) -> String {
        let mut s = String::new();
        let mut n = i;
        for _ in 0..4 {
            s.insert(0, char::from(b'A' + (n % 26) as u8));
            n /= 26;
        }
        s
    }
}
