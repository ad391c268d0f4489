//! The two messages of every cycle: what the robot senses, what it is told to do.
//!
//! These field names are shared by the FMU variables, the zenoh JSON and the links.

use serde::{Deserialize, Serialize};

/// One cycle's raw readings, as the robot reports them.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "schemars", derive(schemars::JsonSchema))]
pub struct SensorFrame {
    /// Raw proximity-CS readings, in the layout's order.
    pub proximity: Vec<f64>,
    /// Raw light-CS readings, in the layout's order.
    pub light: Vec<f64>,
    /// The collision UCS: bump, a range at its minimum, or stalled wheels.
    pub collision: bool,
    /// Angle from the heading to the target, rad, counter-clockwise positive
    /// (0 = straight on); the desired angular velocity is `target_gain` times it.
    pub target_angle: f64,
}

/// One cycle's command.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "schemars", derive(schemars::JsonSchema))]
pub struct MotorCommand {
    /// Angular velocity of the winning node (eq 10), rad/s, counter-clockwise positive.
    pub omega: f64,
    /// Left wheel speed, m/s.
    pub wheel_left: f64,
    /// Right wheel speed, m/s.
    pub wheel_right: f64,
    /// J, the winning node of the angular-velocity map (0 = fastest clockwise turn).
    pub winner: u32,
    /// Fear drive activation y (eq 2).
    pub fear: f64,
    /// Pleasure drive activation y (eq 2, gated by hunger).
    pub pleasure: f64,
    /// Hunger dipole output: positive = hungry, negative = fullness (Fig 9).
    pub hunger: f64,
}

/// Heading error (rad, counter-clockwise positive, in (-pi, pi]) from a pose
/// (x, y, theta) to a goal: section 5's target angle for reactive target reaching.
pub fn heading_error(x: f64, y: f64, theta: f64, goal: [f64; 2]) -> f64 {
    let bearing = (goal[1] - y).atan2(goal[0] - x);
    let e = bearing - theta;
    e.sin().atan2(e.cos())
}
