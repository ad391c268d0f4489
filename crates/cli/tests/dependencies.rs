//! The crate graph a robot binary pulls in: no link depends on the zenoh
//! service, and the simulator only through a link's virtual robot (its
//! `simulate` modules, said so in its Cargo.toml); the zenoh wire crate
//! depends on core, serde's formats and zenoh only; one command type crosses
//! the wire (core's `MotorCommand`, not a copy of its fields).

use std::path::{Path, PathBuf};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// A crate's normal dependencies (target-specific ones too), by name.
fn dependencies(dir: &str) -> Vec<String> {
    let text = std::fs::read_to_string(root().join("crates").join(dir).join("Cargo.toml"))
        .expect("Cargo.toml");
    let t: toml::Table = text.parse().expect("a manifest");
    let mut names: Vec<String> = Vec::new();
    let mut add = |d: Option<&toml::Value>| {
        if let Some(d) = d.and_then(|d| d.as_table()) {
            names.extend(d.keys().cloned());
        }
    };
    add(t.get("dependencies"));
    if let Some(targets) = t.get("target").and_then(|t| t.as_table()) {
        for v in targets.values() {
            add(v.get("dependencies"));
        }
    }
    names
}

/// The `.rs` files under `dir` whose code (comments aside) names `what`.
fn files_naming(dir: &Path, what: &str) -> Vec<String> {
    let mut out = Vec::new();
    for e in std::fs::read_dir(dir).expect("src/") {
        let p = e.expect("entry").path();
        if p.is_dir() {
            out.extend(files_naming(&p, what));
        } else if p.extension().is_some_and(|x| x == "rs") {
            let text = std::fs::read_to_string(&p).expect("source");
            let code = text
                .lines()
                .any(|l| !l.trim_start().starts_with("//") && l.contains(what));
            if code {
                out.push(p.file_name().unwrap().to_string_lossy().into_owned());
            }
        }
    }
    out
}

fn link_crates() -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(root().join("crates"))
        .expect("crates/")
        .map(|e| e.expect("entry").file_name().to_string_lossy().into_owned())
        .filter(|n| n == "link" || n.ends_with("_link"))
        .collect();
    v.sort();
    v
}

#[test]
fn no_link_depends_on_the_service_and_the_simulator_only_for_its_virtual_robot() {
    let links = link_crates();
    assert!(links.len() >= 6, "{links:?}");
    const VIRTUAL: &[&str] = &["virtual_robot.rs", "virtual_rover.rs", "simulate.rs"];
    for c in &links {
        let deps = dependencies(c);
        assert!(
            !deps.iter().any(|d| d == "operant-zenoh"),
            "{c} depends on the zenoh service (the wire crate has what a robot needs)"
        );
        if deps.iter().any(|d| d == "operant-sim") {
            let manifest =
                std::fs::read_to_string(root().join("crates").join(c).join("Cargo.toml")).unwrap();
            let lines: Vec<&str> = manifest.lines().collect();
            let at = lines
                .iter()
                .position(|l| l.starts_with("operant-sim"))
                .unwrap();
            assert!(
                at > 0 && lines[at - 1].starts_with('#') && lines[at - 1].contains("virtual robot"),
                "{c}: say in Cargo.toml that operant-sim is for the virtual robot"
            );
            let users = files_naming(&root().join("crates").join(c).join("src"), "operant_sim");
            assert!(!users.is_empty(), "{c}: operant-sim unused");
            for f in users {
                assert!(
                    VIRTUAL.contains(&f.as_str()),
                    "{c}: {f} uses the simulator outside the virtual robot"
                );
            }
        }
    }
}

#[test]
fn the_wire_crate_depends_on_core_serde_and_zenoh_only() {
    const ALLOWED: &[&str] = &[
        "operant-core",
        "serde",
        "serde_json",
        "ciborium",
        "zenoh",
        "schemars",
    ];
    let deps = dependencies("zenoh_wire");
    assert!(deps.iter().any(|d| d == "zenoh") && deps.iter().any(|d| d == "operant-core"));
    for d in &deps {
        assert!(
            ALLOWED.contains(&d.as_str()),
            "the wire crate depends on {d}"
        );
    }
    assert!(
        dependencies("zenoh_bridge")
            .iter()
            .any(|d| d == "operant-zenoh-wire")
    );
    assert!(
        dependencies("link")
            .iter()
            .any(|d| d == "operant-zenoh-wire")
    );
}

#[test]
fn one_command_type_crosses_the_wire() {
    // MotorCommand's fields are declared once, in core; the wire's Cmd and
    // the service carry it rather than a copy.
    for dir in ["zenoh_wire/src", "zenoh_bridge/src"] {
        let named = files_naming(&root().join("crates").join(dir), "pub wheel_left");
        assert!(
            named.is_empty(),
            "{dir}: {named:?} redeclare MotorCommand's fields"
        );
    }
    let wire = std::fs::read_to_string(root().join("crates/zenoh_wire/src/messages.rs")).unwrap();
    assert!(wire.contains("pub command: MotorCommand"));
    let sense = files_naming(&root().join("crates/zenoh_bridge/src"), "pub struct Sense");
    assert!(
        sense.is_empty(),
        "the service declares its own Sense: {sense:?}"
    );
}
