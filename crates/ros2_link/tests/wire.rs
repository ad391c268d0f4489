//! ros2-link against `ros2-link simulate` (a ROS 2 robot in rmw_zenoh's
//! format, lockstep or real time) through a zenoh router: learning through
//! ROS 2 messages (Fig 11's bar) and the fail-safe (SIGINT, SIGTERM, stale
//! scans, a lost router: a zero Twist is the last message).

use operant_link::testing::{Peer, fig11_trial, median_curve, run, signal};
use std::net::TcpListener;
use std::path::Path;
use std::process::{Child, Command, Stdio};
use std::time::Duration;

const BIN: &str = env!("CARGO_BIN_EXE_ros2-link");

fn endpoint() -> String {
    let l = TcpListener::bind("127.0.0.1:0").unwrap();
    format!("tcp/127.0.0.1:{}", l.local_addr().unwrap().port())
}

/// A simulated robot that is also the router.
fn sim(dir: &Path, name: &str, seed: u64, extra: &[&str]) -> Peer {
    let (e, seed) = (endpoint(), seed.to_string());
    let mut args = vec!["--router", &e, "--seed", &seed];
    args.extend(extra);
    Peer::start(BIN, dir, name, &args, 0)
}

fn link(router: &str, args: &[&str]) -> (i32, String) {
    let mut a = vec!["--connect", router, "--bumper", "bumper"];
    a.extend(args);
    run(BIN, &a)
}

fn zero(t: &serde_json::Value) -> bool {
    t["last_twist"] == serde_json::json!([0.0, 0.0])
}

#[test]
fn fig11_a_simulated_ros2_robot_learns_to_avoid_obstacles_through_ros2_messages() {
    // Fig 11's protocol: 5 trials; a 500-step evaluation (learning off, new
    // start, stuck when stuck) before training and after every 10 training
    // collisions, to 50. Every CS is a bin of a LaserScan, the UCS a Bool
    // bumper, every command a Twist, all CDR on rmw_zenoh keys through a
    // router. Two trials at a time (each has its own robot and router).
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let phase = |trial: u64| {
        move |seed: u64, args: &[&str]| {
            let s = sim(d, &format!("t{trial}-{seed}.json"), seed, &["--lockstep"]);
            let mut a = vec!["--free-run"];
            a.extend(args);
            let (code, err) = link(&s.address, &a);
            assert_eq!(code, 0, "{err}");
            let t = s.finish();
            assert!(zero(&t), "the last Twist is zero: {t}");
            assert_eq!(t["without_attachment"], 0, "{t}");
            assert_eq!(t["out_of_sequence"], 0, "{t}");
            t["contact_steps"].as_u64().unwrap()
        }
    };
    let mut curves: Vec<Vec<u64>> = vec![];
    for pair in [[0, 1], [2, 3], [4, 5]] {
        let got: Vec<Vec<u64>> = std::thread::scope(|s| {
            let hs: Vec<_> = pair
                .iter()
                .filter(|&&t| t < 5)
                .map(|&t| s.spawn(move || fig11_trial(d, t, 5, 10, &mut phase(t))))
                .collect();
            hs.into_iter().map(|h| h.join().unwrap()).collect()
        });
        curves.extend(got);
    }
    let medians = median_curve(&curves);
    eprintln!(
        "median collision steps per 500 at 0, 10, ..., 50 training collisions: {medians:?} {curves:?}"
    );
    assert!(
        medians[0] >= 300,
        "untrained, the robot pushes on: {curves:?}"
    );
    assert!(medians[5] <= 10, "Fig 11's bar at 50: {curves:?}");
}

/// A real-time robot (its own router) and a link wandering on it.
fn running(dir: &Path, name: &str, sim_extra: &[&str], link_extra: &[&str]) -> (Peer, Child) {
    let s = sim(dir, name, 7, sim_extra);
    let child = Command::new(BIN)
        .args(["--connect", &s.address, "--bumper", "bumper", "wander"])
        .args(link_extra)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    (s, child)
}

fn ended(child: Child) -> (i32, String) {
    let out = child.wait_with_output().unwrap();
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

#[test]
fn sigint_and_sigterm_stop_the_robot_with_a_zero_twist_last() {
    let dir = tempfile::tempdir().unwrap();
    for (sig, code) in [("INT", 130), ("TERM", 143)] {
        let (s, child) = running(dir.path(), &format!("{sig}.json"), &[], &[]);
        std::thread::sleep(Duration::from_millis(1500));
        signal(child.id(), sig);
        let (got, err) = ended(child);
        let t = s.finish();
        assert_eq!(got, code, "{err}");
        assert!(t["twists"].as_u64().unwrap() >= 5, "{t}");
        assert!(zero(&t), "{t}");
        assert_eq!(t["without_attachment"], 0, "{t}");
    }
}

#[test]
fn stale_scans_stop_the_link_with_a_zero_twist_last() {
    let dir = tempfile::tempdir().unwrap();
    let (s, child) = running(
        dir.path(),
        "stale.json",
        &["--fault-silent-after", "15"],
        &["--sensor-timeout", "0.5"],
    );
    let (code, err) = ended(child);
    let t = s.finish();
    assert_eq!(code, 1, "{err}");
    assert!(err.contains("sensor loss: no /scan for 0.5 s"), "{err}");
    assert!(zero(&t), "{t}");
}

#[test]
fn a_lost_router_stops_the_link_and_the_robot_hears_the_zero_twist() {
    // rmw_zenoh's topology: a router, and peers that gossip their way to
    // direct links. The robot keeps its link to ros2-link when the router
    // dies; ros2-link notices the router is gone, stops the robot, exits 1.
    let dir = tempfile::tempdir().unwrap();
    let e = endpoint();
    let mut router = Command::new(BIN)
        .args(["router", "--listen", &e])
        .stdout(Stdio::null())
        .spawn()
        .unwrap();
    std::thread::sleep(Duration::from_millis(300));
    let listen = ["--connect", &e, "--listen", "tcp/127.0.0.1:0"];
    let s = Peer::start(BIN, dir.path(), "lost.json", &listen, 0);
    let child = Command::new(BIN)
        .args(listen)
        .args(["--bumper", "bumper", "wander"])
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    std::thread::sleep(Duration::from_millis(1500));
    signal(router.id(), "KILL");
    let _ = router.wait();
    let (code, err) = ended(child);
    let t = s.finish();
    assert_eq!(code, 1, "{err}");
    assert!(err.contains("lost the zenoh router"), "{err}");
    assert!(t["twists"].as_u64().unwrap() >= 5, "{t}");
    assert!(zero(&t), "{t}");
}

#[test]
fn bad_options_are_refused_with_exit_2() {
    let (code, err) = run(BIN, &["--scan-bins", "0", "--connect", "tcp/127.0.0.1:9"]);
    assert_eq!(code, 2, "{err}");
    let (code, err) = run(BIN, &["goal", "1,1"]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("--odom"), "{err}");
}
