//! A Pioneer behind a port: `read` waits for the next SIP (the robot sends
//! one every 100 ms) and maps its sonars, stall and bumper bits and pose;
//! `drive` sends VEL2 (or VEL and RVEL); `idle` drains input and keeps the
//! connection alive; `stop` sends a zero motion command, STOP and CLOSE.

use crate::client::{Client, Event, Ident};
use crate::command::{Command, id};
use crate::robot_type::RobotType;
use crate::sip::{Sip, delta15};
use operant_core::{Polarity, SensorLayout, Wheels};
use operant_link::quantise::Quantiser;
use operant_link::transport::Port;
use operant_link::{LinkError, Pose, Reading, Robot, WireCounters};
use std::time::{Duration, Instant};

/// How motion goes out.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DriveMode {
    /// VEL2: both wheels in one command.
    Vel2,
    /// VEL (mm/s) and RVEL (deg/s).
    VelRvel,
}

/// What the link reads and how it maps it.
#[derive(Debug, Clone)]
pub struct Config {
    /// Sonars used as CSs (SIP indices), in order; empty: the robot type's
    /// forward ring (a Pioneer 1's 7, a later Pioneer's 8 front sonars).
    pub sonars: Vec<usize>,
    /// Sonar range mapped to the CSs' full scale, mm (range polarity: farther reads as nothing).
    pub max_range: f64,
    /// A sonar at or below this is a collision (its minimum range), mm.
    pub min_range: f64,
    /// VEL2 or VEL + RVEL.
    pub drive: DriveMode,
    /// Forward speed the controller holds, m/s.
    pub cruise_speed: f64,
    /// Conversion factors (None: from the SYNC2 subclass).
    pub robot_type: Option<RobotType>,
    /// Seconds without a SIP before the link fails.
    pub sip_timeout: f64,
}

impl Default for Config {
    fn default() -> Self {
        Self {
            sonars: Vec::new(),
            max_range: operant_link::platform::pioneer().range_full_scale_mm(),
            min_range: operant_link::platform::pioneer().range_min_mm(),
            drive: DriveMode::Vel2,
            cruise_speed: operant_link::platform::pioneer().cruise_speed,
            robot_type: None,
            sip_timeout: 1.0,
        }
    }
}

/// The robot.
pub struct Pioneer {
    port: Box<dyn Port>,
    client: Client,
    cfg: Config,
    /// The conversion factors in use.
    pub rtype: RobotType,
    /// Who answered SYNC2.
    pub ident: Ident,
    epoch: Instant,
    sonar_mm: Vec<f64>,
    sips: u64,
    read_sips: u64,
    last: Option<Sip>,
    origin: Option<(u16, u16)>,
    pose_mm: (f64, f64),
    quant: Quantiser,
    out: Vec<u8>,
    buf: Vec<u8>,
    events: Vec<Event>,
    counters: WireCounters,
}

impl Pioneer {
    /// Connect: handshake, then OPEN, ENABLE, SONAR.
    pub fn connect(port: Box<dyn Port>, cfg: Config) -> Result<Self, LinkError> {
        let mut p = Self {
            port,
            client: Client::default(),
            rtype: crate::robot_type::P1,
            ident: Ident::default(),
            epoch: Instant::now(),
            sonar_mm: vec![f64::INFINITY; 32],
            sips: 0,
            read_sips: 0,
            last: None,
            origin: None,
            pose_mm: (0.0, 0.0),
            quant: Quantiser::new(0.004, 127),
            out: Vec::with_capacity(64),
            buf: vec![0; 1024],
            events: Vec::new(),
            counters: WireCounters::default(),
            cfg,
        };
        let now = p.now();
        p.client.start(now, &mut p.out);
        p.flush()?;
        let ident = loop {
            p.pump(Duration::from_millis(50))?;
            if let Some(i) = p.events.iter().find_map(|e| match e {
                Event::Connected(i) => Some(i.clone()),
                _ => None,
            }) {
                break i;
            }
            p.events.clear();
        };
        p.events.retain(|e| matches!(e, Event::Sip(_)));
        let rtype = match p.cfg.robot_type {
            Some(t) => t,
            None => RobotType::from_subclass(&ident.subclass).ok_or_else(|| {
                LinkError::Config(format!(
                    "robot {:?} of class {:?} has subclass {:?}, which has no conversion table here: give --robot-type p1, p2dx or p3dx",
                    ident.name, ident.class, ident.subclass
                ))
            })?,
        };
        if p.cfg.sonars.is_empty() {
            p.cfg.sonars = (0..rtype.sonars.min(8)).collect();
        }
        if let Some(&i) = p.cfg.sonars.iter().find(|&&i| i >= rtype.sonars) {
            return Err(LinkError::Config(format!(
                "--sonars: sonar {i}: a {} has {}",
                rtype.name, rtype.sonars
            )));
        }
        p.rtype = rtype;
        p.ident = ident;
        p.quant = Quantiser::new(
            rtype.vel2_divisor / 1000.0,
            (rtype.max_speed / rtype.vel2_divisor).min(127.0) as i32,
        );
        p.take_sips();
        Ok(p)
    }

    fn now(&self) -> f64 {
        self.epoch.elapsed().as_secs_f64()
    }

    fn flush(&mut self) -> Result<(), LinkError> {
        operant_link::transport::send(&mut *self.port, &mut self.out, &mut self.counters.bytes_out)
    }

    /// Read what arrives within `wait`, run the state machine, send what it says.
    fn pump(&mut self, wait: Duration) -> Result<(), LinkError> {
        let n = self
            .port
            .read_some(&mut self.buf, wait)
            .map_err(|e| match e {
                LinkError::Closed(m) => {
                    LinkError::Closed(format!("the robot closed the connection ({m})"))
                }
                e => e,
            })?;
        self.counters.bytes_in += n as u64;
        let now = self.now();
        let r = self
            .client
            .receive(&self.buf[..n], now, &mut self.out, &mut self.events)
            .and_then(|()| self.client.poll(now, &mut self.out));
        self.flush()?;
        let d = self.client.dropped();
        self.counters.garbage = d.bad_checksums + d.bad_lengths + self.client.bad_sips;
        r.map_err(LinkError::Protocol)
    }

    fn take_sips(&mut self) {
        for e in self.events.drain(..) {
            if let Event::Sip(s) = e {
                for &(i, raw) in &s.sonars {
                    if let Some(v) = self.sonar_mm.get_mut(usize::from(i)) {
                        *v = f64::from(raw) * self.rtype.range_conv;
                    }
                }
                match (self.origin, &self.last) {
                    (None, _) => self.origin = Some((s.x, s.y)),
                    (Some(_), Some(prev)) => {
                        self.pose_mm.0 += f64::from(delta15(s.x, prev.x)) * self.rtype.dist_conv;
                        self.pose_mm.1 += f64::from(delta15(s.y, prev.y)) * self.rtype.dist_conv;
                    }
                    _ => {}
                }
                self.sips += 1;
                self.last = Some(s);
            }
        }
    }

    /// Bad checksums and other packets the framer dropped so far.
    pub fn dropped(&self) -> crate::packet::Dropped {
        self.client.dropped()
    }

    fn send(&mut self, c: &Command) -> Result<(), LinkError> {
        let now = self.now();
        self.client.send(c, now, &mut self.out);
        self.flush()
    }

    fn motion(&self, left: f64, right: f64, q: (i32, i32)) -> Vec<Command> {
        match self.cfg.drive {
            DriveMode::Vel2 => vec![Command::vel2(q.0 as i8, q.1 as i8)],
            DriveMode::VelRvel => {
                let t = self.rtype;
                let (l, r) = if left.is_finite() && right.is_finite() {
                    (left, right)
                } else {
                    (0.0, 0.0)
                };
                let v = (0.5 * (l + r) * 1000.0).clamp(-t.max_speed, t.max_speed);
                let w = ((r - l) / t.wheel_base)
                    .to_degrees()
                    .clamp(-t.max_rot, t.max_rot);
                vec![
                    Command::int(id::VEL, v.round() as i16),
                    Command::int(id::RVEL, w.round() as i16),
                ]
            }
        }
    }
}

impl Robot for Pioneer {
    fn layout(&self) -> (SensorLayout, Wheels) {
        (
            SensorLayout {
                proximity: vec![
                    Polarity::Range {
                        max: self.cfg.max_range
                    };
                    self.cfg.sonars.len()
                ],
                light: vec![],
            },
            Wheels {
                base: self.rtype.wheel_base,
                cruise_speed: self.cfg.cruise_speed,
                max_speed: self.rtype.max_speed / 1000.0,
            },
        )
    }

    fn read(&mut self, r: &mut Reading) -> Result<(), LinkError> {
        let deadline = self.now() + self.cfg.sip_timeout;
        while self.sips <= self.read_sips {
            let left = deadline - self.now();
            if left <= 0.0 {
                return Err(LinkError::Timeout(format!(
                    "no SIP from the robot for {:.1} s",
                    self.cfg.sip_timeout
                )));
            }
            self.pump(Duration::from_secs_f64(left.min(0.05)))?;
            self.take_sips();
        }
        self.read_sips = self.sips;
        let s = self.last.as_ref().expect("a SIP arrived");
        r.proximity.clear();
        r.proximity
            .extend(self.cfg.sonars.iter().map(|&i| self.sonar_mm[i].min(1e6)));
        r.light.clear();
        let at_min = r
            .proximity
            .iter()
            .any(|&mm| mm <= self.cfg.min_range + self.rtype.range_conv);
        r.collision = s.stalled() || s.bumped() || at_min;
        r.pose = Some(Pose {
            x: self.pose_mm.0 / 1000.0,
            y: self.pose_mm.1 / 1000.0,
            theta: f64::from(s.theta) * self.rtype.angle_conv,
        });
        Ok(())
    }

    fn drive(&mut self, left: f64, right: f64) -> Result<(), LinkError> {
        let q = self.quant.units(left, right);
        for c in self.motion(left, right, q) {
            self.send(&c)?;
        }
        Ok(())
    }

    fn idle(&mut self) -> Result<(), LinkError> {
        self.pump(Duration::ZERO)?;
        self.take_sips();
        Ok(())
    }

    fn stop(&mut self) -> Result<(), LinkError> {
        self.quant.reset();
        let mut cmds = self.motion(0.0, 0.0, (0, 0));
        cmds.push(Command::bare(id::STOP));
        cmds.push(Command::bare(id::CLOSE));
        for c in cmds {
            self.send(&c)?;
        }
        Ok(())
    }

    fn describe_drive(&self, left: f64, right: f64) -> String {
        let q = self.quant.peek(left, right);
        self.motion(left, right, q)
            .iter()
            .map(|c| match c.id {
                id::VEL2 => format!("VEL2 L{} R{}", q.0, q.1),
                id::VEL => format!("VEL {}", c.int_arg()),
                _ => format!("RVEL {}", c.int_arg()),
            })
            .collect::<Vec<_>>()
            .join(" ")
    }

    fn counters(&self) -> WireCounters {
        self.counters
    }
}
