//! Reports into a session: the app's own (`AscentReport`, what a decoder knows of one message)
//! or SBS-1 lines, read by the library's parser as `watch` reads them.

use std::ffi::c_char;

use ascent::data::sbs::{self, Line};
use ascent::data::{Icao, Report};

use super::{AscentSession, ASCENT_MAX_QUEUED_REPORTS};
use crate::args;
use crate::error::{guard, AscentStatus, Failure, Result};

/// `AscentReport.fields`: it carries `lat_deg` and `lon_deg`.
pub const ASCENT_REPORT_POSITION: u32 = 1;
/// `AscentReport.fields`: it carries `alt_ft`.
pub const ASCENT_REPORT_ALTITUDE: u32 = 2;
/// `AscentReport.fields`: it carries `on_ground`.
pub const ASCENT_REPORT_ON_GROUND: u32 = 4;
/// `AscentReport.fields`: it carries `callsign`.
pub const ASCENT_REPORT_CALLSIGN: u32 = 8;
/// The longest SBS-1 line, bytes without its line end.
pub const ASCENT_MAX_SBS_LINE_BYTES: usize = 512;
/// The highest address: 24 bits of ICAO address, and bit 24 set for a non-ICAO one (TIS-B,
/// `~abcdef` in dump1090's JSON).
pub const ASCENT_MAX_ADDRESS: u32 = 33554431;

/// What one message says about one aircraft. Fields it does not carry are left out of
/// `fields` (their values are then not read).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default)]
pub struct AscentReport {
    /// The aircraft's address, at most `ASCENT_MAX_ADDRESS`.
    pub address: u32,
    /// `ASCENT_REPORT_*` bits: what the report carries.
    pub fields: u32,
    /// When it was heard, s since the Unix epoch (UTC), 0 to 1e10.
    pub time_s: f64,
    /// Degrees (WGS 84): latitude -90 to 90, longitude -180 to 180.
    pub lat_deg: f64,
    pub lon_deg: f64,
    /// Barometric altitude, ft, -2,000 to 100,000.
    pub alt_ft: f64,
    /// Nonzero when the aircraft reports being on the ground.
    pub on_ground: u32,
    /// Up to 8 letters and digits, NUL-terminated.
    pub callsign: [c_char; 9],
}

/// The highest report time, s since the epoch (the year 2286).
const MAX_TIME_S: f64 = 1e10;

impl AscentReport {
    /// The library's report, every field checked as the SBS-1 reader checks its fields.
    fn to_report(self) -> Result<Report> {
        let bad = |m: String| Failure::argument(format!("`report->{m}"));
        let known = ASCENT_REPORT_POSITION
            | ASCENT_REPORT_ALTITUDE
            | ASCENT_REPORT_ON_GROUND
            | ASCENT_REPORT_CALLSIGN;
        if self.fields & !known != 0 {
            return Err(bad(format!(
                "fields` is {:#x}: only ASCENT_REPORT_* bits ({known:#x})",
                self.fields
            )));
        }
        if self.address > ASCENT_MAX_ADDRESS {
            return Err(bad(format!(
                "address` is {:#x}: at most {ASCENT_MAX_ADDRESS:#x} (24 bits, and bit 24 for a non-ICAO address)",
                self.address
            )));
        }
        if !(0.0..=MAX_TIME_S).contains(&self.time_s) {
            return Err(bad(format!(
                "time_s` is {}: seconds since the Unix epoch, 0 to {MAX_TIME_S:e}",
                self.time_s
            )));
        }
        let has = |bit: u32| self.fields & bit != 0;
        let position = match has(ASCENT_REPORT_POSITION) {
            true => {
                if !(self.lat_deg.abs() <= 90.0 && self.lon_deg.abs() <= 180.0) {
                    return Err(bad(format!(
                        "lat_deg`, `lon_deg` are ({}, {}): not a place on Earth",
                        self.lat_deg, self.lon_deg
                    )));
                }
                Some((self.lat_deg, self.lon_deg))
            }
            false => None,
        };
        let alt_ft = match has(ASCENT_REPORT_ALTITUDE) {
            true => {
                if !(-2000.0..=100_000.0).contains(&self.alt_ft) {
                    return Err(bad(format!(
                        "alt_ft` is {}: -2000 to 100000 ft",
                        self.alt_ft
                    )));
                }
                Some(self.alt_ft)
            }
            false => None,
        };
        let callsign = match has(ASCENT_REPORT_CALLSIGN) {
            true => {
                let n =
                    self.callsign.iter().position(|&c| c == 0).ok_or_else(|| {
                        bad("callsign` has no NUL within its 9 bytes".to_string())
                    })?;
                let c: Vec<u8> = self.callsign[..n].iter().map(|&c| c as u8).collect();
                if !c.iter().all(u8::is_ascii_alphanumeric) {
                    return Err(bad(format!(
                        "callsign` `{}` is not up to 8 letters and digits",
                        String::from_utf8_lossy(&c)
                    )));
                }
                (!c.is_empty()).then(|| String::from_utf8_lossy(&c).into_owned())
            }
            false => None,
        };
        Ok(Report {
            icao: Some(Icao(self.address)),
            time_s: self.time_s,
            position,
            alt_ft,
            callsign,
            on_ground: has(ASCENT_REPORT_ON_GROUND).then_some(self.on_ground != 0),
            velocity: None,
        })
    }
}

impl AscentSession {
    /// Counts one message and queues what it gives, within the queue's bound.
    fn take(&self, parse: impl FnOnce(u64) -> Result<Option<Report>>) -> Result<()> {
        let mut inbox = self.inbox();
        if inbox.ended {
            return Err(Failure::new(
                AscentStatus::State,
                "ascent_session_finish was called: no more reports",
            ));
        }
        if inbox.len() >= ASCENT_MAX_QUEUED_REPORTS {
            return Err(Failure::size(format!(
                "{ASCENT_MAX_QUEUED_REPORTS} reports are queued (docs/LIMITS.md): call ascent_session_step after each push"
            )));
        }
        inbox.stats.messages += 1;
        let n = inbox.stats.messages;
        match parse(n) {
            Ok(Some(r)) => inbox.push(r),
            Ok(None) => {}
            Err(f) => {
                inbox.stats.malformed += 1;
                inbox.stats.last_malformed = Some(f.msg.clone());
                return Err(f);
            }
        }
        Ok(())
    }
}

/// Queues one report. Reports are read in the order they are pushed, on their own clock
/// (`time_s`), as `watch` reads a log's lines. A field out of range is `ASCENT_STATUS_ARGUMENT`
/// naming it, and the report is left out (counted as malformed).
///
/// # Safety
/// `session` is NULL or a live session; `report` is NULL or points to a readable
/// `AscentReport`.
#[no_mangle]
pub unsafe extern "C" fn ascent_session_push_report(
    session: *mut AscentSession,
    report: *const AscentReport,
) -> AscentStatus {
    guard("ascent_session_push_report", || {
        let s = unsafe { args::required(session, "session")? };
        let r = *unsafe { args::required(report, "report")? };
        s.take(|_| r.to_report().map(Some))
    })
}

/// Queues what one SBS-1 line (`len` bytes, its line end optional; at most
/// `ASCENT_MAX_SBS_LINE_BYTES` without it) says, read by the parser of `watch`: a line that
/// says nothing the tracker uses (a SEL, ID, AIR, STA or CLK record, a blank line) is taken and
/// gives nothing. A malformed line is `ASCENT_STATUS_PARSE` with its number and the reason, and
/// counted; the session goes on without it.
///
/// # Safety
/// `session` is NULL or a live session; `line` is NULL or points to `len` readable bytes.
#[no_mangle]
pub unsafe extern "C" fn ascent_session_push_sbs(
    session: *mut AscentSession,
    line: *const c_char,
    len: usize,
) -> AscentStatus {
    guard("ascent_session_push_sbs", || {
        let s = unsafe { args::required(session, "session")? };
        if len > ASCENT_MAX_SBS_LINE_BYTES + 2 {
            return s.take(|n| {
                Err(Failure::new(
                    AscentStatus::Parse,
                    format!("line {n}: longer than {ASCENT_MAX_SBS_LINE_BYTES} bytes"),
                ))
            });
        }
        let bytes =
            unsafe { args::buffer(line.cast::<u8>(), len, len, ("line", "len"), String::new)? };
        let bytes = bytes.strip_suffix(b"\n").unwrap_or(bytes);
        let bytes = bytes.strip_suffix(b"\r").unwrap_or(bytes);
        let offset = s.sbs_offset_s;
        s.take(|n| {
            let malformed =
                |why: String| Failure::new(AscentStatus::Parse, format!("line {n}: {why}"));
            let text = std::str::from_utf8(bytes).map_err(|_| malformed("not UTF-8".into()))?;
            match sbs::parse_line(text, offset) {
                Ok(Line::Report(r)) => Ok(Some(r)),
                Ok(Line::Ignored) => Ok(None),
                Err(e) => Err(malformed(format!(
                    "{e}: `{}`",
                    text.chars().take(80).collect::<String>()
                ))),
            }
        })
    })
}
