//! A Khepera behind a port: each cycle pipelines N, O and E (and H for
//! odometry) in one write, then sends D; the sans-IO session matches the
//! replies, drops noise and echoes, and retries what times out.

use crate::mapping::{Odometry, quantiser, stalled};
use crate::protocol::{Command, Reply, SENSORS};
use crate::session::Session;
use operant_core::{Polarity, SensorLayout, Wheels};
use operant_link::quantise::Quantiser;
use operant_link::transport::Port;
use operant_link::{LinkError, Reading, Robot, WireCounters};
use std::time::{Duration, Instant};

/// What the link reads and how it maps it.
#[derive(Debug, Clone)]
pub struct Config {
    /// Proximity sensors used as CSs (indices into N's 8), in order.
    pub proximity: Vec<usize>,
    /// Light sensors used as CSs (indices into O's 8); empty: O is not read.
    pub light: Vec<usize>,
    /// A proximity reading at or above this is a collision too (None: stalls only).
    pub collision_ir: Option<u16>,
    /// Stalled wheels (E reads 0 while D asked for at least this many units) are a collision.
    pub stall_units: i32,
    /// Read H each cycle for odometry (goal needs it).
    pub odometry: bool,
    /// Largest speed sent, units.
    pub max_units: i32,
    /// Seconds to wait for a reply.
    pub timeout: f64,
    /// Resends before the link fails.
    pub retries: u32,
    /// Send a cycle's sensor requests in one write (false: one at a time,
    /// each waiting for its reply).
    pub pipeline: bool,
}

impl Default for Config {
    fn default() -> Self {
        Self {
            proximity: (0..6).collect(),
            light: (0..6).collect(),
            collision_ir: Some(1023),
            stall_units: 2,
            odometry: true,
            max_units: 127,
            timeout: 0.2,
            retries: 2,
            pipeline: true,
        }
    }
}

impl Config {
    /// Check the sensor indices.
    pub fn validate(&self) -> Result<(), String> {
        for (what, v) in [("--proximity", &self.proximity), ("--light", &self.light)] {
            if let Some(i) = v.iter().find(|&&i| i >= SENSORS) {
                return Err(format!(
                    "{what}: sensor {i}: the Khepera has sensors 0 to 7"
                ));
            }
        }
        if self.proximity.is_empty() {
            return Err("--proximity: at least one proximity sensor".into());
        }
        Ok(())
    }
}

/// The robot.
pub struct Khepera {
    port: Box<dyn Port>,
    session: Session,
    cfg: Config,
    epoch: Instant,
    quant: Quantiser,
    commanded: (i32, i32),
    odometry: Odometry,
    out: Vec<u8>,
    buf: Vec<u8>,
    done: Vec<(Command, Reply)>,
    counters: WireCounters,
}

impl Khepera {
    /// Wrap an open port.
    pub fn new(port: Box<dyn Port>, cfg: Config) -> Self {
        Self {
            port,
            session: Session::new(cfg.timeout, cfg.retries),
            quant: quantiser(cfg.max_units),
            cfg,
            epoch: Instant::now(),
            commanded: (0, 0),
            odometry: Odometry::default(),
            out: Vec::with_capacity(64),
            buf: vec![0; 512],
            done: Vec::with_capacity(4),
            counters: WireCounters::default(),
        }
    }

    fn now(&self) -> f64 {
        self.epoch.elapsed().as_secs_f64()
    }

    fn flush(&mut self) -> Result<(), LinkError> {
        operant_link::transport::send(&mut *self.port, &mut self.out, &mut self.counters.bytes_out)
    }

    /// Send `cmds` in one write and wait for all their replies.
    pub fn transact(&mut self, cmds: &[Command]) -> Result<Vec<(Command, Reply)>, LinkError> {
        let now = self.now();
        for &c in cmds {
            self.session.request(c, now, &mut self.out);
        }
        self.flush()?;
        self.done.clear();
        while self.session.outstanding() > 0 {
            let now = self.now();
            let wait = self.session.deadline().map_or(0.0, |d| d - now).max(0.0);
            let n = self
                .port
                .read_some(&mut self.buf, Duration::from_secs_f64(wait.min(0.5)))?;
            self.counters.bytes_in += n as u64;
            let now = self.now();
            let r = self
                .session
                .receive(&self.buf[..n], now, &mut self.out, &mut self.done)
                .and_then(|()| self.session.poll(now, &mut self.out));
            self.flush()?;
            if let Err(e) = r {
                self.session.clear();
                return Err(LinkError::Timeout(e));
            }
        }
        let c = self.session.counters();
        self.counters.garbage = c.garbage + c.stray + c.errors;
        self.counters.retries = c.retries;
        Ok(std::mem::take(&mut self.done))
    }

    /// The firmware's version fields (B).
    pub fn version(&mut self) -> Result<Vec<String>, LinkError> {
        for (_, r) in self.transact(&[Command::Version])? {
            if let Reply::Version(v) = r {
                return Ok(v);
            }
        }
        Err(LinkError::Protocol("no reply to B".into()))
    }
}

impl Robot for Khepera {
    /// IR sensors 6 and 7 face backwards (docs/protocols.md section 1's layout).
    fn rear_css(&self) -> Vec<usize> {
        self.cfg
            .proximity
            .iter()
            .enumerate()
            .filter(|&(_, &i)| i >= 6)
            .map(|(k, _)| k)
            .collect()
    }

    fn layout(&self) -> (SensorLayout, Wheels) {
        (
            SensorLayout {
                proximity: vec![
                    Polarity::Proximity { full_scale: 1023.0 };
                    self.cfg.proximity.len()
                ],
                light: vec![Polarity::Range { max: 500.0 }; self.cfg.light.len()],
            },
            Wheels::khepera(),
        )
    }

    fn read(&mut self, r: &mut Reading) -> Result<(), LinkError> {
        let mut cmds = vec![Command::Proximity];
        if !self.cfg.light.is_empty() {
            cmds.push(Command::Light);
        }
        cmds.push(Command::ReadSpeed);
        if self.cfg.odometry {
            cmds.push(Command::ReadPosition);
        }
        let replies = if self.cfg.pipeline {
            self.transact(&cmds)?
        } else {
            let mut all = Vec::with_capacity(cmds.len());
            for c in cmds {
                all.extend(self.transact(&[c])?);
            }
            all
        };
        r.proximity.clear();
        r.light.clear();
        r.collision = false;
        for (_, reply) in replies {
            match reply {
                Reply::Proximity(v) => {
                    r.proximity
                        .extend(self.cfg.proximity.iter().map(|&i| f64::from(v[i])));
                    if let Some(t) = self.cfg.collision_ir {
                        r.collision |= self.cfg.proximity.iter().any(|&i| v[i] >= t);
                    }
                }
                Reply::Light(v) => r
                    .light
                    .extend(self.cfg.light.iter().map(|&i| f64::from(v[i]))),
                Reply::Speed(l, rr) => {
                    r.collision |= stalled(self.commanded, (l, rr), self.cfg.stall_units);
                }
                Reply::Position(l, rr) => r.pose = Some(self.odometry.update(l, rr)),
                _ => {}
            }
        }
        Ok(())
    }

    fn drive(&mut self, left: f64, right: f64) -> Result<(), LinkError> {
        let (l, r) = self.quant.units(left, right);
        self.transact(&[Command::SetSpeed(l, r)])?;
        self.commanded = (l, r);
        Ok(())
    }

    fn stop(&mut self) -> Result<(), LinkError> {
        // Bounded: one resend at most, so a dead line still lets the process
        // exit promptly; the D,0,0 bytes are on the wire either way.
        self.session.clear();
        let (t, n) = (self.session.timeout, self.session.retries);
        self.session.timeout = t.min(0.15);
        self.session.retries = 1;
        let r = self.transact(&[Command::SetSpeed(0, 0)]).map(|_| ());
        (self.session.timeout, self.session.retries) = (t, n);
        self.commanded = (0, 0);
        self.quant.reset();
        r
    }

    fn describe_drive(&self, left: f64, right: f64) -> String {
        let (l, r) = self.quant.peek(left, right);
        Command::SetSpeed(l, r).text()
    }

    fn counters(&self) -> WireCounters {
        self.counters
    }
}
