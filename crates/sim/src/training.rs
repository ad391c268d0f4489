//! The training protocol of section 5, shared by every experiment: each
//! angular-map node is turned on in turn until a collision event or a time
//! limit; after a collision the robot gets free (back off, turn in place).
//! Two orders (`Protocol`): `Brief`, the Fig 11 and 12 experiments', and
//! `Explore`, what the links' `explore` and the FMU and zenoh front doors do.

use crate::{Body, Scenario, World};
use operant_core::{Controller, MotorCommand, SensorFrame};
use serde::Serialize;

/// How the explorer goes from node to node.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Protocol {
    /// Back and forth across the map (0, 1, ..., N-1, N-2, ..., 1, 0, 1, ...),
    /// and a turn in place to a fresh heading after a node's time limit: no
    /// node always follows one turning the other way, so the mean weights
    /// take no left-right lean from the order.
    Brief,
    /// Round the map one way (0, 1, ..., N-1, 0, ...), each node starting
    /// where the last one left the robot.
    Explore,
}

/// Steps to cross the arena's diagonal at cruise speed: the default time limit
/// per node, so that an outer node circling in free space still hands over.
pub fn diagonal_steps(body: &Body, scenario: &Scenario) -> usize {
    (scenario.width.hypot(scenario.height) / (body.cruise_speed * body.dt)).ceil() as usize
}

/// How long one node stays on without a collision, in robot seconds: "a brief
/// time" (section 5). Circling on one node for long, a robot meets obstacles
/// with the outer side of its turn and learns Fig 12's pattern reversed
/// (measured on the Pioneer with the diagonal crossing: summed Fig 12
/// contrast positive in 6 of 60 trials; with 1 s, 60 of 60; README, "What
/// made Fig 12 appear").
pub const NODE_TIME_S: f64 = 1.0;

/// `NODE_TIME_S` in control periods of `body`.
pub fn node_time_limit(body: &Body) -> usize {
    ((NODE_TIME_S / body.dt).ceil() as usize).max(1)
}

/// What one protocol step did.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Outcome {
    /// A collision event: the UCS of eq 2 fired (its onset).
    pub collision_event: bool,
    /// The frame carried a collision (onset or still in contact).
    pub in_collision: bool,
    /// The light reward UCS fired.
    pub reward: bool,
    /// The controller's command.
    pub cmd: MotorCommand,
}

/// The node-by-node explorer.
#[derive(Debug, Clone)]
pub struct Explorer {
    /// The node turned on now.
    pub node: usize,
    /// Position in the back-and-forth sweep of the nodes.
    sweep: usize,
    on_node: usize,
    time_limit: usize,
    forced: bool,
    protocol: Protocol,
    collided: bool,
    frame: SensorFrame,
}

impl Explorer {
    /// Start at node 0. `forced`: the robot executes the turned-on node's
    /// angular velocity (eq 10); otherwise the node is only the desired one.
    pub fn new(time_limit: usize, forced: bool, protocol: Protocol) -> Self {
        Self {
            node: 0,
            sweep: 0,
            on_node: 0,
            time_limit: time_limit.max(1),
            forced,
            protocol,
            collided: false,
            frame: SensorFrame::default(),
        }
    }

    /// The next node in the protocol's order.
    fn next_node(&mut self, nodes: usize) {
        self.on_node = 0;
        if self.protocol == Protocol::Explore {
            self.node = (self.node + 1) % nodes;
            return;
        }
        let period = (2 * nodes).saturating_sub(2).max(1);
        self.sweep = (self.sweep + 1) % period;
        self.node = if self.sweep < nodes {
            self.sweep
        } else {
            period - self.sweep
        };
    }

    /// One step: sense, let the controller learn, then free the robot after a
    /// collision or drive the node for one period.
    pub fn step(&mut self, ctl: &mut Controller, world: &mut World) -> Outcome {
        let nodes = ctl.params().nodes;
        self.sense(world);
        let cmd = if self.forced {
            ctl.step_node(&self.frame, self.node)
        } else {
            self.frame.target_angle = ctl.target_angle_for_node(self.node);
            ctl.step(&self.frame)
        }
        .expect("simulated frames are valid");
        let d = *ctl.diagnostics();
        let in_collision = self.frame.collision;
        self.advance(world, nodes, (cmd.wheel_left, cmd.wheel_right));
        Outcome {
            collision_event: d.collision_ucs,
            in_collision,
            reward: d.reward,
            cmd,
        }
    }

    /// The step's frame: the sensors, and a collision if the last drive hit
    /// something or a range sensor is at its minimum.
    pub fn sense(&mut self, world: &mut World) -> &SensorFrame {
        sense(world, self.collided, &mut self.frame);
        &self.frame
    }

    /// The step's end, once the controller has answered the frame `sense`
    /// gave with `wheels` (left, right): after a collision free the robot and
    /// turn on the next node, otherwise drive one period and hand over once
    /// the node's time is up.
    pub fn advance(&mut self, world: &mut World, nodes: usize, wheels: (f64, f64)) {
        if self.frame.collision {
            world.free();
            self.collided = false;
            self.next_node(nodes);
        } else {
            self.collided = world.drive(wheels.0, wheels.1);
            self.on_node += 1;
            if self.on_node >= self.time_limit {
                if self.protocol == Protocol::Brief {
                    world.turn_random();
                }
                self.next_node(nodes);
            }
        }
    }
}

/// Drive with the controller's own commands (no training protocol).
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

    /// The step's frame (as `Explorer::sense`), for a controller elsewhere.
    pub fn sense(&mut self, world: &mut World) -> &SensorFrame {
        sense(world, self.collided, &mut self.frame);
        &self.frame
    }

    /// Drive `wheels` (left, right) for one period; whether the robot is in
    /// collision after the move.
    pub fn drive(&mut self, world: &mut World, wheels: (f64, f64)) -> bool {
        self.collided = world.drive(wheels.0, wheels.1);
        self.collided
    }
}

/// Read the sensors into `frame`, with a collision if the last drive hit
/// something (`collided`) or a range sensor is at its minimum (section 3's UCS).
fn sense(world: &mut World, collided: bool, frame: &mut SensorFrame) {
    world.sense(frame);
    frame.collision = collided || world.at_minimum_range(frame);
}
