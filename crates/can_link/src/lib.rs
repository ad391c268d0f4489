//! # can-link
//!
//! Drive CAN-bus rovers with the operant learning controller, on the shared
//! loop of `operant-link`: an actuator [`profile`] (AgileX, ODrive, any DBC)
//! paired with range sensors mapped from DBC signals ([`dbc`]), over
//! SocketCAN or SLCAN ([`bus`], [`slcan`], sans-IO). [`virtual_rover`] and
//! [`serve`] are a simulated AgileX behind an SLCAN adapter, for tests and demos.
#![forbid(unsafe_code)]
#![warn(missing_docs)]

pub mod bus;
pub mod dbc;
pub mod frame;
pub mod profile;
pub mod rover;
pub mod serve;
pub mod slcan;
pub mod virtual_rover;
