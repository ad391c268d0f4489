//! The shared loop through a scripted robot: what ends the loop, what goes
//! out last (always a stop), the exit codes, and the weights file.

use clap::Parser;
use operant_core::{Polarity, SensorLayout, Wheels};
use operant_link::{Defaults, LinkArgs, LinkError, Reading, Robot, Signals, run};
use std::sync::atomic::Ordering;

#[derive(Parser)]
struct Cli {
    #[command(flatten)]
    link: LinkArgs,
}

fn args(a: &[&str]) -> LinkArgs {
    Cli::parse_from(std::iter::once("test").chain(a.iter().copied())).link
}

const D: Defaults = Defaults {
    name: "test-link",
    period: std::time::Duration::from_millis(100),
    escape_back: 0.07,
    node_time: 2.0,
    turn_speed: 1.0,
};

/// A robot in front of a wall that it touches every `hit_every` cycles; it
/// fails its read at cycle `fail_at`, and logs every call.
#[derive(Default)]
struct Scripted {
    log: Vec<String>,
    cycle: u64,
    hit_every: u64,
    fail_at: Option<u64>,
    fail_drive_at: Option<u64>,
}

impl Robot for Scripted {
    fn layout(&self) -> (SensorLayout, Wheels) {
        (
            SensorLayout {
                proximity: vec![Polarity::Proximity { full_scale: 1023.0 }; 3],
                light: vec![],
            },
            Wheels::khepera(),
        )
    }
    fn read(&mut self, r: &mut Reading) -> Result<(), LinkError> {
        self.cycle += 1;
        if self.fail_at == Some(self.cycle) {
            self.log.push("read failed".into());
            return Err(LinkError::Timeout("the robot stopped answering".into()));
        }
        let hit = self.hit_every > 0 && self.cycle.is_multiple_of(self.hit_every);
        r.proximity = vec![if hit { 1000.0 } else { 10.0 }, 300.0, 10.0];
        r.light.clear();
        r.collision = hit;
        r.pose = None;
        self.log.push("read".into());
        Ok(())
    }
    fn drive(&mut self, l: f64, r: f64) -> Result<(), LinkError> {
        if self.fail_drive_at == Some(self.cycle) {
            return Err(LinkError::Closed("peer went away".into()));
        }
        self.log.push(format!("drive {l:.3} {r:.3}"));
        Ok(())
    }
    fn stop(&mut self) -> Result<(), LinkError> {
        self.log.push("stop".into());
        Ok(())
    }
    fn describe_drive(&self, l: f64, r: f64) -> String {
        format!("would drive {l:.3} {r:.3}")
    }
}

#[test]
fn a_finished_run_stops_the_robot_last_and_exits_zero() {
    let mut r = Scripted::default();
    let s = run(
        &mut r,
        &args(&["--free-run", "--steps", "5"]),
        &D,
        &Signals::none(),
    );
    assert_eq!(s.exit_code, 0, "{}", s.cause);
    assert_eq!(s.cycles, 5);
    assert_eq!(r.log.last().unwrap(), "stop");
    assert_eq!(r.log.iter().filter(|l| l.starts_with("drive")).count(), 5);
    assert!(
        s.cause.contains("5 cycles") && s.cause.contains("stop sent"),
        "{}",
        s.cause
    );
}

#[test]
fn a_link_error_stops_the_robot_and_exits_non_zero_naming_the_cause() {
    for (fail_at, fail_drive_at) in [(Some(4), None), (None, Some(3))] {
        let mut r = Scripted {
            fail_at,
            fail_drive_at,
            ..Scripted::default()
        };
        let s = run(&mut r, &args(&["--free-run"]), &D, &Signals::none());
        assert_eq!(s.exit_code, 1);
        assert_eq!(r.log.last().unwrap(), "stop");
        assert!(
            s.cause.contains("stopped answering") || s.cause.contains("peer went away"),
            "{}",
            s.cause
        );
    }
}

#[test]
fn an_interrupt_ends_the_loop_with_a_stop_and_code_130() {
    let mut r = Scripted::default();
    let sig = Signals::none();
    sig.interrupt_flag().store(true, Ordering::Relaxed);
    let s = run(&mut r, &args(&["--free-run"]), &D, &sig);
    assert_eq!(s.exit_code, 130);
    assert!(s.cause.contains("SIGINT"));
    assert_eq!(r.log, ["stop"]);
}

#[test]
fn explore_backs_off_and_turns_after_each_collision_and_counts_events() {
    let mut r = Scripted {
        hit_every: 60,
        ..Scripted::default()
    };
    let s = run(
        &mut r,
        &args(&["explore", "--free-run", "--collisions", "3"]),
        &D,
        &Signals::none(),
    );
    assert_eq!(s.exit_code, 0, "{}", s.cause);
    assert_eq!(s.training_collisions, 3);
    // Contacts during the get-free manoeuvre are collision events, not training collisions.
    assert!(s.collision_events >= 3, "{}", s.collision_events);
    // After the first collision (cycle 60) the next drive backs off at cruise speed.
    let drives: Vec<_> = r.log.iter().filter(|l| l.starts_with("drive")).collect();
    assert_eq!(drives[59], "drive -0.040 -0.040");
    assert_eq!(r.log.last().unwrap(), "stop");
}

#[test]
fn dry_run_sends_no_motion_but_still_stops() {
    let mut r = Scripted::default();
    let s = run(
        &mut r,
        &args(&["--free-run", "--steps", "3", "--dry-run"]),
        &D,
        &Signals::none(),
    );
    assert_eq!(s.exit_code, 0);
    assert!(!r.log.iter().any(|l| l.starts_with("drive")));
    assert_eq!(r.log.last().unwrap(), "stop");
}

#[test]
fn weights_are_saved_on_exit_and_loaded_at_start_and_a_bad_file_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let w = dir.path().join("w.json");
    let ws = w.to_str().unwrap();
    let mut r = Scripted {
        hit_every: 7,
        ..Scripted::default()
    };
    let s = run(
        &mut r,
        &args(&["explore", "--free-run", "--steps", "300", "--weights", ws]),
        &D,
        &Signals::none(),
    );
    assert_eq!(s.exit_code, 0);
    let first = operant_store::load(&w).unwrap();
    assert!(first.state.steps > 0);
    assert!(
        first.state.zm_fear.iter().any(|&z| z != 0.0),
        "learned something"
    );
    // Learning off, touching the wall, with a save due on every cycle: an
    // evaluation leaves the weights file byte for byte as it was (trace,
    // step count and all: issue 37's `wander --learn off` rewrote it).
    let bytes = std::fs::read(&w).unwrap();
    let mut r = Scripted {
        hit_every: 5,
        ..Scripted::default()
    };
    let s = run(
        &mut r,
        &args(&[
            "--free-run",
            "--steps",
            "40",
            "--weights",
            ws,
            "--learn",
            "off",
            "--save-every",
            "0.000001",
        ]),
        &D,
        &Signals::none(),
    );
    assert_eq!(s.exit_code, 0);
    assert!(s.collision_events > 0, "{s:?}");
    assert_eq!(
        std::fs::read(&w).unwrap(),
        bytes,
        "--learn off rewrote --weights"
    );
    let second = operant_store::load(&w).unwrap();
    assert_eq!(second.state.zm_fear, first.state.zm_fear);
    // Learning on again: the same file is saved (a save due every cycle).
    let mut r = Scripted::default();
    run(
        &mut r,
        &args(&["--free-run", "--steps", "5", "--weights", ws]),
        &D,
        &Signals::none(),
    );
    assert_ne!(std::fs::read(&w).unwrap(), bytes, "learning on saves");
    // Collisions with learning off are counted as events, not as learned from.
    let mut r = Scripted {
        hit_every: 7,
        ..Scripted::default()
    };
    let off = run(
        &mut r,
        &args(&["--free-run", "--steps", "50", "--learn", "off"]),
        &D,
        &Signals::none(),
    );
    assert!(off.collision_events > 0, "{off:?}");
    assert_eq!(
        off.training_collisions, 0,
        "nothing learned with learning off"
    );
    // A file that is not a controller: refused, exit 2, and left as it was.
    std::fs::write(&w, b"not json").unwrap();
    let mut r = Scripted::default();
    let s = run(
        &mut r,
        &args(&["--free-run", "--weights", ws]),
        &D,
        &Signals::none(),
    );
    assert_eq!(s.exit_code, 2, "{}", s.cause);
    assert_eq!(std::fs::read(&w).unwrap(), b"not json");
    assert_eq!(r.log, ["stop"]);
}

#[test]
fn weights_learned_on_another_layout_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let w = dir.path().join("w.json");
    let c = operant_core::Controller::new(
        operant_core::Params::default(),
        SensorLayout::khepera(),
        Wheels::khepera(),
    )
    .unwrap();
    operant_store::save(&w, &c.snapshot()).unwrap();
    let mut r = Scripted::default();
    let s = run(
        &mut r,
        &args(&["--free-run", "--weights", w.to_str().unwrap()]),
        &D,
        &Signals::none(),
    );
    assert_eq!(s.exit_code, 2);
    assert!(s.cause.contains("this robot has 3"), "{}", s.cause);
}
