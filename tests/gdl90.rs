//! Our GDL90 messages through a decoder no one here wrote: the `gdl90` crate. It decodes
//! Heartbeats, Ownship and Traffic Reports; each message of ours of those kinds must come back
//! with its fields. Where the crate disagrees with the ICD, the field
//! is checked on our bytes and the difference said: its frame reader drops the CRC before undoing
//! the byte stuffing (a frame whose CRC holds a 0x7D or 0x7E reads as a bad checksum there: those
//! are skipped and counted; `output::gdl90`'s own test unstuffs one), it reads the alert and
//! address-type nibbles swapped, and it reads the Ownship Geometric Altitude least significant
//! byte first (the ICD and Stratux put the most significant first; `output::gdl90`'s own test
//! checks ours), then multiplies it by 5 in an i16, which overflows: that message is not
//! checked with it.

use ::gdl90::datalink::Gdl90DatalinkMessage as M;
use ::gdl90::types::report::{Altitude, TrafficAlert, VelocityType};
use ascent::output::gdl90 as ours;
use ascent::rng::Rng;
use ours::{frame, id, Emitter, Heartbeat, Report};

/// Whether the frame's CRC bytes were stuffed (the crate cannot read those).
fn crc_stuffed(message: &[u8]) -> bool {
    ours::crc(message)
        .to_le_bytes()
        .iter()
        .any(|b| *b == ours::FLAG || *b == ours::ESCAPE)
}

fn decode(message: &[u8]) -> M {
    ::gdl90::read_raw(&frame(message))
        .unwrap_or_else(|e| panic!("{message:02X?}: {e}"))
        .message_data
}

#[test]
fn heartbeats_decode_with_their_status_and_time() {
    for s in [0u32, 1, 53_467, 65_535, 65_536, 86_399] {
        let h = Heartbeat {
            gps_position_valid: s % 2 == 0,
            initialized: true,
            utc_ok: true,
            seconds_of_day: s,
            ..Heartbeat::default()
        };
        let m = h.encode();
        if crc_stuffed(&m) {
            continue;
        }
        let M::Heartbeat {
            status_byte_1,
            status_byte_2,
            uat_timestamp,
            ..
        } = decode(&m)
        else {
            panic!("not a heartbeat")
        };
        assert_eq!(uat_timestamp as u32, s & 0xFFFF);
        assert_eq!(status_byte_1.gps_pos_valid(), s % 2 == 0);
        assert_eq!(status_byte_2.timestamp_msb(), s >> 16 == 1);
        assert!(status_byte_2.utc_ok());
    }
}

#[test]
fn traffic_and_ownship_reports_decode_with_every_field() {
    let mut rng = Rng::new(20261217);
    let (mut checked, mut stuffed) = (0, 0);
    for k in 0..2000 {
        let r = Report {
            alert: k % 3 == 0,
            address: rng.below(1 << 24) as u32,
            lat_deg: rng.range(-89.0, 89.0),
            lon_deg: rng.range(-179.9, 179.9),
            pressure_alt_ft: Some(rng.range(-1000.0, 60_000.0)),
            airborne: true,
            nic: 8,
            nacp: 9,
            ground_speed_kt: Some(rng.range(0.0, 600.0)),
            vertical_rate_fpm: Some(rng.range(-6000.0, 6000.0)),
            track_deg: Some(rng.range(0.0, 360.0)),
            emitter: Emitter::Light,
            callsign: format!("N{}", rng.below(99_999)),
        };
        let kind = if k % 10 == 0 {
            id::OWNSHIP
        } else {
            id::TRAFFIC
        };
        let m = r.encode(kind);
        if crc_stuffed(&m) {
            stuffed += 1;
            continue;
        }
        let report = match (kind, decode(&m)) {
            (id::OWNSHIP, M::OwnshipReport { report }) => report,
            (id::TRAFFIC, M::TrafficReport { report }) => report,
            (_, other) => panic!("message {kind:#x} read as {other:?}"),
        };
        let unit = 180.0 / (1 << 23) as f64;
        assert!(
            (report.latitude() as f64 - r.lat_deg).abs() < unit + 1e-4,
            "{r:?}"
        );
        assert!(
            (report.longitude() as f64 - r.lon_deg).abs() < unit + 1e-4,
            "{r:?}"
        );
        assert_eq!(report.participant().participant_address, r.address);
        let want_alt = ((r.pressure_alt_ft.unwrap() + 1000.0) / 25.0).round() as i32 * 25 - 1000;
        assert_eq!(report.altitude(), Altitude::Valid(want_alt), "{r:?}");
        assert_eq!((report.nic(), report.nacp()), (8, 9));
        let v = report.velocity();
        assert_eq!(
            v.h_vel,
            VelocityType::Horizontal(r.ground_speed_kt.unwrap().round() as u16)
        );
        assert_eq!(
            v.v_vel,
            VelocityType::Vertical((r.vertical_rate_fpm.unwrap() / 64.0).round() as i16 * 64)
        );
        let track = (r.track_deg.unwrap() * 256.0 / 360.0).round() as u32 as u8;
        assert_eq!(report.track_heading(), track);
        assert_eq!(report.call_sign().tail_number, r.callsign);
        // The alert bit is the high nibble of byte 2 (ICD Table 8, "st"; Stratux sets 0x10
        // there too); the crate reads the two nibbles the other way round, so it is checked on
        // our bytes, with the crate agreeing that the low nibble (its "alert") is clear.
        assert_eq!(m[1], (r.alert as u8) << 4);
        assert_eq!(report.traffic_alert_status(), TrafficAlert::NoTraffic);
        checked += 1;
    }
    // About 2 in 128 CRCs hold a stuffed byte.
    assert!(
        checked > 1900 && stuffed > 0,
        "{checked} checked, {stuffed} stuffed"
    );
}
