//! # operant-fmu
//!
//! The operant controller and the simulated robot in its arena as FMI 2.0
//! Co-Simulation FMUs. One shared library serves every FMU here: the GUID
//! passed to `fmi2Instantiate` picks the model (`descriptions()`), and
//! `cargo xtask fmu` packs the library into one `.fmu` per model with its
//! `modelDescription.xml` (checked in under `modelDescription/`).
//!
//! Layers: `types` (the C types), `vars` (the variable table that the XML and
//! the value references come from), `model` (the small trait a model
//! implements), `instance` (the standard's state machine as data, logging,
//! checks), `abi` (all 34 `fmi2*` entry points, each behind `catch_unwind`),
//! and the models `controller` and `arena`.

pub mod abi;
pub mod arena;
pub mod controller;
pub mod instance;
pub mod model;
#[cfg(feature = "trivial")]
pub mod trivial;
pub mod types;
pub mod vars;

use model::Description;
use std::sync::OnceLock;

/// Every FMU this library implements, with their GUIDs.
pub fn descriptions() -> &'static [(Description, String)] {
    static ALL: OnceLock<Vec<(Description, String)>> = OnceLock::new();
    ALL.get_or_init(|| {
        controller::descriptions()
            .into_iter()
            .chain(arena::descriptions())
            .chain(extra())
            .map(|d| {
                let g = d.guid();
                (d, g)
            })
            .collect()
    })
}

#[cfg(feature = "trivial")]
fn extra() -> Vec<Description> {
    vec![trivial::description()]
}

#[cfg(not(feature = "trivial"))]
fn extra() -> Vec<Description> {
    Vec::new()
}
