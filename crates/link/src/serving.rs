//! What the link binaries share outside the loop: the address with a
//! `--baud` override, a line on stdout that never panics, the exit code of
//! a `Result`, and the TCP accept loop of a virtual robot (`simulate --tcp`).

use crate::Address;
use crate::transport::{self, Port};
use std::time::{Duration, Instant};

/// Parse the address and apply a `--baud` override to a serial one.
pub fn address(s: Option<&str>, baud: Option<u32>) -> Result<Address, String> {
    let mut addr: Address = s.ok_or("no address")?.parse()?;
    if let (Some(b), Address::Serial { baud, .. }) = (baud, &mut addr) {
        *baud = Some(b);
    }
    Ok(addr)
}

/// A line on stdout, flushed; a reader that went away is not an error.
pub fn say(line: &str) {
    use std::io::Write;
    let mut o = std::io::stdout();
    let _ = writeln!(o, "{line}").and_then(|()| o.flush());
}

/// Install the signal handlers, then open the port: what every link does
/// before its handshake (signals first, so Ctrl-C during a slow open is seen).
pub fn open(
    addr: &Address,
    serial: transport::Serial,
) -> Result<(Box<dyn Port>, crate::Signals), crate::LinkError> {
    let signals = crate::Signals::install()?;
    Ok((transport::open(addr, serial)?, signals))
}

/// The exit code of a link that could not start: the error printed after
/// `name`, then 2 for bad options or files, 1 for the link.
pub fn start_failed(name: &str, e: &crate::LinkError) -> std::process::ExitCode {
    eprintln!("{name}: {e}");
    std::process::ExitCode::from(if matches!(e, crate::LinkError::Config(_)) {
        2
    } else {
        1
    })
}

/// A link binary's `main`: its `simulate` subcommand if given (0, or 1 and
/// the error), else the link (its loop's exit code, or `start_failed`).
pub fn main(
    name: &str,
    simulate: Option<impl FnOnce() -> Result<(), String>>,
    drive: impl FnOnce() -> Result<i32, crate::LinkError>,
) -> std::process::ExitCode {
    match simulate {
        Some(sim) => exit_code(&format!("{name} simulate"), sim()),
        None => match drive() {
            Ok(code) => std::process::ExitCode::from(code.clamp(0, 255) as u8),
            Err(e) => start_failed(name, &e),
        },
    }
}

/// 0 for Ok; the error printed after `name` and 1 otherwise.
pub fn exit_code(name: &str, r: Result<(), String>) -> std::process::ExitCode {
    match r {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("{name}: {e}");
            std::process::ExitCode::from(1)
        }
    }
}

/// A virtual robot session's end on `stop` (SIGTERM): what the client has
/// already sent is still read and handled, until a read comes back empty or
/// a bound passes, so the last commands (a link's stop, a CLOSE) are in the
/// ground truth its stats report.
pub struct Ending<'a> {
    stop: &'a dyn Fn() -> bool,
    until: Option<Instant>,
}

impl<'a> Ending<'a> {
    /// How long a stopped session keeps reading at most.
    pub const DRAIN: Duration = Duration::from_millis(200);

    /// Watching `stop`.
    pub fn new(stop: &'a dyn Fn() -> bool) -> Self {
        Self { stop, until: None }
    }

    /// Check before each read: true when the session should end now.
    pub fn now(&mut self) -> bool {
        if self.until.is_none() && (self.stop)() {
            self.until = Some(Instant::now() + Self::DRAIN);
        }
        self.until.is_some_and(|d| Instant::now() >= d)
    }

    /// After a read of `n` bytes: true when stopping and nothing more came.
    pub fn drained(&self, n: usize) -> bool {
        self.until.is_some() && n == 0
    }
}

/// `PORT` (on 127.0.0.1) or `HOST:PORT`.
pub fn bind_address(s: &str) -> String {
    if s.contains(':') {
        s.to_string()
    } else {
        format!("127.0.0.1:{s}")
    }
}

/// Listen on `bind`, print `tcp HOST:PORT` (the real port when 0 was asked
/// for), then `announce()`'s lines, and serve one client at a time with
/// `session` until `stop` (or after one client with `once`).
pub fn serve_tcp(
    name: &str,
    bind: &str,
    once: bool,
    announce: &dyn Fn(),
    stop: &dyn Fn() -> bool,
    session: &mut dyn FnMut(&mut dyn Port) -> Result<(), crate::LinkError>,
) -> Result<(), String> {
    let bind = bind_address(bind);
    let l = std::net::TcpListener::bind(&bind).map_err(|e| format!("{bind}: {e}"))?;
    l.set_nonblocking(true).map_err(|e| e.to_string())?;
    say(&format!(
        "tcp {}",
        l.local_addr().map_err(|e| e.to_string())?
    ));
    announce();
    loop {
        if stop() {
            return Ok(());
        }
        match l.accept() {
            Ok((c, peer)) => {
                let _ = c.set_nonblocking(false);
                let mut p = transport::from_tcp(c, peer.to_string());
                if let Err(e) = session(p.as_mut()) {
                    eprintln!("{name}: {peer}: {e}");
                }
                if once {
                    return Ok(());
                }
            }
            Err(e) if e.kind() == std::io::ErrorKind::WouldBlock => {
                std::thread::sleep(Duration::from_millis(10));
            }
            Err(e) => return Err(e.to_string()),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_stopped_session_reads_until_drained_or_the_bound() {
        let stop = || true;
        let mut e = Ending::new(&stop);
        assert!(!e.now(), "the first check starts draining");
        assert!(!e.drained(12), "bytes still came");
        assert!(e.drained(0), "nothing more: end");
        std::thread::sleep(Ending::DRAIN + Duration::from_millis(20));
        assert!(e.now(), "the bound passed");
        let go_on = || false;
        let mut e = Ending::new(&go_on);
        assert!(
            !e.now() && !e.drained(0),
            "not stopping: an empty read is no end"
        );
    }

    #[test]
    fn baud_overrides_only_serial_addresses() {
        assert_eq!(
            address(Some("serial:/dev/x:9600"), Some(38400)),
            Ok(Address::Serial {
                path: "/dev/x".into(),
                baud: Some(38400)
            })
        );
        assert_eq!(
            address(Some("tcp:h:1"), Some(38400)),
            Ok(Address::Tcp {
                host: "h".into(),
                port: 1
            })
        );
        assert!(address(None, None).unwrap_err().contains("no address"));
        assert_eq!(bind_address("8101"), "127.0.0.1:8101");
        assert_eq!(bind_address("0.0.0.0:8101"), "0.0.0.0:8101");
    }
}
