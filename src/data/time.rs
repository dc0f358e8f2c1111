//! Calendar dates and clock times without a time zone (SBS-1 writes `2026/12/15,18:55:24.123`)
//! to seconds since the Unix epoch, with a fixed UTC offset.

/// Days from 1970-01-01 to a proleptic Gregorian date (H. Hinnant's `days_from_civil`).
fn days_from_civil(y: i64, m: i64, d: i64) -> i64 {
    let y = if m <= 2 { y - 1 } else { y };
    let era = y.div_euclid(400);
    let yoe = y - era * 400;
    let mp = (m + 9) % 12;
    let doy = (153 * mp + 2) / 5 + d - 1;
    let doe = yoe * 365 + yoe / 4 - yoe / 100 + doy;
    era * 146_097 + doe - 719_468
}

/// The date of a day count from 1970-01-01 (H. Hinnant's `civil_from_days`).
fn civil_from_days(z: i64) -> (i64, i64, i64) {
    let z = z + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z - era * 146_097;
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = doy - (153 * mp + 2) / 5 + 1;
    let m = if mp < 10 { mp + 3 } else { mp - 9 };
    (yoe + era * 400 + i64::from(m <= 2), m, d)
}

/// SBS-1's date and time fields (`YYYY/MM/DD`, `HH:MM:SS.mmm`) of `t_s` seconds since the
/// epoch, in UTC; the inverse of [`parse`] to the millisecond.
pub fn format(t_s: f64) -> (String, String) {
    let ms = (t_s * 1000.0).round() as i64;
    let (days, ms_of_day) = (ms.div_euclid(86_400_000), ms.rem_euclid(86_400_000));
    let (y, m, d) = civil_from_days(days);
    let (h, rest) = (ms_of_day / 3_600_000, ms_of_day % 3_600_000);
    let (mi, rest) = (rest / 60_000, rest % 60_000);
    (
        format!("{y:04}/{m:02}/{d:02}"),
        format!("{h:02}:{mi:02}:{:02}.{:03}", rest / 1000, rest % 1000),
    )
}

/// Days in month `m` (1 to 12) of year `y`, Gregorian.
fn days_in_month(y: i64, m: i64) -> i64 {
    match m {
        4 | 6 | 9 | 11 => 30,
        2 if (y % 4 == 0 && y % 100 != 0) || y % 400 == 0 => 29,
        2 => 28,
        _ => 31,
    }
}

/// Seconds since the epoch of `date` (`YYYY/MM/DD`, also `-` separated) and `time`
/// (`HH:MM:SS[.fff]`) in a zone `offset_s` ahead of UTC; `None` when either is malformed or out
/// of range (years 1970 to 2200).
pub fn parse(date: &str, time: &str, offset_s: f64) -> Option<f64> {
    let mut d = date.split(['/', '-']);
    let (y, mo, da) = (d.next()?, d.next()?, d.next()?);
    if d.next().is_some() {
        return None;
    }
    let num = |s: &str, lo: i64, hi: i64| {
        s.parse::<i64>()
            .ok()
            .filter(|v| (lo..=hi).contains(v) && !s.is_empty() && s.len() <= 4)
    };
    let (y, mo) = (num(y, 1970, 2200)?, num(mo, 1, 12)?);
    // The day within its month: 2026/02/31 is no date (it used to read as 3 March).
    let da = num(da, 1, days_in_month(y, mo))?;
    let mut t = time.split(':');
    let (h, mi, s) = (t.next()?, t.next()?, t.next()?);
    if t.next().is_some() {
        return None;
    }
    let (h, mi) = (num(h, 0, 23)?, num(mi, 0, 59)?);
    let sec: f64 = s.parse().ok().filter(|v: &f64| (0.0..61.0).contains(v))?;
    if !s.bytes().all(|b| b.is_ascii_digit() || b == b'.') {
        return None;
    }
    let days = days_from_civil(y, mo, da);
    Some((days * 86_400 + h * 3600 + mi * 60) as f64 + sec - offset_s)
}

/// A UTC offset: `UTC`, `Z`, or `±HH:MM` / `±HHMM`; seconds ahead of UTC.
pub fn parse_offset(s: &str) -> Option<f64> {
    if s.eq_ignore_ascii_case("utc") || s == "Z" {
        return Some(0.0);
    }
    let (sign, rest) = match s.as_bytes().first()? {
        b'+' => (1.0, &s[1..]),
        b'-' => (-1.0, &s[1..]),
        _ => return None,
    };
    let digits: String = rest.chars().filter(|c| *c != ':').collect();
    if digits.len() != 4 || !digits.bytes().all(|b| b.is_ascii_digit()) {
        return None;
    }
    let (h, m): (f64, f64) = (digits[..2].parse().ok()?, digits[2..].parse().ok()?);
    (h <= 14.0 && m < 60.0).then_some(sign * (h * 3600.0 + m * 60.0))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn known_instants() {
        assert_eq!(parse("1970/01/01", "00:00:00.000", 0.0), Some(0.0));
        // 2026-12-15T18:55:24.125Z = 1797360924.125 (checked with `date -u -d`).
        assert_eq!(
            parse("2026/12/15", "18:55:24.125", 0.0),
            Some(1_797_360_924.125)
        );
        assert_eq!(
            parse("2024-02-29", "12:00:00", 3600.0),
            Some(1_709_204_400.0)
        );
        // Leap days of a leap year and of a year divisible by 400; the last day of each month.
        assert!(parse("2000/02/29", "00:00:00", 0.0).is_some());
        for (m, last) in [
            (1, 31),
            (2, 28),
            (4, 30),
            (6, 30),
            (9, 30),
            (11, 30),
            (12, 31),
        ] {
            assert!(parse(&format!("2026/{m:02}/{last}"), "00:00:00", 0.0).is_some());
        }
        for (d, t) in [
            ("2026/13/01", "00:00:00"),
            ("2026/12/15", "24:00:00"),
            ("2026/12", "00:00:00"),
            ("2026/12/15", "1:2"),
            ("x", "y"),
            ("2026/12/15", "10:00:-1"),
            ("9999/01/01", "00:00:00"),
            ("2026/12/15", "10:00:1e3"),
            ("2026/02/31", "00:00:00"),
            ("2026/02/29", "00:00:00"),
            ("2100/02/29", "00:00:00"),
            ("2026/04/31", "00:00:00"),
            ("2026/00/10", "00:00:00"),
        ] {
            assert_eq!(parse(d, t, 0.0), None, "{d} {t}");
        }
    }

    #[test]
    fn format_inverts_parse() {
        for t in [0.0, 1_797_360_924.125, 1_709_204_400.999, 951_782_400.5] {
            let (d, h) = format(t);
            assert_eq!(parse(&d, &h, 0.0), Some(t), "{d} {h}");
        }
        assert_eq!(format(1_797_360_924.125).0, "2026/12/15");
    }

    #[test]
    fn offsets() {
        assert_eq!(parse_offset("UTC"), Some(0.0));
        assert_eq!(parse_offset("+02:00"), Some(7200.0));
        assert_eq!(parse_offset("-0530"), Some(-19800.0));
        for bad in ["2", "+2", "+25:00", "+02:75", "EST"] {
            assert_eq!(parse_offset(bad), None, "{bad}");
        }
    }
}
