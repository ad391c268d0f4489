//! A simulated robot on the far side of zenoh (`operant-zenoh sim-robot`):
//! it publishes its frames, obeys the commands that answer them (matched by
//! `seq`), and can run section 5's training and a Fig 11 evaluation, so the
//! whole learning loop runs distributed.

use crate::keys::Keys;
use crate::messages::{Cmd, Sense};
use crate::net::{Options, zenoh_config};
use operant_sim::training::{Driver, Explorer, Protocol, diagonal_steps};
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

/// A simulated robot and the explore protocol (the simulator's
/// `training::Explorer`: each node executed in turn until a collision or the
/// time to cross the arena's diagonal).
pub struct SimRobot {
    /// The world.
    pub world: World,
    explorer: Explorer,
    driver: Driver,
    nodes: usize,
}

impl SimRobot {
    /// A robot of `body` in `scenario`, start pose and noise from `seed`.
    pub fn new(body: Body, scenario: &Scenario, seed: u64, nodes: usize) -> Self {
        let explorer = Explorer::new(diagonal_steps(&body, scenario), true, Protocol::Explore);
        Self {
            world: World::new(body, scenario, seed),
            explorer,
            driver: Driver::default(),
            nodes,
        }
    }

    fn message(f: &operant_core::SensorFrame, time: f64, explore_node: Option<usize>) -> Sense {
        Sense {
            seq: 0,
            time,
            proximity: f.proximity.clone(),
            light: f.light.clone(),
            collision: f.collision,
            target_angle: 0.0,
            explore_node,
            layout: None,
        }
    }

    /// Train through the service until `events` collision onsets.
    pub fn train(&mut self, c: &mut Client, events: usize) -> Result<usize, String> {
        let (mut n, mut last, mut steps) = (0usize, false, 0usize);
        while n < events {
            let node = self.explorer.node;
            let s = Self::message(
                self.explorer.sense(&mut self.world),
                self.world.time,
                Some(node),
            );
            let col = s.collision;
            let cmd = c.exchange(s)?;
            steps += 1;
            n += usize::from(col && !last);
            last = col;
            self.explorer.advance(
                &mut self.world,
                self.nodes,
                (cmd.wheel_left, cmd.wheel_right),
            );
        }
        Ok(steps)
    }

    /// Drive on the service's commands for `steps` steps; collision steps.
    pub fn run(&mut self, c: &mut Client, steps: usize) -> Result<usize, String> {
        let mut hits = 0;
        for _ in 0..steps {
            let s = Self::message(self.driver.sense(&mut self.world), self.world.time, None);
            let cmd = c.exchange(s)?;
            hits += usize::from(
                self.driver
                    .drive(&mut self.world, (cmd.wheel_left, cmd.wheel_right)),
            );
        }
        Ok(hits)
    }
}
