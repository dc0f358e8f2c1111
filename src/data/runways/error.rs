//! What can go wrong reading the runway database or finding a field or a runway in it.

/// An error of the runway database: a malformed database (file and line), or a code or runway
/// that is not there (with what is).
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum RunwayError {
    /// A row (or the header) is not of the database's form.
    #[error("{origin}:{line}: {msg}")]
    Malformed {
        origin: String,
        line: u64,
        msg: String,
    },
    /// The database is larger than [`super::MAX_BYTES`] or has more than [`super::MAX_ROWS`]
    /// rows.
    #[error("{origin}: {msg}")]
    TooBig { origin: String, msg: String },
    /// A field code that cannot be one: not 2 to [`super::MAX_CODE_LEN`] letters or digits.
    #[error(
        "`{code}` is not a field code: 2 to {} letters or digits (LFBO, KBTP)",
        super::MAX_CODE_LEN
    )]
    BadCode { code: String },
    /// No field of that code; `closest` are codes one edit away (a letter changed, added or
    /// dropped), the nearest first.
    #[error("no field `{code}` in the runway database (of {fields} fields){}", closest_text(.closest))]
    UnknownField {
        code: String,
        fields: usize,
        closest: Vec<String>,
    },
    /// A runway designator that cannot be one: not `16`, `16/34` or `16L/34R`.
    #[error("`{id}` is not a runway: one end (16) or both ends (16/34, 14L/32R), 1 to 3 letters or digits each")]
    BadRunwayId { id: String },
    /// The field has no runway of that designator; `runways` lists the ones it has.
    #[error("{code} has no runway `{id}`; its runways: {}", .runways.join(", "))]
    UnknownRunway {
        code: String,
        id: String,
        runways: Vec<String>,
    },
}

fn closest_text(closest: &[String]) -> String {
    if closest.is_empty() {
        String::new()
    } else {
        format!("; did you mean {}?", closest.join(", "))
    }
}
