//! The controller in an operant-zenoh service (spoken to through
//! operant-zenoh-wire's client): frames go out on
//! `<prefix>/<robot>/sense` (the first declares the layout), commands come
//! back on `<prefix>/<robot>/cmd`, matched by `seq`; learning is switched
//! through the `control` queryable.

use crate::LinkError;
use crate::brain::{Command, TrainSpec, Trained};
use operant_core::{SensorFrame, SensorLayout, Wheels};
use operant_zenoh_wire::messages::{Cmd, LayoutDecl, Sense, TrainRequest};
use operant_zenoh_wire::{Client, Options};

/// The longest wait for the command that answers the first frame.
const FIRST_EXCHANGE: std::time::Duration = std::time::Duration::from_secs(10);

/// A connection to the service for one robot.
pub struct Remote {
    client: Client,
    declare: Option<LayoutDecl>,
    /// Map nodes (from the Params the link was started with).
    pub nodes: usize,
    time: f64,
    /// Learning on or off, sent once the service knows the robot (after its first frame).
    learning: Option<bool>,
    /// Training collisions and manoeuvre contacts the service has counted
    /// (its protocol's), once it trains this robot.
    trained: Option<(u64, u64)>,
}

impl Remote {
    /// Connect as `robot` with this layout.
    pub fn open(
        o: &Options,
        robot: &str,
        layout: SensorLayout,
        wheels: Wheels,
        nodes: usize,
        timeout: std::time::Duration,
    ) -> Result<Self, LinkError> {
        let mut client = Client::open(o, robot).map_err(LinkError::Remote)?;
        client.timeout = timeout;
        Ok(Self {
            client,
            declare: Some(LayoutDecl::Full { layout, wheels }),
            nodes,
            time: 0.0,
            learning: None,
            trained: None,
        })
    }

    fn exchange(&mut self, mut sense: Sense) -> Result<Cmd, LinkError> {
        self.time += 1.0;
        sense.time = self.time;
        sense.layout = self.declare.take();
        // The first frame makes the service create the robot's controller
        // (and, secured, follows the TLS handshake): the robot has not moved
        // yet, so it may wait longer than a cycle's exchange.
        let cycle = self.client.timeout;
        if sense.layout.is_some() {
            self.client.timeout = cycle.max(FIRST_EXCHANGE);
        }
        let c = self.client.exchange(sense).map_err(LinkError::Remote);
        self.client.timeout = cycle;
        let c = c?;
        if let Some(on) = self.learning.take() {
            self.send_learning(on)?;
        }
        Ok(c)
    }

    pub(crate) fn step(&mut self, f: &SensorFrame) -> Result<Command, LinkError> {
        let c = self.exchange(Sense::from_frame(f))?;
        Ok(Command {
            left: c.command.wheel_left,
            right: c.command.wheel_right,
            omega: c.command.omega,
            collision_ucs: None,
        })
    }

    /// One cycle of the service's training protocol (the first asks for it).
    pub(crate) fn train(
        &mut self,
        f: &SensorFrame,
        spec: &TrainSpec,
    ) -> Result<Trained, LinkError> {
        let mut sense = Sense::from_frame(f);
        if self.trained.is_none() {
            // A fresh protocol for this run: the service may still hold one
            // from an earlier run with the same request (which would go on,
            // its counts with it). A robot it does not know yet has none.
            match self.client.control("train_off") {
                Err(e) if !e.contains("no robot") => return Err(LinkError::Remote(e)),
                _ => {}
            }
            sense.train = Some(TrainRequest {
                period: spec.period,
                config: spec.config.clone(),
            });
        }
        let c = self.exchange(sense)?;
        let t = c.training.ok_or_else(|| {
            LinkError::Remote(
                "the service answered a training frame without its training state".into(),
            )
        })?;
        let now = (t.training_collisions, t.manoeuvre_contacts);
        let before = self.trained.replace(now).unwrap_or((0, 0));
        let training_collision = now.0 > before.0;
        Ok(Trained {
            cmd: Command {
                left: c.command.wheel_left,
                right: c.command.wheel_right,
                omega: c.command.omega,
                collision_ucs: Some(training_collision),
            },
            phase: t.phase,
            training_collision,
            manoeuvre_contact: now.1 > before.1,
        })
    }

    /// The service creates a robot's controller with its first frame, so the
    /// switch waits for it (that one frame learns as the service's default).
    pub(crate) fn set_learning(&mut self, on: bool) -> Result<(), LinkError> {
        if self.declare.is_some() {
            self.learning = Some(on);
            return Ok(());
        }
        self.send_learning(on)
    }

    fn send_learning(&mut self, on: bool) -> Result<(), LinkError> {
        self.client
            .control(if on { "learn_on" } else { "learn_off" })
            .map(|_| ())
            .map_err(LinkError::Remote)
    }
}
