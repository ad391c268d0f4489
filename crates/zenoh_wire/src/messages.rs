//! The JSON messages on the wire. Field names are core's `SensorFrame` and
//! `MotorCommand` names, so a frame is a `SensorFrame` plus `seq` and `time`.

use operant_core::{MotorCommand, Phase, SensorFrame, TrainingConfig};
use serde::{Deserialize, Serialize};

/// `<prefix>/<robot>/sense`: one sensor frame.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "schemars", derive(schemars::JsonSchema))]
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
    /// The collision UCS. Required while the service trains the robot (the
    /// protocol turns on it); false when absent otherwise.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub collision: Option<bool>,
    /// Heading error to a target, rad (0 = straight on).
    #[serde(default)]
    pub target_angle: f64,
    /// Section 5's training by hand: node k turned on (desired and executed).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub explore_node: Option<usize>,
    /// Section 5's training protocol, run by the service: from this frame on
    /// (until `control` `train_off`, or the protocol's `collisions`), every
    /// frame is one cycle of it and the command carries the node or the
    /// get-free manoeuvre. A different request restarts the protocol.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub train: Option<TrainRequest>,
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
            collision: self.collision.unwrap_or(false),
            target_angle: self.target_angle,
        }
    }

    /// A frame from a core frame (`seq` and `time` to be set).
    pub fn from_frame(f: &SensorFrame) -> Self {
        Self {
            proximity: f.proximity.clone(),
            light: f.light.clone(),
            collision: Some(f.collision),
            target_angle: f.target_angle,
            ..Self::default()
        }
    }
}

/// A robot's request to be trained by the service.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "schemars", derive(schemars::JsonSchema))]
#[serde(deny_unknown_fields)]
pub struct TrainRequest {
    /// The robot's control period, s: the protocol's times are counted in it.
    #[serde(default = "default_period")]
    pub period: f64,
    /// The protocol's settings (core's `TrainingConfig`; every field optional).
    #[serde(default)]
    pub config: TrainingConfig,
}

fn default_period() -> f64 {
    0.1
}

impl Default for TrainRequest {
    fn default() -> Self {
        Self {
            period: default_period(),
            config: TrainingConfig::default(),
        }
    }
}

/// Where the service's training protocol is for a robot.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "schemars", derive(schemars::JsonSchema))]
pub struct Training {
    /// The protocol's phase this cycle: `node`, `backing`, `turning`, `done`.
    pub phase: Phase,
    /// The node turned on (or last turned on).
    pub node: usize,
    /// Training collisions so far.
    pub training_collisions: u64,
    /// Cycles in contact during the get-free manoeuvre so far.
    pub manoeuvre_contacts: u64,
    /// Cycles of the protocol so far.
    pub cycles: u64,
}

/// A layout by preset name or in full.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "schemars", derive(schemars::JsonSchema))]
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

/// `<prefix>/<robot>/cmd`: the answer to one frame, core's `MotorCommand`
/// (its fields at the top level of the message) with the frame's `seq`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "schemars", derive(schemars::JsonSchema))]
pub struct Cmd {
    /// The frame's `seq`.
    pub seq: u64,
    /// The command: wheel speeds, the winning node, the drives.
    #[serde(flatten)]
    pub command: MotorCommand,
    /// The training protocol, while the service trains this robot.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub training: Option<Training>,
}

impl Cmd {
    /// From a core command.
    pub fn from_core(seq: u64, c: &MotorCommand) -> Self {
        Self {
            seq,
            command: *c,
            training: None,
        }
    }

    /// The watchdog's stop (the last frame's `seq`).
    pub fn stop(seq: u64) -> Self {
        Self::from_core(seq, &MotorCommand::default())
    }
}

/// `<prefix>/<robot>/status`: once a second.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "schemars", derive(schemars::JsonSchema))]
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
    /// The training protocol, while the service trains this robot.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub training: Option<Training>,
    /// In a fleet, the fleet id of the service that answers the robot.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub service: Option<String>,
}

/// `<prefix>/<robot>/error`: why a frame was refused.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "schemars", derive(schemars::JsonSchema))]
pub struct ErrorMsg {
    /// The frame's `seq`, when it could be read.
    pub seq: Option<u64>,
    /// What was wrong.
    pub error: String,
}

/// `<prefix>/<robot>/snapshot`: a robot's learned state as a fleet of
/// services keeps it in zenoh (put by the service that answers the robot,
/// every save interval and when it lets the robot go; held by zenoh
/// storages), so that whichever service owns the robot next restores it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "schemars", derive(schemars::JsonSchema))]
#[serde(deny_unknown_fields)]
pub struct SharedState {
    /// The robot id.
    pub robot: String,
    /// The fleet id of the service that put it.
    pub service: String,
    /// Frames the robot has had answered in total, across services: of two
    /// states, the one with more frames is the newer.
    pub frames: u64,
    /// The service let the robot go (a hand-off, forgetting it, or its
    /// shutdown): the robot's owner may take it at once. Not released: the
    /// service still answers the robot, and a new owner waits for it to let
    /// go while it is alive.
    pub released: bool,
    /// The seq of the last frame the putting service answered. A new owner
    /// restoring a released state leaves a frame up to it unanswered (one
    /// it queued while the hand-off went on: the old owner answered it).
    /// Absent in copies from before it was added.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub last_seq: Option<u64>,
    /// The learned state.
    pub state: operant_core::Snapshot,
}

impl SharedState {
    /// The newest of several copies (storages may hold different ones):
    /// most frames, and of equal frames a released one.
    pub fn newest(copies: impl IntoIterator<Item = SharedState>) -> Option<SharedState> {
        copies.into_iter().max_by_key(|c| (c.frames, c.released))
    }
}
