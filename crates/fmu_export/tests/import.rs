//! The packed FMUs (dist/, from `cargo xtask fmu`) loaded and stepped through
//! an independent Rust importer, the `fmi` crate: its schema parser reads our
//! modelDescription.xml, its loader finds the binary, and a closed loop of the
//! two Khepera FMUs gives the simulator's own numbers.

use fmi::fmi2::import::Fmi2Import;
use fmi::fmi2::instance::{CoSimulation, Common};
use std::path::{Path, PathBuf};

fn dist() -> PathBuf {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let d = root.join("dist");
    if !d.join("OperantArenaKhepera.fmu").exists() {
        // A plain `cargo test`: build the FMUs with a target dir of their own
        // (the test command runs `cargo xtask fmu` before the tests instead).
        let ok = std::process::Command::new(env!("CARGO"))
            .args(["xtask", "fmu"])
            .env("CARGO_TARGET_DIR", root.join("target/xtask-for-tests"))
            .current_dir(&root)
            .status()
            .expect("run cargo xtask fmu")
            .success();
        assert!(ok, "cargo xtask fmu failed");
    }
    d
}

fn vr(import: &Fmi2Import, name: &str) -> u32 {
    use fmi::traits::FmiImport;
    import
        .model_description()
        .model_variables
        .variables
        .iter()
        .find(|v| v.name == name)
        .unwrap_or_else(|| panic!("{name} in the modelDescription"))
        .value_reference
}

#[test]
fn the_fmi_crate_loads_both_fmus_and_the_closed_loop_matches_the_simulator() {
    let d = dist();
    let ctl_imp: Fmi2Import =
        fmi::import::from_path(d.join("OperantControllerKhepera.fmu")).unwrap();
    let arena_imp: Fmi2Import = fmi::import::from_path(d.join("OperantArenaKhepera.fmu")).unwrap();
    let mut ctl = ctl_imp.instantiate_cs("controller", false, false).unwrap();
    let mut arena = arena_imp.instantiate_cs("arena", false, false).unwrap();
    let seed = 4;
    arena
        .set_integer(&[vr(&arena_imp, "seed")], &[seed])
        .unwrap();
    for i in [&mut ctl, &mut arena] {
        i.setup_experiment(None, 0.0, None).unwrap();
        i.enter_initialization_mode().unwrap();
        i.exit_initialization_mode().unwrap();
    }
    let names: Vec<String> = (1..=8)
        .map(|i| format!("proximity[{i}]"))
        .chain((1..=8).map(|i| format!("light[{i}]")))
        .collect();
    let a_out: Vec<u32> = names.iter().map(|n| vr(&arena_imp, n)).collect();
    let c_in: Vec<u32> = names.iter().map(|n| vr(&ctl_imp, n)).collect();
    let (a_col, c_col) = (vr(&arena_imp, "collision"), vr(&ctl_imp, "collision"));
    let c_wheels = [vr(&ctl_imp, "wheel_left"), vr(&ctl_imp, "wheel_right")];
    let a_wheels = [vr(&arena_imp, "wheel_left"), vr(&arena_imp, "wheel_right")];
    let a_pose = [
        vr(&arena_imp, "x"),
        vr(&arena_imp, "y"),
        vr(&arena_imp, "theta"),
    ];
    // The simulator's own run of the same loop (Driver: sense, step, drive).
    let body = operant_fmu::controller::body("khepera");
    let sc = operant_sim::Scenario::builtin("khepera_cluttered").unwrap();
    let (layout, wheels) = body.layout();
    let mut reference =
        operant_core::Controller::new(operant_core::Params::default(), layout, wheels).unwrap();
    let mut world = operant_sim::World::new(body, &sc, seed as u64);
    let mut driver = operant_sim::training::Driver::default();
    let (mut s, mut w, mut b, mut pose) = (vec![0.0; 16], [0.0; 2], [0; 1], [0.0; 3]);
    let mut hits = 0;
    for k in 0..1500 {
        arena.get_real(&a_out, &mut s).unwrap();
        arena.get_boolean(&[a_col], &mut b).unwrap();
        ctl.set_real(&c_in, &s).unwrap();
        ctl.set_boolean(&[c_col], &b).unwrap();
        ctl.do_step(k as f64 * 0.1, 0.1, true).unwrap();
        ctl.get_real(&c_wheels, &mut w).unwrap();
        arena.set_real(&a_wheels, &w).unwrap();
        arena.do_step(k as f64 * 0.1, 0.1, true).unwrap();
        arena.get_real(&a_pose, &mut pose).unwrap();
        let (_, collided) = driver.step(&mut reference, &mut world, 0.0);
        hits += collided as usize;
        assert_eq!(
            pose,
            [world.pose.x, world.pose.y, world.pose.theta],
            "step {k}"
        );
    }
    assert!(hits > 0, "the loop met obstacles (and learned from them)");
}
