//! Where the controller runs: embedded in this process (the default), or
//! remotely in an operant-zenoh service (`--zenoh`), on its key space.

use crate::LinkError;
use operant_core::{Controller, Phase, SensorFrame, Snapshot, Trainer, TrainingConfig};

/// What the loop needs back from a controller step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Command {
    /// Left wheel, m/s.
    pub left: f64,
    /// Right wheel, m/s.
    pub right: f64,
    /// The map's angular velocity (eq 10), rad/s.
    pub omega: f64,
    /// The collision UCS fired (its onset).
    pub collision_ucs: Option<bool>,
}

/// Section 5's protocol as the loop asks for it.
#[derive(Debug, Clone, PartialEq)]
pub struct TrainSpec {
    /// The protocol's settings.
    pub config: TrainingConfig,
    /// The loop's control period, s.
    pub period: f64,
}

/// One cycle of the protocol.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Trained {
    /// What to drive.
    pub cmd: Command,
    /// The phase the cycle ran in.
    pub phase: Phase,
    /// This frame was a training collision.
    pub training_collision: bool,
    /// This frame was a contact during the get-free manoeuvre.
    pub manoeuvre_contact: bool,
}

/// The controller.
pub enum Brain {
    /// In this process.
    Embedded(Box<Controller>),
    /// In an operant-zenoh service.
    #[cfg(feature = "zenoh")]
    Remote(Box<crate::remote::Remote>),
}

impl Brain {
    /// Angular-map nodes (explore cycles through them).
    pub fn nodes(&self) -> usize {
        match self {
            Brain::Embedded(c) => c.params().nodes,
            #[cfg(feature = "zenoh")]
            Brain::Remote(r) => r.nodes,
        }
    }

    /// One controller cycle on the frame's own target (explore goes through
    /// `train`).
    pub fn step(&mut self, frame: &SensorFrame) -> Result<Command, LinkError> {
        match self {
            Brain::Embedded(c) => {
                let cmd = c
                    .step(frame)
                    .map_err(|e| LinkError::Config(format!("controller: {e}")))?;
                Ok(Command {
                    left: cmd.wheel_left,
                    right: cmd.wheel_right,
                    omega: cmd.omega,
                    collision_ucs: Some(c.diagnostics().collision_ucs),
                })
            }
            #[cfg(feature = "zenoh")]
            Brain::Remote(r) => r.step(frame),
        }
    }

    /// One cycle of section 5's training protocol: embedded, `trainer` (made
    /// from `spec` on the first cycle) steps the controller; remote, the
    /// service runs it (the first frame asks for it).
    pub fn train(
        &mut self,
        frame: &SensorFrame,
        spec: &TrainSpec,
        trainer: &mut Option<Trainer>,
    ) -> Result<Trained, LinkError> {
        match self {
            Brain::Embedded(c) => {
                if trainer.is_none() {
                    *trainer = Some(
                        Trainer::new(spec.config.clone(), c, spec.period)
                            .map_err(|e| LinkError::Config(e.to_string()))?,
                    );
                }
                let t = trainer
                    .as_mut()
                    .ok_or(LinkError::Config("no trainer".into()))?;
                let s = t
                    .step(c, frame)
                    .map_err(|e| LinkError::Config(format!("controller: {e}")))?;
                Ok(Trained {
                    cmd: Command {
                        left: s.cmd.wheel_left,
                        right: s.cmd.wheel_right,
                        omega: s.cmd.omega,
                        collision_ucs: Some(s.training_collision),
                    },
                    phase: s.phase,
                    training_collision: s.training_collision,
                    manoeuvre_contact: s.manoeuvre_contact,
                })
            }
            #[cfg(feature = "zenoh")]
            Brain::Remote(r) => r.train(frame, spec),
        }
    }

    /// Learning on or off.
    pub fn set_learning(&mut self, on: bool) -> Result<(), LinkError> {
        match self {
            Brain::Embedded(c) => {
                c.set_learning(on);
                Ok(())
            }
            #[cfg(feature = "zenoh")]
            Brain::Remote(r) => r.set_learning(on),
        }
    }

    /// The learned state to save (embedded only: a remote service keeps its own).
    pub fn snapshot(&self) -> Option<Snapshot> {
        match self {
            Brain::Embedded(c) => Some(c.snapshot()),
            #[cfg(feature = "zenoh")]
            Brain::Remote(_) => None,
        }
    }
}
