//! One way in for either protocol: [`connect`] takes a parsed controller address
//! ([`RobotUrl`]: `hses://`, `es://` or a bare host) and the clients' settings, and returns the
//! connected client as a [`Connection`], which is a [`Robot`] for what both protocols do and the
//! HSES [`Client`] for what only HSES has.

use crate::es::client::{EsClient, EsConfig};
use crate::hses::client::{Client, ClientConfig};
use crate::robot::{Robot, RobotError};
use crate::url::{Protocol, RobotUrl};

/// The clients' settings: each protocol's own, and the HSES file-control port (the address names
/// only the robot-control port).
#[derive(Debug, Clone, Copy)]
pub struct ConnectOptions {
    /// The HSES client's settings.
    pub hses: ClientConfig,
    /// The HSES file-control port.
    pub file_port: u16,
    /// The Ethernet Server client's settings.
    pub es: EsConfig,
}

impl Default for ConnectOptions {
    fn default() -> Self {
        ConnectOptions {
            hses: ClientConfig::default(),
            file_port: crate::hses::client::FILE_PORT,
            es: EsConfig::default(),
        }
    }
}

/// A connected controller, over the protocol its address named.
#[derive(Debug)]
pub enum Connection {
    /// High-Speed Ethernet Server (UDP).
    Hses(Client),
    /// The NX100's Ethernet Server (TCP).
    Es(EsClient),
}

impl Connection {
    /// The controller, for what both protocols do.
    pub fn robot(&mut self) -> &mut dyn Robot {
        match self {
            Connection::Hses(c) => c,
            Connection::Es(c) => c,
        }
    }

    /// The protocol.
    pub fn protocol(&self) -> Protocol {
        match self {
            Connection::Hses(_) => Protocol::Hses,
            Connection::Es(_) => Protocol::EthernetServer,
        }
    }

    /// The HSES client for `operation`, which only HSES has; over the Ethernet Server
    /// [`RobotError::Unsupported`] naming it.
    pub fn hses(&mut self, operation: &'static str) -> Result<&mut Client, RobotError> {
        match self {
            Connection::Hses(c) => Ok(c),
            Connection::Es(_) => Err(RobotError::Unsupported {
                operation,
                protocol: Protocol::EthernetServer,
            }),
        }
    }

    /// The controller as a boxed [`Robot`].
    pub fn into_robot(self) -> Box<dyn Robot> {
        match self {
            Connection::Hses(c) => Box::new(c),
            Connection::Es(c) => Box::new(c),
        }
    }

    /// The HSES client for `operation`, which only HSES has ([`Connection::hses`]).
    pub fn into_hses(self, operation: &'static str) -> Result<Client, RobotError> {
        match self {
            Connection::Hses(c) => Ok(c),
            Connection::Es(_) => Err(RobotError::Unsupported {
                operation,
                protocol: Protocol::EthernetServer,
            }),
        }
    }
}

/// Connects to the controller at `url` over the protocol it names, its port or the protocol's
/// default ([`RobotUrl::port_or_default`]).
pub fn connect(url: &RobotUrl, options: &ConnectOptions) -> Result<Connection, RobotError> {
    let port = url.port_or_default();
    Ok(match url.protocol {
        Protocol::Hses => Connection::Hses(Client::connect_ports(
            &url.host,
            port,
            options.file_port,
            options.hses,
        )?),
        Protocol::EthernetServer => Connection::Es(EsClient::new(&url.host, port, options.es)?),
    })
}
