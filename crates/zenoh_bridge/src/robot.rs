//! A simulated robot on the far side of zenoh (`operant-zenoh sim-robot`),
//! through the wire crate's `Client`:
//! it publishes its frames, obeys the commands that answer them (matched by
//! `seq`), and can run section 5's training and a Fig 11 evaluation, so the
//! whole learning loop runs distributed.

use operant_core::TrainingConfig;
use operant_sim::training::Driver;
use operant_sim::{Body, Scenario, World};
pub use operant_zenoh_wire::Client;
use operant_zenoh_wire::messages::{Sense, TrainRequest};

/// A simulated robot that the service trains: it streams its frames (the
/// first asks for section 5's protocol) and drives the commands that answer
/// them, so the whole learning loop runs distributed.
pub struct SimRobot {
    /// The world.
    pub world: World,
    driver: Driver,
    request: TrainRequest,
}

impl SimRobot {
    /// A robot of `body` in `scenario`, start pose and noise from `seed`,
    /// trained with `config` at the body's control period.
    pub fn new(body: Body, scenario: &Scenario, seed: u64, config: TrainingConfig) -> Self {
        let request = TrainRequest {
            period: body.dt,
            config,
        };
        Self {
            world: World::new(body, scenario, seed),
            driver: Driver::default(),
            request,
        }
    }

    fn message(&mut self) -> Sense {
        let mut s = Sense::from_frame(self.driver.sense(&mut self.world));
        s.time = self.world.time;
        s
    }

    /// Train through the service until `events` training collisions (the
    /// first frame starts the protocol afresh), then end it (`train_off`);
    /// the steps it took.
    pub fn train(&mut self, c: &mut Client, events: u64) -> Result<usize, String> {
        let mut steps = 0usize;
        loop {
            let mut s = self.message();
            if steps == 0 {
                s.train = Some(self.request.clone());
            }
            let cmd = c.exchange(s)?;
            steps += 1;
            let t = cmd
                .training
                .ok_or("the service answered a training frame without its training state")?;
            self.driver.drive(
                &mut self.world,
                (cmd.command.wheel_left, cmd.command.wheel_right),
            );
            if t.training_collisions >= events {
                break;
            }
        }
        c.control("train_off")?;
        Ok(steps)
    }

    /// Drive on the service's commands for `steps` steps; collision steps.
    pub fn run(&mut self, c: &mut Client, steps: usize) -> Result<usize, String> {
        let mut hits = 0;
        for _ in 0..steps {
            let s = self.message();
            let cmd = c.exchange(s)?;
            hits += usize::from(self.driver.drive(
                &mut self.world,
                (cmd.command.wheel_left, cmd.command.wheel_right),
            ));
        }
        Ok(hits)
    }
}
