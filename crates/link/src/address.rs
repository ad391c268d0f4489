//! One address form for every link, parsed in one place (after rust-mavlink's
//! connection strings): `serial:/dev/ttyUSB0:9600`, `serial:/dev/ttyUSB0`
//! (the link's default baud), `tcp:HOST:PORT` (`tcp:[::1]:8101` for IPv6).
//! A bare path starting with `/` is taken as a serial port.

use std::fmt;
use std::str::FromStr;

/// Where a robot is.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Address {
    /// A serial port; `baud` None means the link's default.
    Serial {
        /// Device path (`/dev/ttyUSB0`, a pty, `COM3`).
        path: String,
        /// Bits per second.
        baud: Option<u32>,
    },
    /// A TCP stream (ser2net-style adapters, simulators).
    Tcp {
        /// Host name or address (IPv6 without brackets).
        host: String,
        /// Port.
        port: u16,
    },
}

/// The forms, for error messages and `--help`.
pub const FORMS: &str =
    "serial:PATH[:BAUD] or tcp:HOST:PORT (e.g. serial:/dev/ttyUSB0:9600, tcp:127.0.0.1:8101)";

impl FromStr for Address {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, String> {
        let bad = |why: &str| format!("address {s:?}: {why}; expected {FORMS}");
        if let Some(rest) = s.strip_prefix("serial:") {
            if rest.is_empty() {
                return Err(bad("no device path"));
            }
            // A trailing all-digit field is the baud rate.
            if let Some((path, tail)) = rest.rsplit_once(':')
                && !tail.is_empty()
                && tail.bytes().all(|b| b.is_ascii_digit())
            {
                let baud: u32 = tail.parse().map_err(|_| bad("baud rate out of range"))?;
                if path.is_empty() {
                    return Err(bad("no device path"));
                }
                if baud == 0 {
                    return Err(bad("baud rate 0"));
                }
                return Ok(Address::Serial {
                    path: path.into(),
                    baud: Some(baud),
                });
            }
            return Ok(Address::Serial {
                path: rest.into(),
                baud: None,
            });
        }
        if let Some(rest) = s.strip_prefix("tcp:") {
            let (host, port) = rest.rsplit_once(':').ok_or_else(|| bad("no port"))?;
            let host = host
                .strip_prefix('[')
                .and_then(|h| h.strip_suffix(']'))
                .unwrap_or(host);
            if host.is_empty() {
                return Err(bad("no host"));
            }
            let port: u16 = port
                .parse()
                .map_err(|_| bad("the port is not a number from 1 to 65535"))?;
            if port == 0 {
                return Err(bad("port 0"));
            }
            return Ok(Address::Tcp {
                host: host.into(),
                port,
            });
        }
        if s.starts_with('/') {
            return Ok(Address::Serial {
                path: s.into(),
                baud: None,
            });
        }
        Err(bad("unknown scheme"))
    }
}

impl fmt::Display for Address {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Address::Serial { path, baud: None } => write!(f, "serial:{path}"),
            Address::Serial {
                path,
                baud: Some(b),
            } => write!(f, "serial:{path}:{b}"),
            Address::Tcp { host, port } if host.contains(':') => write!(f, "tcp:[{host}]:{port}"),
            Address::Tcp { host, port } => write!(f, "tcp:{host}:{port}"),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn a(s: &str) -> Address {
        s.parse().unwrap()
    }

    #[test]
    fn serial_with_and_without_baud() {
        assert_eq!(
            a("serial:/dev/ttyUSB0:9600"),
            Address::Serial {
                path: "/dev/ttyUSB0".into(),
                baud: Some(9600)
            }
        );
        assert_eq!(
            a("serial:/dev/pts/3"),
            Address::Serial {
                path: "/dev/pts/3".into(),
                baud: None
            }
        );
        assert_eq!(
            a("/dev/ttyACM0"),
            Address::Serial {
                path: "/dev/ttyACM0".into(),
                baud: None
            }
        );
        assert_eq!(
            a("serial:COM3:38400"),
            Address::Serial {
                path: "COM3".into(),
                baud: Some(38400)
            }
        );
    }

    #[test]
    fn tcp_v4_names_and_v6() {
        assert_eq!(
            a("tcp:127.0.0.1:8101"),
            Address::Tcp {
                host: "127.0.0.1".into(),
                port: 8101
            }
        );
        assert_eq!(
            a("tcp:[::1]:4000"),
            Address::Tcp {
                host: "::1".into(),
                port: 4000
            }
        );
        assert_eq!(
            a("tcp:robot.local:23"),
            Address::Tcp {
                host: "robot.local".into(),
                port: 23
            }
        );
    }

    #[test]
    fn display_round_trips() {
        for s in [
            "serial:/dev/ttyUSB0:9600",
            "serial:/dev/pts/3",
            "tcp:127.0.0.1:8101",
            "tcp:[::1]:4000",
        ] {
            assert_eq!(a(s).to_string(), s);
        }
    }

    #[test]
    fn bad_addresses_say_what_is_wrong_and_list_the_forms() {
        for (s, why) in [
            ("udp:1.2.3.4:5", "unknown scheme"),
            ("tcp:127.0.0.1", "no port"),
            ("tcp:h:80x", "not a number"),
            ("tcp::80", "no host"),
            ("tcp:h:0", "port 0"),
            ("tcp:h:70000", "not a number"),
            ("serial:", "no device path"),
            ("serial:/dev/x:0", "baud rate 0"),
            ("", "unknown scheme"),
        ] {
            let e = s.parse::<Address>().unwrap_err();
            assert!(e.contains(why) && e.contains("tcp:HOST:PORT"), "{s}: {e}");
        }
    }
}
