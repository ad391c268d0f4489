//! # pioneer-link
//!
//! Drive a Pioneer (Pioneer 1 PSOS, and the P2OS, AROS and ARCOS of later
//! Pioneers) over its client-server protocol (docs/protocols.md section 2) with
//! the operant learning controller, on the shared loop of `operant-link`.
//! The protocol is sans-IO ([`packet`], [`command`], [`sip`], [`client`]);
//! [`robot`] puts it on a port; [`virtual_robot`] and [`serve`] are the
//! server side over the simulator's Pioneer 1, for tests and demos.
#![forbid(unsafe_code)]
#![warn(missing_docs)]

pub mod client;
pub mod command;
pub mod packet;
pub mod robot;
pub mod robot_type;
pub mod serve;
pub mod sip;
pub mod virtual_robot;
