//! The thin byte pipes under the sans-IO codecs: a serial port (the
//! `serialport` crate, 8 data bits, no parity, no flow control, stop bits as
//! the protocol asks) or a TCP stream. Reads time out instead of blocking
//! forever; a read timeout is "no bytes yet", end of stream is an error.

use crate::{Address, LinkError};
use std::io::{Read, Write};
use std::net::{TcpStream, ToSocketAddrs};
use std::time::Duration;

/// A byte stream to a robot.
pub trait Port: Send {
    /// Read what is available within `timeout` (an empty result is a timeout).
    fn read_some(&mut self, buf: &mut [u8], timeout: Duration) -> Result<usize, LinkError>;
    /// Write all of `bytes`.
    fn write_all(&mut self, bytes: &[u8]) -> Result<(), LinkError>;
}

/// Write out `out` (if anything is in it) and clear it, counting the bytes.
pub fn send(port: &mut dyn Port, out: &mut Vec<u8>, bytes_out: &mut u64) -> Result<(), LinkError> {
    if out.is_empty() {
        return Ok(());
    }
    *bytes_out += out.len() as u64;
    let r = port.write_all(out);
    out.clear();
    r
}

/// Serial line settings a link asks for.
#[derive(Debug, Clone, Copy)]
pub struct Serial {
    /// Baud when the address gives none.
    pub default_baud: u32,
    /// Two stop bits (Khepera: 8N2) or one.
    pub two_stop_bits: bool,
}

/// Open `addr`.
pub fn open(addr: &Address, serial: Serial) -> Result<Box<dyn Port>, LinkError> {
    match addr {
        Address::Serial { path, baud } => {
            let baud = baud.unwrap_or(serial.default_baud);
            let port = serialport::new(path, baud)
                .data_bits(serialport::DataBits::Eight)
                .parity(serialport::Parity::None)
                .stop_bits(if serial.two_stop_bits {
                    serialport::StopBits::Two
                } else {
                    serialport::StopBits::One
                })
                .flow_control(serialport::FlowControl::None)
                .timeout(Duration::from_millis(100))
                .open()
                .map_err(|e| LinkError::Io(format!("{addr}: {e}")))?;
            Ok(Box::new(SerialPort {
                port,
                name: addr.to_string(),
            }))
        }
        Address::Tcp { host, port } => {
            let name = addr.to_string();
            let sa = (host.as_str(), *port)
                .to_socket_addrs()
                .map_err(|e| LinkError::io(&name, e))?
                .next()
                .ok_or_else(|| LinkError::Io(format!("{name}: no address")))?;
            let s = TcpStream::connect_timeout(&sa, Duration::from_secs(3))
                .map_err(|e| LinkError::io(&name, e))?;
            s.set_nodelay(true).map_err(|e| LinkError::io(&name, e))?;
            Ok(Box::new(TcpPort { s, name }))
        }
    }
}

/// A `Port` over an open serial port (or a pty master).
pub fn from_serial(
    port: Box<dyn serialport::SerialPort>,
    name: impl Into<String>,
) -> Box<dyn Port> {
    Box::new(SerialPort {
        port,
        name: name.into(),
    })
}

/// A `Port` over a connected TCP stream.
pub fn from_tcp(s: TcpStream, name: impl Into<String>) -> Box<dyn Port> {
    let _ = s.set_nodelay(true);
    Box::new(TcpPort {
        s,
        name: name.into(),
    })
}

struct SerialPort {
    port: Box<dyn serialport::SerialPort>,
    name: String,
}

impl Port for SerialPort {
    fn read_some(&mut self, buf: &mut [u8], timeout: Duration) -> Result<usize, LinkError> {
        self.port
            .set_timeout(timeout.max(Duration::from_millis(1)))
            .map_err(|e| LinkError::Io(format!("{}: {e}", self.name)))?;
        match self.port.read(buf) {
            Ok(n) => Ok(n),
            Err(e) if is_timeout(&e) => Ok(0),
            Err(e) => Err(LinkError::io(&self.name, e)),
        }
    }

    fn write_all(&mut self, bytes: &[u8]) -> Result<(), LinkError> {
        self.port
            .write_all(bytes)
            .and_then(|()| self.port.flush())
            .map_err(|e| LinkError::io(&self.name, e))
    }
}

struct TcpPort {
    s: TcpStream,
    name: String,
}

impl Port for TcpPort {
    fn read_some(&mut self, buf: &mut [u8], timeout: Duration) -> Result<usize, LinkError> {
        self.s
            .set_read_timeout(Some(timeout.max(Duration::from_millis(1))))
            .map_err(|e| LinkError::io(&self.name, e))?;
        match self.s.read(buf) {
            Ok(0) => Err(LinkError::Closed(self.name.clone())),
            Ok(n) => Ok(n),
            Err(e) if is_timeout(&e) => Ok(0),
            Err(e) if e.kind() == std::io::ErrorKind::ConnectionReset => {
                Err(LinkError::Closed(format!("{}: {e}", self.name)))
            }
            Err(e) => Err(LinkError::io(&self.name, e)),
        }
    }

    fn write_all(&mut self, bytes: &[u8]) -> Result<(), LinkError> {
        self.s.write_all(bytes).map_err(|e| match e.kind() {
            std::io::ErrorKind::BrokenPipe | std::io::ErrorKind::ConnectionReset => {
                LinkError::Closed(format!("{}: {e}", self.name))
            }
            _ => LinkError::io(&self.name, e),
        })
    }
}

fn is_timeout(e: &std::io::Error) -> bool {
    matches!(
        e.kind(),
        std::io::ErrorKind::TimedOut
            | std::io::ErrorKind::WouldBlock
            | std::io::ErrorKind::Interrupted
    )
}
