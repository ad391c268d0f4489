//! # operant-zenoh
//!
//! The operant controller as an eclipse-zenoh service: a learning controller
//! per robot behind `<prefix>/<robot>/...` key expressions, spoken to in JSON
//! from any language with a zenoh binding. `service` is the logic without the
//! network (bytes and time in, messages out); `net` is the zenoh shell;
//! `robot` is a client and a simulated robot for tests and demos.
//! `config/secure/` (beside this crate's `src/`) is a mutual-TLS +
//! access-control deployment; the `tls` feature (default) builds zenoh's TLS.

pub mod keys;
pub mod messages;
pub mod net;
pub mod robot;
pub mod schemas;
pub mod service;
