//! Section 5's training protocol in the simulator: core's [`Trainer`] (the
//! one implementation every door runs) driving a `World` through its
//! physics, one control period per step, the get-free manoeuvre included.

use crate::{Body, Scenario, World};
use operant_core::{Controller, MotorCommand, Params, Phase, SensorFrame, Trainer, TrainingConfig};

pub use operant_core::training::{Manoeuvre, Order};

/// Steps to cross the arena's diagonal at cruise speed: the time per node of
/// the explore order, so that an outer node circling in free space still
/// hands over.
pub fn diagonal_steps(body: &Body, scenario: &Scenario) -> usize {
    (scenario.width.hypot(scenario.height) / (body.cruise_speed * body.dt)).ceil() as usize
}

/// How long one node stays on without a collision, in robot seconds: "a brief
/// time" (section 5). Circling on one node for long, a robot meets obstacles
/// with the outer side of its turn and learns Fig 12's pattern reversed
/// (measured on the Pioneer with the diagonal crossing: summed Fig 12
/// contrast positive in 6 of 60 trials; with 1 s, 60 of 60; docs/findings.md).
pub const NODE_TIME_S: f64 = 1.0;

/// `NODE_TIME_S` in control periods of `body`.
pub fn node_time_limit(body: &Body) -> usize {
    ((NODE_TIME_S / body.dt).ceil() as usize).max(1)
}

/// The protocol for `body`: `order`, `steps` control periods per node, the
/// node `executed` or only desired, `manoeuvre`, the body's rear-facing
/// proximity CSs (more than 90 degrees off its heading), the blind
/// manoeuvre's backing time of one body diameter at cruise speed, and turns
/// in place at twice the cruise speed (`SIM_TURN_SPEED`).
pub fn config(
    body: &Body,
    order: Order,
    steps: usize,
    executed: bool,
    manoeuvre: Manoeuvre,
    seed: u64,
) -> TrainingConfig {
    TrainingConfig {
        order,
        executed,
        node_time: steps.max(1) as f64 * body.dt,
        manoeuvre,
        back_time: body.diameter() / body.cruise_speed.abs().max(1e-3),
        rear: rear_css(body),
        turn_speed: SIM_TURN_SPEED,
        seed,
        ..TrainingConfig::default()
    }
}

/// Section 5's protocol as every door runs it: the brief order, each node
/// executed for `NODE_TIME_S` or until a collision, the sensed get-free
/// manoeuvre. The links, the controller FMUs' `train` and zenoh's sim-robot
/// use it; measured against the explore order (each node on until the arena's
/// diagonal is crossed, one way round the map) with the default Params over
/// 20 trials, it alone gives Fig 12's pattern on the polygon Pioneer and a
/// robot that wanders (docs/findings.md, "Earlier sweeps of the defaults").
pub fn protocol(body: &Body, seed: u64) -> TrainingConfig {
    config(
        body,
        Order::Brief,
        node_time_limit(body),
        true,
        Manoeuvre::Sensed,
        seed,
    )
}

/// A fresh controller, world and explorer for the light experiments
/// (approach, multi-drive): the explore order with a quarter of the
/// diagonal crossing per node, so a light comes into view during a node.
pub fn light_training(
    params: &Params,
    body: &Body,
    scenario: &Scenario,
    seed: u64,
) -> (Controller, World, Explorer) {
    let (layout, wheels) = body.layout();
    let ctl = Controller::new(params.clone(), layout, wheels).expect("valid params");
    let world = World::new(body.clone(), scenario, seed);
    let steps = diagonal_steps(body, scenario) / 4;
    let tc = config(body, Order::Explore, steps, true, Manoeuvre::Sensed, seed);
    let explorer = Explorer::new(&ctl, body, tc).expect("the bodies' layouts train");
    (ctl, world, explorer)
}

/// The simulator's turn in place, in cruise speeds (core's default is 1).
/// Turns are most of a trained robot's training cycles in the brief order
/// (one after every 1 s node); at 2 they take half as long, and learning is
/// the same: over 40 Khepera trials (seeds 1-40) 38 at most 10 collision
/// steps per 500 at 50 training collisions (36 at 1) and 40 at most 25 at 80
/// (40), Pioneer 10 of 10 and 10 of 10 (10, 7); `reproduce` 12 s, not 18.
pub const SIM_TURN_SPEED: f64 = 2.0;

/// The used proximity CSs facing more than 90 degrees off the heading.
pub fn rear_css(body: &Body) -> Vec<usize> {
    body.used_proximity
        .iter()
        .enumerate()
        .filter(|&(_, &i)| body.proximity[i].heading_deg.abs() > 90.0)
        .map(|(k, _)| k)
        .collect()
}

/// What one protocol step did.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Outcome {
    /// A training collision: the UCS of eq 2 fired with a node on.
    pub collision_event: bool,
    /// The frame carried a collision (onset or still in contact).
    pub in_collision: bool,
    /// The frame was a contact during the get-free manoeuvre.
    pub manoeuvre_contact: bool,
    /// The light reward UCS fired.
    pub reward: bool,
    /// The phase the step ran in.
    pub phase: Phase,
    /// What was driven.
    pub cmd: MotorCommand,
}

/// The trainer and the robot's senses between steps.
#[derive(Debug, Clone)]
pub struct Explorer {
    /// The protocol's state.
    pub trainer: Trainer,
    driver: Driver,
}

impl Explorer {
    /// Train `ctl` in a world of `body` with `config`, one step per control period.
    pub fn new(
        ctl: &Controller,
        body: &Body,
        config: TrainingConfig,
    ) -> Result<Self, operant_core::Error> {
        Ok(Self {
            trainer: Trainer::new(config, ctl, body.dt)?,
            driver: Driver::default(),
        })
    }

    /// The node turned on now.
    pub fn node(&self) -> usize {
        self.trainer.node()
    }

    /// One step: sense, let the trainer step the controller or run the
    /// manoeuvre, and drive the result for one period.
    pub fn step(&mut self, ctl: &mut Controller, world: &mut World) -> Outcome {
        self.driver.sense(world);
        let s = self
            .trainer
            .step(ctl, &self.driver.frame)
            .expect("simulated frames fit the layout");
        let reward = s.stepped && ctl.diagnostics().reward;
        let in_collision = self.driver.frame.collision;
        self.driver
            .drive(world, (s.cmd.wheel_left, s.cmd.wheel_right));
        Outcome {
            collision_event: s.training_collision,
            in_collision,
            manoeuvre_contact: s.manoeuvre_contact,
            reward,
            phase: s.phase,
            cmd: s.cmd,
        }
    }
}

/// Drive with the controller's own commands (no training protocol), or with
/// commands from elsewhere (`sense` then `drive`).
#[derive(Debug, Clone, Default)]
pub struct Driver {
    collided: bool,
    frame: SensorFrame,
}

impl Driver {
    /// One step toward `target_angle` (0: wander). Returns the command and
    /// whether the robot is in collision after the move.
    pub fn step(
        &mut self,
        ctl: &mut Controller,
        world: &mut World,
        target_angle: f64,
    ) -> (MotorCommand, bool) {
        self.sense(world);
        self.frame.target_angle = target_angle;
        let cmd = ctl.step(&self.frame).expect("simulated frames are valid");
        (cmd, self.drive(world, (cmd.wheel_left, cmd.wheel_right)))
    }

    /// The step's frame: the sensors, and a collision if the last drive hit
    /// something or a range sensor is at its minimum (section 3's UCS).
    pub fn sense(&mut self, world: &mut World) -> &mut SensorFrame {
        world.sense(&mut self.frame);
        self.frame.collision = self.collided || world.at_minimum_range(&self.frame);
        &mut self.frame
    }

    /// Drive `wheels` (left, right) for one period; whether the robot is in
    /// collision after the move.
    pub fn drive(&mut self, world: &mut World, wheels: (f64, f64)) -> bool {
        self.collided = world.drive(wheels.0, wheels.1);
        self.collided
    }
}

/// A robot driven as every door drives it after training (`wander`, `goal`):
/// the controller on the frame's own target, and on a stall or a touch the
/// training protocol's get-free manoeuvre (core's `Trainer::driving`).
#[derive(Debug, Clone)]
pub struct Wanderer {
    /// The finished protocol, for its manoeuvre.
    pub trainer: Trainer,
    driver: Driver,
}

impl Wanderer {
    /// A wanderer for `ctl` in a world of `body`; `unstuck` false pushes on at
    /// a contact instead (Fig 11's evaluation). `seed` seeds the fresh headings.
    pub fn new(ctl: &Controller, body: &Body, unstuck: bool, seed: u64) -> Self {
        let mut tc = config(body, Order::Brief, 1, true, Manoeuvre::Sensed, seed);
        tc.unstuck = unstuck;
        Self {
            trainer: Trainer::driving(tc, ctl, body.dt).expect("the bodies' layouts train"),
            driver: Driver::default(),
        }
    }

    /// One period toward `target_angle` with `ctl`, or `pilot`'s command when
    /// given (a hand-wired controller on the same frame); whether the robot is
    /// in collision after the move.
    pub fn step(
        &mut self,
        ctl: &mut Controller,
        world: &mut World,
        target_angle: f64,
        pilot: Option<&mut dyn FnMut(&SensorFrame) -> MotorCommand>,
    ) -> bool {
        let frame = self.driver.sense(world);
        frame.target_angle = target_angle;
        let s = match pilot {
            None => self.trainer.step(ctl, frame),
            Some(p) => {
                let cmd = p(frame);
                self.trainer.drive(ctl, frame, cmd)
            }
        }
        .expect("simulated frames fit the layout");
        self.driver
            .drive(world, (s.cmd.wheel_left, s.cmd.wheel_right))
    }
}
