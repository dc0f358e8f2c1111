//! The live tracker: reports to histories on the model's time grid, and every reason an aircraft
//! is not predicted.

use ascent::data::{Icao, Report};
use ascent::live::tracker::{Tracker, TrackerOptions};
use ascent::{geo::Projection, Config, Scene};

/// A report of aircraft `icao` at `t` flying east from the origin at `v` deg/s of longitude.
fn east(icao: u32, t: f64, v: f64) -> Report {
    let s = Scene::kbtp();
    Report {
        icao: Some(Icao(icao)),
        time_s: t,
        position: Some((s.origin_lat_deg + 0.01, s.origin_lon_deg + v * (t - 1000.0))),
        alt_ft: Some(3000.0),
        callsign: Some("N1".into()),
        on_ground: Some(false),
        velocity: None,
    }
}

fn tracker() -> Tracker {
    Tracker::new(
        &Scene::kbtp(),
        &Config::default(),
        TrackerOptions::default(),
    )
    .unwrap()
}

#[test]
fn histories_are_resampled_onto_the_model_grid_ending_now() {
    // Reports every 0.7 s with jitter, none on a whole second; and 200 a second (the tracker
    // keeps a few of them a second: the same history).
    for step in [0.7, 0.005] {
        history_on_the_grid(step);
    }
}

fn history_on_the_grid(step: f64) {
    let mut t = tracker();
    let mut time = 1000.13;
    while time < 1015.0 {
        t.ingest(&east(0xabc123, time, 1e-4));
        time += step + 0.07 * step * (time * 7.0).sin();
    }
    let now = 1014.5;
    let (ready, not) = t.histories(now);
    assert!(not.is_empty(), "{not:?}");
    assert_eq!(ready.len(), 1);
    let h = &ready[0].history.points;
    assert_eq!(h.len(), 11);
    let p = Projection::new(&Scene::kbtp());
    let s = Scene::kbtp();
    for (i, got) in h.iter().enumerate() {
        let at = now - (10 - i) as f64;
        let want = p.to_scene(
            s.origin_lat_deg + 0.01,
            s.origin_lon_deg + 1e-4 * (at - 1000.0),
            3000.0,
        );
        for c in 0..3 {
            // Linear in longitude is linear in x to well under a metre over 1 km.
            assert!(
                (got[c] as f64 - want[c]).abs() < 1e-3,
                "point {i}: {got:?} vs {want:?}"
            );
        }
    }
    assert_eq!(ready[0].callsign.as_deref(), Some("N1"));
    assert_eq!(ready[0].icao.to_string(), "abc123");
}

#[test]
fn every_aircraft_not_predicted_has_its_reason() {
    let mut t = tracker();
    for k in 0..20 {
        let time = 1000.0 + k as f64;
        t.ingest(&east(1, time, 1e-4)); // fine
        if k < 5 {
            t.ingest(&east(2, time, 1e-4)); // silent after 1004: stale
        }
        if k >= 15 {
            t.ingest(&east(3, time, 1e-4)); // too short
        }
        if k != 10 {
            t.ingest(&Report {
                on_ground: Some(true),
                ..east(4, time, 0.0)
            }); // ground
        }
        if !(8..=18).contains(&k) {
            t.ingest(&east(5, time, 1e-4)); // gap of 11 s: restarted, too short
        }
        t.ingest(&Report {
            position: Some((50.0, 10.0)),
            ..east(6, time, 0.0)
        }); // far away
    }
    let (ready, not) = t.histories(1019.0);
    assert_eq!(ready.iter().map(|r| r.icao.0).collect::<Vec<_>>(), [1]);
    let why = |id: &str| {
        not.iter()
            .find(|n| n.id == id)
            .map(|n| n.reason.clone())
            .unwrap_or_default()
    };
    assert!(why("000002").contains("s old"), "{not:?}");
    assert!(why("000003").contains("too short"), "{not:?}");
    assert!(why("000004").contains("ground"), "{not:?}");
    assert!(why("000005").contains("too short"), "{not:?}");
    assert!(
        !not.iter().any(|n| n.id == "000006"),
        "an aircraft never inside the radius holds no slot and is not listed: {not:?}"
    );
    assert_eq!(t.counts.track_restarts, 1);
    assert_eq!(t.counts.out_of_radius, 20);
    assert_eq!(t.counts.on_ground, 19);
    // Silent aircraft are dropped.
    t.expire(1000.0 + 4.0 + 60.5);
    assert_eq!(t.len(), 4, "aircraft 2 dropped");
    assert_eq!(t.counts.dropped, 1);
}

#[test]
fn old_reports_altitude_and_capacity() {
    let opts = TrackerOptions {
        max_tracked: 2,
        ..TrackerOptions::default()
    };
    let mut t = Tracker::new(&Scene::kbtp(), &Config::default(), opts).unwrap();
    t.ingest(&east(1, 1000.0, 1e-4));
    t.ingest(&east(1, 999.0, 1e-4));
    assert_eq!(t.counts.out_of_order, 1);
    t.ingest(&Report {
        alt_ft: None,
        ..east(2, 1000.0, 1e-4)
    });
    assert_eq!(t.counts.without_altitude, 1, "no altitude heard yet");
    t.ingest(&Report {
        position: None,
        ..east(2, 1001.0, 1e-4)
    });
    t.ingest(&Report {
        alt_ft: None,
        ..east(2, 1002.0, 1e-4)
    });
    assert_eq!(
        t.counts.without_altitude, 1,
        "the altitude heard a second ago is used"
    );
    t.ingest(&east(3, 1000.0, 1e-4));
    assert_eq!((t.len(), t.counts.over_capacity), (2, 1));
    t.ingest(&Report {
        icao: None,
        ..east(3, 1000.0, 1e-4)
    });
    assert_eq!(t.counts.without_address, 1);
    for bad in [
        TrackerOptions {
            radius_km: f64::NAN,
            ..TrackerOptions::default()
        },
        TrackerOptions {
            max_tracked: 0,
            ..TrackerOptions::default()
        },
        TrackerOptions {
            max_gap_s: 1e9,
            ..TrackerOptions::default()
        },
    ] {
        assert!(Tracker::new(&Scene::kbtp(), &Config::default(), bad).is_err());
    }
}

#[test]
fn a_track_dated_after_the_update_says_so_instead_of_contradicting_itself() {
    // A receiver 20 s fast (inside the clock policy's 30 s): 13 s of reports, of which only 1 s
    // lies before the update time. It used to read "13.0 s tracked, needs 10 s".
    let mut t = tracker();
    for k in 0..=13 {
        t.ingest(&east(7, 1019.0 + k as f64, 1e-4));
    }
    let (ready, not) = t.histories(1020.0);
    assert!(ready.is_empty());
    let why = &not[0].reason;
    assert!(
        why.contains("1.0 s tracked up to the update time, needs 10 s")
            && why.contains("12.0 s after the update time"),
        "{why}"
    );
    // On time, the message gives the span tracked and nothing about the clock.
    let mut t = tracker();
    for k in 0..4 {
        t.ingest(&east(8, 1016.0 + k as f64, 1e-4));
    }
    let (_, not) = t.histories(1019.0);
    assert_eq!(
        not[0].reason,
        "history too short: 3.0 s tracked up to the update time, needs 10 s"
    );
}

#[test]
fn addresses_heard_outside_the_radius_or_without_a_position_take_no_slot() {
    // A tracker of 3 slots; 10,000 spoofed addresses, far away or with a callsign only, then
    // three real aircraft: all three are tracked (they used to be "over capacity").
    let opts = TrackerOptions {
        max_tracked: 3,
        ..TrackerOptions::default()
    };
    let mut t = Tracker::new(&Scene::kbtp(), &Config::default(), opts).unwrap();
    for k in 0..10_000u32 {
        let far = Report {
            position: Some((50.0, 10.0)),
            ..east(0x100000 + k, 1000.0 + k as f64 * 1e-3, 0.0)
        };
        let name_only = Report {
            position: None,
            ..east(0x200000 + k, 1000.0 + k as f64 * 1e-3, 0.0)
        };
        t.ingest(&far);
        t.ingest(&name_only);
    }
    assert_eq!(t.len(), 0);
    assert_eq!(t.counts.out_of_radius, 10_000);
    assert!(t.counts.not_remembered > 0, "the side table is bounded too");
    // A callsign heard before the first position is kept (the side table remembers it).
    t.ingest(&Report {
        position: None,
        callsign: Some("N42".into()),
        ..east(3, 1010.5, 1e-4)
    });
    for k in 0..12 {
        for id in 1..=3 {
            t.ingest(&Report {
                callsign: None,
                ..east(id, 1011.0 + k as f64, 1e-4)
            });
        }
    }
    assert_eq!((t.len(), t.counts.over_capacity), (3, 0));
    let (ready, _) = t.histories(1022.0);
    assert_eq!(ready.len(), 3);
    assert_eq!(ready[2].callsign.as_deref(), Some("N42"));
    // An aircraft that leaves the radius gives its slot back.
    t.ingest(&Report {
        position: Some((50.0, 10.0)),
        ..east(1, 1023.0, 0.0)
    });
    assert_eq!(t.len(), 2);
    t.ingest(&east(4, 1023.5, 1e-4));
    assert_eq!((t.len(), t.counts.over_capacity), (3, 0));
}

/// Histories and the reasons for the others come out in address order, whatever order the
/// reports arrived in (the tracks are hashed, not sorted).
#[test]
fn histories_are_in_address_order_whatever_the_arrival_order() {
    // 7919 is odd, so k -> 7919·k mod 2^24 is a bijection: 3,000 distinct, scrambled addresses.
    let ids: Vec<u32> = (0..3000u32)
        .map(|k| k.wrapping_mul(7919) & 0xff_ffff)
        .collect();
    let run = |order: &[u32]| {
        let mut t = tracker();
        for k in 0..12 {
            for &id in order {
                if id % 7 == 0 && k < 8 {
                    continue; // heard too briefly for a history
                }
                let mut r = east(id, 1000.0 + k as f64, 1e-4);
                if id % 5 == 0 {
                    r.on_ground = Some(true);
                }
                t.ingest(&r);
            }
        }
        t.histories(1011.0)
    };
    let (ready, not) = run(&ids);
    assert!(
        ready.len() > 2000 && not.len() > 500,
        "{} {}",
        ready.len(),
        not.len()
    );
    assert!(ready.windows(2).all(|w| w[0].icao < w[1].icao));
    assert!(not.windows(2).all(|w| w[0].id < w[1].id));
    let reversed: Vec<u32> = ids.iter().rev().copied().collect();
    assert_eq!(run(&reversed), (ready, not));
}

#[test]
fn a_full_tracker_gives_up_a_track_silent_past_the_gap_for_an_aircraft_reporting_now() {
    // Three addresses that reported once (a spoofer's, one line every 30 s each) fill the
    // tracker; an aircraft reporting now takes the slot of the oldest once it is over
    // `max_gap_s` (10 s) silent, never one heard within it.
    let mut t = Tracker::new(
        &Scene::kbtp(),
        &Config::default(),
        TrackerOptions {
            max_tracked: 3,
            ..TrackerOptions::default()
        },
    )
    .unwrap();
    t.ingest(&east(1, 1000.0, 1e-4));
    t.ingest(&east(2, 1002.0, 1e-4));
    t.ingest(&east(3, 1008.0, 1e-4));
    t.expire(1009.0);
    t.ingest(&east(4, 1009.0, 1e-4)); // all heard within 10 s: full
    assert_eq!(
        (t.len(), t.counts.over_capacity, t.counts.evicted),
        (3, 1, 0)
    );
    t.expire(1015.0);
    t.ingest(&east(4, 1015.0, 1e-4)); // 1 and 2 silent for 15 and 13 s: 1 goes
    t.ingest(&east(5, 1015.0, 1e-4)); // then 2
    t.ingest(&east(6, 1015.0, 1e-4)); // 3 heard 7 s ago stays
    assert!(t.is_tracked(Icao(4)) && t.is_tracked(Icao(5)) && t.is_tracked(Icao(3)));
    assert!(!t.is_tracked(Icao(1)) && !t.is_tracked(Icao(2)) && !t.is_tracked(Icao(6)));
    assert_eq!((t.counts.evicted, t.counts.over_capacity), (2, 2));
}

#[test]
fn one_position_far_off_the_track_is_set_aside_and_two_that_agree_restart_it() {
    // A bad decode 3 km north at 1010 s: set aside (counted), the aircraft still forecast from
    // its true line. Then the aircraft "jumps" for good (two reports that agree with each other,
    // 3 km north): the track starts again from them.
    let mut t = tracker();
    let north = |r: Report| Report {
        position: r.position.map(|(la, lo)| (la + 0.027, lo)),
        ..r
    };
    for k in 0..20 {
        let time = 1000.0 + f64::from(k);
        let r = east(0xabc123, time, 1e-4);
        t.ingest(&if k == 10 { north(r) } else { r });
    }
    assert_eq!(t.counts.implausible_jumps, 1);
    let (ready, not) = t.histories(1019.0);
    assert!(not.is_empty(), "{not:?}");
    let p = Projection::new(&Scene::kbtp());
    let s = Scene::kbtp();
    for (i, got) in ready[0].history.points.iter().enumerate() {
        let at = 1019.0 - (10 - i) as f64;
        let want = p.to_scene(
            s.origin_lat_deg + 0.01,
            s.origin_lon_deg + 1e-4 * (at - 1000.0),
            3000.0,
        );
        assert!(
            (f64::from(got[1]) - want[1]).abs() < 1e-3,
            "point {i}: {got:?} vs {want:?}"
        );
    }
    let restarts = t.counts.track_restarts;
    t.ingest(&north(east(0xabc123, 1020.0, 1e-4)));
    t.ingest(&north(east(0xabc123, 1021.0, 1e-4)));
    assert_eq!(
        (t.counts.implausible_jumps, t.counts.track_restarts),
        (2, restarts + 1)
    );
}
