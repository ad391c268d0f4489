//! The shell around `VirtualKhepera` for `khepera-link simulate`: a pty or a
//! TCP listener, the serial line's rate emulated (at 8N2 a byte takes 11/baud
//! seconds each way: commands arrive and replies leave no faster), and
//! optional faults for tests (mute, garbage, echo).

use crate::lines::Lines;
use crate::virtual_robot::VirtualKhepera;
use operant_link::LinkError;
use operant_link::serving::Ending;
use operant_link::transport::Port;
use std::collections::VecDeque;
use std::time::{Duration, Instant};

/// Faults to inject.
#[derive(Debug, Clone, Default)]
pub struct Faults {
    /// Stop answering after this many commands.
    pub mute_after: Option<u64>,
    /// Every this many replies, put noise on the line (alternately a noise
    /// line before the reply, and noise that spoils the reply itself).
    pub garbage_every: Option<u64>,
    /// Echo each command line before its reply (as some adapters do).
    pub echo: bool,
}

/// How to serve.
#[derive(Debug, Clone, Default)]
pub struct Options {
    /// Line rate to emulate, baud (0: none).
    pub baud: u32,
    /// Faults.
    pub faults: Faults,
}

/// Serve one connection until it closes or `stop` says so.
pub fn session(
    port: &mut dyn Port,
    robot: &mut VirtualKhepera,
    o: &Options,
    epoch: Instant,
    stop: &dyn Fn() -> bool,
) -> Result<(), LinkError> {
    let byte_time = if o.baud > 0 {
        11.0 / f64::from(o.baud)
    } else {
        0.0
    };
    let t = || epoch.elapsed().as_secs_f64();
    let (mut rx_clock, mut tx_clock) = (t(), t());
    let mut queue: VecDeque<(f64, Vec<u8>)> = VecDeque::new();
    let mut lines = Lines::default();
    let mut got = Vec::new();
    let mut buf = vec![0u8; 1024];
    let mut answered = 0u64;
    let mut replies = 0u64;
    let mut ending = Ending::new(stop);
    loop {
        if ending.now() {
            return Ok(());
        }
        let now = t();
        robot.advance_to(now);
        while let Some((due, _)) = queue.front() {
            if *due > now {
                break;
            }
            let (_, bytes) = queue.pop_front().expect("front exists");
            port.write_all(&bytes)?;
        }
        let wait = queue
            .front()
            .map_or(0.05, |(due, _)| (due - now).clamp(0.0, 0.05));
        let n = match port.read_some(&mut buf, Duration::from_secs_f64(wait)) {
            Ok(n) if ending.drained(n) => return Ok(()),
            Ok(n) => n,
            Err(LinkError::Closed(_)) => return Ok(()),
            Err(e) => return Err(e),
        };
        let now = t();
        for &b in &buf[..n] {
            rx_clock = rx_clock.max(now) + byte_time;
            lines.push(&[b], &mut got);
            for line in got.drain(..) {
                if o.faults.mute_after.is_some_and(|m| answered >= m) {
                    continue;
                }
                answered += 1;
                robot.advance_to(rx_clock);
                let mut out = Vec::with_capacity(64);
                if o.faults.echo {
                    out.extend_from_slice(line.as_bytes());
                    out.extend_from_slice(b"\r\n");
                }
                replies += 1;
                match o.faults.garbage_every {
                    Some(k) if k > 0 && replies.is_multiple_of(k) => {
                        if (replies / k).is_multiple_of(2) {
                            out.extend_from_slice(b"#~"); // spoils this reply
                        } else {
                            out.extend_from_slice(b"\x00\xff\x13noise\r\n");
                        }
                    }
                    _ => {}
                }
                robot.handle(&line, &mut out);
                let start = rx_clock.max(tx_clock);
                tx_clock = start + out.len() as f64 * byte_time;
                queue.push_back((tx_clock, out));
            }
        }
    }
}

/// A virtual Khepera served with its options: `khepera-link simulate`.
pub struct Served {
    /// The robot.
    pub robot: VirtualKhepera,
    /// The line rate and the faults.
    pub opts: Options,
}

impl operant_link::simulate::VirtualRobot for Served {
    fn session(
        &mut self,
        port: &mut dyn Port,
        epoch: Instant,
        stop: &dyn Fn() -> bool,
    ) -> Result<(), LinkError> {
        session(port, &mut self.robot, &self.opts, epoch, stop)
    }

    /// The second line a test or a user reads: where the odometry's origin is.
    fn greeting(&self) -> Vec<String> {
        let [x, y, th] = self.robot.truth.start_pose;
        vec![format!(
            "start {x:.4} {y:.4} {th:.4} (true pose, m m rad: the odometry's origin)"
        )]
    }

    fn truth(&self) -> (String, serde_json::Value) {
        let t = &self.robot.truth;
        let line = format!(
            "{} steps, {} in contact, {} commands, {} malformed; last command {:?}",
            t.steps, t.contact_steps, t.commands, t.malformed, t.last_command
        );
        (line, serde_json::to_value(t).unwrap_or_default())
    }
}
