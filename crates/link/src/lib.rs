//! # operant-link
//!
//! What every robot link shares: the [`Robot`] trait (read a frame, drive,
//! stop), the [control loop](control_loop::run) with its behaviours
//! (`explore`, `wander`, `goal X,Y`), the fail-safe stop, the learned-state
//! file, one [`Address`] form and the thin serial and TCP [`transport`]s. The
//! controller runs embedded (default) or in an operant-zenoh service
//! (`--zenoh`). Protocol codecs live in each link's crate, sans-IO. Also
//! here: [`serving`] (what the link binaries' `main`s share), [`quantise`],
//! [`testing`] (virtual-robot peers and Fig 11 through a wire), [`simulate`]
//! (the virtual robots' shared `simulate` subcommand), [`stall`] (the
//! stalled-wheels UCS for a vehicle with inertia), [`platform`] (the
//! built-in robots' facts, read from `bodies/*.toml`, that the links'
//! defaults come from) and, with zenoh, `sense_source` (range CSs from a
//! `sense` key; the messages and client are operant-zenoh-wire's).
#![forbid(unsafe_code)]
#![warn(missing_docs)]

mod address;
pub mod behaviour;
pub mod brain;
pub mod control_loop;
mod error;
pub mod options;
pub mod platform;
pub mod quantise;
#[cfg(feature = "zenoh")]
pub mod remote;
mod robot;
#[cfg(feature = "zenoh")]
pub mod sense_source;
pub mod serving;
pub mod simulate;
pub mod stall;
pub mod stats;
pub mod testing;
pub mod transport;

pub use address::{Address, FORMS};
pub use control_loop::{Cause, Defaults, Signals, run};
pub use error::LinkError;
pub use options::LinkArgs;
pub use robot::{Pose, Reading, Robot, WireCounters};

/// Print the summary, write `--summary`, and give the exit code: the one
/// ending every link binary shares.
pub fn finish(s: &stats::Summary, args: &LinkArgs) -> i32 {
    let learned = if s.learning {
        format!("{} learned from", s.training_collisions)
    } else {
        "learning off".to_string()
    };
    eprintln!(
        "{}: {} after {} cycles (period mean {:.1} ms, p99 {:.1} ms; {} collision cycles, {} onsets, {learned})",
        s.link,
        s.cause,
        s.cycles,
        s.period.mean * 1e3,
        s.period.p99 * 1e3,
        s.collision_cycles,
        s.collision_events,
    );
    for n in &s.notes {
        eprintln!("{}: {n}", s.link);
    }
    if let Some(p) = &args.summary {
        let text = serde_json::to_vec_pretty(s).unwrap_or_default();
        if let Err(e) = operant_store::write_atomic(p, &text) {
            eprintln!("{}: {e}", s.link);
        }
    }
    s.exit_code
}
