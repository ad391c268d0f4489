//! JSON Schema of every message, generated from the serde types themselves
//! (schemars), so that `schemas/*.json` cannot drift from the code: a test
//! compares the checked-in files with these.

use crate::messages::{Cmd, ErrorMsg, Sense, SharedState, Status};
use operant_core::{Params, Snapshot};

/// (file name, schema) for each key's payload.
pub fn all() -> Vec<(&'static str, serde_json::Value)> {
    let v = |s: schemars::Schema| serde_json::to_value(s).unwrap_or_default();
    vec![
        ("sense.schema.json", v(schemars::schema_for!(Sense))),
        ("cmd.schema.json", v(schemars::schema_for!(Cmd))),
        ("status.schema.json", v(schemars::schema_for!(Status))),
        ("error.schema.json", v(schemars::schema_for!(ErrorMsg))),
        ("state.schema.json", v(schemars::schema_for!(Snapshot))),
        ("params.schema.json", v(schemars::schema_for!(Params))),
        (
            "snapshot.schema.json",
            v(schemars::schema_for!(SharedState)),
        ),
    ]
}

/// The text written to `schemas/<name>`.
pub fn text(schema: &serde_json::Value) -> String {
    let mut s = serde_json::to_string_pretty(schema).unwrap_or_default();
    s.push('\n');
    s
}
