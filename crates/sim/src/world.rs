//! One robot in one arena: sensing, differential-drive motion, collisions.
//! No allocation per step; all randomness from the seeded `Rng`.

use crate::body::{Body, RangeModel};
use crate::geometry::{Circle, Segment, V2};
use crate::rng::Rng;
use crate::scenario::Scenario;
use operant_core::SensorFrame;

/// The robot's pose: position (m) and heading (rad, counter-clockwise from +x).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Pose2 {
    /// x, m.
    pub x: f64,
    /// y, m.
    pub y: f64,
    /// Heading, rad.
    pub theta: f64,
}

/// A robot in an arena.
#[derive(Debug, Clone)]
pub struct World {
    /// The body.
    pub body: Body,
    segments: Vec<Segment>,
    circles: Vec<Circle>,
    lights: Vec<crate::scenario::LightSpec>,
    light_pos: Vec<V2>,
    width: f64,
    height: f64,
    /// The robot's true pose.
    pub pose: Pose2,
    /// The robot's odometry (drifts with wheel slip).
    pub odometry: Pose2,
    /// Simulated time, s.
    pub time: f64,
    rng: Rng,
}

impl World {
    /// A world with the robot at a random free pose.
    pub fn new(body: Body, scenario: &Scenario, seed: u64) -> Self {
        let (segments, circles) = scenario.shapes();
        let light_pos = scenario.lights.iter().map(|l| V2::new(l.x, l.y)).collect();
        let mut w = Self {
            body,
            segments,
            circles,
            lights: scenario.lights.clone(),
            light_pos,
            width: scenario.width,
            height: scenario.height,
            pose: Pose2::default(),
            odometry: Pose2::default(),
            time: 0.0,
            rng: Rng::new(seed),
        };
        w.random_start();
        w
    }

    /// Put the robot at a random pose with at least one body radius of clearance.
    pub fn random_start(&mut self) {
        let r = self.body.radius;
        for _ in 0..10_000 {
            let p = V2::new(
                self.rng.range(r, self.width - r),
                self.rng.range(r, self.height - r),
            );
            if self.clearance(p) > r && self.inside_no_polygon(p) {
                self.pose = Pose2 {
                    x: p.x,
                    y: p.y,
                    theta: self.rng.range(-std::f64::consts::PI, std::f64::consts::PI),
                };
                self.odometry = self.pose;
                return;
            }
        }
        self.pose = Pose2 {
            x: self.width / 2.0,
            y: self.height / 2.0,
            theta: 0.0,
        };
        self.odometry = self.pose;
    }

    fn inside_no_polygon(&self, p: V2) -> bool {
        // A point far from every edge and outside all circles could still be
        // inside a polygon: count ray crossings to the right (walls excluded).
        let crossings = self.segments[4..]
            .iter()
            .filter(|s| s.ray(p, V2::new(1.0, 0.0)).is_some())
            .count();
        crossings % 2 == 0
    }

    /// Distance from the point to the nearest obstacle surface.
    pub fn clearance(&self, p: V2) -> f64 {
        let s = self
            .segments
            .iter()
            .map(|s| s.distance(p))
            .fold(f64::INFINITY, f64::min);
        let c = self
            .circles
            .iter()
            .map(|c| c.distance(p))
            .fold(f64::INFINITY, f64::min);
        s.min(c)
    }

    /// Distance along a ray to the nearest surface.
    pub fn ray(&self, o: V2, d: V2) -> f64 {
        let s = self
            .segments
            .iter()
            .filter_map(|s| s.ray(o, d))
            .fold(f64::INFINITY, f64::min);
        let c = self
            .circles
            .iter()
            .filter_map(|c| c.ray(o, d))
            .fold(f64::INFINITY, f64::min);
        s.min(c)
    }

    fn sensor_origin(&self, p: &crate::body::Pose) -> (V2, f64) {
        let (s, c) = self.pose.theta.sin_cos();
        let o = V2::new(
            self.pose.x + c * p.x - s * p.y,
            self.pose.y + s * p.x + c * p.y,
        );
        (o, self.pose.theta + p.heading_deg.to_radians())
    }

    /// Distance seen by proximity sensor `i` over its cone (three rays), m.
    pub fn range(&self, i: usize) -> f64 {
        let p = &self.body.proximity[i];
        let beam = match &self.body.range {
            RangeModel::Ir { beam_deg, .. } | RangeModel::Sonar { beam_deg, .. } => {
                beam_deg.to_radians()
            }
        };
        let (o, h) = self.sensor_origin(p);
        [-0.5, 0.0, 0.5]
            .iter()
            .map(|k| self.ray(o, V2::angle(h + k * beam)))
            .fold(f64::INFINITY, f64::min)
    }

    /// Fill `frame` with the used sensors' readings; `collision` is left to the caller.
    pub fn sense(&mut self, frame: &mut SensorFrame) {
        frame.proximity.resize(self.body.used_proximity.len(), 0.0);
        for k in 0..self.body.used_proximity.len() {
            let d_mm = self.range(self.body.used_proximity[k]) * 1000.0;
            let reading = match &self.body.range {
                RangeModel::Ir { table, noise, .. } => {
                    let r = ir_reading(table, d_mm);
                    let full = table[0][1];
                    if r > 0.0 {
                        (r + noise * self.rng.normal()).clamp(0.0, full)
                    } else {
                        0.0
                    }
                }
                RangeModel::Sonar {
                    min_mm,
                    max_mm,
                    noise,
                    ..
                } => (d_mm + noise * self.rng.normal()).clamp(*min_mm, *max_mm),
            };
            frame.proximity[k] = reading;
        }
        frame.light.resize(self.body.used_light.len(), 0.0);
        if let Some(model) = self.body.light {
            for k in 0..self.body.used_light.len() {
                let p = self.body.light_sensors[self.body.used_light[k]];
                let (o, h) = self.sensor_origin(&p);
                let mut s = 0.0;
                for (l, pos) in self.lights.iter().zip(&self.light_pos) {
                    let (dx, dy) = (pos.x - o.x, pos.y - o.y);
                    let d = (dx * dx + dy * dy).sqrt();
                    let lobe = if d > 0.0 {
                        ((dx * h.cos() + dy * h.sin()) / d).max(0.0)
                    } else {
                        1.0
                    };
                    s += l.intensity * lobe / (1.0 + (d / model.d0).powi(2));
                }
                let r = model.dark - (model.dark - model.bright) * s.min(1.0)
                    + model.noise * self.rng.normal();
                frame.light[k] = r.clamp(0.0, model.dark);
            }
        }
    }

    /// True when a range sensor reads its minimum range (a UCS per section 3).
    pub fn at_minimum_range(&self, frame: &SensorFrame) -> bool {
        match &self.body.range {
            RangeModel::Sonar { min_mm, .. } => frame.proximity.iter().any(|&r| r <= *min_mm),
            RangeModel::Ir { .. } => false,
        }
    }

    /// Drive the wheels for one period. Returns true on a collision: the body
    /// would overlap an obstacle, so it stays where it is (pushing, stuck).
    pub fn drive(&mut self, left: f64, right: f64) -> bool {
        let dt = self.body.dt;
        let m = self.body.max_wheel_speed;
        let (l, r) = (left.clamp(-m, m), right.clamp(-m, m));
        let slip = self.body.slip;
        let (ls, rs) = (
            l * (1.0 + slip * self.rng.normal()),
            r * (1.0 + slip * self.rng.normal()),
        );
        let next = integrate(self.pose, ls, rs, self.body.wheel_base, dt);
        self.odometry = integrate(self.odometry, l, r, self.body.wheel_base, dt);
        self.time += dt;
        self.move_lights();
        let p = V2::new(next.x, next.y);
        let moved = (next.x - self.pose.x).abs() + (next.y - self.pose.y).abs() > 0.0;
        if moved && self.clearance(p) < self.body.radius {
            self.pose.theta = next.theta; // turning in place is still possible
            true
        } else {
            self.pose = next;
            false
        }
    }

    /// Get free after a collision: back off a body diameter, then turn in
    /// place through a random angle of 90 to 270 degrees (turning is never blocked).
    pub fn free(&mut self) {
        let v = self.body.cruise_speed.abs().max(1e-3);
        let back = (2.0 * self.body.radius / (v * self.body.dt)).ceil() as usize;
        for _ in 0..back {
            self.drive(-v, -v);
        }
        let w = 2.0 * v / self.body.wheel_base; // rad/s turning in place at +-v
        let angle = self.rng.range(0.5, 1.5) * std::f64::consts::PI;
        let turn = (angle / (w * self.body.dt)).ceil() as usize;
        for _ in 0..turn {
            self.drive(-v, v);
        }
    }

    fn move_lights(&mut self) {
        for (l, pos) in self.lights.iter().zip(self.light_pos.iter_mut()) {
            if l.path.len() < 2 || l.speed <= 0.0 {
                continue;
            }
            let perimeter: f64 = (0..l.path.len())
                .map(|i| {
                    let (a, b) = (l.path[i], l.path[(i + 1) % l.path.len()]);
                    ((b[0] - a[0]).powi(2) + (b[1] - a[1]).powi(2)).sqrt()
                })
                .sum();
            let mut s = (self.time * l.speed) % perimeter;
            for i in 0..l.path.len() {
                let (a, b) = (l.path[i], l.path[(i + 1) % l.path.len()]);
                let len = ((b[0] - a[0]).powi(2) + (b[1] - a[1]).powi(2)).sqrt();
                if s <= len {
                    let t = if len > 0.0 { s / len } else { 0.0 };
                    *pos = V2::new(a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1]));
                    break;
                }
                s -= len;
            }
        }
    }

    /// Positions of the lights now.
    pub fn light_positions(&self) -> &[V2] {
        &self.light_pos
    }
}

/// Exact differential-drive motion over dt (an arc, or a line when straight).
pub fn integrate(p: Pose2, left: f64, right: f64, base: f64, dt: f64) -> Pose2 {
    let v = 0.5 * (left + right);
    let w = (right - left) / base;
    let th = p.theta + w * dt;
    let (x, y) = if w.abs() < 1e-9 {
        (p.x + v * dt * p.theta.cos(), p.y + v * dt * p.theta.sin())
    } else {
        let r = v / w;
        (
            p.x + r * (th.sin() - p.theta.sin()),
            p.y - r * (th.cos() - p.theta.cos()),
        )
    };
    Pose2 { x, y, theta: th }
}

/// Linear interpolation in an IR (distance mm, reading) table; 0 beyond it.
pub fn ir_reading(table: &[[f64; 2]], d_mm: f64) -> f64 {
    if d_mm <= table[0][0] {
        return table[0][1];
    }
    for w in table.windows(2) {
        if d_mm <= w[1][0] {
            let t = (d_mm - w[0][0]) / (w[1][0] - w[0][0]);
            return w[0][1] + t * (w[1][1] - w[0][1]);
        }
    }
    0.0
}
