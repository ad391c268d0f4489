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

use operant_core::Params;
use std::path::Path;

/// Read Params from a TOML or JSON file (by extension; TOML otherwise).
pub fn load_params(path: &Path) -> Result<Params, String> {
    let text = std::fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()))?;
    let p: Params = if path.extension().is_some_and(|e| e == "json") {
        serde_json::from_str(&text).map_err(|e| format!("{}: {e}", path.display()))?
    } else {
        toml::from_str(&text).map_err(|e| format!("{}: {e}", path.display()))?
    };
    p.validate()
        .map_err(|e| format!("{}: {e}", path.display()))?;
    Ok(p)
}
