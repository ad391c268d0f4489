//! `ros2-link simulate`: a ROS 2 robot on zenoh for tests and for users
//! without one. The simulator's octagon Pioneer in an arena, with a 270
//! degree laser at its front sonar's place, publishing `/scan`
//! (LaserScan), `/odom` (Odometry) and `/bumper` (Bool, true in contact)
//! and obeying `/cmd_vel` (Twist), in rmw_zenoh's format. Lockstep: each
//! Twist advances one 100 ms period and the state follows; real time: a
//! period every 100 ms, and no Twist for 0.5 s stops the wheels.

use crate::keys::{self, Mapping};
use crate::msgs::{Bool, Header, LaserScan, Message, Odometry, Time, Twist};
use crate::net::{NetOptions, Ros2Node, Ros2Publisher};
use crate::robot::Incoming;
use operant_sim::geometry::V2;
use operant_sim::rng::Rng;
use operant_sim::{Body, Scenario, World};
use serde::Serialize;
use std::sync::Arc;
use std::sync::atomic::AtomicU64;
use std::time::{Duration, Instant};

/// A planar laser on the body.
#[derive(Debug, Clone, Copy)]
pub struct Laser {
    /// Its place ahead of the centre of rotation, m.
    pub x: f64,
    /// Rays.
    pub rays: usize,
    /// Field of view, rad.
    pub fov: f64,
    /// Nearest range, m.
    pub range_min: f64,
    /// Farthest range, m (beyond: `+inf`, REP 117's "no return").
    pub range_max: f64,
    /// Range noise, m (standard deviation).
    pub noise: f64,
}

impl Default for Laser {
    fn default() -> Self {
        Self {
            x: 0.13,
            rays: 271,
            fov: 270f64.to_radians(),
            range_min: 0.05,
            range_max: 5.0,
            noise: 0.005,
        }
    }
}

/// Ground truth, written by `simulate --stats`.
#[derive(Debug, Clone, Default, Serialize)]
pub struct Truth {
    /// World steps.
    pub steps: u64,
    /// Steps in contact.
    pub contact_steps: u64,
    /// Twists taken.
    pub twists: u64,
    /// The last Twist (linear.x, angular.z).
    pub last_twist: (f64, f64),
    /// Twists without rmw_zenoh's attachment (rmw_zenoh would drop them).
    pub without_attachment: u64,
    /// Twists whose sequence number did not increase over their publisher's last.
    pub out_of_sequence: u64,
    /// Twists that did not decode.
    pub malformed: u64,
}

/// The simulated robot.
pub struct VirtualRobot {
    world: World,
    laser: Laser,
    wheels: (f64, f64),
    blocked: bool,
    rng: Rng,
    /// Each publisher's (GID's) last sequence number.
    last_sequence: std::collections::HashMap<[u8; 16], i64>,
    /// The truth so far.
    pub truth: Truth,
}

impl VirtualRobot {
    /// The robot in the scenario named `scenario` (built in, or a TOML file).
    pub fn open(scenario: &str, seed: u64, laser: Laser) -> Result<Self, String> {
        Ok(Self::new(&Scenario::named(scenario)?, seed, laser))
    }

    /// The robot in `scenario` from `seed`.
    pub fn new(scenario: &Scenario, seed: u64, laser: Laser) -> Self {
        Self {
            world: World::new(Body::pioneer(), scenario, seed),
            laser,
            wheels: (0.0, 0.0),
            blocked: false,
            rng: Rng::new(seed ^ 0x5CA7),
            last_sequence: std::collections::HashMap::new(),
            truth: Truth::default(),
        }
    }

    /// A Twist from `cmd_vel` (checked and counted).
    pub fn command(&mut self, m: &Incoming) {
        let Ok(t) = Twist::decode(&m.payload) else {
            self.truth.malformed += 1;
            return;
        };
        match &m.attachment {
            None => self.truth.without_attachment += 1,
            Some(a) => {
                let last = self.last_sequence.insert(a.gid, a.sequence);
                if last.is_some_and(|l| a.sequence <= l) {
                    self.truth.out_of_sequence += 1;
                }
            }
        }
        self.truth.twists += 1;
        let (v, w) = (t.linear[0], t.angular[2]);
        self.truth.last_twist = (v, w);
        let half = 0.5 * w * self.world.body.wheel_base;
        self.wheels = if v.is_finite() && w.is_finite() {
            (v - half, v + half)
        } else {
            (0.0, 0.0)
        };
    }

    /// Stop the wheels (the real-time command timeout).
    pub fn halt(&mut self) {
        self.wheels = (0.0, 0.0);
    }

    /// One period.
    pub fn step(&mut self) {
        self.blocked = self.world.drive(self.wheels.0, self.wheels.1);
        self.truth.steps += 1;
        self.truth.contact_steps += u64::from(self.blocked);
    }

    fn header(&self, frame: &str) -> Header {
        Header {
            stamp: Time::from_nanos((self.world.time * 1e9) as i64),
            frame_id: frame.into(),
        }
    }

    /// The laser's sweep now.
    pub fn scan(&mut self) -> LaserScan {
        let l = self.laser;
        let p = self.world.pose;
        let (s, c) = p.theta.sin_cos();
        let o = V2::new(p.x + c * l.x, p.y + s * l.x);
        let inc = l.fov / (l.rays.max(2) - 1) as f64;
        let start = -0.5 * l.fov;
        let mut ranges = Vec::with_capacity(l.rays);
        for k in 0..l.rays {
            let d = self
                .world
                .ray(o, V2::angle(p.theta + start + k as f64 * inc));
            let r = if d > l.range_max {
                f64::INFINITY
            } else {
                (d + l.noise * self.rng.normal()).max(l.range_min)
            };
            ranges.push(r as f32);
        }
        LaserScan {
            header: self.header("laser"),
            angle_min: start as f32,
            angle_max: (-start) as f32,
            angle_increment: inc as f32,
            time_increment: 0.0,
            scan_time: self.world.body.dt as f32,
            range_min: l.range_min as f32,
            range_max: l.range_max as f32,
            ranges,
            intensities: Vec::new(),
        }
    }

    /// Odometry (the wheels' dead reckoning, drifting with slip).
    pub fn odom(&self) -> Odometry {
        let o = self.world.odometry;
        let (v, w) = if self.blocked {
            (0.0, 0.0)
        } else {
            let (l, r) = self.wheels;
            (0.5 * (l + r), (r - l) / self.world.body.wheel_base)
        };
        Odometry {
            header: self.header("odom"),
            child_frame_id: "base_link".into(),
            position: [o.x, o.y, 0.0],
            orientation: Odometry::from_yaw(o.theta),
            twist: Twist::planar(v, w),
            ..Odometry::default()
        }
    }

    /// The bumper: in contact this period.
    pub fn bumper(&self) -> Bool {
        Bool { data: self.blocked }
    }
}

/// The robot's topics on zenoh.
pub struct Served {
    node: Ros2Node,
    scan: Ros2Publisher,
    odom: Ros2Publisher,
    bumper: Ros2Publisher,
    _sub: zenoh::pubsub::Subscriber<()>,
    rx: std::sync::mpsc::Receiver<Incoming>,
}

impl Served {
    /// Declare the node `operant_sim` with its publishers and `cmd_vel`.
    pub fn open(o: &NetOptions, mapping: Mapping, namespace: &str) -> Result<Self, String> {
        let mut node = Ros2Node::open(o, mapping, namespace, "operant_sim")?;
        let scan = node.publisher("/scan", LaserScan::TYPE, keys::QOS_SENSOR_DATA)?;
        let odom = node.publisher("/odom", Odometry::TYPE, keys::QOS_DEFAULT)?;
        let bumper = node.publisher("/bumper", Bool::TYPE, keys::QOS_DEFAULT)?;
        let (tx, rx) = std::sync::mpsc::channel();
        let sub = node.subscribe(
            "/cmd_vel",
            Twist::TYPE,
            keys::QOS_DEFAULT,
            0,
            tx,
            Arc::new(AtomicU64::new(0)),
        )?;
        Ok(Self {
            node,
            scan,
            odom,
            bumper,
            _sub: sub,
            rx,
        })
    }

    fn publish(&mut self, r: &mut VirtualRobot) -> Result<(), String> {
        self.odom.put(&r.odom().encode())?;
        self.bumper.put(&r.bumper().encode())?;
        self.scan.put(&r.scan().encode())
    }

    /// Serve until `stop`: lockstep (a step per Twist) or real time. After
    /// `silent_after` steps nothing more is published (a sensor fault).
    pub fn run(
        &mut self,
        r: &mut VirtualRobot,
        lockstep: bool,
        silent_after: Option<u64>,
        stop: &dyn Fn() -> bool,
    ) -> Result<(), String> {
        let silent = |r: &VirtualRobot| silent_after.is_some_and(|n| r.truth.steps > n);
        let dt = Duration::from_secs_f64(r.world.body.dt);
        let (mut next, mut last_cmd) = (Instant::now() + dt, Instant::now());
        while !stop() {
            let m = self.rx.recv_timeout(Duration::from_millis(5)).ok();
            if let Some(m) = &m {
                r.command(m);
                last_cmd = Instant::now();
                if lockstep {
                    r.step();
                    if !silent(r) {
                        self.publish(r)?;
                    }
                }
            }
            if !lockstep && Instant::now() >= next {
                next += dt;
                if last_cmd.elapsed() > Duration::from_millis(500) {
                    r.halt();
                }
                r.step();
                if !silent(r) {
                    self.publish(r)?;
                }
            }
        }
        // Twists already on their way (a link's last, zero one) still count.
        while let Ok(m) = self.rx.recv_timeout(Duration::from_millis(100)) {
            r.command(&m);
        }
        Ok(())
    }

    /// Undeclare and close.
    pub fn close(&mut self) {
        self.node.close();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_laser_sees_the_arena_and_the_bumper_a_contact() {
        let sc = Scenario::named("pioneer_lab").unwrap();
        let mut r = VirtualRobot::new(&sc, 3, Laser::default());
        let s = r.scan();
        assert_eq!(s.ranges.len(), 271);
        assert!(s.ranges.iter().all(|&d| d >= 0.05), "{:?}", s.ranges);
        assert!(s.ranges.iter().any(|d| d.is_finite()), "walls within 5 m");
        // Straight ahead until it touches something.
        r.wheels = (0.3, 0.3);
        for _ in 0..2000 {
            r.step();
            if r.bumper().data {
                break;
            }
        }
        assert!(r.bumper().data, "no contact in 2000 steps");
        let near = r
            .scan()
            .ranges
            .iter()
            .copied()
            .fold(f32::INFINITY, f32::min);
        assert!(near < 0.3, "in contact, the nearest return is {near} m");
        let b = LaserScan::decode(&r.scan().encode()).unwrap();
        assert_eq!(b.ranges.len(), 271);
    }
}
