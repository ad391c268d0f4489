//! Section 5's training protocol: the order of nodes, the fresh heading after a
//! node's time, and the Fig 2 layout of the avoidance experiments.

use operant_core::{Controller, Params};
use operant_sim::training::{Explorer, Protocol, node_time_limit};
use operant_sim::{Body, Scenario, World};

/// A 20 m empty box: nodes hand over on time, never on a collision.
fn open_field() -> Scenario {
    Scenario::from_toml("name = \"field\"\nwidth = 20.0\nheight = 20.0\n").unwrap()
}

/// (node, heading change over the step) for `steps` explorer steps.
fn run(protocol: Protocol, steps: usize) -> Vec<(usize, f64)> {
    let body = Body::khepera().proximity_only();
    let (layout, wheels) = body.layout();
    let mut ctl = Controller::new(Params::default(), layout, wheels).unwrap();
    let mut world = World::new(body.clone(), &open_field(), 3);
    world.pose.x = 10.0;
    world.pose.y = 10.0;
    let mut ex = Explorer::new(node_time_limit(&body), false, protocol);
    (0..steps)
        .map(|_| {
            let (node, before) = (ex.node, world.pose.theta);
            let out = ex.step(&mut ctl, &mut world);
            assert!(!out.in_collision, "nothing to hit in the open field");
            (node, world.pose.theta - before)
        })
        .collect()
}

/// The node of each run of equal nodes, in order.
fn order(steps: &[(usize, f64)]) -> Vec<usize> {
    let mut v: Vec<usize> = steps.iter().map(|s| s.0).collect();
    v.dedup();
    v
}

#[test]
fn the_brief_protocol_goes_back_and_forth_across_the_map_one_second_per_node() {
    let s = run(Protocol::Brief, 10 * 14);
    assert_eq!(order(&s), [0, 1, 2, 3, 4, 5, 6, 5, 4, 3, 2, 1, 0, 1]);
    assert!(
        s.chunks(10).all(|c| c.iter().all(|x| x.0 == c[0].0)),
        "10 steps (1 s at 10 Hz) each"
    );
}

#[test]
fn the_explore_protocol_goes_round_the_map_one_way() {
    let body = Body::khepera().proximity_only();
    let (layout, wheels) = body.layout();
    let mut ctl = Controller::new(Params::default(), layout, wheels).unwrap();
    let mut world = World::new(body.clone(), &open_field(), 3);
    (world.pose.x, world.pose.y) = (10.0, 10.0);
    let mut ex = Explorer::new(5, true, Protocol::Explore);
    let mut seen = vec![];
    for _ in 0..5 * 9 {
        seen.push(ex.node);
        ex.step(&mut ctl, &mut world);
    }
    seen.dedup();
    assert_eq!(seen, [0, 1, 2, 3, 4, 5, 6, 0, 1]);
}

#[test]
fn a_node_that_times_out_hands_over_at_a_fresh_heading() {
    // The last step of each node also turns the robot in place by 90 to 270
    // degrees; a driving step of the explorer turns it by far less.
    let s = run(Protocol::Brief, 10 * 6);
    for (k, &(node, turn)) in s.iter().enumerate() {
        let turn = turn.rem_euclid(std::f64::consts::TAU).to_degrees();
        let last_of_node = k % 10 == 9;
        if last_of_node {
            // One step of the node itself (at most 8 rad/s for 0.1 s, 46 deg,
            // and a little wheel slip) on top of the 90-270 degree turn.
            assert!(
                (90.0 - 50.0..=270.0 + 50.0).contains(&turn),
                "node {node}, step {k}: turned {turn:.0} deg"
            );
        } else {
            let small = turn.min(360.0 - turn);
            assert!(small <= 50.0, "node {node}, step {k}: turned {turn:.0} deg");
        }
    }
}

#[test]
fn the_avoidance_layout_has_the_six_front_ir_css_and_no_light() {
    let (layout, _) = Body::khepera().proximity_only().layout();
    assert_eq!((layout.proximity.len(), layout.light.len()), (6, 0));
    let (full, _) = Body::khepera().layout();
    assert_eq!((full.proximity.len(), full.light.len()), (6, 6));
}
