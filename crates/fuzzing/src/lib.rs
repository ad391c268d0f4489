//! # operant-fuzzing
//!
//! One entry point per fuzz target: a function of arbitrary bytes that
//! drives a parser, a session or the FMI ABI the way the outside world can,
//! and panics only on a bug (a panic in our code, a broken invariant, an
//! fmi2Fatal from the FMU, which means it caught a panic of its own).
//! `fuzz/` holds the cargo-fuzz (libFuzzer) binaries, one line each around
//! these; `tests/corpora.rs` replays every committed corpus entry through the
//! same functions on stable Rust, so the test command checks them without
//! nightly. RELIABILITY.md has the runs.

pub mod bytes;
pub mod fmi;
pub mod model;
pub mod seeds;
pub mod service;
pub mod wire;

/// A target: its name (the `fuzz/fuzz_targets/` file and the
/// `fuzz/corpus/` folder) and its entry point.
pub type Target = (&'static str, fn(&[u8]));

/// Every target.
pub const TARGETS: &[Target] = &[
    ("khepera_line", wire::khepera_line),
    ("khepera_session", wire::khepera_session),
    ("psos_stream", wire::psos_stream),
    ("psos_client", wire::psos_client),
    ("slcan", wire::slcan),
    ("can_feedback", wire::can_feedback),
    ("dbc", wire::dbc),
    ("mavlink_vehicle", wire::mavlink_vehicle),
    ("ros2_cdr", wire::ros2_cdr),
    ("zenoh_sense", service::zenoh_sense),
    ("params", model::params),
    ("snapshot", model::snapshot),
    ("fmi_deserialize", fmi::deserialize),
    ("fmi_calls", fmi::calls),
];

/// Run target `name` on `data` (what each `fuzz/fuzz_targets/` binary does).
pub fn run(name: &str, data: &[u8]) {
    let (_, f) = TARGETS
        .iter()
        .find(|(n, _)| *n == name)
        .unwrap_or_else(|| panic!("no fuzz target {name:?}"));
    f(data)
}
