//! A virtual Khepera II: the robot's side of the protocol over the sim
//! crate's Khepera body and arena. Sans-IO: command lines and the time in,
//! reply bytes out; the serving shell (`serve`) adds the port and the line rate.
//!
//! Lockstep (for tests): each `D` advances the world one control period
//! (the body's `dt`). Real time: the world advances with the clock the
//! shell passes in, at the wheel speeds last set. Wheels blocked by an
//! obstacle read 0 on `E` and do not count on `H` (the stall the link
//! detects); a robot pushing into an obstacle stays against it.

use crate::protocol::{Command, ERROR_TEXT, Reply, SENSORS};
use operant_core::SensorFrame;
use operant_sim::{Body, Scenario, World};
use serde::Serialize;

/// Ground truth the virtual robot keeps, written by `simulate --stats`.
#[derive(Debug, Clone, Default, Serialize)]
pub struct Truth {
    /// World steps (control periods) simulated.
    pub steps: u64,
    /// Steps that ended in contact with an obstacle.
    pub contact_steps: u64,
    /// Well-formed commands answered.
    pub commands: u64,
    /// Malformed commands (answered with an error reply).
    pub malformed: u64,
    /// The last command received, as text.
    pub last_command: String,
    /// The true pose (x, y, theta).
    pub pose: [f64; 3],
    /// The true start pose (where the odometry's origin is).
    pub start_pose: [f64; 3],
}

/// The robot.
pub struct VirtualKhepera {
    world: World,
    frame: SensorFrame,
    speed: (i32, i32),
    measured: (i32, i32),
    counters: (i32, i32),
    lockstep: bool,
    /// Simulated time consumed, s (real-time mode).
    sim_time: f64,
    /// The truth so far.
    pub truth: Truth,
}

/// Largest speed the robot accepts, units.
pub const MAX_SPEED: i32 = 127;

impl VirtualKhepera {
    /// The robot in the scenario named `scenario` (built in, or a TOML file).
    pub fn open(scenario: &str, seed: u64, lockstep: bool) -> Result<Self, String> {
        Ok(Self::new(&Scenario::named(scenario)?, seed, lockstep))
    }

    /// A Khepera II in `scenario` at a start pose drawn from `seed`.
    pub fn new(scenario: &Scenario, seed: u64, lockstep: bool) -> Self {
        let world = World::new(Body::khepera().all_sensors(), scenario, seed);
        let mut v = Self {
            world,
            frame: SensorFrame::default(),
            speed: (0, 0),
            measured: (0, 0),
            counters: (0, 0),
            lockstep,
            sim_time: 0.0,
            truth: Truth::default(),
        };
        v.sync_pose();
        v.truth.start_pose = v.truth.pose;
        v
    }

    fn sync_pose(&mut self) {
        let p = self.world.pose;
        self.truth.pose = [p.x, p.y, p.theta];
    }

    fn step_world(&mut self) {
        let unit = crate::mapping::SPEED_UNIT;
        let (l, r) = (
            f64::from(self.speed.0) * unit,
            f64::from(self.speed.1) * unit,
        );
        let blocked = self.world.drive(l, r);
        let dt = self.world.body.dt;
        self.measured = if blocked { (0, 0) } else { self.speed };
        // 1 unit = 1 pulse per 10 ms.
        let pulses = |u: i32| (f64::from(u) * dt / 0.01).round() as i32;
        // Blocked, the body still pivots (the simulator lets it turn): the
        // encoders count that turn, the wheels' speed reads as stalled.
        let (cl, cr) = if blocked {
            let half = (self.speed.1 - self.speed.0) / 2;
            (-half, half)
        } else {
            self.speed
        };
        self.counters.0 = self.counters.0.wrapping_add(pulses(cl));
        self.counters.1 = self.counters.1.wrapping_add(pulses(cr));
        self.truth.steps += 1;
        self.truth.contact_steps += u64::from(blocked);
        self.sync_pose();
    }

    /// Real time: advance the world to `now` (s since start) in whole periods.
    pub fn advance_to(&mut self, now: f64) {
        if self.lockstep {
            return;
        }
        let dt = self.world.body.dt;
        while self.sim_time + dt <= now {
            self.sim_time += dt;
            self.step_world();
        }
    }

    /// Answer one command line (terminator stripped); the reply goes to `out`.
    pub fn handle(&mut self, line: &str, out: &mut Vec<u8>) {
        let cmd = match Command::parse(line) {
            Ok(c) => c,
            Err(_) => {
                self.truth.malformed += 1;
                Reply::Error(ERROR_TEXT.into()).encode(out);
                return;
            }
        };
        self.truth.commands += 1;
        self.truth.last_command = cmd.text();
        let reply = match cmd {
            Command::Version => Reply::Version(vec!["5.02".into(), "5.01".into()]),
            Command::SetSpeed(l, r) => {
                self.speed = (
                    l.clamp(-MAX_SPEED, MAX_SPEED),
                    r.clamp(-MAX_SPEED, MAX_SPEED),
                );
                if self.lockstep {
                    self.step_world();
                }
                Reply::SpeedSet
            }
            Command::ReadSpeed => Reply::Speed(self.measured.0, self.measured.1),
            Command::SetPosition(l, r) => {
                self.counters = (l, r);
                Reply::PositionSet
            }
            Command::ReadPosition => Reply::Position(self.counters.0, self.counters.1),
            Command::Led(..) => Reply::Led,
            Command::Proximity => {
                self.world.sense(&mut self.frame);
                Reply::Proximity(eight(&self.frame.proximity, 1023.0))
            }
            Command::Light => {
                self.world.sense(&mut self.frame);
                Reply::Light(eight(&self.frame.light, 500.0))
            }
        };
        reply.encode(out);
    }
}

fn eight(v: &[f64], max: f64) -> [u16; SENSORS] {
    let mut out = [0u16; SENSORS];
    for (o, x) in out.iter_mut().zip(v) {
        *o = x.round().clamp(0.0, max) as u16;
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn robot() -> VirtualKhepera {
        VirtualKhepera::new(&Scenario::builtin("khepera_cluttered").unwrap(), 3, true)
    }

    fn ask(v: &mut VirtualKhepera, line: &str) -> String {
        let mut out = vec![];
        v.handle(line, &mut out);
        String::from_utf8(out).unwrap()
    }

    #[test]
    fn it_answers_each_command_in_the_protocols_form() {
        let mut v = robot();
        assert_eq!(ask(&mut v, "B"), "b,5.02,5.01\r\n");
        assert_eq!(ask(&mut v, "D,10,-10"), "d\r\n");
        assert_eq!(ask(&mut v, "E"), "e,10,-10\r\n");
        assert_eq!(ask(&mut v, "H"), "h,100,-100\r\n", "10 units for 100 ms");
        assert_eq!(ask(&mut v, "G,0,0"), "g\r\n");
        assert_eq!(ask(&mut v, "H"), "h,0,0\r\n");
        assert_eq!(ask(&mut v, "L,0,1"), "l\r\n");
        let n = ask(&mut v, "N");
        assert!(n.starts_with("n,") && n.split(',').count() == 9, "{n}");
        let o = ask(&mut v, "O");
        assert!(o.starts_with("o,") && o.split(',').count() == 9, "{o}");
        assert_eq!(v.truth.steps, 1);
    }

    #[test]
    fn malformed_commands_get_the_error_reply_and_are_counted() {
        let mut v = robot();
        for bad in ["D,1", "Q", "D,x,y", "N,3", "\u{1}"] {
            assert_eq!(ask(&mut v, bad), "z,Protocol error\r\n", "{bad}");
        }
        assert_eq!(v.truth.malformed, 5);
        assert_eq!(v.truth.commands, 0);
    }

    fn parse_h(s: &str) -> (i32, i32) {
        match crate::protocol::Reply::parse(s.trim_end()) {
            Ok(crate::protocol::Reply::Position(l, r)) => (l, r),
            r => panic!("{r:?}"),
        }
    }

    #[test]
    fn pushing_into_a_wall_stalls_the_wheels() {
        let mut v = robot();
        let mut stalled = false;
        for _ in 0..3000 {
            ask(&mut v, "D,20,20");
            if ask(&mut v, "E") == "e,0,0\r\n" {
                stalled = true;
                break;
            }
        }
        assert!(stalled, "straight on meets an obstacle and stalls");
        assert!(v.truth.contact_steps > 0);
        let before = ask(&mut v, "H");
        ask(&mut v, "D,20,20");
        assert_eq!(ask(&mut v, "H"), before, "a stalled wheel does not count");
        ask(&mut v, "D,10,30");
        let (a, b) = (parse_h(&before), parse_h(&ask(&mut v, "H")));
        assert!(v.truth.contact_steps >= 2);
        assert_eq!((b.0 - a.0, b.1 - a.1), (-100, 100), "only the pivot counts");
    }
}
