//! `watch --gdl90 HOST:PORT`: each update's traffic as electronic flight bags take it, GDL90
//! over UDP (docs/LIVE.md, "Cockpit outputs"). With `--ownship HEX` the pilot's own aircraft
//! gets the Ownship Report and is never sent as traffic, and the traffic-alert bit is set on the
//! aircraft whose pair with ownship has an active tier; without it (a ground station) every
//! aircraft is traffic and no alert bit is set.

use std::collections::HashSet;
use std::net::{SocketAddr, ToSocketAddrs, UdpSocket};

use anyhow::Context;
use ascent::output::gdl90::{self, Heartbeat};
use ascent::output::traffic::TrafficState;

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
    /// Resolves every destination now: a bad one is a usage error, not a silent loss.
    pub fn new(addrs: &[String]) -> anyhow::Result<Gdl90Out> {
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
        Ok(Gdl90Out {
            socket,
            dests,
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
        for d in gdl90::datagrams(&heartbeat, own_pair, &traffic) {
            for dest in &self.dests {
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
