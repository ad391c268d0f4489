//! khepera-link against the virtual Khepera on a pty: learning through the
//! wire protocol (Fig 11's bar), determinism, and the faults the issue names.

use operant_link::testing::{Peer, run, signal};
use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

const BIN: &str = env!("CARGO_BIN_EXE_khepera-link");

/// A running `khepera-link simulate --pty`: `address` is the pty, `lines[0]`
/// the true start pose.
struct Sim;

impl Sim {
    fn start(dir: &Path, seed: u64, extra: &[&str]) -> Peer {
        let seed = seed.to_string();
        let mut args = vec!["--pty", "--seed", &seed];
        args.extend(extra);
        let name = format!("truth-{seed}-{}.json", extra.join("_"));
        Peer::start(BIN, dir, &name, &args, 1)
    }
}

/// Run the link to completion: (exit code, stderr).
fn link(pty: &str, args: &[&str]) -> (i32, String) {
    let mut a = vec![format!("serial:{pty}")];
    a.extend(args.iter().map(|s| s.to_string()));
    run(BIN, &a.iter().map(String::as_str).collect::<Vec<_>>())
}

/// One phase on a fresh virtual robot: the steps it spent in contact.
fn phase(dir: &Path, seed: u64, args: &[&str]) -> u64 {
    let sim = Sim::start(dir, seed, &["--lockstep", "--baud", "0"]);
    let (code, err) = link(&sim.address, args);
    assert_eq!(code, 0, "{err}");
    sim.finish()["contact_steps"].as_u64().unwrap()
}

#[test]
fn fig11_the_khepera_learns_to_avoid_obstacles_through_the_wire_protocol() {
    // The simulator's bar (crates/cli/tests/bars.rs): untrained, a run of 500
    // steps is nearly all collision; after training, the median of 5 trials is
    // at most 10. Here every frame and command crosses the protocol on a pty.
    // All 8 IR and 8 light sensors are CSs, and such a Khepera learns later
    // than the paper's six front IR: by Fig 11's 80 training collisions (the
    // simulator's median <= 10 from 65 over 20 trials).
    let dir = tempfile::tempdir().unwrap();
    let mut before = vec![];
    let mut after = vec![];
    for trial in 0..5u64 {
        let w = dir.path().join(format!("w{trial}.json"));
        let w = w.to_str().unwrap();
        let eval = [
            "wander",
            "--learn",
            "off",
            "--free-run",
            "--steps",
            "500",
            "--no-unstuck",
        ];
        before.push(phase(dir.path(), 111 + trial, &eval));
        let seed = (11 + trial).to_string();
        phase(
            dir.path(),
            11 + trial,
            &[
                "explore",
                "--free-run",
                "--collisions",
                "80",
                "--seed",
                &seed,
                "--weights",
                w,
            ],
        );
        let mut eval_w = eval.to_vec();
        eval_w.extend(["--weights", w]);
        after.push(phase(dir.path(), 111 + trial, &eval_w));
    }
    let median = |v: &mut Vec<u64>| {
        v.sort_unstable();
        v[v.len() / 2]
    };
    eprintln!(
        "collision steps per 500: untrained {before:?}, after 80 training collisions {after:?}"
    );
    let (b, a) = (median(&mut before.clone()), median(&mut after.clone()));
    assert!(b >= 400, "untrained collision steps {before:?}");
    assert!(
        a <= 10,
        "trained collision steps {after:?} (untrained {before:?})"
    );
}

#[test]
fn trained_with_explore_then_goal_with_learning_off_reaches_the_goal() {
    // The state carries over between behaviours: the weights file of an
    // explore run drives a goal run (section 5's target reaching), here to
    // the middle of an arena with walls only, from each of three starts.
    let dir = tempfile::tempdir().unwrap();
    let w = dir.path().join("w.json");
    let w = w.to_str().unwrap();
    phase(
        dir.path(),
        11,
        &[
            "explore",
            "--free-run",
            "--collisions",
            "40",
            "--seed",
            "11",
            "--weights",
            w,
        ],
    );
    for seed in [1u64, 2, 3] {
        let args = ["--lockstep", "--baud", "0", "--scenario", "khepera_light"];
        let sim = Sim::start(dir.path(), seed, &args);
        // The start pose (the second line): the goal (0.3, 0.3) in odometry coordinates.
        let start: Vec<f64> = sim.lines[0]
            .trim_start_matches("start ")
            .split_whitespace()
            .take(3)
            .map(|v| v.parse().unwrap())
            .collect();
        let (c, s) = (start[2].cos(), start[2].sin());
        let (dx, dy) = (0.3 - start[0], 0.3 - start[1]);
        let goal = format!("goal:{:.4},{:.4}", c * dx + s * dy, -s * dx + c * dy);
        let (code, err) = link(
            &sim.address,
            &[
                &goal,
                "--learn",
                "off",
                "--free-run",
                "--steps",
                "3000",
                "--weights",
                w,
            ],
        );
        let truth = sim.finish();
        assert_eq!(code, 0, "{err}");
        assert!(err.contains("goal reached"), "seed {seed}: {err}");
        // Where the robot really is, give or take the tolerance (5 cm) and
        // the odometry's drift from wheel slip.
        let p: Vec<f64> = serde_json::from_value(truth["pose"].clone()).unwrap();
        let miss = (p[0] - 0.3).hypot(p[1] - 0.3);
        assert!(miss < 0.08, "seed {seed}: {miss} m from the goal");
    }
}

#[test]
fn the_same_seeds_give_the_same_learned_weights_bit_for_bit() {
    let dir = tempfile::tempdir().unwrap();
    let run = |name: &str| {
        let w = dir.path().join(name);
        phase(
            dir.path(),
            21,
            &[
                "explore",
                "--free-run",
                "--collisions",
                "10",
                "--seed",
                "4",
                "--weights",
                w.to_str().unwrap(),
            ],
        );
        std::fs::read(w).unwrap()
    };
    let (a, b) = (run("a.json"), run("b.json"));
    assert!(!a.is_empty());
    assert!(a == b, "two identical runs learned different weights");
}

#[test]
fn a_robot_that_stops_answering_ends_the_link_within_a_second_with_a_clear_message() {
    let dir = tempfile::tempdir().unwrap();
    let sim = Sim::start(
        dir.path(),
        1,
        &["--lockstep", "--baud", "0", "--fault-mute-after", "200"],
    );
    let t = Instant::now();
    let (code, err) = link(&sim.address, &["--free-run"]);
    let took = t.elapsed();
    sim.finish();
    assert_ne!(code, 0);
    assert!(err.contains("timeout: no valid reply"), "{err}");
    assert!(err.contains("the stop could not be confirmed"), "{err}");
    // 200 commands take well under 100 ms here; the rest is the timeout.
    assert!(took < Duration::from_millis(1500), "{took:?}");
}

#[test]
fn garbage_and_echoes_on_the_line_are_survived_without_losing_the_loop() {
    let dir = tempfile::tempdir().unwrap();
    let sim = Sim::start(
        dir.path(),
        2,
        &[
            "--lockstep",
            "--baud",
            "0",
            "--fault-garbage-every",
            "7",
            "--fault-echo",
        ],
    );
    let summary = dir.path().join("s.json");
    let (code, err) = link(
        &sim.address,
        &[
            "--free-run",
            "--steps",
            "300",
            "--summary",
            summary.to_str().unwrap(),
        ],
    );
    let truth = sim.finish();
    assert_eq!(code, 0, "{err}");
    let s: serde_json::Value = serde_json::from_slice(&std::fs::read(&summary).unwrap()).unwrap();
    assert_eq!(s["cycles"], 300);
    assert!(s["wire"]["garbage"].as_u64().unwrap() > 20, "{s}");
    assert!(s["wire"]["retries"].as_u64().unwrap() > 5, "{s}");
    assert_eq!(truth["last_command"], "D,0,0");
}

#[test]
fn on_ctrl_c_the_last_command_on_the_wire_is_a_stop_and_the_exit_is_130() {
    for (sig, code) in [("INT", 130), ("TERM", 143)] {
        let dir = tempfile::tempdir().unwrap();
        // Real time at 9600 baud, as a robot on a serial cable.
        let sim = Sim::start(dir.path(), 3, &[]);
        let mut child = Command::new(BIN)
            .arg(format!("serial:{}", sim.address))
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        std::thread::sleep(Duration::from_millis(1500));
        signal(child.id(), sig);
        let status = child.wait().unwrap();
        let mut err = String::new();
        std::io::Read::read_to_string(&mut child.stderr.take().unwrap(), &mut err).unwrap();
        let truth = sim.finish();
        assert_eq!(status.code(), Some(code), "{err}");
        assert!(
            err.contains(&format!("SIG{sig}")) && err.contains("stop sent"),
            "{err}"
        );
        assert_eq!(truth["last_command"], "D,0,0", "{truth}");
        assert!(truth["commands"].as_u64().unwrap() > 20, "{truth}");
    }
}

#[test]
fn bad_addresses_and_options_are_refused_before_anything_is_sent() {
    let out = Command::new(BIN).arg("udp:1.2.3.4:5").output().unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("serial:PATH[:BAUD] or tcp:HOST:PORT"));
    let out = Command::new(BIN)
        .args(["serial:/dev/null", "--proximity", "0,9"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("sensors 0 to 7"));
    let out = Command::new(BIN)
        .args(["tcp:127.0.0.1:1"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("tcp:127.0.0.1:1"));
}

#[test]
fn the_link_drives_the_virtual_robot_over_tcp_too() {
    let dir = tempfile::tempdir().unwrap();
    let args = ["--tcp", "0", "--lockstep", "--baud", "0"];
    let sim = Peer::start(BIN, dir.path(), "tcp.json", &args, 1);
    let (code, err) = run(
        BIN,
        &[
            &format!("tcp:{}", sim.address),
            "--free-run",
            "--steps",
            "50",
        ],
    );
    let truth = sim.finish();
    assert_eq!(code, 0, "{err}");
    assert_eq!(truth["steps"], 51, "50 cycles and the stop: {truth}");
}
