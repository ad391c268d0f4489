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
//! checks), `states` (the FMU states an instance made, so that no foreign
//! pointer is followed), `saved` (what a state's bytes hold: the time, the
//! lifecycle stage, the model), `abi` (all 34 `fmi2*` entry points, each behind `catch_unwind`),
//! and the models `controller` and `arena`.
//!
//! ## The ABI's invariants
//!
//! - Every pointer an importer passes is checked before it is followed: an
//!   `fmi2Component` must be in the registry of live instances (NULL, a
//!   freed instance and a foreign pointer get fmi2Error; fmi2FreeInstance
//!   ignores them); an `fmi2FMUstate` must be one of that instance's states
//!   (`states`), so a foreign, freed or other instance's state is refused.
//!   Arrays and strings are read only after the NULL checks, for the
//!   lengths given (the standard's contract, which cannot be checked).
//! - `fmi2FreeFMUstate` given the state itself where its address belongs
//!   (fmusim 0.0.39 does this) frees it once, logs a warning and returns
//!   fmi2OK (the call did what the caller meant); a double free is refused
//!   with fmi2Error. The last 256 freed states are
//!   remembered for this; their husks stay allocated so no address is
//!   reused while it is remembered.
//! - C enums (`fmi2Type`, `fmi2StatusKind`) are read as `int` and checked;
//!   an out-of-range value is fmi2Error, never undefined behaviour.
//! - A refused argument (a bad state pointer, a bad status kind) logs an
//!   error and returns fmi2Error without changing the instance's state: the
//!   importer loses nothing by the slip. A refused value or call order puts
//!   the instance in the error state, as the standard says.
//! - No panic unwinds into the importer: each entry point runs behind
//!   `catch_unwind`, and a panic makes the instance fatal (fmi2Fatal); the
//!   fuzz targets treat any fmi2Fatal as a bug.
//! - Calls on one instance must not be concurrent (FMI 2.0, 2.1.5); calls on
//!   different instances may be, from any threads.

pub mod abi;
pub mod arena;
pub mod controller;
pub mod docs;
pub mod instance;
pub mod model;
pub mod saved;
pub mod states;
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
