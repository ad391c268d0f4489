//! # operant-zenoh
//!
//! The operant controller as an eclipse-zenoh service: a learning controller
//! per robot behind `<prefix>/<robot>/...` key expressions, spoken to in JSON
//! from any language with a zenoh binding. `service` is the logic without the
//! network (bytes and time in, messages out); `net` is the zenoh shell;
//! `robot` is a simulated robot for tests and demos. The messages, keys,
//! encodings and the robot-side client are operant-zenoh-wire's.
//! `config/secure/` (beside this crate's `src/`) is a mutual-TLS +
//! access-control deployment; the `tls` feature (default) builds zenoh's TLS.

pub mod departures;
pub mod fleet;
pub mod net;
pub mod robot;
pub mod schemas;
pub mod service;
pub mod share;
pub mod storage_manager;
pub mod store;

// The wire, shared with the robot links (operant-zenoh-wire).
pub use operant_zenoh_wire::{keys, messages};
