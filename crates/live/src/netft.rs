//! ATI Net F/T "RDT" UDP streaming (docs/netft-rdt.md): the 8-byte request, the 36-byte
//! big-endian record, and a blocking driver. Counts-per-force/torque are configuration, never
//! assumed.

use std::io;
use std::net::{SocketAddr, ToSocketAddrs, UdpSocket};
use std::time::Duration;

/// The sensor's port.
pub const RDT_PORT: u16 = 49152;
/// Request header word.
pub const HEADER: u16 = 0x1234;
/// Record size.
pub const RECORD_LEN: usize = 36;

/// RDT commands.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Command {
    /// 0x0000 stop streaming.
    Stop = 0x0000,
    /// 0x0002 start real-time streaming (one record per datagram).
    StartRealtime = 0x0002,
    /// 0x0042 set the software bias (tare).
    SetBias = 0x0042,
}

/// Encodes a request (8 bytes, big-endian).
pub fn request(cmd: Command, sample_count: u32) -> [u8; 8] {
    let mut b = [0u8; 8];
    b[0..2].copy_from_slice(&HEADER.to_be_bytes());
    b[2..4].copy_from_slice(&(cmd as u16).to_be_bytes());
    b[4..8].copy_from_slice(&sample_count.to_be_bytes());
    b
}

/// Decodes a request: (command word, sample count); `None` unless 8 bytes with the header.
pub fn decode_request(b: &[u8]) -> Option<(u16, u32)> {
    if b.len() != 8 || u16::from_be_bytes([b[0], b[1]]) != HEADER {
        return None;
    }
    Some((
        u16::from_be_bytes([b[2], b[3]]),
        u32::from_be_bytes([b[4], b[5], b[6], b[7]]),
    ))
}

/// One record as sent.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Record {
    /// RDT sequence (+1 per record sent).
    pub rdt_sequence: u32,
    /// The sensor's internal sample counter.
    pub ft_sequence: u32,
    /// Status word (0 = healthy).
    pub status: u32,
    /// Fx Fy Fz Tx Ty Tz in counts.
    pub counts: [i32; 6],
}

impl Record {
    /// Decodes exactly 36 bytes.
    pub fn decode(b: &[u8]) -> Option<Record> {
        if b.len() != RECORD_LEN {
            return None;
        }
        let w = |i: usize| u32::from_be_bytes([b[4 * i], b[4 * i + 1], b[4 * i + 2], b[4 * i + 3]]);
        Some(Record {
            rdt_sequence: w(0),
            ft_sequence: w(1),
            status: w(2),
            counts: std::array::from_fn(|k| w(3 + k) as i32),
        })
    }
    /// Encodes it.
    pub fn encode(&self) -> [u8; RECORD_LEN] {
        let mut b = [0u8; RECORD_LEN];
        let words = [self.rdt_sequence, self.ft_sequence, self.status]
            .into_iter()
            .chain(self.counts.iter().map(|c| *c as u32));
        for (i, w) in words.enumerate() {
            b[4 * i..4 * i + 4].copy_from_slice(&w.to_be_bytes());
        }
        b
    }
    /// The wrench in N and N·m.
    pub fn wrench(&self, counts_per_force: f64, counts_per_torque: f64) -> [f64; 6] {
        std::array::from_fn(|i| {
            self.counts[i] as f64
                / if i < 3 {
                    counts_per_force
                } else {
                    counts_per_torque
                }
        })
    }
}

/// Driver errors.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum NetFtError {
    /// Socket error.
    #[error("Net F/T {addr}: {what}: {source}")]
    Io {
        /// Sensor address.
        addr: String,
        /// What was being done.
        what: &'static str,
        /// OS error.
        #[source]
        source: io::Error,
    },
    /// Bad configuration.
    #[error("Net F/T: {0}")]
    Config(String),
}

/// A blocking RDT client.
#[derive(Debug)]
pub struct NetFt {
    sock: UdpSocket,
    addr: SocketAddr,
    counts_per_force: f64,
    counts_per_torque: f64,
    /// Datagrams of the wrong size or from another address.
    pub malformed: u64,
}

impl NetFt {
    /// Parses `netft://HOST[:PORT]` (or `HOST[:PORT]`).
    pub fn parse_url(url: &str) -> Result<SocketAddr, NetFtError> {
        let hostport = url.strip_prefix("netft://").unwrap_or(url);
        let with_port = if hostport
            .rsplit_once(':')
            .is_some_and(|(_, p)| p.parse::<u16>().is_ok())
        {
            hostport.to_string()
        } else {
            format!("{hostport}:{RDT_PORT}")
        };
        with_port
            .to_socket_addrs()
            .map_err(|e| NetFtError::Config(format!("`{url}`: {e}")))?
            .next()
            .ok_or_else(|| NetFtError::Config(format!("`{url}`: no address")))
    }

    /// A client for the sensor at `addr` with its calibration's counts per N and per N·m.
    pub fn new(
        addr: SocketAddr,
        counts_per_force: f64,
        counts_per_torque: f64,
    ) -> Result<NetFt, NetFtError> {
        if !(counts_per_force > 0.0 && counts_per_torque > 0.0) {
            return Err(NetFtError::Config(format!(
                "counts per force {counts_per_force} / per torque {counts_per_torque}: expected > 0"
            )));
        }
        let io = |what| {
            let addr = addr.to_string();
            move |source| NetFtError::Io { addr, what, source }
        };
        let local: SocketAddr = if addr.is_ipv4() {
            "0.0.0.0:0".parse().expect("literal")
        } else {
            "[::]:0".parse().expect("literal")
        };
        let sock = UdpSocket::bind(local).map_err(io("binding"))?;
        Ok(NetFt {
            sock,
            addr,
            counts_per_force,
            counts_per_torque,
            malformed: 0,
        })
    }

    fn send(&self, cmd: Command, count: u32) -> Result<(), NetFtError> {
        self.sock
            .send_to(&request(cmd, count), self.addr)
            .map_err(|source| NetFtError::Io {
                addr: self.addr.to_string(),
                what: "sending a request",
                source,
            })?;
        Ok(())
    }

    /// Starts real-time streaming (0 = until stopped).
    pub fn start(&self) -> Result<(), NetFtError> {
        self.send(Command::StartRealtime, 0)
    }

    /// Stops streaming.
    pub fn stop(&self) -> Result<(), NetFtError> {
        self.send(Command::Stop, 0)
    }

    /// Sets the sensor's software bias (tare).
    pub fn set_bias(&self) -> Result<(), NetFtError> {
        self.send(Command::SetBias, 0)
    }

    /// The next record and its wrench, or `None` after `timeout`.
    pub fn recv(&mut self, timeout: Duration) -> Result<Option<(Record, [f64; 6])>, NetFtError> {
        let deadline = std::time::Instant::now() + timeout;
        let mut buf = [0u8; 64];
        loop {
            let left = deadline.saturating_duration_since(std::time::Instant::now());
            if left.is_zero() {
                return Ok(None);
            }
            self.sock
                .set_read_timeout(Some(left))
                .map_err(|source| NetFtError::Io {
                    addr: self.addr.to_string(),
                    what: "setting the timeout",
                    source,
                })?;
            match self.sock.recv_from(&mut buf) {
                Ok((n, from)) => {
                    let Some(r) = (from == self.addr)
                        .then(|| Record::decode(&buf[..n]))
                        .flatten()
                    else {
                        self.malformed += 1;
                        continue;
                    };
                    return Ok(Some((
                        r,
                        r.wrench(self.counts_per_force, self.counts_per_torque),
                    )));
                }
                Err(e)
                    if matches!(
                        e.kind(),
                        io::ErrorKind::WouldBlock | io::ErrorKind::TimedOut
                    ) =>
                {
                    return Ok(None)
                }
                Err(e) if e.kind() == io::ErrorKind::ConnectionRefused => continue,
                Err(source) => {
                    return Err(NetFtError::Io {
                        addr: self.addr.to_string(),
                        what: "receiving",
                        source,
                    })
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn records_round_trip_big_endian() {
        let r = Record {
            rdt_sequence: 7,
            ft_sequence: 70,
            status: 0,
            counts: [1_000_000, -2_000_000, 3, -4, 5, -6],
        };
        let b = r.encode();
        assert_eq!(&b[0..4], &[0, 0, 0, 7]);
        assert_eq!(Record::decode(&b), Some(r));
        assert_eq!(r.wrench(1e6, 1e6)[..2], [1.0, -2.0]);
        assert_eq!(Record::decode(&b[..35]), None);
        assert_eq!(
            request(Command::StartRealtime, 0),
            [0x12, 0x34, 0, 2, 0, 0, 0, 0]
        );
        assert_eq!(decode_request(&request(Command::Stop, 5)), Some((0, 5)));
    }
}
