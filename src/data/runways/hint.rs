//! The codes an unknown field code may have meant: those one edit away (a character changed,
//! added or dropped), so a typo (LFBP) or a US field's 3-letter code (BTP for KBTP) finds its
//! field.

use super::{Field, MAX_CODE_LEN};

/// The most codes suggested.
pub const MAX_SUGGESTIONS: usize = 6;

/// Up to [`MAX_SUGGESTIONS`] codes of `fields` one edit from `code` (capitals, at most
/// [`MAX_CODE_LEN`] long: the caller checked), those that add a character first (`BTP` is more
/// likely `KBTP` than `BTA`), then in order.
pub fn closest(fields: &[Field], code: &str) -> Vec<String> {
    debug_assert!(code.len() <= MAX_CODE_LEN);
    let mut near: Vec<&str> = fields
        .iter()
        .map(|f| f.code.as_str())
        .filter(|c| one_edit_apart(c, code))
        .collect();
    near.sort_by_key(|c| (c.len() <= code.len(), *c));
    near.truncate(MAX_SUGGESTIONS);
    near.into_iter().map(str::to_string).collect()
}

/// Whether `a` and `b` differ by one character changed, added or dropped (ASCII).
fn one_edit_apart(a: &str, b: &str) -> bool {
    let (a, b) = (a.as_bytes(), b.as_bytes());
    let (short, long) = if a.len() <= b.len() { (a, b) } else { (b, a) };
    // The common prefix and suffix; what is left must be one changed or one extra character.
    let head = short.iter().zip(long).take_while(|(x, y)| x == y).count();
    if head == short.len() && long.len() == short.len() {
        return false;
    }
    let tail = short[head..]
        .iter()
        .rev()
        .zip(long[head..].iter().rev())
        .take_while(|(x, y)| x == y)
        .count();
    match long.len() - short.len() {
        0 => head + tail + 1 == short.len(),
        1 => head + tail == short.len(),
        _ => false,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn one_edit_is_a_change_an_addition_or_a_removal() {
        for (a, b, want) in [
            ("LFBO", "LFBP", true),
            ("BTP", "KBTP", true),
            ("KBTP", "BTP", true),
            ("KBTP", "KBT", true),
            ("LFBO", "LFBO", false),
            ("LFBO", "LFOB", false),
            ("LFBO", "KBTP", false),
            ("AB", "ABCD", false),
            ("AAB", "ABB", true),
        ] {
            assert_eq!(one_edit_apart(a, b), want, "{a} {b}");
        }
    }

    #[test]
    fn additions_come_first_and_the_list_is_bounded() {
        let field = |code: &str| Field {
            code: code.into(),
            name: String::new(),
            elevation_ft: None,
            runways: Vec::new(),
        };
        let fields: Vec<Field> = [
            "BTA", "BTB", "KBTP", "LFBA", "LFBB", "LFBC", "LFBD", "LFBE", "LFBF", "LFBG",
        ]
        .into_iter()
        .map(field)
        .collect();
        assert_eq!(closest(&fields, "BTP"), ["KBTP", "BTA", "BTB"]);
        assert_eq!(closest(&fields, "LFBZ").len(), MAX_SUGGESTIONS);
        assert!(closest(&fields, "ZZZZ").is_empty());
    }
}
