//! Checks of what the cockpit outputs send, shared by tests/cockpit.rs and tests/dump1090.rs:
//! GDL90 datagrams split, unstuffed and CRC-checked, messages decoded by the `gdl90` crate (a
//! decoder no one here wrote), NMEA checksums.

use ascent::output::gdl90 as ours;
use ours::frame;

pub use ::gdl90::datalink::Gdl90DatalinkMessage as M;

/// Whether the frame's CRC bytes were stuffed (the crate cannot read those).
pub fn crc_stuffed(message: &[u8]) -> bool {
    ours::crc(message)
        .to_le_bytes()
        .iter()
        .any(|b| *b == ours::FLAG || *b == ours::ESCAPE)
}

pub fn decode(message: &[u8]) -> M {
    ::gdl90::read_raw(&frame(message))
        .unwrap_or_else(|e| panic!("{message:02X?}: {e}"))
        .message_data
}

/// The messages (unstuffed, CRC checked) of one datagram.
pub fn messages(datagram: &[u8]) -> Vec<Vec<u8>> {
    let mut out = Vec::new();
    for f in datagram
        .split(|&b| b == ours::FLAG)
        .filter(|f| !f.is_empty())
    {
        let mut body = Vec::new();
        let mut it = f.iter();
        while let Some(&b) = it.next() {
            body.push(if b == ours::ESCAPE {
                it.next().expect("an escape ends a frame") ^ 0x20
            } else {
                b
            });
        }
        let (m, c) = body.split_at(body.len() - 2);
        assert_eq!(u16::from_le_bytes([c[0], c[1]]), ours::crc(m), "{m:02X?}");
        out.push(m.to_vec());
    }
    out
}

/// Whether an NMEA sentence has its checksum right.
pub fn nmea_ok(line: &str) -> bool {
    let Some(body) = line.strip_prefix('$') else {
        return false;
    };
    let Some((body, sum)) = body.split_once('*') else {
        return false;
    };
    let want = body.bytes().fold(0u8, |a, b| a ^ b);
    u8::from_str_radix(sum.trim_end(), 16) == Ok(want)
}
