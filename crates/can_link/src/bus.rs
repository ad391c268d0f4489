//! The CAN transports behind one trait: SLCAN over a serial port or TCP
//! (`slcan:/dev/ttyACM0`, `slcan:tcp:HOST:PORT`) and Linux SocketCAN
//! (`socketcan:can0`). Profiles and tests talk to `CanBus` only.

use crate::frame::CanFrame;
use crate::slcan::{self, Decoder, Event};
use operant_link::transport::{self, Port, Serial};
use operant_link::{Address, LinkError};
use std::collections::VecDeque;
use std::time::{Duration, Instant};

/// A CAN bus.
pub trait CanBus {
    /// Send one frame.
    fn send(&mut self, f: &CanFrame) -> Result<(), LinkError>;
    /// The next received frame within `timeout` (None: none came).
    fn recv(&mut self, timeout: Duration) -> Result<Option<CanFrame>, LinkError>;
    /// Leave the bus (SLCAN: close the channel).
    fn close(&mut self) -> Result<(), LinkError> {
        Ok(())
    }
    /// Lines or frames dropped as malformed.
    fn bad(&self) -> u64 {
        0
    }
}

/// Where the bus is.
#[derive(Debug, Clone, PartialEq)]
pub enum BusAddress {
    /// `socketcan:IFACE`.
    SocketCan(String),
    /// `slcan:` then a serial or TCP address.
    Slcan(Address),
}

impl std::str::FromStr for BusAddress {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        if let Some(i) = s.strip_prefix("socketcan:") {
            if i.is_empty() || i.len() > 15 {
                return Err(format!("{s:?}: an interface name (e.g. socketcan:can0)"));
            }
            return Ok(BusAddress::SocketCan(i.into()));
        }
        if let Some(rest) = s.strip_prefix("slcan:") {
            let a = if rest.starts_with("tcp:") || rest.starts_with("serial:") {
                rest.to_string()
            } else {
                format!("serial:{rest}")
            };
            return a.parse().map(BusAddress::Slcan);
        }
        Err(format!(
            "bus {s:?}: socketcan:IFACE, slcan:/dev/ttyACM0[:BAUD] or slcan:tcp:HOST:PORT"
        ))
    }
}

/// Open a bus at `kbit` kbit/s (SLCAN sets it; SocketCAN's is the interface's).
pub fn open(a: &BusAddress, kbit: u32) -> Result<Box<dyn CanBus>, LinkError> {
    match a {
        BusAddress::Slcan(addr) => {
            let port = transport::open(
                addr,
                Serial {
                    default_baud: 115_200,
                    two_stop_bits: false,
                },
            )?;
            Ok(Box::new(Slcan::open(port, kbit)?))
        }
        BusAddress::SocketCan(iface) => socket_can(iface),
    }
}

#[cfg(target_os = "linux")]
fn socket_can(iface: &str) -> Result<Box<dyn CanBus>, LinkError> {
    Ok(Box::new(native::SocketCan::open(iface)?))
}

#[cfg(not(target_os = "linux"))]
fn socket_can(_: &str) -> Result<Box<dyn CanBus>, LinkError> {
    Err(LinkError::Config(
        "SocketCAN is Linux only: use slcan:".into(),
    ))
}

/// SLCAN on a byte stream.
pub struct Slcan {
    port: Box<dyn Port>,
    dec: Decoder,
    frames: VecDeque<CanFrame>,
    events: Vec<Event>,
    out: Vec<u8>,
    buf: Vec<u8>,
    /// BEL replies seen (commands the adapter refused).
    pub refused: u64,
    sent_bytes: u64,
}

impl Slcan {
    /// Close (in case it was open), set the bit rate, open. Acknowledgements
    /// are not waited for: many adapters, and python-can, send none.
    pub fn open(port: Box<dyn Port>, kbit: u32) -> Result<Self, LinkError> {
        let rate = slcan::bitrate_command(kbit).ok_or_else(|| {
            LinkError::Config(format!(
                "{kbit} kbit/s: SLCAN has 10, 20, 50, 100, 125, 250, 500, 800, 1000"
            ))
        })?;
        let mut s = Self {
            port,
            dec: Decoder::default(),
            frames: VecDeque::new(),
            events: Vec::new(),
            out: Vec::with_capacity(64),
            buf: vec![0; 512],
            refused: 0,
            sent_bytes: 0,
        };
        s.out
            .extend_from_slice(format!("C\r{rate}\rO\r").as_bytes());
        transport::send(&mut *s.port, &mut s.out, &mut s.sent_bytes)?;
        Ok(s)
    }
}

impl CanBus for Slcan {
    fn send(&mut self, f: &CanFrame) -> Result<(), LinkError> {
        slcan::encode(f, &mut self.out);
        transport::send(&mut *self.port, &mut self.out, &mut self.sent_bytes)
    }

    fn recv(&mut self, timeout: Duration) -> Result<Option<CanFrame>, LinkError> {
        let deadline = Instant::now() + timeout;
        loop {
            if let Some(f) = self.frames.pop_front() {
                return Ok(Some(f));
            }
            let left = deadline.saturating_duration_since(Instant::now());
            let n = self.port.read_some(&mut self.buf, left)?;
            self.dec.push(&self.buf[..n], &mut self.events);
            for e in self.events.drain(..) {
                match e {
                    Event::Frame(f) => self.frames.push_back(f),
                    Event::Error => self.refused += 1,
                    Event::Ok | Event::Other(_) => {}
                }
            }
            if self.frames.is_empty() && left.is_zero() {
                return Ok(None);
            }
        }
    }

    fn close(&mut self) -> Result<(), LinkError> {
        self.out.extend_from_slice(b"C\r");
        transport::send(&mut *self.port, &mut self.out, &mut self.sent_bytes)
    }

    fn bad(&self) -> u64 {
        self.dec.bad
    }
}

#[cfg(target_os = "linux")]
mod native {
    use super::{CanBus, CanFrame, LinkError};
    use socketcan::{CanSocket, EmbeddedFrame, ExtendedId, Frame, Socket, StandardId};
    use std::time::Duration;

    /// A SocketCAN raw socket.
    pub struct SocketCan {
        s: CanSocket,
        name: String,
    }

    impl SocketCan {
        pub fn open(iface: &str) -> Result<Self, LinkError> {
            let s = CanSocket::open(iface)
                .map_err(|e| LinkError::Io(format!("socketcan:{iface}: {e}")))?;
            Ok(Self {
                s,
                name: format!("socketcan:{iface}"),
            })
        }
    }

    impl CanBus for SocketCan {
        fn send(&mut self, f: &CanFrame) -> Result<(), LinkError> {
            let id: socketcan::Id = if f.extended {
                ExtendedId::new(f.id).map(Into::into)
            } else {
                StandardId::new(f.id as u16).map(Into::into)
            }
            .ok_or_else(|| LinkError::Config(format!("CAN id 0x{:X} out of range", f.id)))?;
            let frame = if f.rtr {
                socketcan::CanFrame::new_remote(id, usize::from(f.rtr_len))
            } else {
                socketcan::CanFrame::new(id, &f.data)
            }
            .ok_or_else(|| LinkError::Config("CAN frame: at most 8 bytes".into()))?;
            self.s
                .write_frame(&frame)
                .map_err(|e| LinkError::io(&self.name, e))
        }

        fn recv(&mut self, timeout: Duration) -> Result<Option<CanFrame>, LinkError> {
            self.s
                .set_read_timeout(timeout.max(Duration::from_millis(1)))
                .map_err(|e| LinkError::io(&self.name, e))?;
            match self.s.read_frame() {
                Ok(f) => Ok(Some(CanFrame {
                    id: f.raw_id(),
                    extended: f.is_extended(),
                    rtr: f.is_remote_frame(),
                    rtr_len: f.dlc() as u8,
                    data: if f.is_remote_frame() {
                        vec![]
                    } else {
                        f.data().to_vec()
                    },
                })),
                Err(e)
                    if matches!(
                        e.kind(),
                        std::io::ErrorKind::WouldBlock | std::io::ErrorKind::TimedOut
                    ) =>
                {
                    Ok(None)
                }
                Err(e) => Err(LinkError::io(&self.name, e)),
            }
        }
    }
}

/// An in-memory bus (tests of the profiles through the trait): what is sent
/// is kept in a shared list the test holds on to.
#[derive(Debug, Default)]
pub struct Loopback {
    /// Frames sent.
    pub sent: std::sync::Arc<std::sync::Mutex<Vec<CanFrame>>>,
    /// Frames to receive.
    pub incoming: VecDeque<CanFrame>,
}

impl CanBus for Loopback {
    fn send(&mut self, f: &CanFrame) -> Result<(), LinkError> {
        self.sent
            .lock()
            .map_err(|_| LinkError::Io("loopback poisoned".into()))?
            .push(f.clone());
        Ok(())
    }
    fn recv(&mut self, _: Duration) -> Result<Option<CanFrame>, LinkError> {
        Ok(self.incoming.pop_front())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bus_addresses_parse() {
        assert_eq!(
            "socketcan:can0".parse(),
            Ok(BusAddress::SocketCan("can0".into()))
        );
        assert!(matches!(
            "slcan:/dev/ttyACM0".parse::<BusAddress>(),
            Ok(BusAddress::Slcan(Address::Serial { baud: None, .. }))
        ));
        assert!(matches!(
            "slcan:tcp:127.0.0.1:2000".parse::<BusAddress>(),
            Ok(BusAddress::Slcan(Address::Tcp { port: 2000, .. }))
        ));
        assert!(
            "can0"
                .parse::<BusAddress>()
                .unwrap_err()
                .contains("socketcan:IFACE")
        );
        assert!("socketcan:".parse::<BusAddress>().is_err());
    }
}
