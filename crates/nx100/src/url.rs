//! A controller's address as the command line and configuration name it: `hses://HOST[:PORT]`
//! (the High-Speed Ethernet Server, UDP), `es://HOST[:PORT]` (the NX100's Ethernet Server, TCP),
//! or a bare `HOST[:PORT]` (HSES). Parsed once, here; socket-free.

use std::fmt;
use std::str::FromStr;

/// The HSES robot-control port (docs/hses.md §1).
pub const HSES_PORT: u16 = 10040;
/// The Ethernet Server port of `cellctl emulate` (a controller uses 80, which needs privileges on
/// a PC).
pub const ES_EMULATOR_PORT: u16 = 10080;

/// Which protocol a controller address (and a `Robot`) speaks.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Protocol {
    /// High-Speed Ethernet Server (UDP 10040/10041), DX100 and later.
    Hses,
    /// The NX100's Ethernet Server (TCP 80).
    EthernetServer,
}

impl fmt::Display for Protocol {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Protocol::Hses => "HSES",
            Protocol::EthernetServer => "the Ethernet Server",
        })
    }
}

/// A parsed controller address.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct RobotUrl {
    /// The protocol.
    pub protocol: Protocol,
    /// Host name or IP address.
    pub host: String,
    /// The port, if the address gave one.
    pub port: Option<u16>,
}

/// Why an address was refused: the address, and what was wrong.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct UrlError {
    /// The address as given.
    pub url: String,
    /// What is wrong with it.
    pub why: String,
}

impl fmt::Display for UrlError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{}: {}; expected hses://HOST[:PORT], es://HOST[:PORT] or HOST[:PORT]",
            self.url, self.why
        )
    }
}

impl std::error::Error for UrlError {}

impl RobotUrl {
    /// Parses `hses://H[:P]`, `es://H[:P]` or `H[:P]`.
    pub fn parse(url: &str) -> Result<RobotUrl, UrlError> {
        let err = |why: String| UrlError {
            url: url.to_string(),
            why,
        };
        let (protocol, rest) = match url.split_once("://") {
            Some(("es", r)) => (Protocol::EthernetServer, r),
            Some(("hses", r)) => (Protocol::Hses, r),
            Some((other, _)) => return Err(err(format!("unknown scheme `{other}`"))),
            None => (Protocol::Hses, url),
        };
        let (host, port) = match rest.rsplit_once(':') {
            Some((h, p)) if !h.is_empty() => {
                let p: u16 = p
                    .parse()
                    .map_err(|_| err(format!("port `{p}` is not a number 0-65535")))?;
                (h, Some(p))
            }
            _ => (rest, None),
        };
        if host.is_empty() {
            return Err(err("no host".into()));
        }
        Ok(RobotUrl {
            protocol,
            host: host.to_string(),
            port,
        })
    }

    /// The port, or the protocol's default: [`HSES_PORT`] or [`ES_EMULATOR_PORT`].
    pub fn port_or_default(&self) -> u16 {
        self.port.unwrap_or(match self.protocol {
            Protocol::Hses => HSES_PORT,
            Protocol::EthernetServer => ES_EMULATOR_PORT,
        })
    }
}

impl FromStr for RobotUrl {
    type Err = UrlError;
    fn from_str(s: &str) -> Result<RobotUrl, UrlError> {
        RobotUrl::parse(s)
    }
}

impl fmt::Display for RobotUrl {
    /// The canonical form, which parses back to the same address.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let scheme = match self.protocol {
            Protocol::Hses => "hses",
            Protocol::EthernetServer => "es",
        };
        match self.port {
            Some(p) => write!(f, "{scheme}://{}:{p}", self.host),
            None => write!(f, "{scheme}://{}", self.host),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_three_forms_parse_and_print_back() {
        let u = RobotUrl::parse("192.168.1.31").unwrap();
        assert_eq!(
            (u.protocol, u.host.as_str(), u.port),
            (Protocol::Hses, "192.168.1.31", None)
        );
        assert_eq!(u.port_or_default(), 10040);
        let u = RobotUrl::parse("es://nx100:80").unwrap();
        assert_eq!(
            (u.protocol, u.port_or_default()),
            (Protocol::EthernetServer, 80)
        );
        assert_eq!(RobotUrl::parse("es://h").unwrap().port_or_default(), 10080);
        for s in ["hses://127.0.0.1:10040", "es://nx100", "hses://h"] {
            let u = RobotUrl::parse(s).unwrap();
            assert_eq!(u.to_string(), s);
            assert_eq!(RobotUrl::parse(&u.to_string()).unwrap(), u);
        }
        assert_eq!(
            RobotUrl::parse("127.0.0.1:5").unwrap().to_string(),
            "hses://127.0.0.1:5"
        );
    }

    #[test]
    fn bad_addresses_are_refused_with_the_reason() {
        for (s, why) in [
            ("ftp://h", "unknown scheme `ftp`"),
            ("h:99999", "port `99999`"),
            ("h:x", "port `x`"),
            ("es://", "no host"),
            ("", "no host"),
        ] {
            let e = RobotUrl::parse(s).unwrap_err();
            assert!(e.to_string().contains(why), "{s}: {e}");
            assert!(e.to_string().starts_with(s), "{e}");
        }
    }
}
