//! The checked-in `modelDescription/*.xml` are what the code generates (run
//! `cargo xtask model-description` after changing a variable), and each
//! description is well formed.

use std::path::Path;

#[test]
fn checked_in_model_descriptions_match_the_variable_tables() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../modelDescription");
    let mut seen = 0;
    for (d, guid) in operant_fmu::descriptions() {
        let id = d.header.model_identifier;
        let f = dir.join(format!("{id}.xml"));
        let disk = std::fs::read_to_string(&f).unwrap_or_else(|e| {
            panic!("{}: {e}; run `cargo xtask model-description`", f.display())
        });
        assert_eq!(
            disk,
            d.xml(),
            "{} differs from the code: run `cargo xtask model-description`",
            f.display()
        );
        assert!(disk.contains(&format!("guid=\"{guid}\"")));
        seen += 1;
    }
    let files = std::fs::read_dir(&dir).unwrap().count();
    assert_eq!(files, seen, "a stale file in modelDescription/");
}

#[test]
fn guids_differ_between_models_and_follow_the_content() {
    let all = operant_fmu::descriptions();
    let mut guids: Vec<&String> = all.iter().map(|(_, g)| g).collect();
    guids.sort();
    guids.dedup();
    assert_eq!(guids.len(), all.len());
    let g = operant_fmu::vars::guid_of("a");
    assert_ne!(g, operant_fmu::vars::guid_of("b"));
    assert_eq!(g.len(), 38, "{g}");
}

#[test]
fn controller_parameters_are_core_params_fields() {
    let names: Vec<String> =
        operant_fmu::controller::param_values(&operant_core::Params::default())
            .into_iter()
            .map(|(n, _)| n)
            .collect();
    for n in [
        "nodes",
        "sigma",
        "a_w",
        "w_m",
        "a",
        "t_y",
        "l",
        "p",
        "m",
        "credit",
        "hunger.food_tonic",
    ] {
        assert!(names.iter().any(|x| x == n), "{n} missing from {names:?}");
    }
    let (d, _) = &operant_fmu::descriptions()[0];
    for v in [
        "proximity[1]",
        "proximity[8]",
        "light[8]",
        "collision",
        "target_angle",
        "omega",
        "wheel_left",
        "wheel_right",
        "winner",
        "fear",
        "pleasure",
        "hunger",
        "learning",
    ] {
        assert!(d.vars.iter().any(|x| x.name == v), "{v} missing");
    }
}
