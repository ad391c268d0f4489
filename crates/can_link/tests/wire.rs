//! can-link against the virtual AgileX behind an SLCAN adapter on a pty:
//! learning through CAN (the simulator's Pioneer-sized bar), the e-stop,
//! and SocketCAN on a real vcan0 where the kernel has one.

use operant_link::testing::{Peer, fig11_curves, run};
use std::path::Path;

const BIN: &str = env!("CARGO_BIN_EXE_can-link");
const RANGES: &str = "RANGES_A.range_0,RANGES_A.range_1,RANGES_A.range_2,RANGES_A.range_3,RANGES_B.range_4,RANGES_B.range_5,RANGES_B.range_6";

fn dbc() -> String {
    format!(
        "{}/../../tests/can/operant_rover.dbc",
        env!("CARGO_MANIFEST_DIR")
    )
}

fn sim(dir: &Path, seed: u64, extra: &[&str]) -> Peer {
    let seed = seed.to_string();
    let mut args = vec!["--pty", "--lockstep", "--seed", &seed];
    args.extend(extra);
    Peer::start(BIN, dir, &format!("t{seed}.json"), &args, 0)
}

fn link(pty: &str, args: &[&str]) -> (i32, String) {
    let bus = format!("slcan:{pty}");
    let d = dbc();
    let mut a = vec![
        bus.as_str(),
        "--profile",
        "agilex",
        "--dbc",
        &d,
        "--ranges",
        RANGES,
        "--free-run",
    ];
    a.extend(args);
    run(BIN, &a)
}

fn phase(dir: &Path, seed: u64, args: &[&str]) -> u64 {
    let s = sim(dir, seed, &[]);
    let (code, err) = link(&s.address, args);
    assert_eq!(code, 0, "{err}");
    let t = s.finish();
    assert_eq!(t["control_mode"], 0, "standby at the end: {t}");
    t["contact_steps"].as_u64().unwrap()
}

#[test]
fn fig11_a_simulated_agilex_learns_to_avoid_obstacles_through_slcan() {
    // Fig 11's protocol: 5 trials; a 500-step evaluation (learning off, new
    // start, stuck when stuck) before training and after every 10 training
    // collisions, to 60. The
    // rover is the simulator's Pioneer-sized body; every command is a 0x111
    // frame and every range a DBC signal, through SLCAN on a pty.
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path().to_path_buf();
    let (curves, medians) = fig11_curves(dir.path(), 5, 6, 10, &mut |seed, args| {
        phase(&d, seed, args)
    });
    eprintln!(
        "median collision steps per 500 at 0, 10, ..., 60 training collisions: {medians:?} {curves:?}"
    );
    assert!(medians[0] >= 400, "{curves:?}");
    // Section 5: "about 60 collisions were required" for the Pioneer; this
    // octagon learns by 40 and stays there.
    assert!(
        medians[4..].iter().all(|&m| m * 10 <= medians[0]),
        "{curves:?}"
    );
}

#[test]
fn an_e_stop_on_the_bus_stops_the_link_with_a_message_and_standby() {
    let dir = tempfile::tempdir().unwrap();
    let s = sim(dir.path(), 3, &["--fault-estop-after", "40"]);
    let (code, err) = link(&s.address, &["wander"]);
    let t = s.finish();
    assert_eq!(code, 1, "{err}");
    assert!(err.contains("robot fault: AgileX e-stop"), "{err}");
    assert_eq!(t["control_mode"], 0, "{t}");
    assert_eq!(t["last_motion"], serde_json::json!([0.0, 0.0]), "{t}");
}

#[test]
fn sensor_loss_stops_the_link() {
    // Range signals the rover never sends.
    let dir = tempfile::tempdir().unwrap();
    let s = sim(dir.path(), 4, &[]);
    let bus = format!("slcan:{}", s.address);
    let d = dbc();
    let (code, err) = run(
        BIN,
        &[
            &bus,
            "--profile",
            "agilex",
            "--dbc",
            &d,
            "--ranges",
            "AGILEX_MOTION_STATE.linear_speed,ODRIVE0_HEARTBEAT.axis_error",
        ],
    );
    let t = s.finish();
    assert_eq!(code, 1, "{err}");
    // Nothing comes after the first report (lockstep, no command yet): both go silent.
    assert!(
        err.contains("sensor loss: no ") && err.contains("ODRIVE0_HEARTBEAT.axis_error for 2.0 s"),
        "{err}"
    );
    assert_eq!(t["control_mode"], 0, "{t}");
}

/// Run with `cargo test -p can-link --test wire -- --ignored` on a machine
/// with the vcan module; reported as ignored elsewhere, never as passed.
#[cfg(target_os = "linux")]
#[test]
#[ignore = "needs a vcan0 interface: modprobe vcan; ip link add vcan0 type vcan; ip link set vcan0 up"]
fn socketcan_on_vcan0() {
    use can_link::bus::{BusAddress, open};
    use can_link::frame::CanFrame;
    assert!(
        Path::new("/sys/class/net/vcan0").exists(),
        "no vcan0: modprobe vcan; ip link add vcan0 type vcan; ip link set vcan0 up"
    );
    let a: BusAddress = "socketcan:vcan0".parse().unwrap();
    let (mut tx, mut rx) = (open(&a, 500).unwrap(), open(&a, 500).unwrap());
    let f = CanFrame::new(0x111, &[0x01, 0xF4, 0xFE, 0xD4, 0, 0, 0, 0]);
    tx.send(&f).unwrap();
    let got = rx.recv(std::time::Duration::from_secs(1)).unwrap();
    assert_eq!(got, Some(f));
}

#[test]
fn slcan_over_tcp_drives_the_virtual_rover_too() {
    let dir = tempfile::tempdir().unwrap();
    let s = Peer::start(
        BIN,
        dir.path(),
        "tcp.json",
        &["--tcp", "0", "--lockstep"],
        0,
    );
    let bus = format!("slcan:tcp:{}", s.address);
    let d = dbc();
    let (code, err) = run(
        BIN,
        &[
            &bus,
            "--profile",
            "agilex",
            "--dbc",
            &d,
            "--ranges",
            RANGES,
            "--free-run",
            "--steps",
            "20",
        ],
    );
    let t = s.finish();
    assert_eq!(code, 0, "{err}");
    assert_eq!(t["motion_commands"], 21, "20 cycles and the stop: {t}");
    assert_eq!(t["control_mode"], 0, "{t}");
}
