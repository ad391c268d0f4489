//! # khepera-link
//!
//! Drive a Khepera I or II over its serial ASCII protocol (docs/protocols.md
//! section 1) with the operant learning controller, on the shared loop of
//! `operant-link`. The protocol is sans-IO ([`protocol`], [`lines`],
//! [`session`]); [`robot`] puts it on a port; [`virtual_robot`] and
//! [`serve`] are the robot's side, backed by the simulator, for tests and
//! demos with no robot.
#![forbid(unsafe_code)]
#![warn(missing_docs)]

pub mod lines;
pub mod mapping;
pub mod protocol;
pub mod robot;
pub mod serve;
pub mod session;
pub mod virtual_robot;
