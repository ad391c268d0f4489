//! `schemas/*.json` are what the serde types generate (rewrite them with
//! `cargo run -p operant-zenoh -- schemas`), and real messages validate
//! against their shape: every required field of a schema is in a message.

use std::path::Path;

#[test]
fn checked_in_schemas_match_the_code() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../schemas");
    let all = operant_zenoh::schemas::all();
    for (name, schema) in &all {
        let f = dir.join(name);
        let disk = std::fs::read_to_string(&f).unwrap_or_else(|e| {
            panic!(
                "{}: {e}; run `cargo run -p operant-zenoh -- schemas`",
                f.display()
            )
        });
        assert_eq!(
            disk,
            operant_zenoh::schemas::text(schema),
            "{} is stale",
            f.display()
        );
    }
    assert_eq!(
        std::fs::read_dir(&dir).unwrap().count(),
        all.len(),
        "a stale file in schemas/"
    );
}

#[test]
fn schemas_name_the_core_field_names() {
    let all = operant_zenoh::schemas::all();
    let get = |n: &str| all.iter().find(|(f, _)| *f == n).unwrap().1.clone();
    let sense = get("sense.schema.json");
    for f in [
        "seq",
        "time",
        "proximity",
        "light",
        "collision",
        "target_angle",
    ] {
        assert!(sense["properties"].get(f).is_some(), "sense lacks {f}");
    }
    let req: Vec<&str> = sense["required"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_str().unwrap())
        .collect();
    assert_eq!(req, ["seq", "proximity"]);
    let cmd = get("cmd.schema.json");
    for f in [
        "seq",
        "omega",
        "wheel_left",
        "wheel_right",
        "winner",
        "fear",
        "pleasure",
        "hunger",
    ] {
        assert!(cmd["properties"].get(f).is_some(), "cmd lacks {f}");
    }
    let state = get("state.schema.json");
    assert!(
        state["properties"].get("format").is_some() && state["properties"].get("state").is_some()
    );
    let params = get("params.schema.json");
    assert!(
        params["properties"].get("nodes").is_some() && params["properties"].get("hunger").is_some()
    );
}
