//! Random FLARM data-port sentences with what they encode, as JSON lines, for the independent
//! check in `training/tests/test_flarm_nmea.py` (pynmea2 parses every one, checksums checked):
//!
//!     cargo run --example flarm_sentences -- [N]

use ascent::output::flarm::{self, AircraftType, Alarm, AlarmLevel, Fix, Gps, Target};
use ascent::rng::Rng;
use serde_json::json;

fn main() {
    let n: usize = std::env::args()
        .nth(1)
        .map_or(200, |s| s.parse().expect("N: a count"))
        .min(100_000);
    let mut rng = Rng::new(22);
    let levels = [
        AlarmLevel::None,
        AlarmLevel::Low,
        AlarmLevel::Important,
        AlarmLevel::Urgent,
    ];
    for k in 0..n {
        let fix = Fix {
            time_s: rng.range(1.7e9, 1.9e9),
            lat_deg: rng.range(-89.9, 89.9),
            lon_deg: rng.range(-179.9, 179.9),
            alt_m: rng.range(-300.0, 12_000.0),
            ground_speed_kt: (k % 5 != 0).then(|| rng.range(0.0, 400.0)),
            track_deg: (k % 7 != 0).then(|| rng.range(0.0, 360.0)),
        };
        let target = Target {
            level: levels[k % 4],
            north_m: rng.range(-40_000.0, 40_000.0),
            east_m: rng.range(-40_000.0, 40_000.0),
            vertical_m: rng.range(-3000.0, 3000.0),
            id: rng.below(1 << 24) as u32,
            track_deg: (k % 3 != 0).then(|| rng.range(0.0, 360.0)),
            ground_speed_m_s: (k % 4 != 0).then(|| rng.range(0.0, 250.0)),
            climb_m_s: (k % 6 != 0).then(|| rng.range(-20.0, 20.0)),
            aircraft_type: [
                AircraftType::Glider,
                AircraftType::Powered,
                AircraftType::Unknown,
            ][k % 3],
        };
        let alarm = Alarm {
            level: levels[k % 4],
            bearing_deg: rng.range(-540.0, 540.0),
            vertical_m: target.vertical_m,
            distance_m: target.north_m.hypot(target.east_m),
            id: target.id,
        };
        let line = json!({
            "fix": {"lat": fix.lat_deg, "lon": fix.lon_deg, "alt_m": fix.alt_m, "time_s": fix.time_s},
            "target": {"level": target.level as u8, "id": format!("{:06X}", target.id)},
            "sentences": [
                flarm::gprmc(&fix),
                flarm::gpgga(&fix),
                flarm::pflaa(&target),
                flarm::pflau(k % 50, Gps::Airborne, (k % 2 == 0).then_some(&alarm)),
            ],
        });
        println!("{line}");
    }
}
