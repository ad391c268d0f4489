//! The service without the network: frames, bad input, watchdog, control, persistence.

use operant_zenoh::messages::Sense;
use operant_zenoh::service::{
    Admission, Answer, Claim, Config, Forgotten, Format, HANDOFF_WAIT, Service,
};

fn frame(seq: u64, collision: bool) -> Vec<u8> {
    serde_json::to_vec(&Sense {
        seq,
        time: 0.0,
        proximity: vec![0.0, 900.0, 700.0, 0.0, 0.0, 0.0, 0.0, 0.0],
        light: vec![500.0; 8],
        collision: Some(collision),
        target_angle: 0.3,
        ..Sense::default()
    })
    .unwrap()
}

fn error_of(a: Answer) -> String {
    match a {
        Answer::Error(e) => e.error,
        Answer::Cmd(c) => panic!("expected an error, got {c:?}"),
        Answer::Answered => panic!("expected an error, got none"),
    }
}

#[test]
fn a_frame_gets_a_command_with_its_seq_and_learning_follows_collisions() {
    let mut s = Service::new(Config::default());
    let Answer::Cmd(c) = s.on_sense("r1", &frame(7, false), 0.0) else {
        panic!()
    };
    assert_eq!(c.seq, 7);
    for k in 0..40 {
        s.on_sense("r1", &frame(8 + k, k % 4 == 3), 0.1 * k as f64);
    }
    let st = s.status("r1", 4.0).unwrap();
    assert_eq!((st.frames, st.malformed, st.collisions), (41, 0, 10));
    assert!(
        s.robots["r1"].ctl.state().zm_fear.iter().any(|&z| z < 0.0),
        "eq 7 learned"
    );
}

/// A robot resends a frame whose command it has not heard (lost, or late
/// behind the making of its controller): the service answers it again with
/// the same command and does not step, or learn from, the frame twice.
#[test]
fn a_frame_sent_again_gets_the_same_command_and_is_stepped_once() {
    let mut s = Service::new(Config::default());
    for k in 1..=20 {
        s.on_sense("r1", &frame(k, k % 4 == 0), 0.1 * k as f64);
    }
    let before = s.robots["r1"].ctl.snapshot();
    let first = cmd_of(s.on_sense("r1", &frame(21, true), 2.1));
    let again = cmd_of(s.on_sense("r1", &frame(21, true), 2.6));
    assert_eq!(first, again);
    assert_eq!(s.status("r1", 2.6).unwrap().frames, 21);
    let mut once = Service::new(Config::default());
    for k in 1..=20 {
        once.on_sense("r1", &frame(k, k % 4 == 0), 0.1 * k as f64);
    }
    assert_eq!(once.robots["r1"].ctl.snapshot(), before);
    once.on_sense("r1", &frame(21, true), 2.1);
    assert_eq!(
        once.robots["r1"].ctl.snapshot(),
        s.robots["r1"].ctl.snapshot(),
        "the learned state is as if the frame came once"
    );
    // The next frame is stepped as usual.
    assert_eq!(cmd_of(s.on_sense("r1", &frame(22, false), 2.7)).seq, 22);
    assert_eq!(s.status("r1", 2.7).unwrap().frames, 22);
}

#[test]
fn bad_frames_are_counted_explained_and_harm_no_other_robot() {
    let mut s = Service::new(Config::default());
    s.on_sense("good", &frame(1, false), 0.0);
    s.on_sense("bad", &frame(1, false), 0.0);
    assert!(error_of(s.on_sense("bad", b"{not json", 0.1)).contains("not a sense frame"));
    assert!(
        error_of(s.on_sense("bad", br#"{"seq": "x", "proximity": []}"#, 0.2))
            .contains("invalid type")
    );
    let short = br#"{"seq": 3, "proximity": [1, 2], "light": []}"#;
    assert!(error_of(s.on_sense("bad", short, 0.3)).contains("proximity"));
    // NaN cannot be written in JSON, and an overflowing number is refused by the parser.
    let inf =
        br#"{"seq": 4, "proximity": [1e999, 0, 0, 0, 0, 0, 0, 0], "light": [0,0,0,0,0,0,0,0]}"#;
    assert!(error_of(s.on_sense("bad", inf, 0.4)).contains("out of range"));
    let unknown = br#"{"seq": 5, "proximity": [0,0,0,0,0,0,0,0], "light": [0,0,0,0,0,0,0,0], "colision": true}"#;
    assert!(error_of(s.on_sense("bad", unknown, 0.5)).contains("colision"));
    let st = s.status("bad", 1.0).unwrap();
    assert!(st.malformed >= 4, "{st:?}");
    assert_eq!(st.frames, 1);
    let Answer::Cmd(c) = s.on_sense("good", &frame(2, false), 0.6) else {
        panic!()
    };
    assert_eq!(c.seq, 2);
    assert_eq!(s.status("good", 1.0).unwrap().malformed, 0);
}

#[test]
fn a_new_robot_may_declare_its_layout_and_a_bad_one_is_refused() {
    let mut s = Service::new(Config {
        default_layout: None,
        ..Config::default()
    });
    assert!(error_of(s.on_sense("x", &frame(1, false), 0.0)).contains("no layout"));
    let pioneer = br#"{"seq": 1, "proximity": [5000, 5000, 5000, 400, 5000, 5000, 5000], "layout": "pioneer"}"#;
    assert!(matches!(s.on_sense("p", pioneer, 0.0), Answer::Cmd(_)));
    let bad = br#"{"seq": 1, "proximity": [1], "layout": "roomba"}"#;
    assert!(error_of(s.on_sense("q", bad, 0.0)).contains("roomba"));
}

#[test]
fn watchdog_stops_a_silent_robot_once_and_marks_it_stale() {
    let mut s = Service::new(Config {
        watchdog: 0.5,
        ..Config::default()
    });
    s.on_sense("r", &frame(9, false), 0.0);
    assert!(s.watchdog(0.4).is_empty());
    let stops = s.watchdog(0.6);
    assert_eq!(stops.len(), 1);
    let (id, c) = &stops[0];
    assert_eq!(
        (
            id.as_str(),
            c.seq,
            c.command.wheel_left,
            c.command.wheel_right
        ),
        ("r", 9, 0.0, 0.0)
    );
    assert!(s.watchdog(2.0).is_empty(), "one stop, not a stream");
    assert!(s.status("r", 2.0).unwrap().stale);
    s.on_sense("r", &frame(10, false), 2.1);
    assert!(!s.status("r", 2.1).unwrap().stale);
}

#[test]
fn control_learning_off_leaves_weights_and_save_load_round_trips() {
    let dir = std::env::temp_dir().join(format!("operant-zenoh-svc-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let mut s = Service::new(Config {
        state_dir: Some(dir.clone()),
        ..Config::default()
    });
    s.on_sense("r", &frame(1, false), 0.0);
    s.control("r", "learn_off").unwrap();
    let before = s.robots["r"].ctl.state().zm_fear.clone();
    for k in 0..20 {
        s.on_sense("r", &frame(2 + k, k % 2 == 1), 0.1);
    }
    assert_eq!(s.robots["r"].ctl.state().zm_fear, before);
    s.control("r", "learn_on").unwrap();
    for k in 0..20 {
        s.on_sense("r", &frame(30 + k, k % 2 == 1), 0.2);
    }
    let learned = s.robots["r"].ctl.state().clone();
    assert_ne!(learned.zm_fear, before);
    s.control("r", "save").unwrap();
    s.control("r", "reset").unwrap();
    assert_ne!(s.robots["r"].ctl.state(), &learned);
    s.control("r", "load").unwrap();
    assert_eq!(s.robots["r"].ctl.state(), &learned);
    assert!(
        s.control("r", "dance")
            .unwrap_err()
            .contains("unknown operation")
    );
    // A new service finds the saved state on the robot's first frame.
    let mut again = Service::new(Config {
        state_dir: Some(dir.clone()),
        ..Config::default()
    });
    again.on_sense("r", &frame(1, false), 0.0);
    assert_eq!(again.robots["r"].ctl.state().zm_fear, learned.zm_fear);
    let _ = std::fs::remove_dir_all(&dir);
}

/// What learning owns in a controller's state: both drives' CS weights
/// (eq 5), both maps (eqs 7, 11) and `a_adapt`'s trace and level.
fn learned(st: &operant_core::State) -> impl PartialEq + std::fmt::Debug {
    (
        st.z_fear.clone(),
        st.z_pleasure.clone(),
        st.zm_fear.clone(),
        st.zm_pleasure.clone(),
        st.lead.to_bits(),
        st.lead_level.to_bits(),
        st.lead_count,
    )
}

#[test]
fn learning_off_leaves_every_learned_weight_through_collisions_and_saves() {
    let dir = tmp("learn-off");
    let config = || Config {
        state_dir: Some(dir.clone()),
        ..Config::default()
    };
    let mut s = Service::new(config());
    let trained = teach(&mut s, "r", 0.0);
    assert!(trained.lead_count > 0, "collisions were learned from");
    s.control("r", "learn_off").unwrap();
    // Collision onsets, near readings and silences: every kind of frame
    // that would teach a learning controller.
    for k in 0..60 {
        s.on_sense("r", &frame(41 + k, k % 3 == 0), 1.0 + 0.01 * k as f64);
    }
    assert_eq!(learned(s.robots["r"].ctl.state()), learned(&trained));
    // What the service writes (`<dir>/<robot>.json`, a controller
    // snapshot), by the control `save` and by its periodic saves.
    let on_disk = || {
        let text = std::fs::read_to_string(dir.join("r.json")).unwrap();
        serde_json::from_str::<operant_core::Snapshot>(&text)
            .unwrap()
            .state
    };
    s.control("r", "save").unwrap();
    assert_eq!(learned(&on_disk()), learned(&trained));
    s.on_sense("r", &frame(200, true), 2.0);
    s.save_all(std::time::Duration::from_secs(5)).unwrap();
    assert_eq!(learned(&on_disk()), learned(&trained));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn cbor_frames_are_understood_and_the_robot_is_answered_in_cbor() {
    let mut s = Service::new(Config::default());
    let sense: Sense = serde_json::from_slice(&frame(3, false)).unwrap();
    let cbor = Format::Cbor.encode(&sense).unwrap();
    assert_ne!(cbor, frame(3, false), "a different encoding");
    let Answer::Cmd(c) = s.on_sense_as("c", &cbor, Format::Cbor, 0.0) else {
        panic!()
    };
    assert_eq!(c.seq, 3);
    assert_eq!(s.format_of("c"), Format::Cbor);
    let back: operant_zenoh::messages::Cmd = Format::Cbor
        .decode(&Format::Cbor.encode(&c).unwrap())
        .unwrap();
    assert_eq!(back, c);
    assert!(matches!(
        s.on_sense_as("c", b"\xff\x00", Format::Cbor, 0.1),
        Answer::Error(_)
    ));
}

#[test]
fn a_robot_beyond_max_robots_is_refused_and_the_others_go_on() {
    let mut s = Service::new(Config {
        max_robots: 2,
        ..Config::default()
    });
    for r in ["a", "b"] {
        assert!(matches!(
            s.on_sense(r, &frame(1, false), 0.0),
            Answer::Cmd(_)
        ));
    }
    let e = error_of(s.on_sense("c", &frame(1, false), 0.0));
    assert!(e.contains("\"c\" refused") && e.contains("2 robots"), "{e}");
    assert!(!s.robots.contains_key("c"), "no controller was made for it");
    // Garbage from yet another id makes nothing either.
    error_of(s.on_sense("d", b"{not json", 0.0));
    assert_eq!(s.robots.len(), 2);
    assert!(matches!(
        s.on_sense("a", &frame(2, false), 0.1),
        Answer::Cmd(_)
    ));
}

fn json(v: serde_json::Value) -> Vec<u8> {
    serde_json::to_vec(&v).unwrap()
}

fn cmd_of(a: Answer) -> operant_zenoh::messages::Cmd {
    match a {
        Answer::Cmd(c) => c,
        Answer::Error(e) => panic!("expected a command, got {e:?}"),
        Answer::Answered => panic!("expected a command, got none"),
    }
}

#[test]
fn a_robot_that_asks_to_be_trained_gets_the_protocols_nodes_and_manoeuvre_and_only_streams_frames()
{
    let mut s = Service::new(Config::default());
    let dark = vec![500.0; 8];
    let near = vec![0.0, 900.0, 700.0, 0.0, 0.0, 0.0, 0.0, 0.0];
    let first = json(serde_json::json!({
        "seq": 1, "proximity": near, "light": dark, "collision": false,
        "train": {"period": 0.1, "config": {"order": "explore", "executed": true, "seed": 4}}
    }));
    let c = cmd_of(s.on_sense("t1", &first, 0.0));
    let t = c.training.expect("training state in the command");
    assert_eq!(
        (t.phase, t.node, t.training_collisions),
        (operant_core::Phase::Node, 0, 0)
    );
    // From here on plain frames: a collision is a training collision and
    // the next frames are the get-free manoeuvre (backing: both wheels back).
    let plain = |seq: u64, collision: bool| {
        json(serde_json::json!({
            "seq": seq, "proximity": near, "light": dark, "collision": collision
        }))
    };
    let hit = cmd_of(s.on_sense("t1", &plain(2, true), 0.1));
    assert!(
        hit.command.wheel_left < 0.0 && hit.command.wheel_right < 0.0,
        "{hit:?}"
    );
    assert_eq!(hit.training.unwrap().training_collisions, 1);
    let back = cmd_of(s.on_sense("t1", &plain(3, false), 0.2));
    assert_eq!(back.training.unwrap().phase, operant_core::Phase::Backing);
    let st = s.status("t1", 0.2).unwrap();
    assert_eq!(st.training.unwrap().training_collisions, 1);
    assert_eq!(st.collisions, 1);
    // The status and commands stop carrying training after train_off.
    s.control("t1", "train_off").unwrap();
    let c = cmd_of(s.on_sense("t1", &plain(4, false), 0.3));
    assert!(c.training.is_none());
    s.control("t1", "train").unwrap();
    assert!(s.status("t1", 0.3).unwrap().training.is_some());
}

#[test]
fn control_wander_lets_the_controller_drive_and_runs_the_get_free_manoeuvre_on_a_contact() {
    let mut s = Service::new(Config::default());
    let dark = vec![500.0; 8];
    let clear = vec![0.0; 8];
    let at = |seq: u64, collision: bool| {
        json(serde_json::json!({
            "seq": seq, "proximity": clear, "light": dark, "collision": collision
        }))
    };
    let plain = cmd_of(s.on_sense("w1", &at(1, false), 0.0));
    assert!(plain.training.is_none());
    s.control("w1", "wander").unwrap();
    // Free: the controller's own command (straight on at cruise speed).
    let free = cmd_of(s.on_sense("w1", &at(2, false), 0.1));
    assert_eq!(free.training.unwrap().phase, operant_core::Phase::Done);
    assert_eq!(
        (free.command.wheel_left, free.command.wheel_right),
        (plain.command.wheel_left, plain.command.wheel_right)
    );
    // A contact: backing, both wheels back, and no training collision.
    let hit = cmd_of(s.on_sense("w1", &at(3, true), 0.2));
    assert!(
        hit.command.wheel_left < 0.0 && hit.command.wheel_right < 0.0,
        "{hit:?}"
    );
    let t = hit.training.unwrap();
    assert_eq!((t.training_collisions, t.manoeuvre_contacts), (0, 1));
    // The manoeuvre turns on the flag, so every frame must carry it.
    let silent = json(serde_json::json!({"seq": 4, "proximity": clear, "light": dark}));
    assert!(error_of(s.on_sense("w1", &silent, 0.3)).contains("collision missing"));
    s.control("w1", "train_off").unwrap();
    assert!(cmd_of(s.on_sense("w1", &silent, 0.4)).training.is_none());
}

#[test]
fn training_refuses_a_frame_without_the_collision_flag_and_a_layout_it_cannot_use() {
    let mut s = Service::new(Config::default());
    let (zeros, dark) = (vec![0.0; 8], vec![500.0; 8]);
    let start = json(serde_json::json!({
        "seq": 1, "proximity": zeros, "light": dark, "collision": false, "train": {}
    }));
    cmd_of(s.on_sense("t2", &start, 0.0));
    let silent = json(serde_json::json!({"seq": 2, "proximity": zeros, "light": dark}));
    let e = error_of(s.on_sense("t2", &silent, 0.1));
    assert!(e.contains("collision missing"), "{e}");
    let both = json(serde_json::json!({
        "seq": 3, "proximity": zeros, "light": dark, "collision": false, "explore_node": 2
    }));
    assert!(error_of(s.on_sense("t2", &both, 0.2)).contains("explore_node"));
    assert_eq!(s.status("t2", 0.2).unwrap().malformed, 2);
    // Without training, a frame may leave the flag out (false).
    s.control("t2", "train_off").unwrap();
    cmd_of(s.on_sense("t2", &silent, 0.3));
    // A light-only robot has nothing to train avoidance with.
    let light_only = json(serde_json::json!({
        "seq": 1, "proximity": [], "light": [500.0, 500.0], "collision": false, "train": {},
        "layout": {"layout": {"proximity": [], "light": [{"polarity": "range", "max": 500.0}, {"polarity": "range", "max": 500.0}]},
                   "wheels": {"base": 0.05, "cruise_speed": 0.04, "max_speed": 1.0}}
    }));
    let e = error_of(s.on_sense("t3", &light_only, 0.0));
    assert!(e.contains("train") && e.contains("no proximity CS"), "{e}");
    let bad = json(serde_json::json!({
        "seq": 1, "proximity": zeros, "light": dark, "collision": false,
        "train": {"period": 0.0}
    }));
    assert!(error_of(s.on_sense("t4", &bad, 0.0)).contains("period"));
}

#[test]
fn a_robot_that_goes_silent_mid_manoeuvre_gets_the_watchdogs_stop() {
    let mut s = Service::new(Config::default());
    let (near, dark) = (
        vec![0.0, 900.0, 700.0, 0.0, 0.0, 0.0, 0.0, 0.0],
        vec![500.0; 8],
    );
    let frame = |seq: u64, collision: bool, train: bool| {
        let mut v = serde_json::json!({
            "seq": seq, "proximity": near, "light": dark, "collision": collision
        });
        if train {
            v["train"] = serde_json::json!({});
        }
        json(v)
    };
    cmd_of(s.on_sense("m1", &frame(1, false, true), 0.0));
    let hit = cmd_of(s.on_sense("m1", &frame(2, true, false), 0.1));
    assert!(hit.command.wheel_left < 0.0, "backing off");
    let back = cmd_of(s.on_sense("m1", &frame(3, false, false), 0.2));
    assert_eq!(back.training.unwrap().phase, operant_core::Phase::Backing);
    // Silence: past the watchdog the robot gets one zero command.
    assert!(
        s.watchdog(0.2 + Config::default().watchdog * 0.5)
            .is_empty()
    );
    let stops = s.watchdog(0.2 + Config::default().watchdog + 0.01);
    assert_eq!(stops.len(), 1);
    let (robot, stop) = &stops[0];
    assert_eq!(robot, "m1");
    assert_eq!(
        (stop.seq, stop.command.wheel_left, stop.command.wheel_right),
        (3, 0.0, 0.0)
    );
    assert!(s.status("m1", 1.0).unwrap().stale);
}

/// A fresh directory under the system's temporary one.
fn tmp(name: &str) -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("operant-zenoh-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// A robot that learns from 40 frames (every fourth a collision) from `t`.
fn teach(s: &mut Service, id: &str, t: f64) -> operant_core::State {
    for k in 0..40 {
        s.on_sense(id, &frame(1 + k, k % 4 == 3), t + 0.01 * k as f64);
    }
    s.robots[id].ctl.state().clone()
}

#[test]
fn a_silent_robot_is_forgotten_and_restored_on_its_next_frame_without_a_state_dir() {
    let mut s = Service::new(Config {
        forget_after: 5.0,
        max_robots: 1,
        ..Config::default()
    });
    let learned = teach(&mut s, "a", 0.0);
    assert!(s.forget(4.0).ids.is_empty(), "not silent long enough");
    let Forgotten {
        ids: gone, pending, ..
    } = s.forget(6.0);
    assert_eq!((gone, pending.len()), (vec!["a".to_string()], 0));
    assert!(s.robots.is_empty() && s.dormant() == 1, "kept in memory");
    // The slot is free: another robot is served, and refused once it is full.
    assert!(matches!(
        s.on_sense("b", &frame(1, false), 6.0),
        Answer::Cmd(_)
    ));
    assert!(error_of(s.on_sense("a", &frame(41, false), 6.1)).contains("refused"));
    s.forget(20.0);
    assert!(matches!(
        s.on_sense("a", &frame(41, false), 20.0),
        Answer::Cmd(_)
    ));
    assert_eq!(
        s.robots["a"].ctl.state().zm_fear,
        learned.zm_fear,
        "restored"
    );
    assert_eq!(s.dormant(), 1, "b's state waits in memory now");
}

#[test]
fn forgotten_states_go_to_disk_and_a_robot_back_early_loses_nothing() {
    let dir = tmp("forget");
    let mut s = Service::new(Config {
        forget_after: 5.0,
        state_dir: Some(dir.clone()),
        ..Config::default()
    });
    let a = teach(&mut s, "a", 0.0);
    let b = teach(&mut s, "b", 0.0);
    // A robot that never got a frame through: forgotten with nothing kept.
    error_of(s.on_sense("junk", b"{not json", 0.0));
    let Forgotten {
        ids: gone, pending, ..
    } = s.forget(10.0);
    assert_eq!(gone.len(), 3);
    assert_eq!(pending.len(), 2, "only the robots that learned");
    assert_eq!(s.dormant(), 2, "in memory until written");
    // b comes back before its file is written: its memory copy restores it.
    s.on_sense("b", &frame(41, false), 10.1);
    assert_eq!(s.robots["b"].ctl.state().zm_fear, b.zm_fear);
    let (done, r) =
        operant_zenoh::service::save_snapshots(&pending, std::time::Duration::from_secs(5));
    r.unwrap();
    s.written(&done);
    assert_eq!(s.dormant(), 0);
    assert!(dir.join("a.json").exists() && !dir.join("junk.json").exists());
    s.on_sense("a", &frame(41, false), 11.0);
    assert_eq!(
        s.robots["a"].ctl.state().zm_fear,
        a.zm_fear,
        "from its file"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn saves_write_changed_states_newest_first_within_the_budget() {
    let dir = tmp("budget");
    let mut s = Service::new(Config {
        state_dir: Some(dir.clone()),
        ..Config::default()
    });
    teach(&mut s, "old", 0.0);
    teach(&mut s, "new", 5.0);
    let p = s.snapshots();
    let order: Vec<&str> = p.iter().map(|p| p.robot.as_str()).collect();
    assert_eq!(order, ["new", "old"], "the most recently changed first");
    assert_eq!(s.save_all(std::time::Duration::from_secs(5)), Ok((2, 0)));
    assert_eq!(
        s.save_all(std::time::Duration::from_secs(5)),
        Ok((0, 0)),
        "nothing changed"
    );
    s.on_sense("old", &frame(99, false), 9.0);
    assert_eq!(s.snapshots().len(), 1);
    // A budget already spent writes nothing and says what is left.
    assert_eq!(s.save_all(std::time::Duration::ZERO), Ok((0, 1)));
    let _ = std::fs::remove_dir_all(&dir);
}

fn member_of_fleet(id: &str, others: &[&str]) -> Service {
    let mut s = Service::new(Config {
        fleet: Some(id.into()),
        ..Config::default()
    });
    for o in others {
        assert!(s.member(o, true).is_empty(), "nothing held yet");
    }
    s
}

/// The first robot id `owner` owns in a fleet of `members`.
fn robot_owned_by(owner: &str, members: &[&str]) -> String {
    let mut f = operant_zenoh::fleet::Fleet::new(members[0]);
    for m in members {
        f.join(m);
    }
    (0..)
        .map(|i| format!("r{i}"))
        .find(|r| f.owner(r) == owner)
        .unwrap()
}

#[test]
fn a_fleet_member_answers_only_its_share_and_lets_a_robot_go_when_a_member_joins() {
    let (mut a, mut b) = (member_of_fleet("a", &["b"]), member_of_fleet("b", &["a"]));
    for i in 0..50 {
        let r = format!("r{i}");
        let (oa, ob) = (a.admit(&r), b.admit(&r));
        assert!(
            (oa == Admission::Elsewhere) != (ob == Admission::Elsewhere),
            "{r}: {oa:?} and {ob:?}"
        );
    }
    // Alone, a serves x; when b joins and owns x, a lets it go, released,
    // with its 40 frames, and answers it no more.
    let x = robot_owned_by("b", &["a", "b"]);
    let mut alone = member_of_fleet("a", &[]);
    let learned = teach(&mut alone, &x, 0.0);
    assert!(
        alone.to_share().len() == 1 && alone.to_share().is_empty(),
        "shared once per change"
    );
    let released = alone.member("b", true);
    assert_eq!(released.len(), 1);
    let r = &released[0];
    assert!(r.released && r.service == "a" && r.frames == 40 && r.robot == x);
    assert_eq!(r.last_seq, Some(40), "the last frame a answered");
    assert!(alone.robots.is_empty());
    assert_eq!(alone.admit(&x), Admission::Elsewhere);
    // b takes it from that state at once: learning and frame count go on.
    let Claim::Make(m) = b.claim(&x, Some(r.clone()), 0.0) else {
        panic!("released: taken at once");
    };
    let made = m.make(None);
    b.adopt(&x, *m, made);
    // Frames b queued while a still answered them are not answered again.
    for seq in [39, 40] {
        assert!(matches!(
            b.on_sense(&x, &frame(seq, false), 0.1),
            Answer::Answered
        ));
    }
    assert!(matches!(
        b.on_sense(&x, &frame(41, false), 0.1),
        Answer::Cmd(_)
    ));
    assert_eq!(b.robots[&x].ctl.state().zm_fear, learned.zm_fear);
    assert_eq!(b.status(&x, 0.1).unwrap().frames, 41);
    // Once past the hand-off, an old seq is a robot that started again.
    assert!(matches!(
        b.on_sense(&x, &frame(1, false), 0.2),
        Answer::Cmd(_)
    ));
}

#[test]
fn a_new_owner_waits_for_a_live_holder_to_let_go_but_not_for_a_dead_one() {
    let x = robot_owned_by("b", &["a", "b"]);
    let mut a = member_of_fleet("a", &[]);
    teach(&mut a, &x, 0.0);
    let held = a.to_share().pop().unwrap();
    assert!(!held.released);
    let mut b = member_of_fleet("b", &["a"]);
    // a is alive and still holds x: b leaves its frames unanswered...
    assert!(matches!(b.claim(&x, Some(held.clone()), 10.0), Claim::Wait));
    assert!(matches!(
        b.claim(&x, Some(held.clone()), 10.0 + HANDOFF_WAIT * 0.9),
        Claim::Wait
    ));
    // A later fetch that found nothing (timed out) is no sign the holder let
    // go: still waited for, not made new with its learning lost.
    assert!(matches!(
        b.claim(&x, None, 10.0 + HANDOFF_WAIT * 0.5),
        Claim::Wait
    ));
    // ...for at most HANDOFF_WAIT, then takes the last shared state.
    assert!(matches!(
        b.claim(&x, Some(held.clone()), 10.0 + HANDOFF_WAIT),
        Claim::Make(_)
    ));
    // A holder that died (its token gone) is not waited for.
    let mut c = member_of_fleet("b", &["a"]);
    c.member("a", false);
    assert!(matches!(
        c.claim(&x, Some(held.clone()), 0.0),
        Claim::Make(_)
    ));
    // Nothing shared anywhere: a new robot.
    assert!(matches!(c.claim("fresh", None, 0.0), Claim::Make(_)));
}

/// A partition heals while a member makes a robot from the copy it fetched:
/// the old owner's release, put meanwhile, supersedes that copy, so the
/// maker's robot is not adopted (net.rs checks this under the lock).
#[test]
fn a_release_put_while_a_robot_is_made_supersedes_the_copy_fetched() {
    let x = robot_owned_by("b", &["a", "b"]);
    let mut a = member_of_fleet("a", &[]);
    teach(&mut a, &x, 0.0);
    let held = a.to_share().pop().unwrap();
    let mut b = member_of_fleet("b", &[]);
    let Claim::Make(m) = b.claim(&x, Some(held.clone()), 0.0) else {
        panic!("a dead holder is not waited for");
    };
    assert!(!m.superseded_by(None));
    assert!(!m.superseded_by(Some(&held)), "the copy it was made from");
    let released = a.member("b", true).pop().expect("a lets x go");
    assert_eq!(released.frames, held.frames);
    assert!(m.superseded_by(Some(&released)), "same frames, released");
    let further = operant_zenoh::messages::SharedState {
        frames: held.frames + 1,
        ..held.clone()
    };
    assert!(m.superseded_by(Some(&further)), "answered further");
    // A robot made from the release is not superseded by the held copy.
    let mut c = member_of_fleet("b", &[]);
    let Claim::Make(m) = c.claim(&x, Some(released.clone()), 0.0) else {
        panic!("released: taken");
    };
    assert!(!m.superseded_by(Some(&held)));
    assert!(!m.superseded_by(Some(&released)));
}

/// A partition that heals: a member cut off keeps its robots' controllers,
/// and another may have answered them meanwhile. Frames back after the
/// watchdog's silence are claimed again through the storages before any is
/// answered, so no frame is answered by both.
#[test]
fn a_member_back_from_a_silence_claims_its_robots_again_before_answering() {
    let x = robot_owned_by("a", &["a", "b"]);
    let mut a = member_of_fleet("a", &["b"]);
    teach(&mut a, &x, 0.0);
    assert!(!a.watchdog(5.0).is_empty());
    // Back: not answered from the copy held here, but queued for the maker...
    assert_eq!(a.admit(&x), Admission::Queue);
    assert!(!a.robots.contains_key(&x));
    let mine = a.resumed_state(&x).expect("held aside");
    assert_eq!((mine.service.as_str(), mine.frames), ("a", 40));
    // ...and kept as it was when no storage has anything newer.
    assert!(matches!(a.claim(&x, Some(mine.clone()), 5.0), Claim::Kept));
    assert_eq!(a.admit(&x), Admission::Queue, "its queued frame first");
    a.made(&x);
    a.made(&x);
    assert_eq!(a.admit(&x), Admission::Live, "claimed: live again");
    assert!(matches!(
        a.on_sense(&x, &frame(41, false), 5.0),
        Answer::Cmd(_)
    ));
    assert_eq!(a.status(&x, 5.0).unwrap().frames, 41);

    // b answered x meanwhile (20 more frames) and, alive, still holds it: a
    // waits; b lets go; a takes b's state, not its own.
    let mut b = member_of_fleet("b", &[]);
    teach(&mut b, &x, 0.0);
    for k in 41..=60 {
        b.on_sense(&x, &frame(k, false), 1.0);
    }
    let held = b.to_share().pop().unwrap();
    assert_eq!((held.frames, held.released), (60, false));
    assert!(!a.watchdog(10.0).is_empty());
    assert_eq!(a.admit(&x), Admission::Queue);
    let mine = a.resumed_state(&x).unwrap();
    let newest = operant_zenoh::messages::SharedState::newest([held.clone(), mine.clone()]);
    assert!(matches!(a.claim(&x, newest, 10.0), Claim::Wait));
    a.made(&x);
    let released = b.member("a", true).pop().expect("b lets x go to a");
    assert_eq!(a.admit(&x), Admission::Queue, "still aside, asks again");
    let newest = operant_zenoh::messages::SharedState::newest([released, mine]);
    let Claim::Make(m) = a.claim(&x, newest, 10.1) else {
        panic!("released: taken");
    };
    let made = m.make(None);
    a.adopt(&x, *m, made);
    a.made(&x);
    assert!(a.resumed_state(&x).is_none());
    assert!(matches!(
        a.on_sense(&x, &frame(61, false), 10.1),
        Answer::Cmd(_)
    ));
    assert_eq!(
        a.status(&x, 10.1).unwrap().frames,
        61,
        "b's 60, then this one"
    );

    // Back from a partition, a member may not have heard the holder's token
    // again yet: it waits for the holder as if alive.
    let mut d = member_of_fleet("a", &[]);
    teach(&mut d, &x, 0.0);
    d.watchdog(5.0);
    assert_eq!(d.admit(&x), Admission::Queue);
    assert!(!d.fleet().unwrap().is_live("b"));
    assert!(matches!(d.claim(&x, Some(held.clone()), 5.0), Claim::Wait));
    assert!(matches!(
        d.claim(&x, Some(held.clone()), 5.0 + HANDOFF_WAIT),
        Claim::Make(_)
    ));

    // A member that joins while a robot waits for the maker takes it: the
    // maker answers nothing (the robot's state went out, released).
    let y = robot_owned_by("b", &["a", "b"]);
    let mut c = member_of_fleet("a", &[]);
    teach(&mut c, &y, 0.0);
    c.watchdog(5.0);
    assert_eq!(c.admit(&y), Admission::Queue);
    let released = c.member("b", true);
    assert!(
        released
            .iter()
            .any(|s| s.robot == y && s.released && s.frames == 40)
    );
    assert!(matches!(c.claim(&y, None, 5.0), Claim::Wait));
}

#[test]
fn a_member_drops_its_copy_of_a_robot_another_has_answered_further() {
    let mut a = member_of_fleet("a", &[]);
    teach(&mut a, "y", 0.0);
    let mut newer = a.release_all().pop().unwrap();
    assert!(newer.released && newer.frames == 40);
    // Its own state, or another's with fewer frames: kept.
    assert!(!a.on_shared(&newer));
    newer.service = "b".into();
    newer.frames = 39;
    assert!(!a.on_shared(&newer) && a.robots.contains_key("y"));
    // Another's with more frames (it answered y while cut off from a): a's
    // copy is stale and goes.
    newer.frames = 90;
    assert!(a.on_shared(&newer) && !a.robots.contains_key("y"));
    // A robot forgotten for its silence is let go too.
    teach(&mut a, "z", 0.0);
    let f = a.forget(1e3);
    assert!(
        f.released
            .iter()
            .any(|s| s.robot == "z" && s.released && s.frames == 40)
    );
    // Standalone services keep to themselves.
    let mut solo = Service::new(Config::default());
    teach(&mut solo, "y", 0.0);
    assert!(!solo.on_shared(&newer) && solo.to_share().is_empty() && solo.release_all().is_empty());
}
