//! Section 5's training protocol (`Trainer`): the order of nodes, the credit
//! of a collision to the node that was on (eq 7), the sensor-guided get-free
//! manoeuvre, and what it refuses.

use operant_core::{
    Controller, Error, Manoeuvre, Order, Params, Phase, Polarity, SensorFrame, SensorLayout,
    TrainStep, Trainer, TrainingConfig, Wheels,
};

const PERIOD: f64 = 0.1;

fn controller() -> Controller {
    let layout = SensorLayout {
        proximity: vec![Polarity::Proximity { full_scale: 1000.0 }; 4],
        light: vec![],
    };
    Controller::new(Params::default(), layout, Wheels::khepera()).unwrap()
}

fn frame(proximity: [f64; 4], collision: bool) -> SensorFrame {
    SensorFrame {
        proximity: proximity.to_vec(),
        light: vec![],
        collision,
        target_angle: 0.0,
    }
}

fn free() -> SensorFrame {
    frame([0.0; 4], false)
}

fn config(order: Order) -> TrainingConfig {
    TrainingConfig {
        order,
        node_time: 0.3,
        back_margin: 0.5,
        turn_speed: 1.0,
        ..TrainingConfig::default()
    }
}

fn steps(t: &mut Trainer, c: &mut Controller, f: &SensorFrame, n: usize) -> Vec<TrainStep> {
    (0..n).map(|_| t.step(c, f).unwrap()).collect()
}

/// Node of each cycle in phase Node, runs collapsed.
fn node_order(s: &[TrainStep]) -> Vec<usize> {
    let mut v: Vec<usize> = s
        .iter()
        .filter(|s| s.phase == Phase::Node)
        .map(|s| s.node)
        .collect();
    v.dedup();
    v
}

#[test]
fn the_brief_order_sweeps_back_and_forth_and_turns_to_a_fresh_heading_after_each_node() {
    let mut c = controller();
    let mut t = Trainer::new(config(Order::Brief), &c, PERIOD).unwrap();
    let s = steps(&mut t, &mut c, &free(), 400);
    let nodes = c.params().nodes;
    let mut expect: Vec<usize> = (0..nodes).chain((1..nodes - 1).rev()).collect();
    expect.extend(0..3);
    assert_eq!(node_order(&s)[..expect.len()], expect[..]);
    // Three cycles per node, then a turn in place (wheels opposite) of 90 to
    // 180 degrees at 2 v / base rad/s.
    let spin = 2.0 * 0.04 / 0.053;
    let (min, max) = (
        (std::f64::consts::FRAC_PI_2 / spin / PERIOD).ceil() as usize,
        (std::f64::consts::PI / spin / PERIOD).ceil() as usize,
    );
    let mut k = 0;
    let mut turns = vec![];
    while k < s.len() {
        let run = s[k..].iter().take_while(|x| x.phase == s[k].phase).count();
        if s[k].phase == Phase::Turning {
            assert!(
                s[k..k + run]
                    .iter()
                    .all(|x| x.cmd.wheel_left == -x.cmd.wheel_right && x.cmd.wheel_left != 0.0)
            );
            turns.push(run);
        } else if k + run < s.len() {
            assert_eq!(run, 3, "0.3 s per node at 10 Hz");
        }
        k += run;
    }
    assert!(turns.len() > 10);
    assert!(
        turns[..turns.len() - 1]
            .iter()
            .all(|&n| (min..=max).contains(&n)),
        "{turns:?}"
    );
    assert!(
        turns.iter().any(|&n| n != turns[0]),
        "the headings are drawn"
    );
    assert!(
        s.iter()
            .all(|x| !x.training_collision && !x.manoeuvre_contact)
    );
}

#[test]
fn the_explore_order_goes_round_the_map_one_way_with_no_turns() {
    let mut c = controller();
    let cfg = TrainingConfig {
        node_time: 0.3,
        ..TrainingConfig::explore(0.3)
    };
    let mut t = Trainer::new(cfg, &c, PERIOD).unwrap();
    let s = steps(&mut t, &mut c, &free(), 3 * 9);
    assert!(s.iter().all(|x| x.phase == Phase::Node));
    assert_eq!(node_order(&s), [0, 1, 2, 3, 4, 5, 6, 0, 1]);
    // Executed: node 0's wheels turn the robot at eq 10's fastest clockwise rate.
    assert!(s[0].cmd.wheel_left > s[0].cmd.wheel_right);
}

#[test]
fn a_collision_is_learned_for_the_node_that_was_on_then_the_robot_backs_off_and_turns() {
    let mut c = controller();
    let mut t = Trainer::new(config(Order::Explore), &c, PERIOD).unwrap();
    t.step(&mut c, &free()).unwrap();
    let node = t.node();
    let hit = t
        .step(&mut c, &frame([0.0, 800.0, 300.0, 0.0], true))
        .unwrap();
    assert!(hit.stepped && hit.training_collision && !hit.manoeuvre_contact);
    assert_eq!((hit.phase, hit.node), (Phase::Node, node));
    assert!(
        hit.cmd.wheel_left < 0.0 && hit.cmd.wheel_left == hit.cmd.wheel_right,
        "backs off at once"
    );
    // Eq 7: the inhibition is centred on the node that was on (G), not the next one.
    let zm = &c.state().zm_fear;
    let col = 1;
    let deepest = (0..zm.nrows())
        .min_by(|&a, &b| zm[(a, col)].total_cmp(&zm[(b, col)]))
        .unwrap();
    assert_eq!(deepest, c.diagnostics().g);
    let before = c.state().clone();
    // Backing: the contact is gone; the front CSs fall as the robot backs,
    // but for one that now sees the obstacle from a new angle.
    let backed = frame([500.0, 400.0, 100.0, 0.0], false);
    let mut s = vec![];
    loop {
        let x = t.step(&mut c, &backed).unwrap();
        s.push(x);
        if x.phase == Phase::Node {
            break;
        }
        assert!(
            !x.stepped,
            "the controller is not stepped while getting free"
        );
        assert!(s.len() < 100);
    }
    assert_eq!(
        c.state().zm_fear,
        before.zm_fear,
        "nothing is learned while getting free"
    );
    assert_eq!(
        c.state().steps,
        before.steps + 1,
        "stepped again only on the next node"
    );
    let backing = s.iter().take_while(|x| x.phase == Phase::Backing).count();
    assert_eq!(
        backing, 4,
        "back_margin 0.5 s past the cleared contact (no rear CS declared, so \
         a front CS reading nearer does not stop it): {s:?}"
    );
    let turning = s[backing..]
        .iter()
        .take_while(|x| x.phase == Phase::Turning)
        .count();
    assert!((11..=21).contains(&turning), "{turning}");
    assert_eq!(s[backing + turning].phase, Phase::Node);
    assert_eq!(s[backing + turning].node, (node + 1) % c.params().nodes);
    assert_eq!(t.counts().training_collisions, 1);
}

#[test]
fn backing_stops_at_once_on_a_new_contact_or_a_cs_reading_nearer() {
    for (name, second) in [
        ("new contact", frame([0.0, 400.0, 100.0, 0.0], true)),
        ("rear CS near", frame([0.0, 400.0, 100.0, 400.0], false)),
    ] {
        let mut c = controller();
        let cfg = TrainingConfig {
            rear: vec![3],
            ..config(Order::Explore)
        };
        let mut t = Trainer::new(cfg, &c, PERIOD).unwrap();
        t.step(&mut c, &frame([0.0, 800.0, 300.0, 0.0], true))
            .unwrap();
        let clear = t
            .step(&mut c, &frame([0.0, 500.0, 200.0, 0.0], false))
            .unwrap();
        assert_eq!(clear.phase, Phase::Backing, "{name}");
        let s = t.step(&mut c, &second).unwrap();
        assert_eq!(s.phase, Phase::Turning, "{name}: backing stopped");
        assert_eq!(s.manoeuvre_contact, second.collision, "{name}");
        assert!(!s.training_collision && !s.stepped, "{name}");
    }
}

#[test]
fn contacts_while_getting_free_are_counted_apart_and_never_fire_the_ucs() {
    let mut c = controller();
    let mut t = Trainer::new(config(Order::Explore), &c, PERIOD).unwrap();
    t.step(&mut c, &frame([0.0, 800.0, 0.0, 0.0], true))
        .unwrap();
    // Stuck: every frame a contact. Backing gives up after the margin, the
    // turn runs in contact, and the next node's first frame, still touching,
    // is no UCS onset: the controller is not taught by the manoeuvre's contacts.
    let stuck = frame([0.0, 800.0, 0.0, 0.0], true);
    let mut s = vec![];
    while s.len() < 200 {
        let x = t.step(&mut c, &stuck).unwrap();
        s.push(x);
        if x.phase == Phase::Node {
            break;
        }
    }
    let first_node = s.last().unwrap();
    assert_eq!(first_node.phase, Phase::Node);
    assert!(first_node.stepped && !first_node.training_collision && first_node.manoeuvre_contact);
    assert!(!c.diagnostics().collision_ucs);
    assert_eq!(t.counts().training_collisions, 1);
    assert_eq!(t.counts().manoeuvre_contacts as usize, s.len());
    let backing = s.iter().filter(|x| x.phase == Phase::Backing).count();
    assert_eq!(
        backing, 4,
        "stalled backing gives up after the margin (5 cycles)"
    );
    // After a manoeuvre that cleared, a new contact is an onset again.
    for _ in 0..100 {
        if t.step(&mut c, &free()).unwrap().phase == Phase::Node {
            break;
        }
    }
    let hit = t.step(&mut c, &stuck).unwrap();
    assert!(hit.training_collision && c.diagnostics().collision_ucs);
}

#[test]
fn the_blind_manoeuvre_backs_for_its_time_whatever_the_sensors_say() {
    let mut c = controller();
    let cfg = TrainingConfig {
        manoeuvre: Manoeuvre::Blind,
        back_time: 1.4,
        ..config(Order::Explore)
    };
    let mut t = Trainer::new(cfg, &c, PERIOD).unwrap();
    t.step(&mut c, &frame([0.0, 800.0, 0.0, 0.0], true))
        .unwrap();
    let s = steps(&mut t, &mut c, &frame([900.0, 0.0, 0.0, 900.0], true), 40);
    let backing = s.iter().take_while(|x| x.phase == Phase::Backing).count();
    assert_eq!(
        backing + 1,
        14,
        "1.4 s of backing, the collision frame's move included"
    );
}

#[test]
fn the_same_seed_gives_the_same_protocol_bit_for_bit() {
    let run = |seed| {
        let mut c = controller();
        let cfg = TrainingConfig {
            seed,
            ..config(Order::Brief)
        };
        let mut t = Trainer::new(cfg, &c, PERIOD).unwrap();
        let mut out = vec![];
        for k in 0..600 {
            let f = frame([(k % 13) as f64 * 70.0, 0.0, 0.0, 0.0], k % 17 == 0);
            let s = t.step(&mut c, &f).unwrap();
            out.push(format!(
                "{:?}",
                (s.phase, s.node, s.cmd.wheel_left, s.cmd.wheel_right)
            ));
        }
        (out, c.snapshot())
    };
    assert_eq!(run(3), run(3));
    assert_ne!(run(3).0, run(4).0);
}

#[test]
fn after_its_collisions_training_is_over_and_the_controller_drives() {
    let mut c = controller();
    let cfg = TrainingConfig {
        collisions: 2,
        ..config(Order::Explore)
    };
    let mut t = Trainer::new(cfg, &c, PERIOD).unwrap();
    let mut k = 0;
    while t.phase() != Phase::Done {
        t.step(&mut c, &frame([0.0, 800.0, 0.0, 0.0], k % 20 == 0))
            .unwrap();
        k += 1;
        assert!(k < 200);
    }
    assert_eq!(t.counts().training_collisions, 2);
    let mut f = free();
    f.target_angle = 1.5;
    let s = t.step(&mut c, &f).unwrap();
    assert!(s.stepped && s.phase == Phase::Done);
    assert!(s.cmd.omega > 0.0, "the frame's own target steers");
}

#[test]
fn what_the_protocol_cannot_use_is_refused_with_a_reason() {
    let c = controller();
    let light_only = Controller::new(
        Params::default(),
        SensorLayout {
            proximity: vec![],
            light: vec![Polarity::Range { max: 500.0 }; 2],
        },
        Wheels::khepera(),
    )
    .unwrap();
    let parked = Controller::new(
        Params::default(),
        c.layout().clone(),
        Wheels {
            cruise_speed: 0.0,
            ..Wheels::khepera()
        },
    )
    .unwrap();
    let cfg = TrainingConfig::default();
    let msg = |r: Result<Trainer, Error>| r.unwrap_err().to_string();
    assert!(msg(Trainer::new(cfg.clone(), &light_only, PERIOD)).contains("no proximity CS"));
    assert!(msg(Trainer::new(cfg.clone(), &parked, PERIOD)).contains("cruise_speed"));
    assert!(msg(Trainer::new(cfg.clone(), &c, 0.0)).contains("period"));
    let rear = TrainingConfig {
        rear: vec![4],
        ..cfg.clone()
    };
    assert!(msg(Trainer::new(rear, &c, PERIOD)).contains("rear CS 4"));
    let bad = TrainingConfig {
        node_time: f64::NAN,
        ..cfg.clone()
    };
    assert!(msg(Trainer::new(bad, &c, PERIOD)).contains("node_time"));
    let mut c = controller();
    let mut t = Trainer::new(cfg, &c, PERIOD).unwrap();
    let short = SensorFrame {
        proximity: vec![0.0; 3],
        ..free()
    };
    assert!(
        t.step(&mut c, &short)
            .unwrap_err()
            .to_string()
            .contains("proximity")
    );
    assert_eq!(t.counts().cycles, 0, "a refused frame changes nothing");
}

#[test]
fn a_trainer_restored_from_hostile_state_errs_or_runs_but_never_panics() {
    let mut c = controller();
    let t = Trainer::new(config(Order::Explore), &c, PERIOD).unwrap();
    let good = serde_json::to_value(&t).unwrap();
    let edits: [(&str, serde_json::Value); 6] = [
        ("nodes", 0.into()),
        ("node", 999.into()),
        ("period", 0.0.into()),
        ("spin", 0.0.into()),
        ("count", u64::MAX.into()),
        ("reference", serde_json::json!([1.0, 2.0, 3.0, 4.0, 5.0])),
    ];
    for (field, value) in edits {
        let mut v = good.clone();
        v[field] = value;
        let mut t: Trainer = serde_json::from_value(v).unwrap();
        for k in 0..50 {
            let _ = t.step(&mut c, &frame([0.0, 800.0, 0.0, 0.0], k % 7 == 0));
        }
    }
}

#[test]
fn a_driving_trainer_lets_the_controller_drive_and_gets_free_on_a_contact() {
    let mut c = controller();
    let mut t = Trainer::driving(config(Order::Brief), &c, PERIOD).unwrap();
    let mut twin = c.clone();
    let s = t.step(&mut c, &free()).unwrap();
    let own = twin.step(&free()).unwrap();
    assert_eq!((s.phase, s.stepped), (Phase::Done, true));
    assert_eq!(
        (s.cmd.wheel_left, s.cmd.wheel_right),
        (own.wheel_left, own.wheel_right)
    );
    // A touch: the controller sees it (and learns from it), the wheels back off.
    let hit = t
        .step(&mut c, &frame([900.0, 0.0, 0.0, 0.0], true))
        .unwrap();
    assert!(hit.stepped && hit.manoeuvre_contact && !hit.training_collision);
    assert!(
        hit.cmd.wheel_left < 0.0 && hit.cmd.wheel_right < 0.0,
        "{:?}",
        hit.cmd
    );
    // Clear: back for the margin, turn, then the controller again.
    let rest = steps(&mut t, &mut c, &free(), 60);
    assert!(rest.iter().any(|s| s.phase == Phase::Turning));
    assert_eq!(rest.last().unwrap().phase, Phase::Done);
    assert!(rest.last().unwrap().stepped);
    // Unstuck off: a contact is the controller's alone.
    let mut c = controller();
    let off = TrainingConfig {
        unstuck: false,
        ..config(Order::Brief)
    };
    let mut t = Trainer::driving(off, &c, PERIOD).unwrap();
    let s = t
        .step(&mut c, &frame([900.0, 0.0, 0.0, 0.0], true))
        .unwrap();
    assert_eq!(s.phase, Phase::Done);
    assert!(!s.manoeuvre_contact);
}

#[test]
fn manoeuvres_that_end_in_contact_try_the_next_escape() {
    // A robot that stays in contact whatever it does (a box wedged against
    // a wall): each manoeuvre backs with the next of `ESCAPES`.
    let mut c = controller();
    let mut t = Trainer::driving(config(Order::Brief), &c, PERIOD).unwrap();
    let stuck = frame([900.0, 0.0, 0.0, 0.0], true);
    let s = steps(&mut t, &mut c, &stuck, 400);
    let v = Wheels::khepera().cruise_speed;
    let mut motions: Vec<(f64, f64)> = s
        .windows(2)
        .filter(|w| w[1].phase == Phase::Backing || (w[1].manoeuvre_contact && w[1].stepped))
        .map(|w| (w[1].cmd.wheel_left / v, w[1].cmd.wheel_right / v))
        .collect();
    motions.dedup();
    let want: Vec<(f64, f64)> = operant_core::training::ESCAPES.to_vec();
    assert!(motions.len() >= want.len(), "{motions:?}");
    for (got, want) in motions.iter().zip(&want) {
        assert!(
            (got.0 - want.0).abs() < 1e-9 && (got.1 - want.1).abs() < 1e-9,
            "{motions:?}"
        );
    }
}
