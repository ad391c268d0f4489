//! Section 5's training protocol, written once for every door: "we turn on
//! each node in the angular map for a brief time until a collision is
//! registered, then switch to a new angular map node and repeat the process".
//!
//! A pure, seeded state machine over control cycles. Each cycle the door
//! hands [`Trainer::step`] the frame it read; the trainer steps the
//! controller with the node turned on (so eq 7 credits that node with the
//! collision frame itself), or runs a cycle of the get-free manoeuvre (the
//! controller not stepped), and returns the wheel speeds to drive. The
//! manoeuvre is guided by the sensors: back off until the contact has
//! cleared plus a margin (bounded in time), stopping at once when backing
//! meets something (a new contact, or a rear-facing CS, where the robot has
//! one, reading nearer than when backing began), then turn in place to a
//! fresh heading. Contacts during the manoeuvre are counted apart and
//! are never training collisions.

use crate::{Controller, Error, MotorCommand, SensorFrame};
use serde::{Deserialize, Serialize};

/// How the trainer goes from node to node.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[cfg_attr(feature = "schemars", derive(schemars::JsonSchema))]
#[serde(rename_all = "snake_case")]
pub enum Order {
    /// Back and forth across the map (0, 1, ..., N-1, N-2, ..., 1, 0, 1, ...),
    /// and a turn in place to a fresh heading after a node's time: no node
    /// always follows one turning the other way, so the mean weights take no
    /// left-right lean from the order (Figs 11 and 12).
    Brief,
    /// Round the map one way (0, 1, ..., N-1, 0, ...), each node starting
    /// where the last one left the robot.
    Explore,
}

/// How the robot gets free after a training collision.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[cfg_attr(feature = "schemars", derive(schemars::JsonSchema))]
#[serde(rename_all = "snake_case")]
pub enum Manoeuvre {
    /// Back off until the contact clears plus `back_margin`, stop backing at
    /// once on a new contact or a CS reading nearer, then turn in place.
    Sensed,
    /// Back off for `back_time` whatever the sensors say, then turn in place
    /// (the protocol before the sensed manoeuvre; kept to measure against).
    Blind,
}

/// The protocol's settings. Times are seconds of robot time, turned into
/// cycles with the control period the door runs at.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "schemars", derive(schemars::JsonSchema))]
#[serde(default, deny_unknown_fields)]
pub struct TrainingConfig {
    /// The order of nodes.
    pub order: Order,
    /// The turned-on node is executed (its eq 10 angular velocity at cruise
    /// speed) rather than only desired (its target angle, the map steering).
    pub executed: bool,
    /// How long one node stays on without a collision, s: "a brief time".
    /// Unit: s.
    pub node_time: f64,
    /// The get-free manoeuvre.
    pub manoeuvre: Manoeuvre,
    /// Sensed: time backing on after the contact has cleared, s.
    /// Unit: s.
    pub back_margin: f64,
    /// Sensed: the longest backing, s.
    /// Unit: s.
    pub back_max: f64,
    /// Blind: time backing, s.
    /// Unit: s.
    pub back_time: f64,
    /// Wheel speed turning in place, in cruise speeds (at most the wheels'
    /// `max_speed`).
    /// Dimensionless (cruise speeds).
    pub turn_speed: f64,
    /// Sensed: the proximity CSs that face backwards (indices into the
    /// frame's `proximity`), if the robot has any. The network never needs
    /// them; only the manoeuvre does, to stop backing into something.
    /// Dimensionless (indices).
    pub rear: Vec<usize>,
    /// Sensed: a rear CS whose input (eq 1's I, 0 to 1) rises by more than
    /// this above its value when backing began stops the backing.
    /// Dimensionless.
    pub near_rise: f64,
    /// Training collisions after which training is over and the controller
    /// drives on its own (the "evaluation" phase); 0: train on.
    /// Dimensionless (a count).
    pub collisions: u64,
    /// Once training is over (`Phase::Done`, or a trainer made by
    /// [`Trainer::driving`]), a contact (a stall or a touch) runs the get-free
    /// manoeuvre and hands back to the controller: getting unstuck is a
    /// behaviour, not only a training step. Off: the controller alone drives.
    pub unstuck: bool,
    /// Seed of the fresh headings.
    /// Dimensionless (any integer).
    pub seed: u64,
}

impl Default for TrainingConfig {
    fn default() -> Self {
        Self {
            order: Order::Brief,
            executed: true,
            node_time: 1.0,
            manoeuvre: Manoeuvre::Sensed,
            back_margin: 1.4,
            back_max: 3.0,
            back_time: 1.4,
            turn_speed: 1.0,
            rear: Vec::new(),
            near_rise: 0.15,
            collisions: 0,
            unstuck: true,
            seed: 1,
        }
    }
}

impl TrainingConfig {
    /// The links' and the FMUs' explore protocol: each node executed in turn,
    /// one way round the map.
    pub fn explore(node_time: f64) -> Self {
        Self {
            order: Order::Explore,
            executed: true,
            node_time,
            ..Self::default()
        }
    }
}

/// Where the protocol is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[cfg_attr(feature = "schemars", derive(schemars::JsonSchema))]
#[serde(rename_all = "snake_case")]
pub enum Phase {
    /// A node is turned on and the controller is stepped.
    Node,
    /// Getting free: backing off.
    Backing,
    /// Getting free, or a fresh heading after a node's time: turning in place.
    Turning,
    /// Training is over: the controller drives with the frame's own target.
    Done,
}

/// What one cycle did.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrainStep {
    /// What to drive: the controller's command in `Node` and `Done`, the
    /// manoeuvre's wheels (and their angular velocity) otherwise.
    pub cmd: MotorCommand,
    /// The phase this cycle ran in.
    pub phase: Phase,
    /// The node turned on (or last turned on).
    pub node: usize,
    /// The controller was stepped (it saw and learned from this frame).
    pub stepped: bool,
    /// This frame was a training collision: the UCS fired with the node on.
    pub training_collision: bool,
    /// The frame carried a contact during the manoeuvre (not a training collision).
    pub manoeuvre_contact: bool,
}

/// Counts since training began.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "schemars", derive(schemars::JsonSchema))]
pub struct TrainCounts {
    /// Cycles run.
    pub cycles: u64,
    /// Training collisions (UCS onsets with a node on).
    pub training_collisions: u64,
    /// Cycles of the get-free manoeuvre and of fresh-heading turns.
    pub manoeuvre_cycles: u64,
    /// Of those, cycles in contact.
    pub manoeuvre_contacts: u64,
}

/// The protocol's state for one robot.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Trainer {
    config: TrainingConfig,
    period: f64,
    nodes: usize,
    speed: f64,
    /// Wheel speed turning in place, m/s.
    turn: f64,
    /// Rad/s turning in place at +-turn.
    spin: f64,
    base: f64,
    node_cycles: u64,
    phase: Phase,
    node: usize,
    sweep: usize,
    on_node: u64,
    /// Cycles left in the phase (Blind backing, turning), or run so far (Sensed backing).
    count: u64,
    cleared: u64,
    contact_cleared: bool,
    turn_sign: f64,
    /// Manoeuvres in a row that left the robot in contact: each tries the
    /// next of `ESCAPES` (a box against a wall may not turn in place).
    failures: u32,
    /// Training is over: the manoeuvre hands back to the controller (`Done`).
    finished: bool,
    /// The last controller cycle after training was free of contact: the
    /// next contact is a fresh one.
    fresh: bool,
    rng: u64,
    reference: Vec<f64>,
    last: MotorCommand,
    counts: TrainCounts,
}

/// The get-free motions, in cruise speeds (left, right), tried in turn while
/// manoeuvres keep ending in contact: straight back first (section 5's
/// robot), then forward, then the four arcs. A disc always gets free with
/// the first; a polygon wedged between a wall behind and a box beside needs
/// another, and the robot finds it by its contact sense alone.
pub const ESCAPES: [(f64, f64); 6] = [
    (-1.0, -1.0),
    (1.0, 1.0),
    (-1.0, -0.3),
    (-0.3, -1.0),
    (1.0, 0.3),
    (0.3, 1.0),
];

/// Eq 1's I of proximity CS `k` (0 where a restored state names a CS the
/// layout does not have).
fn input(layout: &[crate::Polarity], frame: &SensorFrame, k: usize) -> f64 {
    match (layout.get(k), frame.proximity.get(k)) {
        (Some(p), Some(&x)) => p.input(x),
        _ => 0.0,
    }
}

/// Cycles for `t` seconds at `period`, at least `min` (a whole number of
/// periods stays that number, whatever the rounding of `t`).
fn cycles(t: f64, period: f64, min: u64) -> u64 {
    ((t / period - 1e-9).ceil() as u64).max(min)
}

impl Trainer {
    /// A trainer for `ctl` (its map and wheels), run every `period` seconds.
    /// Refuses what the protocol cannot use: a layout with no proximity CS
    /// (nothing to get free by), a robot with no cruise speed (it cannot
    /// back off or turn), or settings that are not positive and finite.
    pub fn new(config: TrainingConfig, ctl: &Controller, period: f64) -> Result<Self, Error> {
        let pos = |name, v: f64| {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(Error::Training(format!(
                    "{name} = {v}: must be a positive, finite number of seconds"
                )))
            }
        };
        pos("period", period)?;
        pos("node_time", config.node_time)?;
        pos("back_max", config.back_max)?;
        pos("back_time", config.back_time)?;
        if !(config.back_margin.is_finite() && config.back_margin >= 0.0) {
            return Err(Error::Training(format!(
                "back_margin = {}: must be zero or more seconds",
                config.back_margin
            )));
        }
        if !(config.turn_speed.is_finite() && config.turn_speed > 0.0) {
            return Err(Error::Training(format!(
                "turn_speed = {}: must be a positive number of cruise speeds",
                config.turn_speed
            )));
        }
        if !(config.near_rise.is_finite() && config.near_rise > 0.0) {
            return Err(Error::Training(format!(
                "near_rise = {}: must be a positive input level (0 to 1)",
                config.near_rise
            )));
        }
        let np = ctl.layout().proximity.len();
        if np == 0 {
            return Err(Error::Training(
                "the layout has no proximity CS: the protocol learns avoidance from collisions \
                 and gets free by the proximity CSs"
                    .into(),
            ));
        }
        if let Some(&k) = config.rear.iter().find(|&&k| k >= np) {
            return Err(Error::Training(format!(
                "rear CS {k}: the layout has {np} proximity CSs (0 to {})",
                np - 1
            )));
        }
        let w = ctl.wheels();
        let speed = w.cruise_speed.abs().min(w.max_speed);
        if speed <= 0.0 {
            return Err(Error::Training(
                "the wheels' cruise_speed is 0: the robot cannot explore, back off or turn".into(),
            ));
        }
        let nodes = ctl.params().nodes;
        let turn = (speed * config.turn_speed).min(w.max_speed);
        let rear = config.rear.len();
        Ok(Self {
            node_cycles: cycles(config.node_time, period, 1),
            rng: config.seed ^ 0x9E37_79B9_7F4A_7C15,
            config,
            period,
            nodes,
            speed,
            turn,
            spin: 2.0 * turn / w.base,
            base: w.base,
            phase: Phase::Node,
            node: 0,
            sweep: 0,
            on_node: 0,
            count: 0,
            cleared: 0,
            contact_cleared: false,
            turn_sign: 1.0,
            failures: 0,
            finished: false,
            fresh: true,
            reference: vec![0.0; rear],
            last: MotorCommand::default(),
            counts: TrainCounts::default(),
        })
    }

    /// A trainer whose training is already over: the controller drives on
    /// the frame's own target (`wander`, `goal`), and with `unstuck` a
    /// contact runs the get-free manoeuvre first.
    pub fn driving(config: TrainingConfig, ctl: &Controller, period: f64) -> Result<Self, Error> {
        let mut t = Self::new(config, ctl, period)?;
        t.phase = Phase::Done;
        t.finished = true;
        Ok(t)
    }

    /// The settings.
    pub fn config(&self) -> &TrainingConfig {
        &self.config
    }

    /// The control period, s.
    pub fn period(&self) -> f64 {
        self.period
    }

    /// Where the protocol is.
    pub fn phase(&self) -> Phase {
        self.phase
    }

    /// The node turned on now (or last).
    pub fn node(&self) -> usize {
        self.node
    }

    /// Counts so far.
    pub fn counts(&self) -> TrainCounts {
        self.counts
    }

    fn uniform(&mut self) -> f64 {
        // splitmix64: deterministic, seeded by the config.
        self.rng = self.rng.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.rng;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    }

    fn next_node(&mut self) {
        self.on_node = 0;
        // At least one node, even in a state restored from hostile bytes.
        let n = self.nodes.max(1);
        if self.config.order == Order::Explore {
            self.node = (self.node + 1) % n;
            return;
        }
        let period = (2 * n).saturating_sub(2).max(1);
        self.sweep = (self.sweep + 1) % period;
        self.node = if self.sweep < n {
            self.sweep
        } else {
            period - self.sweep
        };
    }

    /// Start a turn in place to a fresh heading: 90 to 180 degrees either
    /// way (the headings of a counter-clockwise turn of 90 to 270 degrees).
    fn start_turn(&mut self) {
        let angle = (0.5 + 0.5 * self.uniform()) * std::f64::consts::PI;
        self.turn_sign = if self.uniform() < 0.5 { 1.0 } else { -1.0 };
        self.count = cycles(angle / self.spin, self.period, 1);
        self.phase = Phase::Turning;
    }

    fn start_backing(&mut self, ctl: &Controller, frame: &SensorFrame) {
        self.phase = Phase::Backing;
        self.cleared = 0;
        self.contact_cleared = false;
        self.count = match self.config.manoeuvre {
            Manoeuvre::Sensed => 0,
            Manoeuvre::Blind => cycles(self.config.back_time, self.period, 1),
        };
        let layout = &ctl.layout().proximity;
        for (r, &k) in self.reference.iter_mut().zip(&self.config.rear) {
            *r = input(layout, frame, k);
        }
    }

    /// A rear CS reads nearer than when backing began: something behind.
    fn nearer(&self, ctl: &Controller, frame: &SensorFrame) -> bool {
        let layout = &ctl.layout().proximity;
        self.reference
            .iter()
            .zip(&self.config.rear)
            .any(|(&r, &k)| input(layout, frame, k) - r > self.config.near_rise)
    }

    /// One backing cycle; false when backing is over.
    fn back(&mut self, ctl: &Controller, frame: &SensorFrame) -> bool {
        match self.config.manoeuvre {
            Manoeuvre::Blind => {
                self.count = self.count.saturating_sub(1);
                self.count > 0
            }
            Manoeuvre::Sensed => {
                self.count += 1;
                let margin = cycles(self.config.back_margin, self.period, 1);
                if frame.collision {
                    // Contact after it had cleared: backing hit something;
                    // contact that backing has not cleared in the margin:
                    // backing is stalled.
                    if self.contact_cleared || self.count >= margin {
                        return false;
                    }
                } else {
                    self.contact_cleared = true;
                    self.cleared += 1;
                }
                let max = cycles(self.config.back_max, self.period, 1);
                !(self.nearer(ctl, frame) || self.count >= max || self.cleared >= margin)
            }
        }
    }

    /// A cycle after training: drive `cmd`, or on a contact (with `unstuck`)
    /// start the get-free manoeuvre.
    fn done_cycle(
        &mut self,
        ctl: &Controller,
        frame: &SensorFrame,
        cmd: MotorCommand,
        mut out: TrainStep,
    ) -> TrainStep {
        self.last = cmd;
        out.cmd = cmd;
        if !frame.collision {
            self.fresh = true;
            self.failures = 0;
        } else if self.config.unstuck {
            // A stall or a touch: get free, then the controller again. A
            // contact the last manoeuvre left behind tries the next escape.
            self.note_contact(self.fresh);
            self.fresh = false;
            out.manoeuvre_contact = true;
            self.counts.manoeuvre_contacts += 1;
            self.start_backing(ctl, frame);
            out.cmd = self.backing_motion();
        }
        out
    }

    /// One cycle after training with the command of another controller (a
    /// hand-wired baseline driven like the network): `cmd` while free, the
    /// get-free manoeuvre on contact with `unstuck`. Before training is over
    /// (a trainer not made by [`Trainer::driving`]) it trains `ctl` as `step`.
    pub fn drive(
        &mut self,
        ctl: &mut Controller,
        frame: &SensorFrame,
        cmd: MotorCommand,
    ) -> Result<TrainStep, Error> {
        if self.phase != Phase::Done {
            return self.step(ctl, frame);
        }
        self.counts.cycles += 1;
        let out = TrainStep {
            cmd,
            phase: Phase::Done,
            node: self.node,
            stepped: false,
            training_collision: false,
            manoeuvre_contact: false,
        };
        Ok(self.done_cycle(ctl, frame, cmd, out))
    }

    /// A contact that starts a manoeuvre: a fresh one (a UCS onset) starts
    /// the escapes over; one the last manoeuvre left behind tries the next.
    fn note_contact(&mut self, onset: bool) {
        self.failures = if onset {
            0
        } else {
            self.failures.saturating_add(1)
        };
    }

    /// This manoeuvre's backing motion at cruise speed: the escape its
    /// failures in a row have reached.
    fn backing_motion(&mut self) -> MotorCommand {
        let (l, r) = ESCAPES[self.failures as usize % ESCAPES.len()];
        let v = self.speed;
        self.motion(v * l, v * r)
    }

    fn motion(&mut self, left: f64, right: f64) -> MotorCommand {
        let omega = (right - left) / self.base;
        MotorCommand {
            omega,
            wheel_left: left,
            wheel_right: right,
            ..self.last
        }
    }

    /// One cycle on the frame just read: the command to drive.
    pub fn step(&mut self, ctl: &mut Controller, frame: &SensorFrame) -> Result<TrainStep, Error> {
        if frame.proximity.len() != ctl.layout().proximity.len() {
            return Err(Error::Length {
                field: "proximity",
                expected: ctl.layout().proximity.len(),
                got: frame.proximity.len(),
            });
        }
        self.counts.cycles += 1;
        let node = self.node;
        let mut out = TrainStep {
            cmd: self.last,
            phase: self.phase,
            node,
            stepped: false,
            training_collision: false,
            manoeuvre_contact: false,
        };
        match self.phase {
            Phase::Done => {
                let cmd = ctl.step(frame)?;
                out.stepped = true;
                return Ok(self.done_cycle(ctl, frame, cmd, out));
            }
            Phase::Node => {
                let cmd = if self.config.executed {
                    ctl.step_node(frame, node)?
                } else {
                    ctl.step_toward_node(frame, node)?
                };
                out.stepped = true;
                self.last = cmd;
                out.cmd = cmd;
                if frame.collision {
                    // The UCS onset is a training collision; a contact the
                    // controller did not take as one (still touching after a
                    // manoeuvre) is the manoeuvre's and starts another.
                    out.training_collision = ctl.diagnostics().collision_ucs;
                    out.manoeuvre_contact = !out.training_collision;
                    self.note_contact(out.training_collision);
                    self.counts.training_collisions += u64::from(out.training_collision);
                    self.counts.manoeuvre_contacts += u64::from(out.manoeuvre_contact);
                    self.next_node();
                    let done = self.config.collisions > 0
                        && self.counts.training_collisions >= self.config.collisions;
                    if done {
                        self.phase = Phase::Done;
                        self.finished = true;
                        out.cmd = self.motion(0.0, 0.0);
                    } else {
                        self.start_backing(ctl, frame);
                        out.cmd = self.backing_motion();
                    }
                    return Ok(out);
                }
                self.failures = 0;
                self.on_node += 1;
                if self.on_node >= self.node_cycles {
                    self.next_node();
                    if self.config.order == Order::Brief {
                        self.start_turn();
                    }
                }
                return Ok(out);
            }
            Phase::Backing | Phase::Turning => {}
        }
        // The manoeuvre: the controller only notes the contact state, so that
        // its next UCS is an onset after the manoeuvre, not during it.
        ctl.observe_contact(frame.collision);
        self.counts.manoeuvre_cycles += 1;
        out.manoeuvre_contact = frame.collision;
        self.counts.manoeuvre_contacts += u64::from(frame.collision);
        if self.phase == Phase::Backing {
            if self.back(ctl, frame) {
                out.cmd = self.backing_motion();
                return Ok(out);
            }
            self.start_turn();
        }
        // Turning.
        let s = self.turn_sign * self.turn;
        out.cmd = self.motion(-s, s);
        out.phase = Phase::Turning;
        self.count = self.count.saturating_sub(1);
        if self.count == 0 {
            self.phase = if self.finished {
                Phase::Done
            } else {
                Phase::Node
            };
        }
        Ok(out)
    }
}
