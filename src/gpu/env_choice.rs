//! Engine options that an environment variable sets when the option is left unset
//! (`ASCENT_WEIGHTS`, `ASCENT_REDUCTIONS`, `ASCENT_BLOCK_ROWS`), read by one rule: the option
//! wins; else the variable's value, trimmed and case-insensitive, must name a choice (empty
//! counts as unset); else the default. A value that names nothing is an error, never a silent
//! default.

use crate::error::{Error, Result};

/// The choices one environment variable offers.
pub struct EnvChoice<T: 'static> {
    /// The variable's name.
    pub var: &'static str,
    /// What it picks, for the error (`weight format`).
    pub what: &'static str,
    /// Each accepted value (lower case) and what it picks.
    pub choices: &'static [(&'static str, T)],
}

impl<T: Copy> EnvChoice<T> {
    /// `option` if given, else the choice `value` (the variable's value, if set) names, else
    /// `default`.
    pub fn resolve(&self, option: Option<T>, value: Option<&str>, default: T) -> Result<T> {
        if let Some(o) = option {
            return Ok(o);
        }
        let v = match value.map(|v| v.trim().to_ascii_lowercase()) {
            None => return Ok(default),
            Some(v) if v.is_empty() => return Ok(default),
            Some(v) => v,
        };
        match self.choices.iter().find(|(name, _)| *name == v) {
            Some(&(_, t)) => Ok(t),
            None => {
                let names: Vec<&str> = self.choices.iter().map(|(n, _)| *n).collect();
                Err(Error::Gpu(format!(
                    "{}={v}: unknown {}, expected {}",
                    self.var,
                    self.what,
                    names.join(" or ")
                )))
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const PICK: EnvChoice<u8> = EnvChoice {
        var: "ASCENT_TEST",
        what: "test value",
        choices: &[("one", 1), ("two", 2)],
    };

    #[test]
    fn option_then_value_then_default_and_a_bad_value_is_an_error() {
        assert_eq!(PICK.resolve(Some(2), Some("one"), 0).unwrap(), 2);
        assert_eq!(PICK.resolve(None, Some(" ONE "), 0).unwrap(), 1);
        assert_eq!(PICK.resolve(None, Some(""), 0).unwrap(), 0);
        assert_eq!(PICK.resolve(None, None, 0).unwrap(), 0);
        let err = PICK
            .resolve(None, Some("three"), 0)
            .unwrap_err()
            .to_string();
        assert!(
            err.contains("ASCENT_TEST=three: unknown test value, expected one or two"),
            "{err}"
        );
    }
}
