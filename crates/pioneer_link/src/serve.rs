//! The TCP shell around `VirtualPioneer` for `pioneer-link simulate`, with
//! faults for tests: drop the connection after N commands, spoil every Nth
//! SIP's checksum, or stay open between clients (as a robot on a serial
//! line does when its client dies).

use crate::packet::Decoder;
use crate::virtual_robot::VirtualPioneer;
use operant_link::LinkError;
use operant_link::serving::Ending;
use operant_link::transport::Port;
use std::time::{Duration, Instant};

/// Faults to inject.
#[derive(Debug, Clone, Default)]
pub struct Faults {
    /// Close the connection after this many commands.
    pub drop_after: Option<u64>,
    /// Spoil the checksum of every Nth SIP.
    pub bad_checksum_every: Option<u64>,
    /// Stay open between clients (a new client finds SIPs flowing).
    pub stay_open: bool,
}

/// Serve one connection until it closes, a fault drops it, or `stop`.
pub fn session(
    port: &mut dyn Port,
    robot: &mut VirtualPioneer,
    faults: &Faults,
    epoch: Instant,
    stop: &dyn Fn() -> bool,
) -> Result<(), LinkError> {
    let t = || epoch.elapsed().as_secs_f64();
    robot.new_client(faults.stay_open, t());
    let mut decoder = Decoder::default();
    let (mut buf, mut packets, mut out) = (vec![0u8; 1024], Vec::new(), Vec::new());
    let (mut commands, mut sips) = (0u64, 0u64);
    let mut ending = Ending::new(stop);
    loop {
        if ending.now() {
            return Ok(());
        }
        robot.tick(t(), &mut out);
        send(port, &mut out, faults, &mut sips)?;
        let n = match port.read_some(&mut buf, Duration::from_millis(5)) {
            Ok(n) if ending.drained(n) => return Ok(()),
            Ok(n) => n,
            Err(LinkError::Closed(_)) => return Ok(()),
            Err(e) => return Err(e),
        };
        decoder.push(&buf[..n], &mut packets);
        for d in packets.drain(..) {
            commands += 1;
            robot.handle(&d, t(), &mut out);
            if faults.drop_after.is_some_and(|k| commands >= k) {
                send(port, &mut out, faults, &mut sips)?;
                return Ok(());
            }
        }
        send(port, &mut out, faults, &mut sips)?;
    }
}

fn send(
    port: &mut dyn Port,
    out: &mut Vec<u8>,
    faults: &Faults,
    sips: &mut u64,
) -> Result<(), LinkError> {
    if out.is_empty() {
        return Ok(());
    }
    if let Some(k) = faults.bad_checksum_every {
        // Spoil the last byte of every kth SIP-sized packet in this batch.
        let mut i = 0;
        while i + 3 <= out.len() {
            if out[i] == 0xFA && out[i + 1] == 0xFB {
                let end = i + 3 + usize::from(out[i + 2]);
                if end <= out.len() && out[i + 2] > 20 {
                    *sips += 1;
                    if k > 0 && sips.is_multiple_of(k) {
                        out[end - 1] ^= 0x5A;
                    }
                }
                i = end.max(i + 1);
            } else {
                i += 1;
            }
        }
    }
    let r = port.write_all(out);
    out.clear();
    r
}

/// A virtual Pioneer served with its faults: `pioneer-link simulate`.
pub struct Served {
    /// The robot.
    pub robot: VirtualPioneer,
    /// The faults.
    pub faults: Faults,
}

impl operant_link::simulate::VirtualRobot for Served {
    fn session(
        &mut self,
        port: &mut dyn Port,
        epoch: Instant,
        stop: &dyn Fn() -> bool,
    ) -> Result<(), LinkError> {
        session(port, &mut self.robot, &self.faults, epoch, stop)
    }

    fn truth(&self) -> (String, serde_json::Value) {
        let t = &self.robot.truth;
        let line = format!(
            "{} steps, {} in contact, {} commands, {} malformed, {} connections; last command {}",
            t.steps, t.contact_steps, t.commands, t.malformed, t.connections, t.last_command
        );
        (line, serde_json::to_value(t).unwrap_or_default())
    }
}
