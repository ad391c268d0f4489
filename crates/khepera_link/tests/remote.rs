//! `--zenoh`: the controller runs in an operant-zenoh service (in this test
//! process, on loopback), the link only speaks the wire; training through
//! it teaches the robot as the embedded controller does.

use operant_link::testing::{Peer, run};
use operant_zenoh::net::{Running, serve_loopback};
use operant_zenoh::service::Config;

const BIN: &str = env!("CARGO_BIN_EXE_khepera-link");

fn phase(seed: u64, endpoint: &str, robot: &str, args: &[&str], dir: &std::path::Path) -> u64 {
    let zenoh = ["--zenoh", "--robot-id", robot, "--zenoh-connect", endpoint];
    lockstep(seed, &[&zenoh[..], args].concat(), dir)
}

/// The link with `args` against a lockstep virtual Khepera of `seed`; the
/// robot's steps in contact.
fn lockstep(seed: u64, args: &[&str], dir: &std::path::Path) -> u64 {
    let seed = seed.to_string();
    let sim_args = ["--pty", "--lockstep", "--baud", "0", "--seed", &seed];
    let sim = Peer::start(BIN, dir, "t.json", &sim_args, 1);
    let serial = format!("serial:{}", sim.address);
    let mut a = vec![serial.as_str(), "--free-run"];
    a.extend(args);
    let (code, err) = run(BIN, &a);
    let t = sim.finish();
    assert_eq!(code, 0, "{err}");
    t["contact_steps"].as_u64().unwrap()
}

/// A service on loopback (a long watchdog: the lockstep runs pause between
/// phases), its endpoint, and a scratch directory.
fn service() -> (Running, String, tempfile::TempDir) {
    let (running, client) = serve_loopback(Config {
        watchdog: 30.0,
        ..Config::default()
    })
    .unwrap();
    let endpoint = client.connect[0].clone();
    (running, endpoint, tempfile::tempdir().unwrap())
}

/// Three robots, each trained through the service with its own seed: one
/// learning run is a draw, so the test asks for at least two of three.
#[test]
fn explore_through_the_zenoh_service_teaches_the_robot_to_avoid_obstacles() {
    let (running, endpoint, dir) = service();
    let eval = ["wander", "--learn", "off", "--steps", "500", "--no-unstuck"];
    let before = phase(111, &endpoint, "k7", &eval, dir.path());
    assert!(before >= 400, "untrained {before}");
    let mut after = Vec::new();
    for (robot, seed) in [("k7", "11"), ("k8", "12"), ("k9", "13")] {
        let train = ["explore", "--collisions", "80", "--seed", seed];
        phase(seed.parse().unwrap(), &endpoint, robot, &train, dir.path());
        after.push(phase(111, &endpoint, robot, &eval, dir.path()));
    }
    running.stop().unwrap();
    let learned = after.iter().filter(|&&a| a * 10 <= before).count();
    assert!(learned >= 2, "untrained {before}, trained {after:?}");
}

/// The same protocol in two doors: `explore` with the controller embedded
/// in the link and `explore --zenoh` with the service running it, against
/// the same lockstep virtual Khepera (seed 21), learn the same state bit for bit.
#[test]
fn explore_embedded_and_through_the_service_learn_the_same_state_bit_for_bit() {
    let (running, endpoint, dir) = service();
    let train = ["explore", "--collisions", "15", "--seed", "21"];
    phase(21, &endpoint, "twin", &train, dir.path());
    let remote = running.service.lock().unwrap().robots["twin"]
        .ctl
        .snapshot();
    running.stop().unwrap();

    let weights = dir.path().join("embedded.json");
    let w = weights.to_str().unwrap();
    lockstep(
        21,
        &[&["--weights", w][..], &train[..]].concat(),
        dir.path(),
    );
    let embedded = operant_store::load(&weights).unwrap();
    assert_eq!(
        serde_json::to_string(&remote).unwrap(),
        serde_json::to_string(&embedded).unwrap()
    );
    assert!(
        embedded.state.zm_fear.iter().any(|&w| w < 0.0),
        "it learned"
    );
}
