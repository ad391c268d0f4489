//! Section 5's reactive target reaching: the desired angular velocity is
//! proportional to the heading error to a goal, computed from odometry, and
//! the learned avoidance map deviates the robot around obstacles.

use crate::training::Wanderer;
use crate::{Body, Scenario, World};
use operant_core::Controller;
use serde::Serialize;

pub use operant_core::heading_error;

/// One goal-seeking run.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct Run {
    /// The goal, m.
    pub goal: [f64; 2],
    /// Steps to reach it (true position within `reach` m), if reached.
    pub steps: Option<usize>,
    /// Steps spent in collision on the way.
    pub collision_steps: usize,
    /// True path, every 5 steps.
    pub path: Vec<[f64; 2]>,
}

/// Drive toward `goal` on odometry with learning off for at most `budget`
/// steps; a stall or a touch runs the training protocol's get-free manoeuvre
/// (`goal` as every door runs it: getting unstuck is a behaviour).
pub fn run(
    ctl: &Controller,
    body: &Body,
    scenario: &Scenario,
    goal: [f64; 2],
    budget: usize,
    reach: f64,
    seed: u64,
) -> Run {
    let mut c = ctl.clone();
    c.set_learning(false);
    let mut world = World::new(body.clone(), scenario, seed);
    let mut wanderer = Wanderer::new(&c, body, true, seed);
    let mut out = Run {
        goal,
        steps: None,
        collision_steps: 0,
        path: vec![[world.pose.x, world.pose.y]],
    };
    for k in 0..budget {
        let o = world.odometry;
        let err = heading_error(o.x, o.y, o.theta, goal);
        let collided = wanderer.step(&mut c, &mut world, err, None);
        out.collision_steps += collided as usize;
        if k % 5 == 0 {
            out.path.push([world.pose.x, world.pose.y]);
        }
        if (world.pose.x - goal[0]).hypot(world.pose.y - goal[1]) <= reach {
            out.steps = Some(k + 1);
            out.path.push([world.pose.x, world.pose.y]);
            break;
        }
    }
    out
}

/// A random goal with clearance of at least two body radii.
pub fn random_goal(body: &Body, scenario: &Scenario, seed: u64) -> [f64; 2] {
    let mut w = World::new(body.clone(), scenario, seed ^ 0x9e37_79b9);
    loop {
        w.random_start();
        if w.clearance(crate::geometry::V2::new(w.pose.x, w.pose.y)) > 2.0 * body.radius {
            return [w.pose.x, w.pose.y];
        }
    }
}
