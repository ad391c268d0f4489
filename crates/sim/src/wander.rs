//! Fig 13's measure: a robot wandering for 500 steps as a user runs it (core's
//! `Trainer::driving`: the controller drives, and a stall or a touch runs the
//! get-free manoeuvre), scored by collision steps AND ground covered, beside a
//! hand-wired Braitenberg avoider with the same manoeuvre from the same starts.
//! Turning in place covers one or two cells, so it cannot pass.

use crate::learning_curve::{Eval, Tally};
use crate::training::Wanderer;
use crate::{Body, Scenario, World, braitenberg};
use operant_core::{Controller, MotorCommand, SensorFrame};

/// Who drives: the learned network, or the hand-wired avoider.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Pilot {
    /// The controller's own commands (learning off).
    Network,
    /// `braitenberg::wheels` on the same sensors.
    Braitenberg,
}

/// Collision steps and cells of one body diameter visited in `steps` steps
/// of wandering from the start `seed` gives, with the get-free manoeuvre
/// when `unstuck`.
pub fn evaluate(
    ctl: &Controller,
    pilot: Pilot,
    body: &Body,
    scenario: &Scenario,
    steps: usize,
    seed: u64,
    unstuck: bool,
) -> Eval {
    run(ctl, pilot, body, scenario, steps, seed, unstuck).0
}

/// `evaluate` and the path driven.
pub fn run(
    ctl: &Controller,
    pilot: Pilot,
    body: &Body,
    scenario: &Scenario,
    steps: usize,
    seed: u64,
    unstuck: bool,
) -> (Eval, Vec<[f64; 2]>) {
    let mut c = ctl.clone();
    c.set_learning(false);
    let mut world = World::new(body.clone(), scenario, seed);
    let mut wanderer = Wanderer::new(&c, body, unstuck, seed);
    let (layout, _) = body.layout();
    let headings = body.used_headings();
    let mut p = Vec::with_capacity(headings.len());
    let mut braitenberg = |frame: &SensorFrame| {
        braitenberg::normalised(frame, &layout, &mut p);
        let (l, r) = braitenberg::wheels(&p, &headings, body.cruise_speed);
        MotorCommand {
            wheel_left: l,
            wheel_right: r,
            ..MotorCommand::default()
        }
    };
    let mut tally = Tally::new(body, steps);
    let mut path = Vec::with_capacity(steps + 1);
    path.push([world.pose.x, world.pose.y]);
    for _ in 0..steps {
        let hand: Option<&mut dyn FnMut(&SensorFrame) -> MotorCommand> = match pilot {
            Pilot::Network => None,
            Pilot::Braitenberg => Some(&mut braitenberg),
        };
        let collided = wanderer.step(&mut c, &mut world, 0.0, hand);
        path.push([world.pose.x, world.pose.y]);
        tally.step(&world, collided);
    }
    (tally.eval(), path)
}
