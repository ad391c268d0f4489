//! # mavlink-link
//!
//! Drive an ArduPilot or PX4 ground rover over MAVLink from a companion
//! computer with the operant learning controller, on the shared loop of
//! `operant-link` (docs/protocols.md section 3). [`setpoint`] turns forward
//! speed and turn rate into the message that carries them, [`vehicle`] is
//! the sans-IO state of the vehicle (ids, heartbeat, mode, arming, acks,
//! range CSs, speed, pose), [`mode`] the modes in each autopilot's
//! numbers, and [`robot`] puts both on a `mavlink` crate connection.
#![forbid(unsafe_code)]
#![warn(missing_docs)]

pub mod mode;
pub mod robot;
pub mod setpoint;
pub mod vehicle;
