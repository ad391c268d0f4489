//! The `Robot` abstraction every link implements: read one sensor frame,
//! apply a motor command, stop. Speeds are SI (m/s per wheel); each link
//! converts them to its wire units and clamps them to its robot's limits.

use crate::LinkError;
use operant_core::{SensorLayout, Wheels};
use serde::Serialize;

/// A pose from the robot's odometry (m, m, rad counter-clockwise).
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize)]
pub struct Pose {
    /// x, m.
    pub x: f64,
    /// y, m.
    pub y: f64,
    /// Heading, rad.
    pub theta: f64,
}

/// One sensor frame as the robot gives it.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Reading {
    /// Raw proximity readings, the layout's CSs in order.
    pub proximity: Vec<f64>,
    /// Raw light readings.
    pub light: Vec<f64>,
    /// The collision UCS as the robot detects it (bump, minimum range, stall).
    pub collision: bool,
    /// Odometry, when the robot has it.
    pub pose: Option<Pose>,
}

/// Bytes and faults on the wire, for the loop's statistics.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize)]
pub struct WireCounters {
    /// Bytes written.
    pub bytes_out: u64,
    /// Bytes read.
    pub bytes_in: u64,
    /// Garbage dropped (bad lines, bad checksums, stray replies).
    pub garbage: u64,
    /// Requests sent again after a timeout or a lost reply.
    pub retries: u64,
}

/// A robot behind a link.
pub trait Robot {
    /// Its CSs (each one's polarity) and wheel geometry: all the controller knows of it.
    fn layout(&self) -> (SensorLayout, Wheels);
    /// The proximity CSs (indices into the layout's) that face backwards:
    /// explore's get-free manoeuvre stops backing when one reads nearer.
    /// The controller never sees this. Default: none.
    fn rear_css(&self) -> Vec<usize> {
        Vec::new()
    }
    /// Read one frame into `r`.
    fn read(&mut self, r: &mut Reading) -> Result<(), LinkError>;
    /// Apply wheel speeds (m/s, left and right).
    fn drive(&mut self, left: f64, right: f64) -> Result<(), LinkError>;
    /// Stop the wheels (the fail-safe: the last thing every link sends).
    fn stop(&mut self) -> Result<(), LinkError>;
    /// Called while the loop waits out its period (every 10 ms or so) and in
    /// place of `drive` in a dry run: keep the link alive (a Pioneer needs a
    /// command at least every 500 ms) and drain input. Default: nothing.
    fn idle(&mut self) -> Result<(), LinkError> {
        Ok(())
    }
    /// What `drive` would put on the wire, for `--dry-run`.
    fn describe_drive(&self, left: f64, right: f64) -> String;
    /// Counters so far.
    fn counters(&self) -> WireCounters {
        WireCounters::default()
    }
    /// What the link has to say about the run, after `stop` (how the stop
    /// was confirmed, what the robot refused): lines for the summary.
    fn notes(&self) -> Vec<String> {
        Vec::new()
    }
}
