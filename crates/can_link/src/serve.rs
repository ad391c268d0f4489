//! The SLCAN adapter side of `can-link simulate`: commands (`C`, `Sn`, `O`,
//! and whatever else) are acknowledged with CR, frames go to the virtual
//! rover, and its frames go back as SLCAN lines.

use crate::slcan::{self, Decoder, Event};
use crate::virtual_rover::VirtualAgilex;
use operant_link::LinkError;
use operant_link::serving::Ending;
use operant_link::transport::Port;
use std::time::{Duration, Instant};

/// Serve one connection until it closes or `stop`.
pub fn session(
    port: &mut dyn Port,
    rover: &mut VirtualAgilex,
    epoch: Instant,
    stop: &dyn Fn() -> bool,
) -> Result<(), LinkError> {
    let (mut dec, mut events, mut frames) = (Decoder::default(), Vec::new(), Vec::new());
    let (mut buf, mut out) = (vec![0u8; 1024], Vec::new());
    let mut ending = Ending::new(stop);
    loop {
        if ending.now() {
            return Ok(());
        }
        rover.tick(epoch.elapsed().as_secs_f64(), &mut frames);
        let n = match port.read_some(&mut buf, Duration::from_millis(5)) {
            Ok(n) if ending.drained(n) => return Ok(()),
            Ok(n) => n,
            Err(LinkError::Closed(_)) => return Ok(()),
            Err(e) => return Err(e),
        };
        dec.push(&buf[..n], &mut events);
        for e in events.drain(..) {
            match e {
                Event::Frame(f) => rover.handle(&f, &mut frames),
                Event::Other(_) => out.push(b'\r'),
                Event::Ok | Event::Error => {}
            }
        }
        for f in frames.drain(..) {
            slcan::encode(&f, &mut out);
        }
        if !out.is_empty() {
            port.write_all(&out)?;
            out.clear();
        }
    }
}

impl operant_link::simulate::VirtualRobot for VirtualAgilex {
    fn session(
        &mut self,
        port: &mut dyn Port,
        epoch: Instant,
        stop: &dyn Fn() -> bool,
    ) -> Result<(), LinkError> {
        session(port, self, epoch, stop)
    }

    fn truth(&self) -> (String, serde_json::Value) {
        let t = &self.truth;
        let line = format!(
            "{} steps, {} in contact, {} motion commands, control mode {}",
            t.steps, t.contact_steps, t.motion_commands, t.control_mode
        );
        (line, serde_json::to_value(t).unwrap_or_default())
    }
}
