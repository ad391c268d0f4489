//! Each parameter's description and unit, read from the doc comments of
//! core's `Params` and `TrainingConfig` (through their JSON schemas, which
//! carry the doc comments), so the model descriptions cannot drift from the
//! source. A numeric field's doc comment ends with `Unit: U.` or a sentence
//! starting `Dimensionless`; `schemas/params.schema.json` has the same text.

use operant_core::{Params, TrainingConfig};
use serde_json::Value;
use std::collections::BTreeMap;

/// The units a doc comment may name, each declared in UnitDefinitions.
pub const UNITS: &[&str] = &["s", "rad/s", "1/s", "m", "m/s", "mm", "rad"];

/// A parameter's documentation.
#[derive(Debug, Clone, PartialEq)]
pub struct Doc {
    /// The doc comment on one line, without its `Unit:` sentence.
    pub text: String,
    /// The unit its `Unit:` sentence names; None for dimensionless values,
    /// flags and choices.
    pub unit: Option<&'static str>,
}

/// The docs of `Params`' fields by dotted name (`hunger.food_tonic`).
pub fn params() -> BTreeMap<String, Doc> {
    fields("", &schema::<Params>())
}

/// The docs of `TrainingConfig`'s fields as `training.*` names.
pub fn training() -> BTreeMap<String, Doc> {
    fields("training", &schema::<TrainingConfig>())
}

fn schema<T: schemars::JsonSchema>() -> Value {
    serde_json::to_value(schemars::schema_for!(T)).unwrap_or_default()
}

/// Every leaf property of `root`, nested structs (`$ref`s to an object with
/// properties) walked into with a dotted prefix.
fn fields(prefix: &str, root: &Value) -> BTreeMap<String, Doc> {
    fn walk(prefix: &str, node: &Value, root: &Value, out: &mut BTreeMap<String, Doc>) {
        let Some(props) = node.get("properties").and_then(Value::as_object) else {
            return;
        };
        for (k, p) in props {
            let name = if prefix.is_empty() {
                k.clone()
            } else {
                format!("{prefix}.{k}")
            };
            let target = p
                .get("$ref")
                .and_then(Value::as_str)
                .and_then(|r| r.strip_prefix("#/$defs/"))
                .and_then(|d| root.get("$defs")?.get(d));
            if let Some(t) = target.filter(|t| t.get("properties").is_some()) {
                walk(&name, t, root, out);
            } else {
                let text = p.get("description").and_then(Value::as_str).unwrap_or("");
                out.insert(name, doc(text));
            }
        }
    }
    let mut out = BTreeMap::new();
    walk(prefix, root, root, &mut out);
    out
}

/// A doc comment's text on one line, its `Unit: U.` sentence taken out.
fn doc(comment: &str) -> Doc {
    let line = comment.split_whitespace().collect::<Vec<_>>().join(" ");
    // Rustdoc's intra-doc links, [`Name`], read as plain code.
    let line = line.replace("[`", "`").replace("`]", "`");
    match line.rsplit_once("Unit: ") {
        Some((before, u)) => {
            let u = u.trim_end_matches('.');
            Doc {
                text: before.trim_end().to_string(),
                unit: UNITS.iter().copied().find(|k| *k == u),
            }
        }
        None => Doc {
            text: line,
            unit: None,
        },
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_unit_sentence_is_taken_out_and_named() {
        let d = doc("w_m, the [`maximum`]\nangular velocity (eqs 6, 10).\nUnit: rad/s.");
        assert_eq!(d.text, "w_m, the `maximum` angular velocity (eqs 6, 10).");
        assert_eq!(d.unit, Some("rad/s"));
        assert_eq!(doc("A gain. Dimensionless.").unit, None);
        assert_eq!(doc("Unit: furlongs.").unit, None, "an unknown unit is none");
    }

    #[test]
    fn every_params_field_is_documented_with_a_unit_or_dimensionless() {
        let docs = params();
        assert!(docs.contains_key("hunger.food_tonic") && docs.contains_key("w_m"));
        assert_eq!(docs["w_m"].unit, Some("rad/s"));
        for (name, v) in crate::controller::param_values(&Params::default()) {
            let d = docs
                .get(&name)
                .unwrap_or_else(|| panic!("{name} has no doc"));
            assert!(d.text.len() > 10, "{name}: {:?}", d.text);
            let numeric = matches!(
                v,
                crate::vars::Value::Real(_) | crate::vars::Value::Integer(_)
            );
            if numeric && d.unit.is_none() {
                assert!(
                    d.text.contains("Dimensionless"),
                    "{name}: no unit, not said dimensionless"
                );
            }
        }
        let t = training();
        assert_eq!(t["training.node_time"].unit, Some("s"));
    }
}
