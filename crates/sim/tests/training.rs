//! Section 5's training protocol in the simulator: core's trainer driving the
//! world through its physics (the order of nodes, the fresh heading, the
//! get-free manoeuvre), and the Fig 2 layout of the avoidance experiments.

use operant_core::{Controller, Params, Phase};
use operant_sim::training::{Explorer, Manoeuvre, Order, config, node_time_limit};
use operant_sim::{Body, Scenario, World};

/// A 20 m empty box: nodes hand over on time, never on a collision.
fn open_field() -> Scenario {
    Scenario::from_toml("name = \"field\"\nwidth = 20.0\nheight = 20.0\n").unwrap()
}

/// (phase, node, heading change over the step) for `steps` explorer steps.
fn run(order: Order, steps: usize) -> Vec<(Phase, usize, f64)> {
    let body = Body::khepera().proximity_only();
    let (layout, wheels) = body.layout();
    let mut ctl = Controller::new(Params::default(), layout, wheels).unwrap();
    let mut world = World::new(body.clone(), &open_field(), 3);
    world.pose.x = 10.0;
    world.pose.y = 10.0;
    let executed = order == Order::Explore;
    let cfg = config(
        &body,
        order,
        node_time_limit(&body),
        executed,
        Manoeuvre::Sensed,
        3,
    );
    let mut ex = Explorer::new(&ctl, &body, cfg).unwrap();
    (0..steps)
        .map(|_| {
            let (node, before) = (ex.node(), world.pose.theta);
            let out = ex.step(&mut ctl, &mut world);
            assert!(!out.in_collision, "nothing to hit in the open field");
            let d = world.pose.theta - before;
            (out.phase, node, d.sin().atan2(d.cos()))
        })
        .collect()
}

/// The node of each run of node-phase steps, in order.
fn order(steps: &[(Phase, usize, f64)]) -> Vec<usize> {
    let mut v: Vec<usize> = steps
        .iter()
        .filter(|s| s.0 == Phase::Node)
        .map(|s| s.1)
        .collect();
    v.dedup();
    v
}

/// Runs of equal phase: (phase, length, total heading change).
fn runs(steps: &[(Phase, usize, f64)]) -> Vec<(Phase, usize, f64)> {
    let mut out: Vec<(Phase, usize, f64)> = vec![];
    for &(p, _, d) in steps {
        match out.last_mut() {
            Some(r) if r.0 == p => {
                r.1 += 1;
                r.2 += d;
            }
            _ => out.push((p, 1, d)),
        }
    }
    out
}

#[test]
fn the_brief_protocol_goes_back_and_forth_across_the_map_one_second_per_node() {
    let s = run(Order::Brief, 10 * 14 * 3);
    assert_eq!(order(&s)[..14], [0, 1, 2, 3, 4, 5, 6, 5, 4, 3, 2, 1, 0, 1]);
    let r = runs(&s);
    assert!(
        r[..r.len() - 1]
            .iter()
            .filter(|x| x.0 == Phase::Node)
            .all(|x| x.1 == 10),
        "10 steps (1 s at 10 Hz) per node: {r:?}"
    );
}

#[test]
fn the_explore_protocol_goes_round_the_map_one_way() {
    let body = Body::khepera().proximity_only();
    let (layout, wheels) = body.layout();
    let mut ctl = Controller::new(Params::default(), layout, wheels).unwrap();
    let mut world = World::new(body.clone(), &open_field(), 3);
    (world.pose.x, world.pose.y) = (10.0, 10.0);
    let cfg = config(&body, Order::Explore, 5, true, Manoeuvre::Sensed, 3);
    let mut ex = Explorer::new(&ctl, &body, cfg).unwrap();
    let mut seen = vec![];
    for _ in 0..5 * 9 {
        seen.push(ex.node());
        assert_eq!(ex.step(&mut ctl, &mut world).phase, Phase::Node);
    }
    seen.dedup();
    assert_eq!(seen, [0, 1, 2, 3, 4, 5, 6, 0, 1]);
}

#[test]
fn a_node_that_times_out_hands_over_at_a_fresh_heading_turned_through_the_physics() {
    // Between nodes the robot turns in place, step by step, by 90 to 180
    // degrees either way; a node's own steps turn it by far less.
    let s = run(Order::Brief, 10 * 80);
    let r = runs(&s);
    let turns: Vec<f64> = r
        .iter()
        .filter(|x| x.0 == Phase::Turning)
        .map(|x| x.2.to_degrees().abs())
        .collect();
    assert!(turns.len() >= 5, "{r:?}");
    for t in &turns[..turns.len() - 1] {
        // Whole control periods and a little wheel slip: within 10 degrees.
        assert!((80.0..=190.0).contains(t), "turned {t:.0} deg: {r:?}");
    }
    assert!(
        turns.iter().any(|&t| t < 135.0) && turns.iter().any(|&t| t > 135.0),
        "{turns:?}"
    );
    for x in r.iter().filter(|x| x.0 == Phase::Node) {
        assert!(x.2.to_degrees().abs() < 10.0 * 50.0, "{x:?}");
    }
}

#[test]
fn after_a_training_collision_the_robot_backs_away_through_the_physics_then_turns() {
    let body = Body::khepera().proximity_only();
    let sc = Scenario::builtin("khepera_cluttered").unwrap();
    let (layout, wheels) = body.layout();
    let mut ctl = Controller::new(Params::default(), layout, wheels).unwrap();
    let mut world = World::new(body.clone(), &sc, 5);
    let cfg = config(
        &body,
        Order::Brief,
        node_time_limit(&body),
        false,
        Manoeuvre::Sensed,
        5,
    );
    let mut ex = Explorer::new(&ctl, &body, cfg).unwrap();
    let mut hit = None;
    for _ in 0..20_000 {
        let before = world.pose;
        let o = ex.step(&mut ctl, &mut world);
        if o.collision_event {
            hit = Some(before);
            break;
        }
    }
    let at = hit.expect("the untrained robot meets an obstacle");
    let mut gone = 0.0;
    let mut phases = vec![];
    loop {
        let o = ex.step(&mut ctl, &mut world);
        phases.push(o.phase);
        if o.phase == Phase::Backing {
            // Straight back along the heading, step by step, further each step.
            let (dx, dy) = (world.pose.x - at.x, world.pose.y - at.y);
            let ahead = dx * at.theta.cos() + dy * at.theta.sin();
            assert!(
                ahead < 0.0 && -ahead > gone,
                "backing: {ahead} after {gone}"
            );
            gone = -ahead;
        }
        if o.phase == Phase::Node {
            break;
        }
        assert!(phases.len() < 200);
    }
    assert!(gone > 0.01, "backed {gone} m");
    assert_eq!(phases[0], Phase::Backing);
    assert!(phases.contains(&Phase::Turning));
    assert_eq!(ex.trainer.counts().training_collisions, 1);
}

#[test]
fn the_avoidance_layout_has_the_six_front_ir_css_and_no_light() {
    let (layout, _) = Body::khepera().proximity_only().layout();
    assert_eq!((layout.proximity.len(), layout.light.len()), (6, 0));
    let (full, _) = Body::khepera().layout();
    assert_eq!((full.proximity.len(), full.light.len()), (6, 6));
}

#[test]
fn in_the_cluttered_arena_the_sensed_manoeuvre_spends_under_a_tenth_of_training_in_contact() {
    use operant_sim::learning_curve::{self, Config};
    let body = Body::khepera().proximity_only();
    let sc = Scenario::builtin("khepera_cluttered").unwrap();
    let share = |m: Manoeuvre| {
        let cfg = Config {
            trials: 3,
            max_collisions: 40,
            manoeuvre: m,
            ..Config::default()
        };
        let (_, trials) = learning_curve::run(&Params::default(), &body, &sc, &cfg);
        let c: u64 = trials.iter().map(|t| t.counts.manoeuvre_contacts).sum();
        let n: u64 = trials.iter().map(|t| t.counts.cycles).sum();
        assert!(trials.iter().all(|t| t.counts.training_collisions == 40));
        c as f64 / n as f64
    };
    let (sensed, blind) = (share(Manoeuvre::Sensed), share(Manoeuvre::Blind));
    assert!(sensed <= 0.10, "sensed {sensed}");
    assert!(sensed < blind, "sensed {sensed} against blind {blind}");
}
