//! Section 4.2: fear and pleasure learned together in one run among obstacles
//! and lights. Training follows the section 5 protocol; at checkpoints a copy
//! with learning off is evaluated for collisions and for time near a light.

use crate::approach::light_distance;
use crate::training::{Driver, light_training};
use crate::{Body, Scenario, World};
use operant_core::{Controller, Params};
use serde::Serialize;

/// One checkpoint.
#[derive(Debug, Clone, Copy, Serialize, PartialEq)]
pub struct Checkpoint {
    /// Training steps so far.
    pub training_steps: usize,
    /// Training collision events so far.
    pub training_collisions: usize,
    /// Reward UCSs so far.
    pub rewards: usize,
    /// Evaluation: steps in collision per `eval_steps` (median of the eval seeds).
    pub collision_steps: f64,
    /// Evaluation: steps within `near` m of a light per `eval_steps` (median).
    pub near_light_steps: f64,
}

/// Evaluate with learning off from `seeds` starts: (collision, near-light) medians.
pub fn evaluate(
    ctl: &Controller,
    body: &Body,
    scenario: &Scenario,
    steps: usize,
    near: f64,
    seeds: &[u64],
) -> (f64, f64) {
    let (mut c_all, mut n_all) = (Vec::new(), Vec::new());
    for &seed in seeds {
        let mut c = ctl.clone();
        c.set_learning(false);
        let mut world = World::new(body.clone(), scenario, seed);
        let mut driver = Driver::default();
        let (mut col, mut nearby) = (0.0, 0.0);
        for _ in 0..steps {
            let (_, collided) = driver.step(&mut c, &mut world, 0.0);
            col += f64::from(u8::from(collided));
            nearby += f64::from(u8::from(light_distance(&world) <= near));
        }
        c_all.push(col);
        n_all.push(nearby);
    }
    c_all.sort_by(f64::total_cmp);
    n_all.sort_by(f64::total_cmp);
    (
        crate::learning_curve::median(&c_all),
        crate::learning_curve::median(&n_all),
    )
}

/// Train for `checkpoints.last()` steps, evaluating at each checkpoint (and at 0).
pub fn run(
    params: &Params,
    body: &Body,
    scenario: &Scenario,
    checkpoints: &[usize],
    eval_steps: usize,
    seed: u64,
) -> (Vec<Checkpoint>, Controller) {
    let (mut ctl, mut world, mut explorer) = light_training(params, body, scenario, seed);
    let near = 3.0 * body.radius;
    let seeds: Vec<u64> = (0..5).map(|k| seed * 7919 + k).collect();
    let (mut steps, mut collisions, mut rewards) = (0, 0, 0);
    let mut out = Vec::new();
    let mut mark = |ctl: &Controller, steps, collisions, rewards| {
        let (c, n) = evaluate(ctl, body, scenario, eval_steps, near, &seeds);
        out.push(Checkpoint {
            training_steps: steps,
            training_collisions: collisions,
            rewards,
            collision_steps: c,
            near_light_steps: n,
        });
    };
    mark(&ctl, 0, 0, 0);
    for &cp in checkpoints {
        while steps < cp {
            let o = explorer.step(&mut ctl, &mut world);
            collisions += o.collision_event as usize;
            rewards += o.reward as usize;
            steps += 1;
        }
        mark(&ctl, steps, collisions, rewards);
    }
    (out, ctl)
}
