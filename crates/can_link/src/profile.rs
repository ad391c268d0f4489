//! Rover profiles (docs/protocols.md section 4): what frames start, drive and
//! stop a rover, and which feedback frames mean a fault.
//!
//! - `agilex`: Scout, Scout Mini, Tracer, Hunter, protocol V2 (500 kbit/s,
//!   big-endian): 0x421 control mode (1 CAN at start, 0 standby at the end),
//!   0x111 motion (linear mm/s, angular mrad/s) at 50 Hz; 0x211 system state
//!   (e-stop, exception or error bits stop the loop), 0x221 motion state.
//! - `odrive`: two ODrive axes on CANSimple (250 kbit/s, little-endian,
//!   id = node << 5 | cmd): closed-loop state and velocity control at start,
//!   Set_Input_Vel in turns/s, heartbeats' axis errors stop the loop, idle at the end.
//! - `dbc`: wheel speeds, or forward speed and turn rate, into signals of the user's DBC.

use crate::dbc::SignalRef;
use crate::frame::CanFrame;
use operant_link::LinkError;
use std::time::Duration;

/// A rover's CAN dialect.
pub trait Profile: Send {
    /// Its name, for messages.
    fn name(&self) -> &'static str;
    /// The bus bit rate, kbit/s.
    fn kbit(&self) -> u32;
    /// Frames that put the rover under our control.
    fn start(&mut self) -> Vec<CanFrame>;
    /// Frames for wheel speeds (m/s) over a track `track` m wide.
    fn command(&mut self, left: f64, right: f64, track: f64) -> Vec<CanFrame>;
    /// Frames that stop it and hand it back.
    fn stop(&mut self) -> Vec<CanFrame>;
    /// A feedback frame; a fault the rover reports is an error.
    fn on_frame(&mut self, f: &CanFrame) -> Result<(), LinkError>;
    /// The measured forward speed, m/s, signed (reversing is negative), if the rover reports one.
    fn speed(&self) -> Option<f64>;
    /// The measured turn rate, rad/s (magnitude), if the rover reports one:
    /// a turn in place that does not turn is a stall too.
    fn turn_rate(&self) -> Option<f64> {
        None
    }
    /// How often the command must be repeated.
    fn repeat(&self) -> Duration;
    /// Odometry from where the rover started (x ahead, y left), if it reports it.
    fn pose(&self) -> Option<operant_link::Pose> {
        None
    }
}

/// Differential odometry from cumulative wheel travel (m), the first reading the origin.
#[derive(Debug, Clone, Default)]
pub struct WheelOdometry {
    last: Option<(f64, f64)>,
    /// The pose so far.
    pub pose: Option<operant_link::Pose>,
}

impl WheelOdometry {
    /// New cumulative travel of each wheel over a `track` m wide base.
    pub fn update(&mut self, left: f64, right: f64, track: f64) {
        let p = self.pose.get_or_insert_with(operant_link::Pose::default);
        if let Some((l0, r0)) = self.last {
            let (dl, dr) = (left - l0, right - r0);
            let (ds, dth) = (0.5 * (dl + dr), (dr - dl) / track);
            let mid = p.theta + 0.5 * dth;
            p.x += ds * mid.cos();
            p.y += ds * mid.sin();
            let th = p.theta + dth;
            p.theta = th.sin().atan2(th.cos());
        }
        self.last = Some((left, right));
    }
}

fn finite(v: f64) -> f64 {
    if v.is_finite() { v } else { 0.0 }
}

/// AgileX protocol V2.
#[derive(Debug, Default)]
pub struct Agilex {
    speed: Option<f64>,
    turn: Option<f64>,
    /// Track width for the odometry, m (set by the rover).
    pub track: f64,
    odometry: WheelOdometry,
}

/// AgileX ids.
pub mod agilex {
    /// Motion command.
    pub const MOTION_CMD: u16 = 0x111;
    /// Control mode.
    pub const CONTROL_MODE: u16 = 0x421;
    /// System state.
    pub const SYSTEM_STATE: u16 = 0x211;
    /// Motion state.
    pub const MOTION_STATE: u16 = 0x221;
    /// Odometry.
    pub const ODOMETRY: u16 = 0x311;
}

/// Forward speed and turn rate as 0x111's layout (also 0x221's).
pub fn agilex_motion(v: f64, omega: f64) -> [u8; 8] {
    let l = (finite(v) * 1000.0).round().clamp(-32768.0, 32767.0) as i16;
    let a = (finite(omega) * 1000.0).round().clamp(-32768.0, 32767.0) as i16;
    let (l, a) = (l.to_be_bytes(), a.to_be_bytes());
    [l[0], l[1], a[0], a[1], 0, 0, 0, 0]
}

impl Agilex {
    /// An AgileX whose odometry uses this track width (m).
    pub fn new(track: f64) -> Self {
        Self {
            track,
            ..Self::default()
        }
    }
}

impl Profile for Agilex {
    fn name(&self) -> &'static str {
        "agilex"
    }
    fn kbit(&self) -> u32 {
        500
    }
    fn start(&mut self) -> Vec<CanFrame> {
        vec![CanFrame::new(agilex::CONTROL_MODE, &[0x01])]
    }
    fn command(&mut self, left: f64, right: f64, track: f64) -> Vec<CanFrame> {
        let (v, w) = (0.5 * (left + right), (right - left) / track);
        vec![CanFrame::new(agilex::MOTION_CMD, &agilex_motion(v, w))]
    }
    fn stop(&mut self) -> Vec<CanFrame> {
        vec![
            CanFrame::new(agilex::MOTION_CMD, &[0; 8]),
            CanFrame::new(agilex::CONTROL_MODE, &[0x00]),
        ]
    }
    fn on_frame(&mut self, f: &CanFrame) -> Result<(), LinkError> {
        match f.id as u16 {
            agilex::SYSTEM_STATE if f.data.len() >= 6 => {
                let errors = u16::from_be_bytes([f.data[4], f.data[5]]);
                match f.data[0] {
                    1 => {
                        return Err(LinkError::Robot(
                            "AgileX e-stop (0x211 vehicle state 1)".into(),
                        ));
                    }
                    2 => {
                        return Err(LinkError::Robot(format!(
                            "AgileX exception (0x211), error bits 0x{errors:04X}"
                        )));
                    }
                    _ if errors != 0 => {
                        return Err(LinkError::Robot(format!(
                            "AgileX error bits 0x{errors:04X} (0x211)"
                        )));
                    }
                    _ => {}
                }
            }
            agilex::MOTION_STATE if f.data.len() >= 2 => {
                self.speed = Some(f64::from(i16::from_be_bytes([f.data[0], f.data[1]])) / 1000.0);
                if f.data.len() >= 4 {
                    self.turn =
                        Some(f64::from(i16::from_be_bytes([f.data[2], f.data[3]])).abs() / 1000.0);
                }
            }
            _ => {}
        }
        Ok(())
    }
    fn speed(&self) -> Option<f64> {
        self.speed
    }
    fn turn_rate(&self) -> Option<f64> {
        self.turn
    }
    fn repeat(&self) -> Duration {
        Duration::from_millis(20) // 50 Hz
    }
    fn pose(&self) -> Option<operant_link::Pose> {
        self.odometry.pose
    }
}

/// ODrive CANSimple commands.
pub mod odrive {
    /// Heartbeat: u32 axis error, u8 state.
    pub const HEARTBEAT: u32 = 0x001;
    /// Set_Axis_State: u32.
    pub const SET_AXIS_STATE: u32 = 0x007;
    /// Encoder estimates: f32 turns, f32 turns/s.
    pub const ENCODER_ESTIMATES: u32 = 0x009;
    /// Set_Controller_Mode: i32 control mode, i32 input mode.
    pub const SET_CONTROLLER_MODE: u32 = 0x00B;
    /// Set_Input_Vel: f32 turns/s, f32 torque feed-forward.
    pub const SET_INPUT_VEL: u32 = 0x00D;
    /// Axis states.
    pub const IDLE: u32 = 1;
    /// Closed-loop control.
    pub const CLOSED_LOOP: u32 = 8;
}

/// Two ODrive axes.
#[derive(Debug)]
pub struct Odrive {
    /// Node ids (left, right).
    pub nodes: (u8, u8),
    /// Wheel radius, m.
    pub radius: f64,
    /// +1 or -1 per wheel (a mirrored motor turns the other way).
    pub signs: (f64, f64),
    vel: [Option<f64>; 2],
}

impl Odrive {
    /// Axes `nodes` driving wheels of `radius`.
    pub fn new(nodes: (u8, u8), radius: f64, signs: (f64, f64)) -> Self {
        Self {
            nodes,
            radius,
            signs,
            vel: [None; 2],
        }
    }

    fn frame(node: u8, cmd: u32, data: &[u8]) -> CanFrame {
        CanFrame::new(((u32::from(node) << 5) | cmd) as u16, data)
    }

    fn two_f32(a: f32, b: f32) -> [u8; 8] {
        let (a, b) = (a.to_le_bytes(), b.to_le_bytes());
        [a[0], a[1], a[2], a[3], b[0], b[1], b[2], b[3]]
    }

    fn state(&self, s: u32) -> Vec<CanFrame> {
        [self.nodes.0, self.nodes.1]
            .iter()
            .map(|&n| Self::frame(n, odrive::SET_AXIS_STATE, &s.to_le_bytes()))
            .collect()
    }
}

impl Profile for Odrive {
    fn name(&self) -> &'static str {
        "odrive"
    }
    fn kbit(&self) -> u32 {
        250
    }
    fn start(&mut self) -> Vec<CanFrame> {
        let mut v = Vec::new();
        for n in [self.nodes.0, self.nodes.1] {
            let mut d = [0u8; 8];
            d[..4].copy_from_slice(&2i32.to_le_bytes()); // velocity control
            d[4..].copy_from_slice(&1i32.to_le_bytes()); // passthrough input
            v.push(Self::frame(n, odrive::SET_CONTROLLER_MODE, &d));
        }
        v.extend(self.state(odrive::CLOSED_LOOP));
        v
    }
    fn command(&mut self, left: f64, right: f64, _track: f64) -> Vec<CanFrame> {
        let turns = |v: f64, sign: f64| {
            (finite(v) / (2.0 * std::f64::consts::PI * self.radius) * sign) as f32
        };
        vec![
            Self::frame(
                self.nodes.0,
                odrive::SET_INPUT_VEL,
                &Self::two_f32(turns(left, self.signs.0), 0.0),
            ),
            Self::frame(
                self.nodes.1,
                odrive::SET_INPUT_VEL,
                &Self::two_f32(turns(right, self.signs.1), 0.0),
            ),
        ]
    }
    fn stop(&mut self) -> Vec<CanFrame> {
        let mut v = self.command(0.0, 0.0, 1.0);
        v.extend(self.state(odrive::IDLE));
        v
    }
    fn on_frame(&mut self, f: &CanFrame) -> Result<(), LinkError> {
        let (node, cmd) = ((f.id >> 5) as u8, f.id & 0x1F);
        let side = if node == self.nodes.0 {
            0
        } else if node == self.nodes.1 {
            1
        } else {
            return Ok(());
        };
        match cmd {
            odrive::HEARTBEAT if f.data.len() >= 5 => {
                let err = u32::from_le_bytes([f.data[0], f.data[1], f.data[2], f.data[3]]);
                if err != 0 {
                    return Err(LinkError::Robot(format!(
                        "ODrive node {node}: axis error 0x{err:08X} (state {})",
                        f.data[4]
                    )));
                }
            }
            odrive::ENCODER_ESTIMATES if f.data.len() >= 8 => {
                let tps = f32::from_le_bytes([f.data[4], f.data[5], f.data[6], f.data[7]]);
                let s = if side == 0 {
                    self.signs.0
                } else {
                    self.signs.1
                };
                self.vel[side] =
                    Some(f64::from(tps) * s * 2.0 * std::f64::consts::PI * self.radius);
            }
            _ => {}
        }
        Ok(())
    }
    fn speed(&self) -> Option<f64> {
        match self.vel {
            [Some(l), Some(r)] => Some(0.5 * (l + r)),
            _ => None,
        }
    }
    fn repeat(&self) -> Duration {
        Duration::from_millis(100)
    }
}

/// The user's DBC: wheel speeds, or forward speed and turn rate, into signals.
#[derive(Debug)]
pub struct DbcDrive {
    /// (left, right) wheel speed signals, or (speed, omega).
    pub signals: (SignalRef, SignalRef),
    /// True: the pair is forward speed and turn rate.
    pub speed_omega: bool,
    /// The bus bit rate.
    pub kbit: u32,
    /// A forward-speed feedback signal, if any.
    pub speed_feedback: Option<SignalRef>,
    speed: Option<f64>,
}

impl DbcDrive {
    /// A DBC profile.
    pub fn new(
        signals: (SignalRef, SignalRef),
        speed_omega: bool,
        kbit: u32,
        speed_feedback: Option<SignalRef>,
    ) -> Self {
        Self {
            signals,
            speed_omega,
            kbit,
            speed_feedback,
            speed: None,
        }
    }
}

impl Profile for DbcDrive {
    fn name(&self) -> &'static str {
        "dbc"
    }
    fn kbit(&self) -> u32 {
        self.kbit
    }
    fn start(&mut self) -> Vec<CanFrame> {
        vec![]
    }
    fn command(&mut self, left: f64, right: f64, track: f64) -> Vec<CanFrame> {
        let (a, b) = if self.speed_omega {
            (0.5 * (left + right), (right - left) / track)
        } else {
            (left, right)
        };
        let (sa, sb) = &self.signals;
        let frame_for = |s: &SignalRef| CanFrame {
            id: s.id,
            extended: s.extended,
            data: vec![0; s.len],
            ..CanFrame::default()
        };
        let mut fa = frame_for(sa);
        sa.encode(a / sa.metres(), &mut fa.data);
        if sb.id == sa.id && sb.extended == sa.extended {
            sb.encode(b / sb.metres(), &mut fa.data);
            vec![fa]
        } else {
            let mut fb = frame_for(sb);
            sb.encode(b / sb.metres(), &mut fb.data);
            vec![fa, fb]
        }
    }
    fn stop(&mut self) -> Vec<CanFrame> {
        self.command(0.0, 0.0, 1.0)
    }
    fn on_frame(&mut self, f: &CanFrame) -> Result<(), LinkError> {
        if let Some(s) = &self.speed_feedback
            && s.id == f.id
            && let Some(v) = s.decode(&f.data)
        {
            self.speed = Some(v.abs() * s.metres());
        }
        Ok(())
    }
    fn speed(&self) -> Option<f64> {
        self.speed
    }
    fn repeat(&self) -> Duration {
        Duration::from_millis(100)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::slcan;

    fn line(f: &CanFrame) -> String {
        let mut v = vec![];
        slcan::encode(f, &mut v);
        String::from_utf8(v).unwrap()
    }

    #[test]
    fn agilex_frames_match_the_protocol_vector() {
        let mut a = Agilex::default();
        assert_eq!(line(&a.start()[0]), "t421101\r");
        // 0.5 m/s and -0.3 rad/s over a 1 m track: left 0.65, right 0.35.
        let f = a.command(0.65, 0.35, 1.0);
        assert_eq!(line(&f[0]), "t111801F4FED400000000\r");
        let s: Vec<_> = a.stop().iter().map(line).collect();
        assert_eq!(s, ["t11180000000000000000\r", "t421100\r"]);
    }

    #[test]
    fn an_agilex_e_stop_or_error_is_a_fault() {
        let mut a = Agilex::default();
        assert!(
            a.on_frame(&CanFrame::new(0x211, &[0, 1, 0, 250, 0, 0, 0, 1]))
                .is_ok()
        );
        let e = a
            .on_frame(&CanFrame::new(0x211, &[1, 1, 0, 250, 0, 0, 0, 2]))
            .unwrap_err();
        assert!(e.to_string().contains("e-stop"));
        let e = a
            .on_frame(&CanFrame::new(0x211, &[0, 1, 0, 250, 0x01, 0x02, 0, 3]))
            .unwrap_err();
        assert!(e.to_string().contains("0x0102"));
        a.on_frame(&CanFrame::new(0x221, &agilex_motion(-0.25, 0.0)))
            .unwrap();
        assert_eq!(a.speed(), Some(-0.25), "reversing is a negative speed");
    }

    #[test]
    fn odrive_frames_match_the_protocol_vectors() {
        // docs/protocols.md, node 3: closed loop `t067408000000`; 2.0 turns/s `t06D80000004000000000`.
        let mut o = Odrive::new((3, 4), 1.0 / (2.0 * std::f64::consts::PI), (1.0, 1.0));
        let start: Vec<_> = o.start().iter().map(line).collect();
        assert!(start.contains(&"t067408000000\r".to_string()), "{start:?}");
        assert!(
            start.contains(&"t06B80200000001000000\r".to_string()),
            "{start:?}"
        );
        let c: Vec<_> = o.command(2.0, -1.0, 0.5).iter().map(line).collect();
        assert_eq!(c[0], "t06D80000004000000000\r");
        assert_eq!(c[1], "t08D8000080BF00000000\r", "node 4, -1 turn/s");
        let stop: Vec<_> = o.stop().iter().map(line).collect();
        assert!(stop.contains(&"t067401000000\r".to_string()), "idle");
    }

    #[test]
    fn an_odrive_axis_error_is_a_fault_and_encoders_give_the_speed() {
        let mut o = Odrive::new((0, 1), 0.1, (1.0, -1.0));
        assert!(
            o.on_frame(&CanFrame::new(0x001, &[0, 0, 0, 0, 8, 0, 0, 0]))
                .is_ok()
        );
        let e = o
            .on_frame(&CanFrame::new(0x021, &[0x40, 0, 0, 0, 1, 0, 0, 0]))
            .unwrap_err();
        assert!(
            e.to_string().contains("node 1: axis error 0x00000040"),
            "{e}"
        );
        let est = |tps: f32| {
            let mut d = [0u8; 8];
            d[4..].copy_from_slice(&tps.to_le_bytes());
            d
        };
        o.on_frame(&CanFrame::new(0x009, &est(1.0))).unwrap();
        o.on_frame(&CanFrame::new(0x029, &est(-1.0))).unwrap();
        let v = 2.0 * std::f64::consts::PI * 0.1;
        assert!(
            (o.speed().unwrap() - v).abs() < 1e-6,
            "the mirrored right wheel forward too"
        );
        assert!(
            o.on_frame(&CanFrame::new(0x0E1, &[0xFF; 8])).is_ok(),
            "another node"
        );
    }
}
