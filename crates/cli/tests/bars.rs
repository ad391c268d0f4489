//! The bars, asserted on the experiments' own JSON at fixed seeds (the
//! paper's Figs 9, 11, 12, 13, 15 and sections 4.2 and 5).

use operant::experiments::{self, Ctx, Robot};
use operant_core::Params;
use serde_json::Value;

fn ctx(trials: usize, robots: Vec<Robot>) -> Ctx {
    Ctx {
        params: Params::default(),
        seed: 1,
        trials,
        wander_trials: 20,
        robots,
        all_sensors: false,
        explore: false,
        progress: Box::new(|_| {}),
    }
}

fn one(name: &str, c: &Ctx) -> Value {
    let mut r = experiments::run(name, c).expect("known experiment");
    assert_eq!(r.len(), 1);
    r.remove(0).json
}

fn f(v: &Value) -> f64 {
    v.as_f64().expect("a number")
}

/// Training collisions at which the median first falls to `bar` or below.
fn first_at_most(points: &[Value], bar: f64) -> Option<u64> {
    points
        .iter()
        .find(|p| f(&p["median"]) <= bar && p["training_collisions"].as_u64() > Some(0))
        .and_then(|p| p["training_collisions"].as_u64())
}

#[test]
fn fig11_khepera_untrained_collides_then_learns_by_50() {
    let v = one("learning-curve", &ctx(5, vec![Robot::Khepera]));
    let pts = v["points"].as_array().unwrap();
    assert!(f(&pts[0]["median"]) >= 400.0, "untrained: {}", pts[0]);
    let by = first_at_most(pts, 10.0);
    assert!(
        by.is_some_and(|b| b <= 50),
        "median <= 10 first at {by:?}: {pts:?}"
    );
    let at80 = pts
        .iter()
        .find(|p| p["training_collisions"] == 80)
        .expect("80 training collisions reached");
    assert!(f(&at80["median"]) <= 10.0, "median at 80: {at80}");
    for p in pts {
        for k in ["training_collisions", "median", "min", "max"] {
            assert!(p.get(k).is_some(), "point lacks {k}: {p}");
        }
    }
}

#[test]
fn fig11_pioneer_learns_by_60() {
    let v = one("learning-curve", &ctx(5, vec![Robot::Pioneer]));
    let pts = v["points"].as_array().unwrap();
    assert!(f(&pts[0]["median"]) >= 400.0, "untrained: {}", pts[0]);
    let by = first_at_most(pts, 10.0);
    assert!(
        by.is_some_and(|b| b <= 60),
        "median <= 10 first at {by:?}: {pts:?}"
    );
}

/// Fig 13's two bars on the experiment's JSON: median collision steps per
/// 500 wandering, and median cells against the Braitenberg avoider's.
fn fig13(c: &Ctx) -> (f64, f64) {
    let v = one("wander", c);
    assert_eq!(v["trials"].as_array().unwrap().len(), c.wander_trials);
    (f(&v["collision_steps"]), f(&v["coverage"]))
}

#[test]
fn fig13_the_trained_khepera_wanders_the_cluttered_arena_without_touching() {
    let (collisions, coverage) = fig13(&ctx(5, vec![Robot::Khepera]));
    assert!(collisions <= 10.0, "collision steps per 500: {collisions}");
    assert!(coverage >= 0.75, "coverage against Braitenberg: {coverage}");
}

#[test]
fn fig13_the_trained_pioneer_wanders_the_lab_without_touching() {
    let (collisions, coverage) = fig13(&ctx(5, vec![Robot::Pioneer]));
    assert!(collisions <= 10.0, "collision steps per 500: {collisions}");
    assert!(coverage >= 0.75, "coverage against Braitenberg: {coverage}");
}

#[test]
fn fig13_catches_a_robot_that_avoids_by_turning_in_place() {
    // The printed eq 9 (one wide Gaussian, the conditioned part at gain 1)
    // with the trace in the map: the least-inhibited node is an outer one,
    // and the trained Khepera spins where it stands. It collides no more than
    // the wandering robot; only the coverage bar tells them apart.
    let mut c = ctx(5, vec![Robot::Khepera]);
    c.params = Params {
        sigma_desired: 0.0,
        conditioned_gain: 1.0,
        trace_role: operant_core::TraceRole::All,
        ..Params::default()
    };
    let (collisions, coverage) = fig13(&c);
    assert!(collisions <= 10.0, "it avoids: {collisions}");
    assert!(coverage < 0.5, "and covers little: {coverage}");
}

/// Fig 12: the CSs on each side, together, inhibit the turns toward that side
/// more than the turns away from it (left CSs: counter-clockwise nodes, above
/// the centre), recomputed here from the mean weights.
fn assert_fig12_sign_pattern(robot: Robot) {
    let v = one("weights", &ctx(5, vec![robot]));
    let zm = v["mean_zm_fear"].as_array().unwrap();
    let headings: Vec<f64> = v["headings_deg"]
        .as_array()
        .unwrap()
        .iter()
        .map(f)
        .collect();
    let n = v["nodes"].as_u64().unwrap() as usize;
    let c = (n as f64 - 1.0) / 2.0;
    let (mut left, mut right) = ((0.0, 0.0), (0.0, 0.0));
    for (i, &h) in headings.iter().enumerate() {
        let row: Vec<f64> = zm[i].as_array().unwrap().iter().map(f).collect();
        let ccw: f64 = (0..n).filter(|&j| j as f64 > c).map(|j| -row[j]).sum();
        let cw: f64 = (0..n).filter(|&j| (j as f64) < c).map(|j| -row[j]).sum();
        if h > 0.0 {
            left = (left.0 + ccw, left.1 + cw);
        } else if h < 0.0 {
            right = (right.0 + cw, right.1 + ccw);
        }
    }
    assert!(
        left.0 > left.1,
        "{robot:?}: left CSs inhibit left turns {:.3}, right turns {:.3}",
        left.0,
        left.1
    );
    assert!(
        right.0 > right.1,
        "{robot:?}: right CSs inhibit right turns {:.3}, left turns {:.3}",
        right.0,
        right.1
    );
    // Learned inhibition is real inhibition: every weight in [-1, 0], some well below 0.
    let all: Vec<f64> = zm
        .iter()
        .flat_map(|r| r.as_array().unwrap().iter().map(f))
        .collect();
    assert!(all.iter().all(|&z| (-1.0..=0.0).contains(&z)));
    assert!(all.iter().any(|&z| z < -0.2), "{all:?}");
}

#[test]
fn fig12_sign_pattern_in_the_mean_khepera_weights() {
    assert_fig12_sign_pattern(Robot::Khepera);
}

#[test]
fn fig12_sign_pattern_in_the_mean_pioneer_weights() {
    assert_fig12_sign_pattern(Robot::Pioneer);
}

#[test]
fn approach_reaches_a_static_light_from_18_of_20_starts_and_follows_a_moving_one() {
    let v = one("approach", &ctx(3, vec![]));
    let reached = f(&v["median_reached"]);
    let untrained = f(&v["median_reached_untrained"]);
    assert!(reached >= 18.0, "reached {reached} of 20: {v}");
    assert!(untrained < reached, "untrained reached {untrained}");
    let d = f(&v["median_follow_distance"]);
    let d0 = f(&v["median_follow_distance_untrained"]);
    // reproduce's bar (Fig 15): at most half the untrained robot's distance.
    assert!(d <= 0.5 * d0, "following: trained {d} vs untrained {d0}");
}

#[test]
fn multi_drive_collisions_fall_and_light_reaching_rises_in_one_run() {
    let v = one("multi-drive", &ctx(5, vec![]));
    let col: Vec<f64> = v["median_collision_steps"]
        .as_array()
        .unwrap()
        .iter()
        .map(f)
        .collect();
    let near: Vec<f64> = v["median_near_light_steps"]
        .as_array()
        .unwrap()
        .iter()
        .map(f)
        .collect();
    let colls: Vec<f64> = v["median_training_collisions"]
        .as_array()
        .unwrap()
        .iter()
        .map(f)
        .collect();
    assert!(col[0] >= 400.0, "untrained {col:?}");
    // Fig 11's bar, in the two-drive run: median <= 10 by <= 50 training collisions.
    let by = (1..col.len()).find(|&i| col[i] <= 10.0);
    assert!(
        by.is_some_and(|i| colls[i] <= 50.0),
        "collisions {col:?} at training collisions {colls:?}"
    );
    assert!(col.last().unwrap() * 10.0 <= col[0], "stays down: {col:?}");
    assert!(near.last().unwrap() > &near[0], "near light {near:?}");
}

#[test]
fn fig9_fullness_strictly_increases_with_meal_size() {
    let v = one("hunger", &ctx(1, vec![]));
    let meals = v["meals"].as_array().unwrap();
    let mut distinct: Vec<(u64, u64)> = Vec::new();
    for m in meals {
        let e = (
            m["eaten"].as_u64().unwrap(),
            m["fullness"].as_u64().unwrap(),
        );
        if distinct.last().is_none_or(|d| d.0 != e.0) {
            distinct.push(e);
        }
    }
    assert!(distinct.len() >= 3, "{distinct:?}");
    assert!(distinct.windows(2).all(|w| w[0].1 < w[1].1), "{distinct:?}");
    assert!(v["trace"].as_array().unwrap().len() >= 1200);
}

#[test]
fn target_reaching_reaches_15_of_20_goals_and_beats_untrained() {
    let v = one("target", &ctx(3, vec![]));
    let (reached, untrained) = (f(&v["median_reached"]), f(&v["median_reached_untrained"]));
    assert!(reached >= 15.0, "{reached} of 20: {}", v["trials"]);
    assert!(reached > untrained, "{}", v["trials"]);
}
