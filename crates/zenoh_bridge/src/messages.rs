//! The JSON messages on the wire. Field names are core's `SensorFrame` and
//! `MotorCommand` names, so a frame is a `SensorFrame` plus `seq` and `time`.

use operant_core::{MotorCommand, SensorFrame};
use serde::{Deserialize, Serialize};

/// `<prefix>/<robot>/sense`: one sensor frame.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Sense {
    /// The robot's sequence number; the command that answers it carries it back.
    pub seq: u64,
    /// The robot's clock, s (informational).
    #[serde(default)]
    pub time: f64,
    /// Raw proximity readings (the layout's polarity and scale).
    pub proximity: Vec<f64>,
    /// Raw light readings.
    #[serde(default)]
    pub light: Vec<f64>,
    /// The collision UCS.
    #[serde(default)]
    pub collision: bool,
    /// Heading error to a target, rad (0 = straight on).
    #[serde(default)]
    pub target_angle: f64,
    /// Section 5's training: node k turned on (desired and executed).
    #[serde(default)]
    pub explore_node: Option<usize>,
    /// A new robot may declare its layout in its first frame: a preset name
    /// (`khepera`, `khepera6`, `pioneer`) or a core `SensorLayout`.
    #[serde(default)]
    pub layout: Option<LayoutDecl>,
}

impl Sense {
    /// The core frame.
    pub fn frame(&self) -> SensorFrame {
        SensorFrame {
            proximity: self.proximity.clone(),
            light: self.light.clone(),
            collision: self.collision,
            target_angle: self.target_angle,
        }
    }
}

/// A layout by preset name or in full.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(untagged)]
pub enum LayoutDecl {
    /// `khepera` (8 + 8, all sensors), `khepera6` (the paper's 6 + 6), `pioneer`.
    Preset(String),
    /// Any layout, with its wheels.
    Full {
        /// The CSs.
        layout: operant_core::SensorLayout,
        /// The wheels.
        wheels: operant_core::Wheels,
    },
}

/// `<prefix>/<robot>/cmd`: the answer to one frame.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct Cmd {
    /// The frame's `seq`.
    pub seq: u64,
    /// Angular velocity, rad/s, counter-clockwise positive.
    pub omega: f64,
    /// Left wheel speed, m/s.
    pub wheel_left: f64,
    /// Right wheel speed, m/s.
    pub wheel_right: f64,
    /// The winning angular-map node.
    pub winner: u32,
    /// Fear drive activation.
    pub fear: f64,
    /// Pleasure drive activation.
    pub pleasure: f64,
    /// Hunger signal.
    pub hunger: f64,
}

impl Cmd {
    /// From a core command.
    pub fn from_core(seq: u64, c: &MotorCommand) -> Self {
        Self {
            seq,
            omega: c.omega,
            wheel_left: c.wheel_left,
            wheel_right: c.wheel_right,
            winner: c.winner,
            fear: c.fear,
            pleasure: c.pleasure,
            hunger: c.hunger,
        }
    }

    /// The watchdog's stop (the last frame's `seq`).
    pub fn stop(seq: u64) -> Self {
        Self::from_core(seq, &MotorCommand::default())
    }
}

/// `<prefix>/<robot>/status`: once a second.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct Status {
    /// The robot id.
    pub robot: String,
    /// Well-formed frames answered.
    pub frames: u64,
    /// Malformed frames (answered on `error`).
    pub malformed: u64,
    /// Collision events (UCS onsets) seen.
    pub collisions: u64,
    /// Learning on or off.
    pub learning: bool,
    /// Seconds since the last frame.
    pub last_frame_age: f64,
    /// The watchdog stopped the robot and no frame has come since.
    pub stale: bool,
}

/// `<prefix>/<robot>/error`: why a frame was refused.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct ErrorMsg {
    /// The frame's `seq`, when it could be read.
    pub seq: Option<u64>,
    /// What was wrong.
    pub error: String,
}
