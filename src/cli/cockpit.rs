//! The cockpit outputs of `watch` (docs/LIVE.md, "Cockpit outputs"): `--gdl90 HOST:PORT`, each
//! update's traffic as electronic flight bags take it, GDL90 over UDP; `--flarm-listen`, FLARM's
//! NMEA data port over TCP. With `--ownship HEX` the pilot's own aircraft gets the ownship
//! messages and is never sent as traffic, and the alerts are its pairs' active tiers; without it
//! (a ground station) every aircraft is GDL90 traffic with no alert bit, and FLARM is refused.

use std::collections::{HashMap, HashSet};
use std::net::{SocketAddr, ToSocketAddrs, UdpSocket};

use anyhow::Context;
use ascent::conflict::tier::{Tier, Tiers};
use ascent::output::flarm::AlarmLevel;
use ascent::output::gdl90::{self, Heartbeat};
use ascent::output::traffic::TrafficState;

/// Every cockpit output `watch` was asked for, and ownship.
pub struct Cockpit {
    ownship: Option<u32>,
    pub gdl90: Option<Gdl90Out>,
    pub flarm: Option<FlarmOut>,
}

impl Cockpit {
    /// Checks the flags and opens the outputs (the FLARM port listens from now on).
    pub fn new(
        ownship: Option<&str>,
        gdl90: &[String],
        discover: Option<&str>,
        flarm: Option<&str>,
    ) -> anyhow::Result<Cockpit> {
        let ownship = ownship.map(parse_ownship).transpose()?;
        let gdl90 = if gdl90.is_empty() && discover.is_none() {
            None
        } else {
            Some(Gdl90Out::new(gdl90, discover)?)
        };
        let flarm = match (flarm, ownship) {
            (Some(addr), Some(_)) => Some(FlarmOut::new(addr)?),
            (Some(_), None) => anyhow::bail!(
                "--flarm-listen needs --ownship HEX: FLARM's data port describes the traffic around one aircraft"
            ),
            (None, _) => None,
        };
        Ok(Cockpit {
            ownship,
            gdl90,
            flarm,
        })
    }

    /// Whether any cockpit output is on.
    pub fn is_on(&self) -> bool {
        self.gdl90.is_some() || self.flarm.is_some()
    }

    /// Sends one update at feed time `t_s`: `states` every aircraft forecast, `tiers` the
    /// session's alert tiers.
    pub fn send(&mut self, t_s: f64, states: &[TrafficState], tiers: &Tiers, x_bearing_deg: f64) {
        let own_id = self.ownship.map(|o| format!("{o:06x}"));
        // The tier of each aircraft's pair with ownship.
        let mut with_ownship: HashMap<u32, Tier> = HashMap::new();
        if let Some(o) = own_id.as_deref() {
            for (x, y, tier) in tiers.active() {
                let other = if x == o {
                    y
                } else if y == o {
                    x
                } else {
                    continue;
                };
                if let Ok(icao) = u32::from_str_radix(other, 16) {
                    let e = with_ownship.entry(icao).or_default();
                    *e = (*e).max(tier);
                }
            }
        }
        if let Some(g) = &mut self.gdl90 {
            let alerted: HashSet<u32> = with_ownship.keys().copied().collect();
            g.send(t_s, states, self.ownship, &alerted);
        }
        if let Some(f) = &mut self.flarm {
            let own = self
                .ownship
                .and_then(|o| states.iter().find(|s| s.icao == o));
            let others: Vec<_> = states
                .iter()
                .filter(|s| Some(s.icao) != self.ownship)
                .map(|s| {
                    let level = match with_ownship.get(&s.icao).copied().unwrap_or_default() {
                        Tier::None => AlarmLevel::None,
                        Tier::Advisory => AlarmLevel::Low,
                        Tier::Caution => AlarmLevel::Important,
                        Tier::Warning => AlarmLevel::Urgent,
                    };
                    (s, level)
                })
                .collect();
            f.send(t_s, own, &others, x_bearing_deg);
        }
    }
}

/// At most this many `--gdl90` destinations.
pub const MAX_DESTINATIONS: usize = 16;

/// What the GDL90 output has done (the status block of every update).
#[derive(Clone, Debug, Default, serde::Serialize)]
pub struct Gdl90Stats {
    pub datagrams: u64,
    pub send_errors: u64,
    pub last_error: Option<String>,
}

pub struct Gdl90Out {
    socket: UdpSocket,
    dests: Vec<SocketAddr>,
    pub discovery: Option<super::gdl90_discover::Discovery>,
    pub stats: Gdl90Stats,
}

/// `--ownship HEX`: a 24-bit ICAO address in hex.
pub fn parse_ownship(s: &str) -> anyhow::Result<u32> {
    u32::from_str_radix(s.trim(), 16)
        .ok()
        .filter(|v| s.trim().len() == 6 && *v < 1 << 24)
        .with_context(|| {
            format!("--ownship `{s}`: give the 24-bit ICAO address as 6 hex digits (a0beef)")
        })
}

impl Gdl90Out {
    /// Resolves every destination now (a bad one is a usage error, not a silent loss) and
    /// listens for EFBs' announcements on `discover`.
    pub fn new(addrs: &[String], discover: Option<&str>) -> anyhow::Result<Gdl90Out> {
        anyhow::ensure!(
            addrs.len() <= MAX_DESTINATIONS,
            "--gdl90 given {} times: at most {MAX_DESTINATIONS}",
            addrs.len()
        );
        let mut dests = Vec::new();
        for a in addrs {
            ascent::live::feed::check_address(a).map_err(|e| anyhow::anyhow!("--gdl90 {e}"))?;
            let d = a
                .to_socket_addrs()
                .with_context(|| format!("--gdl90 {a}"))?
                .next()
                .with_context(|| format!("--gdl90 {a}: no address"))?;
            dests.push(d);
        }
        let socket = UdpSocket::bind("0.0.0.0:0").context("--gdl90: a UDP socket")?;
        let _ = socket.set_broadcast(true);
        let discovery = discover
            .map(super::gdl90_discover::Discovery::new)
            .transpose()?;
        Ok(Gdl90Out {
            socket,
            dests,
            discovery,
            stats: Gdl90Stats::default(),
        })
    }

    /// Sends one update at feed time `t_s`: `states` every aircraft forecast, `ownship` its
    /// address, `alerted` the aircraft in an active alert with it.
    pub fn send(
        &mut self,
        t_s: f64,
        states: &[TrafficState],
        ownship: Option<u32>,
        alerted: &HashSet<u32>,
    ) {
        let own = ownship.and_then(|o| states.iter().find(|s| s.icao == o));
        let heartbeat = Heartbeat {
            gps_position_valid: own.is_some(),
            initialized: true,
            utc_ok: true,
            seconds_of_day: t_s.rem_euclid(86_400.0) as u32,
            ..Heartbeat::default()
        };
        let own_report = own.map(|s| s.gdl90_report(false));
        let traffic: Vec<gdl90::Report> = states
            .iter()
            .filter(|s| Some(s.icao) != ownship)
            .map(|s| s.gdl90_report(ownship.is_some() && alerted.contains(&s.icao)))
            .collect();
        // No GNSS height in SBS-1: the geometric altitude is the pressure altitude (docs/LIVE.md).
        let own_pair = own_report.as_ref().zip(own.map(|s| s.alt_ft));
        let mut dests = self.dests.clone();
        if let Some(d) = &mut self.discovery {
            dests.extend(
                d.poll()
                    .iter()
                    .map(|f| f.0)
                    .filter(|a| !self.dests.contains(a)),
            );
        }
        for d in gdl90::datagrams(&heartbeat, own_pair, &traffic) {
            for dest in &dests {
                match self.socket.send_to(&d, dest) {
                    Ok(_) => self.stats.datagrams += 1,
                    Err(e) => {
                        self.stats.send_errors += 1;
                        self.stats.last_error = Some(format!("{dest}: {e}"));
                    }
                }
            }
        }
    }
}

/// `--flarm-listen ADDR:PORT`: FLARM's NMEA data port over TCP, to every client connected
/// (XCSoar, LK8000, SkyDemon), each update: `$PFLAU` with the most urgent alarm, `$PFLAA` for
/// each aircraft within [`FLARM_RANGE_M`] of ownship, `$GPRMC` and `$GPGGA` for ownship. A
/// client that does not keep up (its socket buffer full) or fails is dropped, never waited for.
pub struct FlarmOut {
    listener: std::net::TcpListener,
    clients: Vec<std::net::TcpStream>,
    pub stats: FlarmStats,
}

/// At most this many FLARM clients at once; more are refused.
pub const MAX_FLARM_CLIENTS: usize = 16;
/// `$PFLAA` is sent for aircraft this close to ownship, m (FLARM's own range is a few km).
pub const FLARM_RANGE_M: f64 = 20_000.0;

/// What the FLARM port has done (the status block of every update).
#[derive(Clone, Debug, Default, serde::Serialize)]
pub struct FlarmStats {
    pub clients: usize,
    pub accepted: u64,
    pub dropped: u64,
    pub sentences: u64,
}

impl FlarmOut {
    pub fn new(addr: &str) -> anyhow::Result<FlarmOut> {
        ascent::live::feed::check_address(addr)
            .map_err(|e| anyhow::anyhow!("--flarm-listen {e}"))?;
        let listener =
            std::net::TcpListener::bind(addr).with_context(|| format!("--flarm-listen {addr}"))?;
        listener.set_nonblocking(true)?;
        Ok(FlarmOut {
            listener,
            clients: Vec::new(),
            stats: FlarmStats::default(),
        })
    }

    /// Accepts waiting clients, then sends one update: `own` ownship's state (nothing but
    /// `$PFLAU` without it), `others` the rest, each with its alarm level.
    pub fn send(
        &mut self,
        t_s: f64,
        own: Option<&TrafficState>,
        others: &[(&TrafficState, ascent::output::flarm::AlarmLevel)],
        x_bearing_deg: f64,
    ) {
        use ascent::output::flarm::{self, Alarm, AlarmLevel, Fix, Gps};
        while let Ok((c, _)) = self.listener.accept() {
            if self.clients.len() < MAX_FLARM_CLIENTS && c.set_nonblocking(true).is_ok() {
                self.clients.push(c);
                self.stats.accepted += 1;
            }
        }
        let mut text = String::new();
        let mut alarm: Option<Alarm> = None;
        let mut received = 0;
        if let Some(o) = own {
            for (s, level) in others {
                let tg = s.flarm_target(o, x_bearing_deg, *level);
                let distance = tg.north_m.hypot(tg.east_m);
                if distance > FLARM_RANGE_M {
                    continue;
                }
                received += 1;
                text += &flarm::pflaa(&tg);
                if *level > alarm.as_ref().map_or(AlarmLevel::None, |a| a.level) {
                    let bearing =
                        tg.east_m.atan2(tg.north_m).to_degrees() - o.track_deg.unwrap_or(0.0);
                    alarm = Some(Alarm {
                        level: *level,
                        bearing_deg: bearing,
                        vertical_m: tg.vertical_m,
                        distance_m: distance,
                        id: s.icao,
                    });
                }
            }
            let fix = Fix {
                time_s: t_s,
                lat_deg: o.lat_deg,
                lon_deg: o.lon_deg,
                alt_m: o.alt_ft * ascent::geo::FT_KM * 1000.0,
                ground_speed_kt: o.ground_speed_kt,
                track_deg: o.track_deg,
            };
            text = flarm::gprmc(&fix) + &flarm::gpgga(&fix) + &text;
        }
        let gps = if own.is_some() {
            Gps::Airborne
        } else {
            Gps::None
        };
        text += &flarm::pflau(received, gps, alarm.as_ref());
        let lines = text.matches('\n').count() as u64;
        let before = self.clients.len();
        self.clients.retain_mut(|c| {
            use std::io::Write;
            // All or nothing: a client that cannot take the whole update is dropped, so none
            // ever reads half a sentence.
            matches!(c.write(text.as_bytes()), Ok(n) if n == text.len())
        });
        self.stats.dropped += (before - self.clients.len()) as u64;
        self.stats.sentences += lines * self.clients.len() as u64;
        self.stats.clients = self.clients.len();
    }
}
