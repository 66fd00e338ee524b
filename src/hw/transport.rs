//! Byte transports with read timeouts: RS232 (and pseudo-terminals) via the serialport crate,
//! and TCP with TCP_NODELAY. No protocol knowledge lives here.

use std::io::{ErrorKind, Read, Write};
use std::net::{TcpStream, ToSocketAddrs};
use std::time::Duration;
use thiserror::Error;

/// RS232 baud rate of both SDH2 controllers.
pub const BAUD_RATE: u32 = 115_200;

/// A transport failure.
#[derive(Debug, Error)]
pub enum TransportError {
    /// The endpoint could not be opened.
    #[error("cannot open {endpoint}: {detail}")]
    Open {
        /// Device path or address.
        endpoint: String,
        /// Why.
        detail: String,
    },
    /// The peer closed the connection.
    #[error("{endpoint} closed the connection")]
    Closed {
        /// Device path or address.
        endpoint: String,
    },
    /// Reading or writing failed.
    #[error("i/o error on {endpoint}: {source}")]
    Io {
        /// Device path or address.
        endpoint: String,
        /// The OS error.
        source: std::io::Error,
    },
}

/// A byte stream with timed reads. Implementations: [`TcpTransport`], [`SerialTransport`].
pub trait Transport: Send {
    /// Read whatever is available into `buf`, waiting at most `timeout` for the first byte.
    /// `Ok(0)` means the timeout passed with nothing received.
    fn read_timeout(&mut self, buf: &mut [u8], timeout: Duration) -> Result<usize, TransportError>;
    /// Write all bytes.
    fn write_all(&mut self, bytes: &[u8]) -> Result<(), TransportError>;
    /// Whether SDH binary frames carry a CRC on this link (RS232 and pty: yes; TCP: no).
    fn uses_crc(&self) -> bool;
    /// Device path or address, for messages.
    fn endpoint(&self) -> &str;
    /// Close and open the same endpoint again (after a disconnect).
    fn reopen(&mut self) -> Result<(), TransportError>;
}

fn io_err(endpoint: &str, source: std::io::Error) -> TransportError {
    TransportError::Io {
        endpoint: endpoint.to_string(),
        source,
    }
}

fn is_timeout(e: &std::io::Error) -> bool {
    matches!(
        e.kind(),
        ErrorKind::WouldBlock | ErrorKind::TimedOut | ErrorKind::Interrupted
    )
}

/// TCP client transport with TCP_NODELAY.
pub struct TcpTransport {
    endpoint: String,
    connect_timeout: Duration,
    stream: TcpStream,
}

impl TcpTransport {
    /// Connect to `host:port` within `connect_timeout`.
    pub fn connect(
        host: &str,
        port: u16,
        connect_timeout: Duration,
    ) -> Result<Self, TransportError> {
        let endpoint = format!("{host}:{port}");
        let stream = open_tcp(&endpoint, connect_timeout)?;
        Ok(TcpTransport {
            endpoint,
            connect_timeout,
            stream,
        })
    }

    /// Wrap an accepted stream (the emulator's side).
    pub fn from_stream(stream: TcpStream) -> Result<Self, TransportError> {
        let endpoint = stream
            .peer_addr()
            .map(|a| a.to_string())
            .unwrap_or_else(|_| "tcp peer".into());
        stream.set_nodelay(true).map_err(|e| io_err(&endpoint, e))?;
        Ok(TcpTransport {
            endpoint,
            connect_timeout: Duration::from_secs(1),
            stream,
        })
    }
}

fn open_tcp(endpoint: &str, timeout: Duration) -> Result<TcpStream, TransportError> {
    let open = |detail: String| TransportError::Open {
        endpoint: endpoint.to_string(),
        detail,
    };
    let addrs = endpoint
        .to_socket_addrs()
        .map_err(|e| open(e.to_string()))?;
    let mut last = String::from("no address");
    for addr in addrs {
        match TcpStream::connect_timeout(&addr, timeout) {
            Ok(s) => {
                s.set_nodelay(true).map_err(|e| open(e.to_string()))?;
                return Ok(s);
            }
            Err(e) => last = e.to_string(),
        }
    }
    Err(open(last))
}

impl Transport for TcpTransport {
    fn read_timeout(&mut self, buf: &mut [u8], timeout: Duration) -> Result<usize, TransportError> {
        let t = timeout.max(Duration::from_micros(100));
        self.stream
            .set_read_timeout(Some(t))
            .map_err(|e| io_err(&self.endpoint, e))?;
        match self.stream.read(buf) {
            Ok(0) if !buf.is_empty() => Err(TransportError::Closed {
                endpoint: self.endpoint.clone(),
            }),
            Ok(n) => Ok(n),
            Err(e) if is_timeout(&e) => Ok(0),
            Err(e) => Err(io_err(&self.endpoint, e)),
        }
    }

    fn write_all(&mut self, bytes: &[u8]) -> Result<(), TransportError> {
        self.stream
            .write_all(bytes)
            .map_err(|e| io_err(&self.endpoint, e))
    }

    fn uses_crc(&self) -> bool {
        false
    }

    fn endpoint(&self) -> &str {
        &self.endpoint
    }

    fn reopen(&mut self) -> Result<(), TransportError> {
        let _ = self.stream.shutdown(std::net::Shutdown::Both);
        self.stream = open_tcp(&self.endpoint, self.connect_timeout)?;
        Ok(())
    }
}

/// RS232 transport: 115200 8N1, raw, no flow control (a pty slave works the same way).
pub struct SerialTransport {
    endpoint: String,
    /// `None` only between closing and reopening.
    port: Option<Box<dyn serialport::SerialPort>>,
}

fn open_serial(path: &str) -> Result<Box<dyn serialport::SerialPort>, TransportError> {
    serialport::new(path, BAUD_RATE)
        .data_bits(serialport::DataBits::Eight)
        .parity(serialport::Parity::None)
        .stop_bits(serialport::StopBits::One)
        .flow_control(serialport::FlowControl::None)
        .timeout(Duration::from_millis(100))
        .open()
        .map_err(|e| TransportError::Open {
            endpoint: path.to_string(),
            detail: e.to_string(),
        })
}

impl SerialTransport {
    /// Open a serial device (or a pty slave) by path.
    pub fn open(path: &str) -> Result<Self, TransportError> {
        Ok(SerialTransport {
            endpoint: path.to_string(),
            port: Some(open_serial(path)?),
        })
    }

    /// Wrap an already open port (the emulator's pty master).
    pub fn from_port(endpoint: String, port: Box<dyn serialport::SerialPort>) -> Self {
        SerialTransport {
            endpoint,
            port: Some(port),
        }
    }
}

impl SerialTransport {
    fn port(&mut self) -> Result<&mut Box<dyn serialport::SerialPort>, TransportError> {
        self.port.as_mut().ok_or_else(|| TransportError::Closed {
            endpoint: self.endpoint.clone(),
        })
    }
}

impl Transport for SerialTransport {
    fn read_timeout(&mut self, buf: &mut [u8], timeout: Duration) -> Result<usize, TransportError> {
        let t = timeout.max(Duration::from_millis(1));
        let endpoint = self.endpoint.clone();
        let port = self.port()?;
        port.set_timeout(t).map_err(|e| TransportError::Io {
            endpoint: endpoint.clone(),
            source: std::io::Error::other(e.to_string()),
        })?;
        match port.read(buf) {
            Ok(n) => Ok(n),
            Err(e) if is_timeout(&e) => Ok(0),
            Err(e) => Err(io_err(&endpoint, e)),
        }
    }

    fn write_all(&mut self, bytes: &[u8]) -> Result<(), TransportError> {
        let endpoint = self.endpoint.clone();
        let port = self.port()?;
        port.write_all(bytes)
            .and_then(|_| port.flush())
            .map_err(|e| io_err(&endpoint, e))
    }

    fn uses_crc(&self) -> bool {
        true
    }

    fn endpoint(&self) -> &str {
        &self.endpoint
    }

    /// Closes the port first: the device is opened exclusively.
    fn reopen(&mut self) -> Result<(), TransportError> {
        self.port = None;
        self.port = Some(open_serial(&self.endpoint)?);
        Ok(())
    }
}

/// A pseudo-terminal pair: the master end for the emulator, the slave path for the driver.
#[cfg(unix)]
pub struct PtyPair {
    /// The emulator's end.
    pub master: SerialTransport,
    /// Path the driver opens (`--port`).
    pub slave_path: String,
    /// The slave, held open so the master never sees a hang-up while the driver reconnects.
    pub slave_keepalive: serialport::TTYPort,
}

/// Create a pseudo-terminal pair (raw mode, as `TTYPort::pair` sets it up). Not thread-safe
/// in the serialport crate: callers serialise.
#[cfg(unix)]
pub fn pty_pair() -> Result<PtyPair, TransportError> {
    let open = |detail: String| TransportError::Open {
        endpoint: "pseudo-terminal".into(),
        detail,
    };
    let (master, slave) = serialport::TTYPort::pair().map_err(|e| open(e.to_string()))?;
    let name =
        serialport::SerialPort::name(&slave).ok_or_else(|| open("the slave has no name".into()))?;
    let master = SerialTransport::from_port(format!("pty master of {name}"), Box::new(master));
    Ok(PtyPair {
        master,
        slave_path: name,
        slave_keepalive: slave,
    })
}
