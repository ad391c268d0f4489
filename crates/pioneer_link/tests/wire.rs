//! pioneer-link against the virtual Pioneer 1 over TCP: learning through
//! the protocol (the simulator's Pioneer bar), and the faults the issue names.

use operant_link::testing::{Peer, fig11_curves, run};
use std::path::Path;
use std::process::{Command, Stdio};
use std::time::Duration;

const BIN: &str = env!("CARGO_BIN_EXE_pioneer-link");

/// A running `pioneer-link simulate --tcp 0`: `address` is HOST:PORT.
struct Sim;

impl Sim {
    fn start(dir: &Path, seed: u64, extra: &[&str]) -> Peer {
        let seed = seed.to_string();
        let mut args = vec!["--tcp", "0", "--seed", &seed];
        args.extend(extra);
        let name = format!("truth-{seed}-{}.json", extra.join("_"));
        Peer::start(BIN, dir, &name, &args, 0)
    }
}

fn link(addr: &str, args: &[&str]) -> (i32, String) {
    let tcp = format!("tcp:{addr}");
    let mut a = vec![tcp.as_str()];
    a.extend(args);
    run(BIN, &a)
}

fn phase(dir: &Path, seed: u64, args: &[&str]) -> u64 {
    let sim = Sim::start(dir, seed, &["--lockstep"]);
    let (code, err) = link(&sim.address, args);
    assert_eq!(code, 0, "{err}");
    sim.finish()["contact_steps"].as_u64().unwrap()
}

#[test]
fn fig11_the_pioneer_learns_to_avoid_obstacles_through_the_wire_protocol() {
    // The simulator's Pioneer bar (crates/cli/tests/bars.rs), by the same
    // protocol: 5 trials; before training and after every 5 training
    // collisions, a 500-step run with learning off from a new start counts
    // the steps in contact; the median over trials must be nearly all
    // collision untrained and reach 10 or less by 60 training collisions.
    // Every frame and command crosses PSOS packets over TCP; each phase is
    // a fresh virtual robot, the learned state carried in the weights file.
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path().to_path_buf();
    let (curves, medians) = fig11_curves(dir.path(), 5, 12, 5, &mut |seed, args| {
        let mut a = args.to_vec();
        a.push("--free-run");
        phase(&d, seed, &a)
    });
    eprintln!("median collision steps per 500, every 5 training collisions: {medians:?}");
    assert!(medians[0] >= 400, "untrained {curves:?}");
    assert!(
        medians.iter().any(|&m| m <= 10),
        "never at most 10 by 60: {curves:?}"
    );
}

#[test]
fn the_server_dropping_the_connection_stops_the_link_with_a_clear_message() {
    let dir = tempfile::tempdir().unwrap();
    let sim = Sim::start(dir.path(), 1, &["--lockstep", "--fault-drop-after", "100"]);
    let (code, err) = link(&sim.address, &["--free-run"]);
    sim.finish();
    assert_eq!(code, 1, "{err}");
    assert!(err.contains("the robot closed the connection"), "{err}");
}

#[test]
fn bad_checksums_are_dropped_and_counted_while_the_loop_goes_on() {
    let dir = tempfile::tempdir().unwrap();
    let sim = Sim::start(dir.path(), 2, &["--fault-bad-checksum-every", "3"]);
    let summary = dir.path().join("s.json");
    let (code, err) = link(
        &sim.address,
        &["--steps", "20", "--summary", summary.to_str().unwrap()],
    );
    let truth = sim.finish();
    assert_eq!(code, 0, "{err}");
    assert!(err.contains("packets with bad checksums"), "{err}");
    let s: serde_json::Value = serde_json::from_slice(&std::fs::read(&summary).unwrap()).unwrap();
    assert_eq!(s["cycles"], 20);
    assert!(s["wire"]["garbage"].as_u64().unwrap() >= 5, "{s}");
    assert_eq!(truth["last_command"], "CLOSE");
}

#[test]
fn an_idle_controller_still_sends_a_keepalive_every_500_ms() {
    // A 2 s period: between cycles the loop is idle, and the robot's
    // watchdog (about 2 s) must never see a silence of more than 500 ms.
    let dir = tempfile::tempdir().unwrap();
    let sim = Sim::start(dir.path(), 3, &[]);
    let (code, err) = link(&sim.address, &["--period", "2s", "--steps", "2"]);
    let truth = sim.finish();
    assert_eq!(code, 0, "{err}");
    let gap = truth["max_gap"].as_f64().unwrap();
    assert!(gap > 0.05 && gap <= 0.5, "longest silence {gap} s: {truth}");
    assert_eq!(truth["watchdog_stops"], 0);
}

#[test]
fn a_robot_left_open_by_a_dead_client_is_closed_and_synced_again() {
    let dir = tempfile::tempdir().unwrap();
    let sim = Sim::start(dir.path(), 4, &["--fault-stay-open"]);
    let mut first = Command::new(BIN)
        .arg(format!("tcp:{}", sim.address))
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    std::thread::sleep(Duration::from_millis(800));
    first.kill().unwrap(); // SIGKILL: no stop, no CLOSE
    first.wait().unwrap();
    std::thread::sleep(Duration::from_millis(200));
    let (code, err) = link(&sim.address, &["--steps", "5"]);
    let truth = sim.finish();
    assert_eq!(code, 0, "{err}");
    assert_eq!(truth["connections"], 2, "{truth}");
    assert!(
        truth["closes"].as_u64().unwrap() >= 2,
        "the stale session and the exit: {truth}"
    );
}

#[test]
fn vel_and_rvel_drive_the_robot_too() {
    let dir = tempfile::tempdir().unwrap();
    let sim = Sim::start(dir.path(), 5, &["--lockstep"]);
    let (code, err) = link(
        &sim.address,
        &[
            "--drive",
            "vel-rvel",
            "explore",
            "--free-run",
            "--steps",
            "200",
        ],
    );
    let truth = sim.finish();
    assert_eq!(code, 0, "{err}");
    // One world step per RVEL: 200 cycles and the final stop.
    assert_eq!(truth["steps"], 201, "{truth}");
}

#[test]
fn an_unknown_robot_subclass_asks_for_a_robot_type() {
    // A peer that answers the handshake as some other robot.
    let l = std::net::TcpListener::bind("127.0.0.1:0").unwrap();
    let addr = l.local_addr().unwrap().to_string();
    let server = std::thread::spawn(move || {
        use std::io::{Read, Write};
        let (mut c, _) = l.accept().unwrap();
        let mut d = pioneer_link::packet::Decoder::default();
        let (mut buf, mut pk) = ([0u8; 256], vec![]);
        loop {
            let n = c.read(&mut buf).unwrap();
            if n == 0 {
                return;
            }
            d.push(&buf[..n], &mut pk);
            for p in pk.drain(..) {
                let mut out = vec![];
                match p.as_slice() {
                    [0] | [1] => pioneer_link::packet::frame(&p, &mut out),
                    [2] => pioneer_link::packet::frame(b"\x02r\0Rover\0moon9\0", &mut out),
                    _ => {}
                }
                c.write_all(&out).unwrap();
            }
        }
    });
    let (code, err) = link(&addr, &["--steps", "1"]);
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("moon9") && err.contains("--robot-type"),
        "{err}"
    );
    drop(server);
}
