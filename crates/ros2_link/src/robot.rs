//! A ROS 2 robot behind topics: the CSs from a LaserScan (binned) or from
//! Range topics, the collision UCS from a range at or below `min_range` or
//! a Bool bumper, the pose from Odometry; commands as `cmd_vel` Twists.
//! Reading waits for fresh sensor messages; none for `sensor_timeout` is a
//! sensor loss. The topics themselves are a [`Wire`] (zenoh in `net`, a
//! queue in tests).

use crate::cdr::CdrError;
use crate::mapping::{self, Bins};
use crate::msgs::{Bool, LaserScan, Message, Odometry, Range, Twist};
use operant_core::{Polarity, SensorLayout, Wheels};
use operant_link::{LinkError, Pose, Reading, Robot, WireCounters};
use std::time::{Duration, Instant};

/// One sample from a subscribed topic (its index in [`Config::subscriptions`]).
#[derive(Debug, Clone, PartialEq)]
pub struct Incoming {
    /// Which subscription.
    pub topic: usize,
    /// The CDR bytes.
    pub payload: Vec<u8>,
    /// rmw_zenoh's attachment, when the sample had one.
    pub attachment: Option<crate::keys::Attachment>,
}

/// The topics as the robot sees them.
pub trait Wire {
    /// The next sample within `timeout`, if any.
    fn recv(&mut self, timeout: Duration) -> Result<Option<Incoming>, LinkError>;
    /// Publish one Twist on `cmd_vel`.
    fn publish_cmd(&mut self, cdr: &[u8]) -> Result<(), LinkError>;
    /// An error when the network under the topics is gone (a lost router).
    fn check(&mut self) -> Result<(), LinkError> {
        Ok(())
    }
    /// Samples dropped below the robot (bad attachments), and bytes in and out.
    fn counters(&self) -> WireCounters {
        WireCounters::default()
    }
    /// Deliver what was published and close.
    fn close(&mut self) {}
}

/// Where the CSs come from.
#[derive(Debug, Clone, PartialEq)]
pub enum Sensors {
    /// A LaserScan topic binned.
    Scan {
        /// Its topic.
        topic: String,
        /// The bins.
        bins: Bins,
    },
    /// One CS per Range topic.
    Ranges(Vec<String>),
}

/// A ROS 2 robot's settings.
#[derive(Debug, Clone)]
pub struct Config {
    /// The CSs.
    pub sensors: Sensors,
    /// Range that maps to "nothing near" (the CSs' full scale), m.
    pub max_range: f64,
    /// A CS at or below this is a collision, m (0: never).
    pub min_range: f64,
    /// A `std_msgs/Bool` bumper topic (true: in contact).
    pub bumper: Option<String>,
    /// A `nav_msgs/Odometry` topic for the pose.
    pub odom: Option<String>,
    /// Whether Range messages carry `variance` (Iron and later).
    pub range_variance: bool,
    /// Track width the controller drives with, m.
    pub track: f64,
    /// Forward speed, m/s.
    pub cruise: f64,
    /// Largest forward speed, m/s.
    pub max_speed: f64,
    /// Largest turn rate, rad/s.
    pub max_turn: f64,
    /// Seconds without a sensor message before the loss is fatal.
    pub sensor_timeout: f64,
    /// Lockstep: every read waits for a fresh message on every sensor topic
    /// (a simulator answering each command); otherwise the newest CSs once
    /// they are fresh or `sensor_wait` has passed.
    pub lockstep: bool,
    /// Seconds a read waits for fresh CSs before taking the newest.
    pub sensor_wait: f64,
}

impl Config {
    /// Every topic to subscribe to, with its type, in [`Incoming::topic`] order:
    /// the CS topics, then the bumper, then odometry.
    pub fn subscriptions(&self) -> Vec<(String, &'static str)> {
        let mut v: Vec<(String, &'static str)> = match &self.sensors {
            Sensors::Scan { topic, .. } => vec![(topic.clone(), LaserScan::TYPE)],
            Sensors::Ranges(t) => t
                .iter()
                .map(|t| (t.clone(), "sensor_msgs/msg/Range"))
                .collect(),
        };
        v.extend(self.bumper.iter().map(|t| (t.clone(), Bool::TYPE)));
        v.extend(self.odom.iter().map(|t| (t.clone(), Odometry::TYPE)));
        v
    }

    /// Refuse settings the link cannot run with.
    pub fn check(&self) -> Result<(), LinkError> {
        if self.cs_count() == 0 {
            return Err(LinkError::Config(
                "no CSs: give --scan TOPIC with --scan-bins N >= 1, or --range TOPIC".into(),
            ));
        }
        if !(self.max_range > self.min_range && self.min_range >= 0.0) {
            return Err(LinkError::Config("0 <= --min-range < --max-range".into()));
        }
        if !(self.track > 0.0 && self.max_speed > 0.0 && self.max_turn > 0.0) {
            return Err(LinkError::Config(
                "--track, --max-speed and --max-turn must be > 0".into(),
            ));
        }
        Ok(())
    }

    fn cs_count(&self) -> usize {
        match &self.sensors {
            Sensors::Scan { bins, .. } => bins.n,
            Sensors::Ranges(t) => t.len(),
        }
    }
}

/// The robot.
pub struct Ros2Robot<W: Wire> {
    wire: W,
    cfg: Config,
    topics: Vec<(String, &'static str)>,
    values: Vec<Option<f64>>,
    /// Per subscription: a message since the last read.
    fresh: Vec<bool>,
    /// Per subscription: when its last message came (None: never).
    heard: Vec<Option<Instant>>,
    started: Instant,
    bumper: bool,
    pose: Option<Pose>,
    scratch: Vec<Option<f64>>,
    /// Messages that did not decode, with the last error.
    pub malformed: u64,
    /// The last decode error.
    pub last_error: Option<String>,
    /// Twists published.
    pub sent: u64,
    /// When the greeting (a zero Twist) was last sent, until a sensor is heard.
    greeted: Instant,
}

impl<W: Wire> Ros2Robot<W> {
    /// A robot on `wire` (already subscribed to `cfg.subscriptions()`).
    pub fn new(wire: W, cfg: Config) -> Result<Self, LinkError> {
        cfg.check()?;
        let n = cfg.cs_count();
        let topics = cfg.subscriptions();
        let k = topics.len();
        let mut r = Self {
            wire,
            cfg,
            topics,
            values: vec![None; n],
            fresh: vec![false; k],
            heard: vec![None; k],
            started: Instant::now(),
            bumper: false,
            pose: None,
            scratch: Vec::new(),
            malformed: 0,
            last_error: None,
            sent: 0,
            greeted: Instant::now(),
        };
        // A zero Twist first: safe on any robot, and a lockstep simulator's
        // cue to publish its first state.
        r.greet()?;
        Ok(r)
    }

    fn greet(&mut self) -> Result<(), LinkError> {
        self.greeted = Instant::now();
        self.sent += 1;
        self.wire.publish_cmd(&Twist::default().encode())
    }

    fn handle(&mut self, m: Incoming) {
        let Some((topic, ty)) = self.topics.get(m.topic) else {
            return;
        };
        let r: Result<(), CdrError> = match *ty {
            LaserScan::TYPE => LaserScan::decode(&m.payload).map(|s| {
                if let Sensors::Scan { bins, .. } = &self.cfg.sensors {
                    bins.nearest(&s, &mut self.scratch);
                    self.values.clone_from(&self.scratch);
                }
            }),
            Bool::TYPE => Bool::decode(&m.payload).map(|b| self.bumper = b.data),
            Odometry::TYPE => Odometry::decode(&m.payload).map(|o| {
                self.pose = Some(Pose {
                    x: o.position[0],
                    y: o.position[1],
                    theta: o.yaw(),
                });
            }),
            _ => Range::decode(&m.payload, self.cfg.range_variance).map(|r| {
                self.values[m.topic] = mapping::range_of(&r);
            }),
        };
        match r {
            Ok(()) => {
                self.fresh[m.topic] = true;
                self.heard[m.topic] = Some(Instant::now());
            }
            Err(e) => {
                self.malformed += 1;
                self.last_error = Some(format!("{topic}: {e}"));
            }
        }
    }

    /// The Twist for these wheel speeds within the limits.
    fn twist(&self, left: f64, right: f64) -> Twist {
        let c = &self.cfg;
        mapping::twist(left, right, c.track, c.max_speed, c.max_turn)
    }

    /// The CS subscriptions (the first `n` for ranges, the first for a scan).
    fn cs_topics(&self) -> std::ops::Range<usize> {
        match &self.cfg.sensors {
            Sensors::Scan { .. } => 0..1,
            Sensors::Ranges(t) => 0..t.len(),
        }
    }

    fn ready(&self, waited: f64) -> bool {
        let cs = self.cs_topics();
        if self.cfg.lockstep {
            // Odometry and a bumper answer every step too.
            return self.fresh.iter().all(|&f| f);
        }
        let all_fresh = self.fresh[cs.clone()].iter().all(|&f| f);
        let all_heard = self.heard[cs].iter().all(Option::is_some);
        // Odometry, when asked for, once before the first frame: `goal`
        // cannot start without a pose (it is the last subscription).
        let pose = self.cfg.odom.is_none() || self.pose.is_some();
        pose && (all_fresh || (waited >= self.cfg.sensor_wait && all_heard))
    }

    fn loss(&self) -> Option<String> {
        let t = self.cfg.sensor_timeout;
        // Odometry counts once it is awaited (never heard yet).
        let odom = (self.cfg.odom.is_some() && self.pose.is_none()).then(|| self.topics.len() - 1);
        let silent: Vec<&str> = self
            .cs_topics()
            .chain(odom)
            .filter(|&i| {
                let since = self.heard[i].unwrap_or(self.started);
                since.elapsed().as_secs_f64() >= t
            })
            .map(|i| self.topics[i].0.as_str())
            .collect();
        if silent.is_empty() {
            return None;
        }
        let bad = match (&self.last_error, self.malformed) {
            (Some(e), n) => format!(" ({n} malformed, the last: {e})"),
            _ => String::new(),
        };
        Some(format!(
            "sensor loss: no {} for {t:.1} s{bad}",
            silent.join(", ")
        ))
    }
}

impl<W: Wire> Robot for Ros2Robot<W> {
    fn layout(&self) -> (SensorLayout, Wheels) {
        (
            SensorLayout {
                proximity: vec![
                    Polarity::Range {
                        max: self.cfg.max_range
                    };
                    self.values.len()
                ],
                light: vec![],
            },
            Wheels {
                base: self.cfg.track,
                cruise_speed: self.cfg.cruise,
                max_speed: self.cfg.max_speed,
            },
        )
    }

    fn rear_css(&self) -> Vec<usize> {
        match &self.cfg.sensors {
            Sensors::Scan { bins, .. } => bins
                .centres()
                .iter()
                .enumerate()
                .filter(|(_, a)| a.abs() > 0.6 * std::f64::consts::PI)
                .map(|(i, _)| i)
                .collect(),
            Sensors::Ranges(_) => Vec::new(),
        }
    }

    fn read(&mut self, r: &mut Reading) -> Result<(), LinkError> {
        let start = Instant::now();
        loop {
            self.wire.check()?;
            if let Some(m) = self.wire.recv(Duration::from_millis(5))? {
                self.handle(m);
                // Take every sample already queued before deciding.
                while let Some(m) = self.wire.recv(Duration::ZERO)? {
                    self.handle(m);
                }
            }
            if self.ready(start.elapsed().as_secs_f64()) {
                break;
            }
            // Nothing heard yet: greet again every second (a simulator that
            // subscribed after the first greeting).
            if self.heard.iter().all(Option::is_none)
                && self.greeted.elapsed() >= Duration::from_secs(1)
            {
                self.greet()?;
            }
            if let Some(e) = self.loss() {
                return Err(LinkError::Timeout(e));
            }
        }
        self.fresh.iter_mut().for_each(|f| *f = false);
        r.proximity.clear();
        r.proximity
            .extend(self.values.iter().map(|v| v.unwrap_or(self.cfg.max_range)));
        r.light.clear();
        let near = self.cfg.min_range > 0.0 && r.proximity.iter().any(|&d| d <= self.cfg.min_range);
        r.collision = near || self.bumper;
        r.pose = self.pose;
        Ok(())
    }

    fn drive(&mut self, left: f64, right: f64) -> Result<(), LinkError> {
        let t = self.twist(left, right);
        self.sent += 1;
        self.wire.publish_cmd(&t.encode())
    }

    fn idle(&mut self) -> Result<(), LinkError> {
        while let Some(m) = self.wire.recv(Duration::ZERO)? {
            self.handle(m);
        }
        Ok(())
    }

    fn stop(&mut self) -> Result<(), LinkError> {
        self.sent += 1;
        let r = self.wire.publish_cmd(&Twist::default().encode());
        self.wire.close();
        r
    }

    fn describe_drive(&self, left: f64, right: f64) -> String {
        let t = self.twist(left, right);
        format!(
            "cmd_vel: linear.x {:.3} m/s, angular.z {:.3} rad/s",
            t.linear[0], t.angular[2]
        )
    }

    fn counters(&self) -> WireCounters {
        let mut c = self.wire.counters();
        c.garbage += self.malformed;
        c
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::collections::VecDeque;
    use std::f64::consts::PI;

    #[derive(Default)]
    struct Queue {
        incoming: VecDeque<Incoming>,
        sent: Vec<Vec<u8>>,
        closed: bool,
    }

    impl Wire for &mut Queue {
        fn recv(&mut self, _: Duration) -> Result<Option<Incoming>, LinkError> {
            Ok(self.incoming.pop_front())
        }
        fn publish_cmd(&mut self, cdr: &[u8]) -> Result<(), LinkError> {
            self.sent.push(cdr.to_vec());
            Ok(())
        }
        fn close(&mut self) {
            self.closed = true;
        }
    }

    fn cfg() -> Config {
        Config {
            sensors: Sensors::Scan {
                topic: "/scan".into(),
                bins: Bins { n: 3, fov: PI },
            },
            max_range: 0.5,
            min_range: 0.05,
            bumper: Some("/bumper".into()),
            odom: Some("/odom".into()),
            range_variance: true,
            track: 0.3,
            cruise: 0.2,
            max_speed: 0.4,
            max_turn: 2.0,
            sensor_timeout: 0.05,
            lockstep: true,
            sensor_wait: 0.0,
        }
    }

    fn msg(topic: usize, payload: Vec<u8>) -> Incoming {
        Incoming {
            topic,
            payload,
            attachment: None,
        }
    }

    /// A queue holding a bumper reading, odometry at `pose`, then a scan.
    fn queue(bumper: bool, pose: Odometry, near: f32) -> Queue {
        let mut q = Queue::default();
        q.incoming.push_back(msg(1, Bool { data: bumper }.encode()));
        q.incoming.push_back(msg(2, pose.encode()));
        q.incoming.push_back(scan(near));
        q
    }

    fn scan(r: f32) -> Incoming {
        let s = LaserScan {
            angle_min: -1.0,
            angle_increment: 1.0,
            range_min: 0.02,
            range_max: 4.0,
            ranges: vec![r, 1.0, 0.3],
            ..LaserScan::default()
        };
        msg(0, s.encode())
    }

    #[test]
    fn through_the_wire_trait_read_drive_and_stop() {
        let pose = Odometry {
            position: [1.0, 2.0, 0.0],
            orientation: Odometry::from_yaw(0.5),
            ..Odometry::default()
        };
        let mut q = queue(false, pose, 0.04);
        let mut robot = Ros2Robot::new(&mut q, cfg()).unwrap();
        assert_eq!(robot.rear_css(), Vec::<usize>::new());
        let mut reading = Reading::default();
        robot.read(&mut reading).unwrap();
        // Rays at -1, 0, 1 rad: bins left (0.3 at 1 rad), centre (1.0 beyond
        // full scale, kept), right (0.04).
        assert_eq!(reading.proximity, [0.3f32 as f64, 1.0, 0.04f32 as f64]);
        assert!(reading.collision, "0.04 m is within --min-range 0.05");
        let p = reading.pose.unwrap();
        assert!((p.x - 1.0).abs() < 1e-12 && (p.theta - 0.5).abs() < 1e-12);
        robot.drive(0.1, 0.3).unwrap();
        robot.stop().unwrap();
        drop(robot);
        let last = Twist::decode(q.sent.last().unwrap()).unwrap();
        assert_eq!(last, Twist::default(), "a zero Twist is the last message");
        assert_eq!(q.sent.len(), 3, "the greeting, the command, the stop");
        assert_eq!(Twist::decode(&q.sent[0]).unwrap(), Twist::default());
        let first = Twist::decode(&q.sent[1]).unwrap();
        assert!((first.linear[0] - 0.2).abs() < 1e-12);
        assert!((first.angular[2] - 0.2 / 0.3).abs() < 1e-12);
        assert!(q.closed);
    }

    #[test]
    fn a_bumper_is_the_collision_and_silence_is_a_sensor_loss() {
        let mut q = queue(true, Odometry::default(), 2.0);
        let mut robot = Ros2Robot::new(&mut q, cfg()).unwrap();
        let mut reading = Reading::default();
        robot.read(&mut reading).unwrap();
        assert!(reading.collision);
        let e = robot.read(&mut reading).unwrap_err();
        assert!(
            e.to_string().contains("sensor loss: no /scan for 0.1 s"),
            "{e}"
        );
    }

    #[test]
    fn malformed_messages_are_counted_and_named() {
        let mut q = Queue::default();
        q.incoming.push_back(msg(0, vec![0, 1, 0, 0, 9]));
        let mut c = cfg();
        c.lockstep = false;
        let mut robot = Ros2Robot::new(&mut q, c).unwrap();
        let mut reading = Reading::default();
        let e = robot.read(&mut reading).unwrap_err().to_string();
        assert!(
            e.contains("1 malformed") && e.contains("/scan: truncated"),
            "{e}"
        );
        assert_eq!(robot.counters().garbage, 1);
    }

    #[test]
    fn a_robot_with_odometry_asked_for_waits_for_its_first_pose() {
        // Real time: a scan alone is not a frame while --odom has said nothing.
        let mut q = Queue::default();
        q.incoming.push_back(scan(2.0));
        let mut c = cfg();
        c.lockstep = false;
        let mut robot = Ros2Robot::new(&mut q, c).unwrap();
        let e = robot.read(&mut Reading::default()).unwrap_err().to_string();
        // The scan, heard once, may fall silent in the same check (a busy
        // machine): the loss names /odom either way.
        assert!(e.contains("sensor loss: no "), "{e}");
        assert!(e.contains("/odom for 0.1 s"), "{e}");
    }

    #[test]
    fn bad_settings_are_refused() {
        let mut q = Queue::default();
        let mut c = cfg();
        c.sensors = Sensors::Ranges(vec![]);
        assert!(Ros2Robot::new(&mut q, c).is_err());
        let mut c = cfg();
        c.min_range = 1.0;
        assert!(Ros2Robot::new(&mut q, c).is_err());
    }
}
