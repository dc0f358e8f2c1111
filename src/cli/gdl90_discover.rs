//! `watch --gdl90-discover`: GDL90 to every EFB that announces itself the way ForeFlight does, a
//! UDP broadcast on port 63093 of `{"App":"ForeFlight","GDL90":{"port":4000}}` every few seconds;
//! the traffic goes to the announcing address on the port it names, until it falls silent.

use std::net::{SocketAddr, UdpSocket};

use anyhow::Context;

/// At most this many EFBs found at once; later ones are counted, not served.
pub const MAX_DISCOVERED: usize = 16;
/// An EFB not heard for this long is forgotten, s (ForeFlight announces every 5 s).
pub const FORGET_AFTER_S: f64 = 30.0;
/// Announcements read per update at most (the rest wait in the socket, or are lost with it).
pub const MAX_READ_PER_UPDATE: usize = 256;
/// The longest announcement read, bytes (ForeFlight's is under 100).
pub const MAX_ANNOUNCEMENT_BYTES: usize = 1024;

/// What discovery has done (the status block of every update).
#[derive(Clone, Debug, Default, serde::Serialize)]
pub struct DiscoveryStats {
    pub announcements: u64,
    /// Not JSON, no `GDL90.port`, a port of 0, or too long.
    pub malformed: u64,
    /// Announcements from a new EFB while [`MAX_DISCOVERED`] were served.
    pub refused: u64,
    /// The EFBs served now.
    pub destinations: Vec<String>,
}

/// The listening socket and the EFBs found.
pub struct Discovery {
    socket: UdpSocket,
    found: Vec<(SocketAddr, web_time::Instant)>,
    pub stats: DiscoveryStats,
}

/// The port an announcement names, if it is one.
pub fn announced_port(datagram: &[u8]) -> Option<u16> {
    if datagram.len() > MAX_ANNOUNCEMENT_BYTES {
        return None;
    }
    let v: serde_json::Value = serde_json::from_slice(datagram).ok()?;
    let port = v.get("GDL90")?.get("port")?.as_u64()?;
    u16::try_from(port).ok().filter(|p| *p != 0)
}

impl Discovery {
    /// Listens on `addr` (0.0.0.0:63093 unless told otherwise).
    pub fn new(addr: &str) -> anyhow::Result<Discovery> {
        ascent::live::feed::check_address(addr)
            .map_err(|e| anyhow::anyhow!("--gdl90-discover {e}"))?;
        let socket = UdpSocket::bind(addr).with_context(|| format!("--gdl90-discover {addr}"))?;
        socket.set_nonblocking(true)?;
        Ok(Discovery {
            socket,
            found: Vec::new(),
            stats: DiscoveryStats::default(),
        })
    }

    /// Reads the announcements waiting and forgets the EFBs fallen silent; returns where to send.
    pub fn poll(&mut self) -> &[(SocketAddr, web_time::Instant)] {
        let now = web_time::Instant::now();
        let mut buf = [0u8; MAX_ANNOUNCEMENT_BYTES + 1];
        for _ in 0..MAX_READ_PER_UPDATE {
            let Ok((n, from)) = self.socket.recv_from(&mut buf) else {
                break;
            };
            self.stats.announcements += 1;
            let Some(port) = announced_port(&buf[..n]) else {
                self.stats.malformed += 1;
                continue;
            };
            let dest = SocketAddr::new(from.ip(), port);
            if let Some(f) = self.found.iter_mut().find(|f| f.0 == dest) {
                f.1 = now;
            } else if self.found.len() < MAX_DISCOVERED {
                self.found.push((dest, now));
            } else {
                self.stats.refused += 1;
            }
        }
        self.found
            .retain(|f| now.duration_since(f.1).as_secs_f64() < FORGET_AFTER_S);
        self.stats.destinations = self.found.iter().map(|f| f.0.to_string()).collect();
        &self.found
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn foreflight_announcements_name_their_port_and_others_do_not() {
        assert_eq!(
            announced_port(br#"{"App":"ForeFlight","GDL90":{"port":4000}}"#),
            Some(4000)
        );
        assert_eq!(announced_port(br#"{"GDL90":{"port":0}}"#), None);
        assert_eq!(announced_port(br#"{"GDL90":{"port":70000}}"#), None);
        assert_eq!(announced_port(br#"{"App":"ForeFlight"}"#), None);
        assert_eq!(announced_port(b"\x7e\x00garbage"), None);
        let long = format!(r#"{{"GDL90":{{"port":4000}},"x":"{}"}}"#, "a".repeat(2000));
        assert_eq!(announced_port(long.as_bytes()), None);
    }
}
