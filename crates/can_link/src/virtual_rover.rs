//! A virtual AgileX rover behind an SLCAN adapter: the sim crate's Pioneer 1
//! body (its 7 sonars standing in for a Scout's ultrasonic ring) in an arena,
//! taking protocol V2 commands and answering with its motion and system
//! state and with its ranges in the frames `tests/can/operant_rover.dbc`
//! defines (RANGES_A 0x6A0: sonars 0-3, RANGES_B 0x6A1: sonars 4-6, u16 mm,
//! little-endian). Lockstep: each 0x111 advances one 100 ms period and the
//! feedback follows (and one report answers each 0x421); real time: feedback
//! every 100 ms.

use crate::frame::CanFrame;
use crate::profile::{agilex, agilex_motion};
use operant_core::SensorFrame;
use operant_sim::{Body, Scenario, World};
use serde::Serialize;

/// RANGES_A's id.
pub const RANGES_A: u16 = 0x6A0;
/// RANGES_B's id.
pub const RANGES_B: u16 = 0x6A1;

/// Ground truth, written by `simulate --stats`.
#[derive(Debug, Clone, Default, Serialize)]
pub struct Truth {
    /// World steps.
    pub steps: u64,
    /// Steps in contact.
    pub contact_steps: u64,
    /// Motion commands (0x111) taken.
    pub motion_commands: u64,
    /// Frames received.
    pub frames: u64,
    /// The last 0x421 control mode byte (0 standby, 1 CAN).
    pub control_mode: u8,
    /// The last 0x111 (linear m/s, angular rad/s).
    pub last_motion: (f64, f64),
    /// The e-stop was raised.
    pub estop: bool,
}

/// The rover.
pub struct VirtualAgilex {
    world: World,
    frame: SensorFrame,
    wheels: (f64, f64),
    blocked: bool,
    lockstep: bool,
    sim_time: f64,
    estop_after: Option<u64>,
    travel: (f64, f64),
    count: u8,
    /// The truth so far.
    pub truth: Truth,
}

impl VirtualAgilex {
    /// The rover in the scenario named `scenario` (built in, or a TOML file).
    pub fn open(
        scenario: &str,
        seed: u64,
        lockstep: bool,
        estop_after: Option<u64>,
    ) -> Result<Self, String> {
        Ok(Self::new(
            &Scenario::named(scenario)?,
            seed,
            lockstep,
            estop_after,
        ))
    }

    /// A rover in `scenario` from `seed`; an e-stop after `estop_after` motion commands.
    pub fn new(scenario: &Scenario, seed: u64, lockstep: bool, estop_after: Option<u64>) -> Self {
        Self {
            world: World::new(Body::pioneer().all_sensors(), scenario, seed),
            frame: SensorFrame::default(),
            wheels: (0.0, 0.0),
            blocked: false,
            lockstep,
            sim_time: 0.0,
            estop_after,
            travel: (0.0, 0.0),
            count: 0,
            truth: Truth::default(),
        }
    }

    fn step(&mut self) {
        self.blocked = self.world.drive(self.wheels.0, self.wheels.1);
        // Encoders: the wheels' travel (a blocked rover's wheels stall).
        if !self.blocked {
            let dt = self.world.body.dt;
            self.travel.0 += self.wheels.0 * dt;
            self.travel.1 += self.wheels.1 * dt;
        }
        self.truth.steps += 1;
        self.truth.contact_steps += u64::from(self.blocked);
    }

    /// The feedback frames for the present state.
    pub fn feedback(&mut self, out: &mut Vec<CanFrame>) {
        self.world.sense(&mut self.frame);
        let mm: Vec<u16> = self
            .frame
            .proximity
            .iter()
            .map(|&d| d.round().clamp(0.0, 65535.0) as u16)
            .collect();
        let pack = |v: &[u16]| v.iter().flat_map(|x| x.to_le_bytes()).collect::<Vec<u8>>();
        out.push(CanFrame::new(RANGES_A, &pack(&mm[..4.min(mm.len())])));
        out.push(CanFrame::new(RANGES_B, &pack(&mm[4.min(mm.len())..])));
        let (l, r) = if self.blocked {
            (0.0, 0.0)
        } else {
            self.wheels
        };
        let base = self.world.body.wheel_base;
        out.push(CanFrame::new(
            agilex::MOTION_STATE,
            &agilex_motion(0.5 * (l + r), (r - l) / base),
        ));
        let mm = |m: f64| ((m * 1000.0).round() as i64 as i32).to_be_bytes();
        let (l, r) = (mm(self.travel.0), mm(self.travel.1));
        out.push(CanFrame::new(
            agilex::ODOMETRY,
            &[l[0], l[1], l[2], l[3], r[0], r[1], r[2], r[3]],
        ));
        let state = u8::from(self.truth.estop);
        self.count = self.count.wrapping_add(1);
        let battery = 250u16.to_be_bytes(); // 25.0 V
        out.push(CanFrame::new(
            agilex::SYSTEM_STATE,
            &[
                state,
                self.truth.control_mode,
                battery[0],
                battery[1],
                0,
                0,
                0,
                self.count,
            ],
        ));
    }

    /// Real time: advance to `now` and give the feedback due.
    pub fn tick(&mut self, now: f64, out: &mut Vec<CanFrame>) {
        if self.lockstep {
            return;
        }
        while self.sim_time + self.world.body.dt <= now {
            self.sim_time += self.world.body.dt;
            self.step();
            self.feedback(out);
        }
    }

    /// A frame from the bus.
    pub fn handle(&mut self, f: &CanFrame, out: &mut Vec<CanFrame>) {
        self.truth.frames += 1;
        match f.id as u16 {
            agilex::CONTROL_MODE if !f.data.is_empty() => {
                self.truth.control_mode = f.data[0];
                if f.data[0] != 1 {
                    self.wheels = (0.0, 0.0);
                }
                // A state report answers the mode change (the first frame a
                // lockstep client reads before its first command).
                self.feedback(out);
            }
            agilex::MOTION_CMD if f.data.len() >= 4 => {
                let v = f64::from(i16::from_be_bytes([f.data[0], f.data[1]])) / 1000.0;
                let w = f64::from(i16::from_be_bytes([f.data[2], f.data[3]])) / 1000.0;
                self.truth.last_motion = (v, w);
                self.truth.motion_commands += 1;
                if self
                    .estop_after
                    .is_some_and(|n| self.truth.motion_commands > n)
                {
                    self.truth.estop = true;
                }
                let half = 0.5 * w * self.world.body.wheel_base;
                self.wheels = if self.truth.control_mode == 1 && !self.truth.estop {
                    (v - half, v + half)
                } else {
                    (0.0, 0.0)
                };
                if self.lockstep {
                    self.step();
                    self.feedback(out);
                }
            }
            _ => {}
        }
    }
}
