//! Fig 11: collisions in 500 steps against training collisions.
//!
//! From zero weights, training turns on each angular-map node in turn (the
//! desired node, through the target angle) until a collision event or a time
//! limit, frees the robot (back off, turn in place) and moves to the next node. Every
//! `eval_every` training collisions, a copy of the controller with learning
//! off runs `eval_steps` steps from a new random start with no target, and the
//! steps spent in collision are counted.

use crate::{Body, Scenario, World};
use operant_core::{Controller, Params, SensorFrame};
use serde::Serialize;

/// How to run the protocol.
#[derive(Debug, Clone, Serialize)]
pub struct Config {
    /// Independent trials (seeds `seed`, `seed + 1`, ...).
    pub trials: usize,
    /// Training stops after this many collision events.
    pub max_collisions: usize,
    /// Evaluate every this many training collisions (and before training).
    pub eval_every: usize,
    /// Steps per evaluation run.
    pub eval_steps: usize,
    /// Steps a node stays on without a collision before the next one; 0 means
    /// the time to cross the arena's diagonal at cruise speed.
    pub node_time_limit: usize,
    /// First seed.
    pub seed: u64,
}

impl Default for Config {
    fn default() -> Self {
        Self {
            trials: 5,
            max_collisions: 80,
            eval_every: 5,
            eval_steps: 500,
            node_time_limit: 0,
            seed: 1,
        }
    }
}

/// One point of the curve over all trials.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct Point {
    /// Training collisions so far.
    pub training_collisions: usize,
    /// Median of the trials' collision steps per `eval_steps`.
    pub median: f64,
    /// Best trial.
    pub min: usize,
    /// Worst trial.
    pub max: usize,
}

/// The curve and each trial's raw counts.
#[derive(Debug, Clone, Serialize)]
pub struct Curve {
    /// The body's name.
    pub robot: String,
    /// The protocol.
    pub config: Config,
    /// Median, min and max per evaluation point.
    pub points: Vec<Point>,
    /// trials[t][k]: collision steps of trial t at evaluation k.
    pub trials: Vec<Vec<usize>>,
}

/// Steps in collision during an evaluation run (learning off, no target).
pub fn evaluate(
    ctl: &Controller,
    body: &Body,
    scenario: &Scenario,
    steps: usize,
    seed: u64,
) -> usize {
    let mut c = ctl.clone();
    c.set_learning(false);
    let mut world = World::new(body.clone(), scenario, seed);
    let mut frame = SensorFrame::default();
    let mut collided = false;
    let mut count = 0;
    for _ in 0..steps {
        world.sense(&mut frame);
        frame.collision = collided || world.at_minimum_range(&frame);
        frame.target_angle = 0.0;
        let cmd = c.step(&frame).expect("simulated frames are valid");
        collided = world.drive(cmd.wheel_left, cmd.wheel_right);
        count += collided as usize;
    }
    count
}

/// One trial: the collision counts at each evaluation point.
pub fn trial(
    params: &Params,
    body: &Body,
    scenario: &Scenario,
    cfg: &Config,
    seed: u64,
) -> Vec<usize> {
    let (layout, wheels) = body.layout();
    let mut ctl = Controller::new(params.clone(), layout, wheels).expect("valid params");
    let mut world = World::new(body.clone(), scenario, seed);
    let nodes = params.nodes;
    let mut frame = SensorFrame::default();
    let (mut collided, mut node, mut on_node, mut collisions) = (false, 0usize, 0usize, 0usize);
    let eval_seed = |k: usize| seed.wrapping_mul(1_000_003).wrapping_add(k as u64);
    let mut out = vec![evaluate(&ctl, body, scenario, cfg.eval_steps, eval_seed(0))];
    let time_limit = match cfg.node_time_limit {
        0 => {
            (scenario.width.hypot(scenario.height) / (body.cruise_speed * body.dt)).ceil() as usize
        }
        n => n,
    };
    let mut guard = 0usize;
    while collisions < cfg.max_collisions && guard < 2_000_000 {
        guard += 1;
        world.sense(&mut frame);
        frame.collision = collided || world.at_minimum_range(&frame);
        frame.target_angle = ctl.target_angle_for_node(node);
        let cmd = ctl.step(&frame).expect("simulated frames are valid");
        if frame.collision {
            // A collision event (its onset) is one training collision; a robot
            // still in contact (no new onset) is freed the same way, uncounted.
            world.free();
            collided = false;
            node = (node + 1) % nodes;
            on_node = 0;
            if !ctl.diagnostics().collision_ucs {
                continue;
            }
            collisions += 1;
            if collisions % cfg.eval_every == 0 {
                out.push(evaluate(
                    &ctl,
                    body,
                    scenario,
                    cfg.eval_steps,
                    eval_seed(collisions),
                ));
            }
            continue;
        }
        collided = world.drive(cmd.wheel_left, cmd.wheel_right);
        on_node += 1;
        if on_node >= time_limit {
            node = (node + 1) % nodes;
            on_node = 0;
        }
    }
    out
}

/// All trials and their median, min and max curve.
pub fn run(params: &Params, body: &Body, scenario: &Scenario, cfg: &Config) -> Curve {
    let trials: Vec<Vec<usize>> = (0..cfg.trials)
        .map(|t| trial(params, body, scenario, cfg, cfg.seed + t as u64))
        .collect();
    let len = trials.iter().map(Vec::len).min().unwrap_or(0);
    let points = (0..len)
        .map(|k| {
            let mut v: Vec<usize> = trials.iter().map(|t| t[k]).collect();
            v.sort_unstable();
            let n = v.len();
            let median = if n % 2 == 1 {
                v[n / 2] as f64
            } else {
                0.5 * (v[n / 2 - 1] + v[n / 2]) as f64
            };
            Point {
                training_collisions: k * cfg.eval_every,
                median,
                min: v[0],
                max: v[n - 1],
            }
        })
        .collect();
    Curve {
        robot: body.name.clone(),
        config: cfg.clone(),
        points,
        trials,
    }
}
