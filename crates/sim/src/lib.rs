//! # operant-sim
//!
//! A fast, deterministic 2D arena for the operant controller: walls, circles
//! and convex polygons as obstacles, point lights, and robot bodies as data
//! (`bodies/*.toml`: Khepera II, the octagon Pioneer 1, Enki's e-puck). The
//! same seed gives the same run, bit for bit. `training` is section 5's
//! protocol (and the `Wanderer` that drives a trained robot as the doors do);
//! `learning_curve` (Fig 11), `wander` (Fig 13), `fig12`, `approach` (Figs 5,
//! 15), `multi_drive` (section 4.2), `target` (section 5) and `hunger` (Fig 9)
//! are the experiments' protocols, and `braitenberg` the hand-wired reference
//! they are compared to.
#![forbid(unsafe_code)]
#![warn(missing_docs)]

pub mod approach;
pub mod body;
pub mod braitenberg;
pub mod diagnose;
pub mod fig12;
pub mod geometry;
pub mod hunger;
pub mod learning_curve;
pub mod multi_drive;
pub mod par;
pub mod rng;
pub mod scenario;
pub mod target;
pub mod training;
pub mod wander;
pub mod world;

pub use body::Body;
pub use scenario::Scenario;
pub use world::World;

/// Why a body or scenario file was refused.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// Not valid TOML for this schema.
    #[error("parse error: {0}")]
    Parse(String),
    /// Valid TOML, impossible values.
    #[error("{0}")]
    Invalid(String),
}
