//! A simulated robot on the far side of zenoh (`operant-zenoh sim-robot`):
//! it publishes its frames, obeys the commands that answer them (matched by
//! `seq`), and can run section 5's training and a Fig 11 evaluation, so the
//! whole learning loop runs distributed.

use crate::keys::Keys;
use crate::messages::{Cmd, Sense, TrainRequest};
use crate::net::{Options, zenoh_config};
use operant_core::TrainingConfig;
use operant_sim::training::Driver;
use operant_sim::{Body, Scenario, World};
use std::time::Duration;
use zenoh::Wait;
use zenoh::bytes::Encoding;
use zenoh::handlers::FifoChannelHandler;
use zenoh::qos::CongestionControl;
use zenoh::sample::Sample;

/// One robot's connection to the service.
pub struct Client {
    session: zenoh::Session,
    keys: Keys,
    /// The robot's `sense` publisher, on a declared key expression (sent as
    /// a number). A declared publisher only sends once it has heard of a
    /// subscriber: an access-control set-up must let the service's
    /// `sense` subscriber declaration reach the robot (config/secure).
    sense: zenoh::pubsub::Publisher<'static>,
    /// The robot id.
    pub robot: String,
    cmds: zenoh::pubsub::Subscriber<FifoChannelHandler<Sample>>,
    seq: u64,
    /// How long to wait for a command.
    pub timeout: Duration,
}

impl Client {
    /// Connect as `robot`.
    pub fn open(o: &Options, robot: &str) -> Result<Self, String> {
        let session = zenoh::open(zenoh_config(o)?)
            .wait()
            .map_err(|e| format!("zenoh: {e}"))?;
        let keys = Keys::new(&o.prefix);
        let cmds = session
            .declare_subscriber(keys.key(robot, "cmd"))
            .wait()
            .map_err(|e| e.to_string())?;
        let sense_key = session
            .declare_keyexpr(keys.key(robot, "sense"))
            .wait()
            .map_err(|e| e.to_string())?;
        let sense = session
            .declare_publisher(sense_key)
            .encoding(Encoding::APPLICATION_JSON)
            .congestion_control(CongestionControl::Block)
            .express(true)
            .wait()
            .map_err(|e| e.to_string())?;
        Ok(Self {
            session,
            keys,
            sense,
            robot: robot.into(),
            cmds,
            seq: 0,
            timeout: Duration::from_secs(5),
        })
    }

    /// Publish a frame (its `seq` is set here) and wait for the command that answers it.
    pub fn exchange(&mut self, mut sense: Sense) -> Result<Cmd, String> {
        self.seq += 1;
        sense.seq = self.seq;
        let bytes = serde_json::to_vec(&sense).map_err(|e| e.to_string())?;
        self.sense.put(bytes).wait().map_err(|e| e.to_string())?;
        let deadline = std::time::Instant::now() + self.timeout;
        loop {
            let left = deadline.saturating_duration_since(std::time::Instant::now());
            if left.is_zero() {
                return Err(format!(
                    "no command on {} for seq {} within {:?} (is the service up and \
                     reachable, and does its access control let robot {:?} publish its sense?)",
                    self.keys.key(&self.robot, "cmd"),
                    self.seq,
                    self.timeout,
                    self.robot
                ));
            }
            if let Ok(Some(s)) = self.cmds.recv_timeout(left) {
                let c: Cmd =
                    serde_json::from_slice(&s.payload().to_bytes()).map_err(|e| e.to_string())?;
                if c.seq == self.seq {
                    return Ok(c);
                }
            }
        }
    }

    /// A `control` operation (`learn_on`, `learn_off`, `reset`, `save`, `load`).
    pub fn control(&self, op: &str) -> Result<String, String> {
        let replies = self
            .session
            .get(format!("{}?op={op}", self.keys.key(&self.robot, "control")))
            .wait()
            .map_err(|e| e.to_string())?;
        match replies.recv_timeout(self.timeout) {
            Ok(Some(r)) => match r.result() {
                Ok(s) => Ok(String::from_utf8_lossy(&s.payload().to_bytes()).into_owned()),
                Err(e) => Err(String::from_utf8_lossy(&e.payload().to_bytes()).into_owned()),
            },
            _ => Err(format!("no reply to control {op}")),
        }
    }
}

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
            self.driver
                .drive(&mut self.world, (cmd.wheel_left, cmd.wheel_right));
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
            hits += usize::from(
                self.driver
                    .drive(&mut self.world, (cmd.wheel_left, cmd.wheel_right)),
            );
        }
        Ok(hits)
    }
}
