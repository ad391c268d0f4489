//! # operant-zenoh-wire
//!
//! What travels between a robot and the operant zenoh service, and nothing
//! else: the messages (`messages`), the key space (`keys`), the payload
//! format a zenoh encoding names (`format`), the session options
//! (`options`) and the robot-side client (`client`). The service
//! (operant-zenoh) and every robot link depend on this crate, so a robot
//! binary carries neither the service nor the simulator.

pub mod client;
pub mod format;
pub mod keys;
pub mod messages;
pub mod options;

pub use client::Client;
pub use format::Format;
pub use keys::Keys;
pub use options::{Options, zenoh_config};
