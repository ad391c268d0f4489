//! # operant-core
//!
//! Chang & Gaudiano's neural network of classical and operant conditioning
//! (after Grossberg), as a pure, deterministic library: a mobile robot learns,
//! unsupervised, to avoid obstacles (collisions punish, eq 7) and to approach
//! lights (light rewards, eq 11), with a gated-dipole hunger cycle deciding when
//! it cares about light (section 4.3).
//!
//! One [`SensorFrame`] in, one [`MotorCommand`] out, learning as it goes:
//!
//! ```
//! use operant_core::{Controller, Params, SensorFrame, SensorLayout, Wheels};
//! let mut c = Controller::new(Params::default(), SensorLayout::khepera(), Wheels::khepera())?;
//! let frame = SensorFrame {
//!     proximity: vec![0.0; 8],
//!     light: vec![480.0; 8],
//!     collision: false,
//!     target_angle: 0.0,
//! };
//! let cmd = c.step(&frame)?;
//! assert_eq!(cmd.omega, 0.0); // untrained, no target: straight on
//! # Ok::<(), operant_core::Error>(())
//! ```
//!
//! [`Trainer`] is section 5's training protocol, the one every door runs:
//! each cycle's frame in, the controller stepped with a node turned on (or
//! the sensor-guided get-free manoeuvre), the wheel speeds out.
//!
//! No I/O, clocks, threads, global state or randomness: callers pass
//! everything in, and the same inputs give the same outputs bit for bit.
//! The only platform knowledge is the [`SensorLayout`] (each CS's polarity and
//! full scale) and the [`Wheels`].
#![forbid(unsafe_code)]
#![warn(missing_docs)]

mod controller;
pub mod dipole;
pub mod equations;
mod error;
mod frame;
mod layout;
mod params;
mod state;
pub mod training;

pub use controller::{Controller, Diagnostics, Drive};
pub use dipole::{GatedDipole, HungerCycle};
pub use error::Error;
pub use frame::{MotorCommand, SensorFrame, heading_error};
pub use layout::{Polarity, SensorLayout, Wheels};
pub use params::{Credit, DriveDecay, HungerParams, MapLearning, Params, TraceRole};
pub use state::{SNAPSHOT_FORMAT, STATE_VERSION, Snapshot, State};
pub use training::{Manoeuvre, Order, Phase, TrainCounts, TrainStep, Trainer, TrainingConfig};
