//! `--zenoh`: the controller runs in an operant-zenoh service (in this test
//! process, on loopback), the link only speaks the wire; training through
//! it teaches the robot as the embedded controller does.

use operant_zenoh::net::{Options, serve};
use operant_zenoh::service::Config;
use std::io::{BufRead, BufReader};
use std::process::{Command, Stdio};

const BIN: &str = env!("CARGO_BIN_EXE_khepera-link");

fn phase(seed: u64, endpoint: &str, args: &[&str], stats: &std::path::Path) -> u64 {
    let mut sim = Command::new(BIN)
        .args([
            "simulate",
            "--pty",
            "--lockstep",
            "--baud",
            "0",
            "--seed",
            &seed.to_string(),
        ])
        .arg("--stats")
        .arg(stats)
        .stdout(Stdio::piped())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let mut line = String::new();
    BufReader::new(sim.stdout.take().unwrap())
        .read_line(&mut line)
        .unwrap();
    let pty = line.trim().strip_prefix("pty ").unwrap().to_string();
    let out = Command::new(BIN)
        .arg(format!("serial:{pty}"))
        .args([
            "--zenoh",
            "--robot-id",
            "k7",
            "--zenoh-connect",
            endpoint,
            "--free-run",
        ])
        .args(args)
        .output()
        .unwrap();
    Command::new("kill")
        .args(["-TERM", &sim.id().to_string()])
        .status()
        .unwrap();
    sim.wait().unwrap();
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let t: serde_json::Value = serde_json::from_slice(&std::fs::read(stats).unwrap()).unwrap();
    t["contact_steps"].as_u64().unwrap()
}

#[test]
fn explore_through_the_zenoh_service_teaches_the_robot_to_avoid_obstacles() {
    let port = std::net::TcpListener::bind("127.0.0.1:0")
        .unwrap()
        .local_addr()
        .unwrap()
        .port();
    let server = Options {
        listen: vec![format!("tcp/127.0.0.1:{port}")],
        save_every: 0.0,
        ..Options::default()
    };
    let running = serve(
        &server,
        Config {
            watchdog: 30.0,
            ..Config::default()
        },
    )
    .unwrap();
    let endpoint = format!("tcp/127.0.0.1:{port}");
    let dir = tempfile::tempdir().unwrap();
    let stats = dir.path().join("t.json");
    let eval = ["wander", "--learn", "off", "--steps", "500"];
    let before = phase(111, &endpoint, &eval, &stats);
    phase(
        11,
        &endpoint,
        &["explore", "--collisions", "40", "--seed", "11"],
        &stats,
    );
    let after = phase(111, &endpoint, &eval, &stats);
    running.stop().unwrap();
    assert!(before >= 400, "untrained {before}");
    assert!(after * 10 <= before, "untrained {before}, trained {after}");
}
