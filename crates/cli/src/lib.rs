//! # operant (the CLI's library)
//!
//! The paper's experiments on the built-in simulator, each a function that
//! returns a `report::Report` (JSON, CSV, figures, claims); `operant
//! reproduce` runs them all and writes `report.md`. The binary is a thin
//! clap layer over this.
#![forbid(unsafe_code)]
#![warn(missing_docs)]

pub mod experiments;
pub mod plot;
pub mod report;

pub use operant_store::load_params;
