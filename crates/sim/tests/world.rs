//! The arena's physics and sensors, and the Fig 11 protocol's first bars.

use operant_sim::geometry::{Circle, Segment, V2};
use operant_sim::world::{Pose2, integrate, ir_reading};
use operant_sim::{Body, Scenario, World, learning_curve};

#[test]
fn rays_hit_segments_and_circles_at_the_right_distance() {
    let wall = Segment {
        a: V2::new(1.0, -1.0),
        b: V2::new(1.0, 1.0),
    };
    assert_eq!(wall.ray(V2::new(0.0, 0.0), V2::new(1.0, 0.0)), Some(1.0));
    assert_eq!(wall.ray(V2::new(0.0, 0.0), V2::new(-1.0, 0.0)), None);
    let c = Circle {
        c: V2::new(2.0, 0.0),
        r: 0.5,
    };
    assert!((c.ray(V2::new(0.0, 0.0), V2::new(1.0, 0.0)).unwrap() - 1.5).abs() < 1e-12);
    assert_eq!(c.ray(V2::new(0.0, 0.0), V2::new(0.0, 1.0)), None);
    assert!((wall.distance(V2::new(0.0, 2.0)) - 2f64.sqrt()).abs() < 1e-12);
}

#[test]
fn ir_response_follows_the_table_and_is_zero_beyond_it() {
    let t = [[0.0, 1023.0], [10.0, 1000.0], [20.0, 450.0], [55.0, 0.0]];
    assert_eq!(ir_reading(&t, 5.0), 1011.5);
    assert_eq!(ir_reading(&t, 15.0), 725.0);
    assert_eq!(ir_reading(&t, 100.0), 0.0);
}

#[test]
fn differential_drive_arcs_and_lines() {
    let p = integrate(Pose2::default(), 0.1, 0.1, 0.05, 1.0);
    assert!((p.x - 0.1).abs() < 1e-12 && p.y.abs() < 1e-12);
    // Turning in place: right wheel forward, left back, counter-clockwise.
    let p = integrate(Pose2::default(), -0.025, 0.025, 0.05, 1.0);
    assert!((p.theta - 1.0).abs() < 1e-12 && p.x.abs() < 1e-12);
}

fn empty_arena() -> Scenario {
    Scenario::from_toml("name = \"box\"\nwidth = 0.6\nheight = 0.6\n").unwrap()
}

#[test]
fn a_robot_pushing_into_a_wall_stays_stuck_and_keeps_colliding() {
    let mut w = World::new(Body::khepera(), &empty_arena(), 1);
    w.body.slip = 0.0;
    w.pose = Pose2 {
        x: 0.3,
        y: 0.3,
        theta: 0.0,
    };
    let mut hits = 0;
    for _ in 0..200 {
        hits += w.drive(0.04, 0.04) as usize;
    }
    assert!(hits > 100, "stuck against the wall: {hits} collision steps");
    assert!(w.pose.x <= 0.6 - w.body.radius + 1e-9 && w.pose.x > 0.55);
    // Front IR sensors see the wall at contact: near full scale.
    let mut f = operant_core::SensorFrame::default();
    w.sense(&mut f);
    assert_eq!(f.proximity.len(), 6);
    assert!(
        f.proximity[2] > 900.0 && f.proximity[3] > 900.0,
        "{:?}",
        f.proximity
    );
    assert!(
        f.proximity[0] < 100.0,
        "the +90 degree sensor sees nothing near: {:?}",
        f.proximity
    );
}

#[test]
fn light_sensors_read_lower_facing_a_light() {
    let sc = Scenario::builtin("khepera_lights").unwrap();
    let mut w = World::new(Body::khepera(), &sc, 2);
    w.pose = Pose2 {
        x: 0.16,
        y: 0.08,
        theta: std::f64::consts::PI,
    }; // facing the light at (0.08, 0.08)
    let mut f = operant_core::SensorFrame::default();
    w.sense(&mut f);
    let front = 0.5 * (f.light[2] + f.light[3]);
    assert!(front < 300.0, "facing the light: {:?}", f.light);
    assert!(front < f.light[0] && front < f.light[5], "{:?}", f.light);
}

#[test]
fn bodies_and_scenarios_parse_and_bad_files_are_refused() {
    let k = Body::khepera();
    assert_eq!((k.proximity.len(), k.used_proximity.len()), (8, 6));
    assert_eq!(Body::pioneer().proximity.len(), 7);
    for name in ["khepera_cluttered", "pioneer_lab", "khepera_lights"] {
        assert!(Scenario::builtin(name).is_some(), "{name}");
    }
    let err = Scenario::from_toml("name = \"x\"\nwidth = -1\nheight = 1\n").unwrap_err();
    assert!(err.to_string().contains("positive"), "{err}");
    let err = Body::from_toml("name = 1").unwrap_err();
    assert!(err.to_string().contains("parse"), "{err}");
}

#[test]
fn same_seed_same_curve_bit_for_bit() {
    let cfg = learning_curve::Config {
        trials: 1,
        max_collisions: 5,
        ..Default::default()
    };
    let (b, s) = (
        Body::khepera(),
        Scenario::builtin("khepera_cluttered").unwrap(),
    );
    let p = operant_core::Params::default();
    let (a, ta) = learning_curve::run(&p, &b, &s, &cfg);
    let (again, tb) = learning_curve::run(&p, &b, &s, &cfg);
    assert_eq!(a.trials, again.trials);
    assert_eq!(ta[0].controller.state(), tb[0].controller.state());
    let (other, _) = learning_curve::run(&p, &b, &s, &learning_curve::Config { seed: 99, ..cfg });
    assert_ne!(a.trials, other.trials);
    // Trials run on several threads; the result is the serial one.
    let serial = learning_curve::trial(&p, &b, &s, &cfg, cfg.seed);
    assert_eq!(serial.evals, a.trials[0]);
}
