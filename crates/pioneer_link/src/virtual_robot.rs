//! A virtual Pioneer 1: the server side of the protocol (as MobileSim, now
//! AMRISim, emulates it) over the sim crate's Pioneer body and arena.
//! Sans-IO: packets and the time in, packets out; `serve` adds TCP.
//!
//! It answers SYNC0 and SYNC1 with their echoes and SYNC2 with its name,
//! class `Pioneer` and subclass `pion1m`, so clients pick Pioneer 1 units;
//! after OPEN it sends SIPs (all 7 sonars each time). Real time: a SIP
//! every 100 ms, the world advancing with the clock. Lockstep (tests): the
//! world advances one 100 ms period on each VEL2 or RVEL, and a SIP
//! follows. Blocked wheels set both stall bits; like PSOS, it stops the
//! wheels after 2 s without a command.

use crate::command::{Command, id};
use crate::packet;
use crate::robot_type::P1;
use crate::sip::Sip;
use operant_core::SensorFrame;
use operant_sim::{Body, Scenario, World};
use serde::Serialize;

/// Ground truth, written by `simulate --stats`.
#[derive(Debug, Clone, Default, Serialize)]
pub struct Truth {
    /// World steps simulated.
    pub steps: u64,
    /// Steps that ended in contact.
    pub contact_steps: u64,
    /// Command packets received.
    pub commands: u64,
    /// Packets that did not parse as commands.
    pub malformed: u64,
    /// The last command received (its name).
    pub last_command: String,
    /// The longest silence from the client while open, s.
    pub max_gap: f64,
    /// Clients that completed the handshake.
    pub connections: u64,
    /// CLOSE received.
    pub closes: u64,
    /// The watchdog stopped the wheels.
    pub watchdog_stops: u64,
    /// True pose (x, y, theta).
    pub pose: [f64; 3],
}

/// The robot.
pub struct VirtualPioneer {
    world: World,
    frame: SensorFrame,
    /// Wheel speeds, mm/s.
    wheels: (f64, f64),
    trans: f64,
    rot_deg: f64,
    blocked: bool,
    sync: u8,
    open: bool,
    lockstep: bool,
    sim_time: f64,
    next_sip: f64,
    last_heard: Option<f64>,
    /// The truth so far.
    pub truth: Truth,
}

/// SIP period, s.
pub const SIP_PERIOD: f64 = 0.1;
/// The robot's watchdog, s.
pub const WATCHDOG: f64 = 2.0;

/// Command names, for the truth's `last_command`.
pub fn name(cmd: u8) -> &'static str {
    match cmd {
        id::PULSE => "PULSE",
        id::OPEN => "OPEN",
        id::CLOSE => "CLOSE",
        id::ENABLE => "ENABLE",
        id::SETA => "SETA",
        id::SETV => "SETV",
        id::SETO => "SETO",
        id::MOVE => "MOVE",
        id::ROTATE => "ROTATE",
        id::SETRV => "SETRV",
        id::VEL => "VEL",
        id::HEAD => "HEAD",
        id::DHEAD => "DHEAD",
        id::CONFIG => "CONFIG",
        id::RVEL => "RVEL",
        id::SETRA => "SETRA",
        id::SONAR => "SONAR",
        id::STOP => "STOP",
        id::VEL2 => "VEL2",
        id::BUMP_STALL => "BUMP_STALL",
        id::ESTOP => "ESTOP",
        _ => "?",
    }
}

impl VirtualPioneer {
    /// The robot in the scenario named `scenario` (built in, or a TOML file).
    pub fn open(scenario: &str, seed: u64, lockstep: bool) -> Result<Self, String> {
        Ok(Self::new(&Scenario::named(scenario)?, seed, lockstep))
    }

    /// A Pioneer 1 in `scenario` at a start pose drawn from `seed`.
    pub fn new(scenario: &Scenario, seed: u64, lockstep: bool) -> Self {
        let mut v = Self {
            world: World::new(Body::pioneer().all_sensors(), scenario, seed),
            frame: SensorFrame::default(),
            wheels: (0.0, 0.0),
            trans: 0.0,
            rot_deg: 0.0,
            blocked: false,
            sync: 0,
            open: false,
            lockstep,
            sim_time: 0.0,
            next_sip: 0.0,
            last_heard: None,
            truth: Truth::default(),
        };
        v.sync_pose();
        v
    }

    /// Start a new client connection: the handshake again (unless `stay_open`:
    /// a robot still open from an earlier client, sending SIPs).
    pub fn new_client(&mut self, stay_open: bool, now: f64) {
        self.sync = 0;
        self.open = stay_open && self.open;
        self.last_heard = Some(now);
        self.next_sip = now;
    }

    fn sync_pose(&mut self) {
        let p = self.world.pose;
        self.truth.pose = [p.x, p.y, p.theta];
    }

    fn step_world(&mut self) {
        let (l, r) = (self.wheels.0 / 1000.0, self.wheels.1 / 1000.0);
        self.blocked = self.world.drive(l, r);
        self.truth.steps += 1;
        self.truth.contact_steps += u64::from(self.blocked);
        self.sync_pose();
    }

    fn set_from_trans_rot(&mut self) {
        let half = self.rot_deg.to_radians() * self.world.body.wheel_base / 2.0 * 1000.0;
        self.wheels = (self.trans - half, self.trans + half);
    }

    /// The SIP for the present state.
    pub fn sip(&mut self) -> Vec<u8> {
        self.world.sense(&mut self.frame);
        let o = self.world.odometry;
        let raw15 = |m: f64| ((m * 1000.0 / P1.dist_conv).round() as i64).rem_euclid(0x8000) as u16;
        let stall = u8::from(self.blocked);
        let s = Sip {
            kind: if self.wheels == (0.0, 0.0) {
                0x32
            } else {
                0x33
            },
            x: raw15(o.x),
            y: raw15(o.y),
            theta: (o.theta / P1.angle_conv).round() as i16,
            left_vel: (if self.blocked { 0.0 } else { self.wheels.0 } / P1.vel_conv).round() as i16,
            right_vel: (if self.blocked { 0.0 } else { self.wheels.1 } / P1.vel_conv).round()
                as i16,
            battery: 125,
            stall_left: stall,
            stall_right: stall,
            control: 0,
            flags: 1,
            compass: 0,
            sonars: self
                .frame
                .proximity
                .iter()
                .enumerate()
                .map(|(i, &mm)| {
                    (
                        i as u8,
                        (mm / P1.range_conv).round().clamp(0.0, 65535.0) as u16,
                    )
                })
                .collect(),
            trailer: Some([0; 5]),
        };
        let mut out = vec![];
        packet::frame(&s.data(), &mut out);
        out
    }

    /// Advance to `now`: the world (real time), SIPs due, the watchdog.
    pub fn tick(&mut self, now: f64, out: &mut Vec<u8>) {
        if !self.lockstep {
            while self.sim_time + self.world.body.dt <= now {
                self.sim_time += self.world.body.dt;
                self.step_world();
            }
        }
        if self.open
            && self.last_heard.is_some_and(|t| now - t > WATCHDOG)
            && self.wheels != (0.0, 0.0)
        {
            self.wheels = (0.0, 0.0);
            (self.trans, self.rot_deg) = (0.0, 0.0);
            self.truth.watchdog_stops += 1;
        }
        if self.open && !self.lockstep && now >= self.next_sip {
            self.next_sip = now + SIP_PERIOD;
            out.extend(self.sip());
        }
    }

    /// One packet's data from the client; replies go to `out`.
    pub fn handle(&mut self, data: &[u8], now: f64, out: &mut Vec<u8>) {
        if self.open
            && let Some(t) = self.last_heard
        {
            self.truth.max_gap = self.truth.max_gap.max(now - t);
        }
        self.last_heard = Some(now);
        let c = match Command::parse(data) {
            Ok(c) => c,
            Err(_) => {
                self.truth.malformed += 1;
                return;
            }
        };
        self.truth.commands += 1;
        self.truth.last_command = name(c.id).into();
        if !self.open {
            // The handshake: echo SYNC0, SYNC1; SYNC2 gets the identification.
            // After SYNC2, command 1 is OPEN, no longer SYNC1.
            match c.id {
                id::OPEN if self.sync == 3 => {
                    self.open = true;
                    self.truth.connections += 1;
                    self.next_sip = now + SIP_PERIOD;
                    out.extend(self.sip());
                }
                0 | 1 if c.arg == crate::command::Arg::None => {
                    self.sync = c.id + 1;
                    packet::frame(&[c.id], out);
                }
                2 if self.sync == 2 => {
                    self.sync = 3;
                    packet::frame(b"\x02operant-virtual\0Pioneer\0pion1m\0", out);
                }
                _ => {}
            }
            return;
        }
        match c.id {
            id::CLOSE => {
                self.open = false;
                self.sync = 0;
                self.wheels = (0.0, 0.0);
                self.truth.closes += 1;
            }
            id::VEL2 => {
                let (l, r) = c.vel2_wheels();
                self.wheels = (
                    f64::from(l) * P1.vel2_divisor,
                    f64::from(r) * P1.vel2_divisor,
                );
                self.lockstep_step(out);
            }
            id::VEL => {
                self.trans = f64::from(c.int_arg()).clamp(-P1.max_speed, P1.max_speed);
                self.set_from_trans_rot();
            }
            id::RVEL => {
                self.rot_deg = f64::from(c.int_arg()).clamp(-P1.max_rot, P1.max_rot);
                self.set_from_trans_rot();
                self.lockstep_step(out);
            }
            id::STOP | id::ESTOP => {
                self.wheels = (0.0, 0.0);
                (self.trans, self.rot_deg) = (0.0, 0.0);
            }
            _ => {}
        }
        let m = P1.max_speed;
        self.wheels = (self.wheels.0.clamp(-m, m), self.wheels.1.clamp(-m, m));
    }

    fn lockstep_step(&mut self, out: &mut Vec<u8>) {
        if self.lockstep {
            self.step_world();
            out.extend(self.sip());
        }
    }

    /// True while a client is connected and open.
    pub fn is_open(&self) -> bool {
        self.open
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn packets(bytes: &[u8]) -> Vec<Vec<u8>> {
        let mut d = packet::Decoder::default();
        let mut v = vec![];
        d.push(bytes, &mut v);
        v
    }

    fn robot() -> VirtualPioneer {
        VirtualPioneer::new(&Scenario::builtin("pioneer_lab").unwrap(), 2, true)
    }

    #[test]
    fn the_handshake_identifies_a_pioneer_1_and_open_starts_sips() {
        let mut v = robot();
        let mut out = vec![];
        for k in [0u8, 1] {
            out.clear();
            v.handle(&[k], 0.0, &mut out);
            assert_eq!(packets(&out), vec![vec![k]]);
        }
        out.clear();
        v.handle(&[2], 0.0, &mut out);
        let p = packets(&out);
        assert!(p[0].ends_with(b"Pioneer\0pion1m\0"));
        out.clear();
        v.handle(&[1], 0.0, &mut out);
        let sip = Sip::parse(&packets(&out)[0]).unwrap();
        assert_eq!(sip.sonars.len(), 7);
        assert!(v.is_open());
    }

    #[test]
    fn vel2_moves_the_robot_in_pioneer_1_units() {
        let mut v = robot();
        let mut out = vec![];
        for d in [[0u8].as_slice(), &[1], &[2], &[1]] {
            v.handle(d, 0.0, &mut out);
        }
        out.clear();
        // 50 x 4 = 200 mm/s on both wheels for one 100 ms period.
        v.handle(&Command::vel2(50, 50).data(), 0.1, &mut out);
        let sip = Sip::parse(&packets(&out)[0]).unwrap();
        if !sip.stalled() {
            assert_eq!(sip.left_vel, (200.0 / P1.vel_conv).round() as i16);
            assert_eq!(sip.kind, 0x33);
        }
        assert_eq!(v.truth.steps, 1);
        assert_eq!(v.truth.last_command, "VEL2");
    }
}
