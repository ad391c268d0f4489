//! Approach (section 4.1, Figs 5 and 15): the pleasure drive's UCS is a rise
//! in sensed light above a threshold; eq 11 teaches the light CSs to excite
//! the nodes that turned toward the light. After training, with learning off,
//! the robot should reach a static light and follow a moving one.

use crate::training::{Driver, light_training};
use crate::{Body, Scenario, World};
use operant_core::{Controller, Params};
use serde::Serialize;

/// Training steps in the light arena before Fig 15's tests.
pub const TRAIN_STEPS: usize = 20_000;
/// Step budget for reaching the static light from one start.
pub const BUDGET: usize = 3_000;
/// Reached: the robot's centre within this of the light, m.
pub const REACH: f64 = 0.05;
/// Static-light starts per trial.
pub const STARTS: usize = 20;
/// Moving light: steps before the distance counts, and steps that count.
pub const FOLLOW: (usize, usize) = (500, 3_000);

/// Train from zero weights with the section 5 protocol for `steps` steps.
/// Returns the controller and the number of reward UCSs seen.
pub fn train(
    params: &Params,
    body: &Body,
    scenario: &Scenario,
    steps: usize,
    seed: u64,
) -> (Controller, usize) {
    let (mut ctl, mut world, mut explorer) = light_training(params, body, scenario, seed);
    let rewards = (0..steps)
        .filter(|_| explorer.step(&mut ctl, &mut world).reward)
        .count();
    (ctl, rewards)
}

/// Distance from the robot's centre to the nearest light.
pub fn light_distance(world: &World) -> f64 {
    world
        .light_positions()
        .iter()
        .map(|l| (l.x - world.pose.x).hypot(l.y - world.pose.y))
        .fold(f64::INFINITY, f64::min)
}

/// Static-light runs from random starts.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct Reach {
    /// Starts from which the robot came within `reach_distance` of the light.
    pub reached: usize,
    /// Starts tried.
    pub starts: usize,
    /// Steps to reach, per start (None: budget spent).
    pub steps: Vec<Option<usize>>,
    /// Start-to-light distances, m.
    pub start_distance: Vec<f64>,
}

/// From `starts` random poses, run with learning off for at most `budget`
/// steps; a start counts when the robot's centre comes within `reach` m.
pub fn reach(
    ctl: &Controller,
    body: &Body,
    scenario: &Scenario,
    starts: usize,
    budget: usize,
    reach: f64,
    seed: u64,
) -> Reach {
    let mut out = Reach {
        reached: 0,
        starts,
        steps: Vec::with_capacity(starts),
        start_distance: Vec::with_capacity(starts),
    };
    for s in 0..starts {
        let mut c = ctl.clone();
        c.set_learning(false);
        let mut world = World::new(body.clone(), scenario, seed.wrapping_add(s as u64));
        out.start_distance.push(light_distance(&world));
        let mut driver = Driver::default();
        let hit = (0..budget).find(|_| {
            driver.step(&mut c, &mut world, 0.0);
            light_distance(&world) <= reach
        });
        out.reached += hit.is_some() as usize;
        out.steps.push(hit.map(|k| k + 1));
    }
    out
}

/// Mean distance to the nearest light over `steps` steps after `warmup`, and
/// the robot and light paths (every `every` steps) for the figure.
pub fn follow(
    ctl: &Controller,
    body: &Body,
    scenario: &Scenario,
    warmup: usize,
    steps: usize,
    seed: u64,
) -> (f64, Vec<[f64; 4]>) {
    let mut c = ctl.clone();
    c.set_learning(false);
    let mut world = World::new(body.clone(), scenario, seed);
    let mut driver = Driver::default();
    let (mut sum, mut path) = (0.0, Vec::new());
    for k in 0..warmup + steps {
        driver.step(&mut c, &mut world, 0.0);
        if k >= warmup {
            sum += light_distance(&world);
        }
        if k % 10 == 0 {
            let l = world.light_positions()[0];
            path.push([world.pose.x, world.pose.y, l.x, l.y]);
        }
    }
    (sum / steps.max(1) as f64, path)
}

/// Fig 15's two tests of one trained controller, as `reproduce` runs them.
#[derive(Debug, Clone)]
pub struct Tests {
    /// The static light from [`STARTS`] random starts.
    pub reach: Reach,
    /// Mean distance to the moving light, m.
    pub follow: f64,
    /// Robot and light positions of the follow run (see [`follow`]).
    pub path: Vec<[f64; 4]>,
}

/// Run Fig 15's tests of `ctl` for trial `seed`: the static-light starts from
/// seed `seed * 100`, the moving light from seed `seed + 7`.
pub fn tests(
    ctl: &Controller,
    body: &Body,
    still: &Scenario,
    moving: &Scenario,
    seed: u64,
) -> Tests {
    let reach = reach(ctl, body, still, STARTS, BUDGET, REACH, seed * 100);
    let (follow, path) = follow(ctl, body, moving, FOLLOW.0, FOLLOW.1, seed + 7);
    Tests {
        reach,
        follow,
        path,
    }
}
