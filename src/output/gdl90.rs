//! GDL90 messages, as electronic flight bags (ForeFlight, SkyDemon, Garmin Pilot, Avare) take
//! traffic from Stratux-style receivers: the FAA's GDL 90 Data Interface Specification
//! (560-1058-00 Rev A). Each message is framed with flag bytes, its CRC appended LSB first and
//! 0x7D/0x7E inside it escaped; [`Heartbeat`], the ForeFlight ID message, Ownship and Traffic
//! Reports ([`Report`]) and Ownship Geometric Altitude.

/// The flag byte that opens and closes every frame.
pub const FLAG: u8 = 0x7E;
/// The control-escape byte: a 0x7D or 0x7E inside a frame becomes 0x7D, byte ^ 0x20.
pub const ESCAPE: u8 = 0x7D;

/// Message IDs (ICD §3, ForeFlight's extension for 0x65).
pub mod id {
    pub const HEARTBEAT: u8 = 0x00;
    pub const OWNSHIP: u8 = 0x0A;
    pub const OWNSHIP_GEOMETRIC_ALTITUDE: u8 = 0x0B;
    pub const TRAFFIC: u8 = 0x14;
    pub const FOREFLIGHT: u8 = 0x65;
}

/// The CRC-16-CCITT table of the ICD (§2.2.3): polynomial 0x1021, computed at compile time.
const CRC_TABLE: [u16; 256] = {
    let mut t = [0u16; 256];
    let mut i = 0;
    while i < 256 {
        let mut crc = (i as u16) << 8;
        let mut bit = 0;
        while bit < 8 {
            crc = if crc & 0x8000 != 0 {
                (crc << 1) ^ 0x1021
            } else {
                crc << 1
            };
            bit += 1;
        }
        t[i] = crc;
        i += 1;
    }
    t
};

/// The frame check sequence of a message (ID and data), as the ICD's `crcCompute` gives it.
pub fn crc(message: &[u8]) -> u16 {
    message.iter().fold(0u16, |crc, &b| {
        CRC_TABLE[(crc >> 8) as usize] ^ (crc << 8) ^ b as u16
    })
}

/// A message (ID and data) as it goes on the wire: flag, the bytes and the CRC (LSB first)
/// with 0x7D and 0x7E escaped, flag.
pub fn frame(message: &[u8]) -> Vec<u8> {
    let c = crc(message);
    let mut out = Vec::with_capacity(message.len() + 6);
    out.push(FLAG);
    for &b in message.iter().chain(&c.to_le_bytes()) {
        if b == FLAG || b == ESCAPE {
            out.extend([ESCAPE, b ^ 0x20]);
        } else {
            out.push(b);
        }
    }
    out.push(FLAG);
    out
}

/// The Heartbeat (ID 0x00, ICD §3.1), sent once a UTC second.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Heartbeat {
    /// Status byte 1, bit 7: a valid GPS position (here: ownship is tracked).
    pub gps_position_valid: bool,
    /// Status byte 1, bit 0: the receiver is initialized.
    pub initialized: bool,
    /// Status byte 2, bit 6: conflict situational awareness requested.
    pub csa_requested: bool,
    /// Status byte 2, bit 5: conflict situational awareness not available.
    pub csa_not_available: bool,
    /// Status byte 2, bit 0: the time is valid UTC.
    pub utc_ok: bool,
    /// Seconds since 0000Z (17 bits: the top one goes into status byte 2, bit 7).
    pub seconds_of_day: u32,
    /// Uplink messages received in the last second (5 bits).
    pub uplinks: u8,
    /// Basic and Long reports received in the last second (10 bits).
    pub reports: u16,
}

impl Heartbeat {
    /// The message bytes (ID and data).
    pub fn encode(&self) -> [u8; 7] {
        let s = self.seconds_of_day % 86_400;
        let status1 = (self.gps_position_valid as u8) << 7 | self.initialized as u8;
        let status2 = ((s >> 16) as u8 & 1) << 7
            | (self.csa_requested as u8) << 6
            | (self.csa_not_available as u8) << 5
            | self.utc_ok as u8;
        let counts = ((self.uplinks.min(31) as u16) << 11) | self.reports.min(1023);
        [
            id::HEARTBEAT,
            status1,
            status2,
            s as u8,
            (s >> 8) as u8,
            (counts >> 8) as u8,
            counts as u8,
        ]
    }
}

/// ForeFlight's ID message (0x65, sub-ID 0): who is sending, so the app lists the device.
pub fn foreflight_id(name: &str, long_name: &str) -> [u8; 39] {
    let mut m = [0u8; 39];
    m[0] = id::FOREFLIGHT;
    m[1] = 0; // sub-ID: device ID
    m[2] = 1; // version
    m[3..11].fill(0xFF); // serial number: invalid
    fill_text(&mut m[11..19], name);
    fill_text(&mut m[19..35], long_name);
    // Capabilities: bit 0 clear, geometric altitudes are above the WGS-84 ellipsoid.
    m
}

/// `text` as printable ASCII, cut or padded with spaces to `out`'s length.
fn fill_text(out: &mut [u8], text: &str) {
    let mut chars = text.bytes().filter(|b| (0x20..0x7F).contains(b));
    for o in out {
        *o = chars.next().unwrap_or(b' ');
    }
}

/// The emitter category of a report (ICD §3.5.1.10), as far as a feed tells it.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Emitter {
    #[default]
    Unknown = 0,
    Light = 1,
    Small = 2,
    Large = 3,
    HighVortexLarge = 4,
    Heavy = 5,
    HighlyManeuverable = 6,
    Rotorcraft = 7,
    Glider = 9,
    LighterThanAir = 10,
    Parachutist = 11,
    UltraLight = 12,
    Unmanned = 14,
}

/// One Traffic Report (0x14) or Ownship Report (0x0A) (ICD §3.5.1): every field in its unit;
/// [`Report::encode`] scales, clamps and marks the unknown ones.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Report {
    /// The traffic-alert bit: this aircraft has an active alert with ownship.
    pub alert: bool,
    /// The 24-bit ICAO address.
    pub address: u32,
    pub lat_deg: f64,
    pub lon_deg: f64,
    /// Pressure altitude, ft (None: invalid).
    pub pressure_alt_ft: Option<f64>,
    pub airborne: bool,
    /// Navigation integrity and accuracy categories (0 to 15; 0 unknown).
    pub nic: u8,
    pub nacp: u8,
    /// Ground speed, kt (None: unknown).
    pub ground_speed_kt: Option<f64>,
    /// Vertical rate, ft/min (None: unknown).
    pub vertical_rate_fpm: Option<f64>,
    /// True track over the ground, degrees (None: unknown).
    pub track_deg: Option<f64>,
    pub emitter: Emitter,
    /// Up to 8 characters (digits, capitals and spaces; others become spaces).
    pub callsign: String,
}

impl Report {
    /// The message bytes (ID and the 27 data bytes).
    pub fn encode(&self, message_id: u8) -> [u8; 28] {
        let mut m = [0u8; 28];
        m[0] = message_id;
        // Alert status (high nibble) and address type 0, ADS-B with an ICAO address.
        m[1] = (self.alert as u8) << 4;
        put24(&mut m[2..5], self.address & 0xFF_FFFF);
        put24(&mut m[5..8], semicircles(self.lat_deg.clamp(-90.0, 90.0)));
        put24(&mut m[8..11], semicircles(wrap_lon(self.lon_deg)));
        let alt = self
            .pressure_alt_ft
            .filter(|a| a.is_finite())
            .map_or(0xFFF, |a| {
                (((a + 1000.0) / 25.0).round()).clamp(0.0, 0xFFE as f64) as u16
            });
        // Misc: bit 3 airborne, bit 2 report updated (0), bits 1-0 the track type (1: true
        // track, 0: not valid).
        let track = self.track_deg.filter(|t| t.is_finite());
        let misc = (self.airborne as u16) << 3 | track.is_some() as u16;
        m[11] = (alt >> 4) as u8;
        m[12] = ((alt & 0xF) << 4 | misc) as u8;
        m[13] = (self.nic.min(15) << 4) | self.nacp.min(15);
        let h = self
            .ground_speed_kt
            .filter(|v| v.is_finite())
            .map_or(0xFFF, |v| v.round().clamp(0.0, 0xFFE as f64) as u16);
        // Vertical velocity: signed, 64 ft/min units, ±32,576 at most; 0x800 unknown.
        let v = self
            .vertical_rate_fpm
            .filter(|v| v.is_finite())
            .map_or(0x800, |v| {
                ((v / 64.0).round().clamp(-509.0, 509.0) as i16 as u16) & 0xFFF
            });
        m[14] = (h >> 4) as u8;
        m[15] = ((h & 0xF) << 4) as u8 | (v >> 8) as u8;
        m[16] = v as u8;
        m[17] = track.map_or(0, |t| {
            (t.rem_euclid(360.0) * 256.0 / 360.0).round() as u32 as u8
        });
        m[18] = self.emitter as u8;
        let call: String = self
            .callsign
            .chars()
            .map(|c| {
                let c = c.to_ascii_uppercase();
                if c.is_ascii_digit() || c.is_ascii_uppercase() {
                    c
                } else {
                    ' '
                }
            })
            .collect();
        fill_text(&mut m[19..27], &call);
        m[27] = 0; // emergency/priority code: none; spare
        m
    }
}

/// Ownship Geometric Altitude (0x0B, ICD §3.8): the height above the WGS-84 ellipsoid, ft (5 ft
/// units), with the vertical figure of merit unknown.
pub fn ownship_geometric_altitude(alt_ft: f64) -> [u8; 5] {
    let a = (alt_ft / 5.0)
        .round()
        .clamp(i16::MIN as f64, i16::MAX as f64) as i16;
    let [hi, lo] = a.to_be_bytes();
    [id::OWNSHIP_GEOMETRIC_ALTITUDE, hi, lo, 0x7F, 0xFF]
}

/// Traffic Reports per datagram at most, and the largest datagram, bytes (a UDP payload that
/// fits a 1,500-byte Ethernet frame).
pub const MAX_REPORTS_PER_DATAGRAM: usize = 35;
pub const MAX_DATAGRAM_BYTES: usize = 1472;

/// One second of GDL90 as datagrams: the Heartbeat, ForeFlight's ID message, ownship's report
/// and geometric altitude when ownship is known, then the Traffic Reports, packed at most
/// [`MAX_REPORTS_PER_DATAGRAM`] and [`MAX_DATAGRAM_BYTES`] a datagram.
pub fn datagrams(
    heartbeat: &Heartbeat,
    ownship: Option<(&Report, f64)>,
    traffic: &[Report],
) -> Vec<Vec<u8>> {
    let mut first = frame(&heartbeat.encode());
    first.extend(frame(&foreflight_id("ascent", "ascent forecasts")));
    if let Some((r, geo_alt_ft)) = ownship {
        first.extend(frame(&r.encode(id::OWNSHIP)));
        first.extend(frame(&ownship_geometric_altitude(geo_alt_ft)));
    }
    let mut out = vec![first];
    let mut current: Vec<u8> = Vec::new();
    let mut in_current = 0;
    for r in traffic {
        let f = frame(&r.encode(id::TRAFFIC));
        if in_current == MAX_REPORTS_PER_DATAGRAM || current.len() + f.len() > MAX_DATAGRAM_BYTES {
            out.push(std::mem::take(&mut current));
            in_current = 0;
        }
        current.extend(f);
        in_current += 1;
    }
    if !current.is_empty() {
        out.push(current);
    }
    out
}

/// A 24-bit value, most significant byte first.
fn put24(out: &mut [u8], v: u32) {
    out.copy_from_slice(&[(v >> 16) as u8, (v >> 8) as u8, v as u8]);
}

/// Degrees as the ICD's 24-bit signed fraction of a half circle (180 / 2^23 degrees per unit,
/// 2.4 m), truncated towards zero as the ICD's worked example is (44.90708 is 0x1FEF15).
fn semicircles(deg: f64) -> u32 {
    let units = (deg * (1u32 << 23) as f64 / 180.0).trunc();
    (units.clamp(-(1i64 << 23) as f64, ((1i64 << 23) - 1) as f64) as i32 as u32) & 0xFF_FFFF
}

/// A longitude in [-180, 180).
fn wrap_lon(deg: f64) -> f64 {
    (deg + 180.0).rem_euclid(360.0) - 180.0
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The ICD's Heartbeat example (§2.2.4): `7E 00 81 41 DB D0 08 02 B3 8B 7E`.
    #[test]
    fn the_icd_heartbeat_example() {
        let h = Heartbeat {
            gps_position_valid: true,
            initialized: true,
            csa_requested: true,
            utc_ok: true,
            seconds_of_day: 0xD0DB,
            uplinks: 1,
            reports: 2,
            ..Heartbeat::default()
        };
        assert_eq!(
            frame(&h.encode()),
            [0x7E, 0x00, 0x81, 0x41, 0xDB, 0xD0, 0x08, 0x02, 0xB3, 0x8B, 0x7E]
        );
    }

    /// The ICD's Traffic Report example (§3.5.4, Table 12).
    #[test]
    fn the_icd_traffic_report_example() {
        let r = Report {
            alert: false,
            address: 0xAB4549,
            lat_deg: 44.90708,
            lon_deg: -122.99488,
            pressure_alt_ft: Some(5000.0),
            airborne: true,
            nic: 10,
            nacp: 9,
            ground_speed_kt: Some(123.0),
            vertical_rate_fpm: Some(64.0),
            track_deg: Some(45.0),
            emitter: Emitter::Light,
            callsign: "N825V".into(),
        };
        assert_eq!(
            r.encode(id::TRAFFIC),
            [
                0x14, 0x00, 0xAB, 0x45, 0x49, 0x1F, 0xEF, 0x15, 0xA8, 0x89, 0x78, 0x0F, 0x09, 0xA9,
                0x07, 0xB0, 0x01, 0x20, 0x01, 0x4E, 0x38, 0x32, 0x35, 0x56, 0x20, 0x20, 0x20, 0x00
            ]
        );
    }

    #[test]
    fn flag_and_escape_bytes_inside_a_message_are_stuffed() {
        let m = [0x14, 0x7E, 0x01, 0x7D, 0x02];
        let f = frame(&m);
        assert_eq!(f[0], FLAG);
        assert_eq!(*f.last().unwrap(), FLAG);
        assert!(f[1..f.len() - 1].iter().all(|&b| b != FLAG));
        // Unstuffed, the frame is the message and its CRC, LSB first.
        let mut body = Vec::new();
        let mut it = f[1..f.len() - 1].iter();
        while let Some(&b) = it.next() {
            body.push(if b == ESCAPE {
                it.next().unwrap() ^ 0x20
            } else {
                b
            });
        }
        assert_eq!(&body[..5], &m);
        assert_eq!(u16::from_le_bytes([body[5], body[6]]), crc(&m));
        assert_eq!(&f[1..6], &[0x14, 0x7D, 0x5E, 0x01, 0x7D]);
    }

    #[test]
    fn unknown_and_out_of_range_fields_are_marked_or_clamped() {
        let r = Report {
            pressure_alt_ft: None,
            ground_speed_kt: Some(f64::NAN),
            vertical_rate_fpm: Some(1e9),
            track_deg: Some(-90.0),
            lat_deg: 95.0,
            lon_deg: 190.0,
            callsign: "n1ab-x/yzw".into(),
            ..Report::default()
        };
        let m = r.encode(id::TRAFFIC);
        assert_eq!((m[11], m[12] >> 4), (0xFF, 0xF), "altitude invalid");
        assert_eq!(m[12] & 0xF, 0b0001, "on the ground, true track");
        assert_eq!((m[14], m[15] >> 4), (0xFF, 0xF), "speed unknown");
        let v = ((m[15] as u16 & 0xF) << 8) | m[16] as u16;
        assert_eq!(v, 509, "vertical rate clamped");
        assert_eq!(m[17], 192, "270 degrees");
        assert_eq!(&m[5..8], &[0x40, 0x00, 0x00], "latitude clamped to 90");
        assert_eq!(&m[8..11], &[0x87, 0x1C, 0x72], "190 E wraps to 170 W");
        assert_eq!(&m[19..27], b"N1AB X Y");
        let v = Report {
            vertical_rate_fpm: None,
            ..Report::default()
        }
        .encode(id::OWNSHIP);
        assert_eq!((v[0], v[15] & 0xF, v[16]), (id::OWNSHIP, 0x8, 0x00));
    }

    #[test]
    fn geometric_altitude_is_most_significant_byte_first_in_5_ft() {
        assert_eq!(
            ownship_geometric_altitude(1234.0),
            [0x0B, 0x00, 0xF7, 0x7F, 0xFF]
        );
        assert_eq!(
            ownship_geometric_altitude(-1000.0),
            [0x0B, 0xFF, 0x38, 0x7F, 0xFF]
        );
        assert_eq!(ownship_geometric_altitude(1e9)[1..3], [0x7F, 0xFF]);
    }

    #[test]
    fn datagrams_stay_under_their_bounds_and_start_with_the_heartbeat() {
        let traffic: Vec<Report> = (0..100)
            .map(|k| Report {
                // Addresses full of 0x7D and 0x7E: the most stuffing there is.
                address: 0x7E7D7E - k,
                lat_deg: 40.0,
                lon_deg: -80.0,
                ..Report::default()
            })
            .collect();
        let own = Report::default();
        let d = datagrams(&Heartbeat::default(), Some((&own, 1000.0)), &traffic);
        assert_eq!(&d[0][..2], &[FLAG, id::HEARTBEAT]);
        let frames = |b: &[u8]| b.iter().filter(|&&x| x == FLAG).count() / 2;
        assert_eq!(frames(&d[0]), 4);
        let mut reports = 0;
        for g in &d[1..] {
            assert!(g.len() <= MAX_DATAGRAM_BYTES && frames(g) <= MAX_REPORTS_PER_DATAGRAM);
            reports += frames(g);
        }
        assert_eq!(reports, 100);
        assert!(datagrams(&Heartbeat::default(), None, &[]).len() == 1);
    }

    #[test]
    fn the_crc_table_is_the_icds() {
        // Entries of the ICD's table (§2.2.3, generated by crcInit).
        assert_eq!(
            [CRC_TABLE[1], CRC_TABLE[2], CRC_TABLE[255]],
            [0x1021, 0x2042, 0x1EF0]
        );
    }
}
