//! One robot in one arena: sensing, differential-drive motion, collisions.
//! No allocation per step; all randomness from the seeded `Rng`.

use crate::body::{Body, RangeModel};
use crate::geometry::{Circle, Segment, V2, convex_contains};
use crate::rng::Rng;
use crate::scenario::Scenario;
use operant_core::SensorFrame;

/// The robot's pose: position (m) and heading (rad, counter-clockwise from +x).
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub struct Pose2 {
    /// x, m.
    pub x: f64,
    /// y, m.
    pub y: f64,
    /// Heading, rad.
    pub theta: f64,
}

/// A robot in an arena. Serialises whole (body, arena, pose, time, the
/// generator's state): a restored world continues bit for bit.
#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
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
    /// Obstacles within sensing reach of the robot this step (indices), so
    /// that each ray tests a handful of shapes, not the whole arena.
    #[serde(skip)]
    near_segments: Vec<usize>,
    #[serde(skip)]
    near_circles: Vec<usize>,
    /// Robot centre to the farthest point a range sensor can see, m.
    reach: f64,
    /// Where the near lists were gathered (NaN: not yet; a restored world
    /// gathers again at its next `sense`, and `drive` scans everything until then).
    #[serde(skip, default = "not_gathered")]
    gathered_at: V2,
    /// cos and sin of the outer rays' offsets from a sensor's axis (half the beam).
    beam: (f64, f64),
    /// Each proximity and light sensor's axis in the body frame (unit vectors),
    /// read from the body's poses at construction.
    prox_axes: Vec<V2>,
    light_axes: Vec<V2>,
    /// The body's outline at the pose being tested (scratch, `shape` bodies only).
    #[serde(skip)]
    outline: Vec<V2>,
}

impl World {
    /// A world with the robot at a random free pose.
    pub fn new(body: Body, scenario: &Scenario, seed: u64) -> Self {
        let (segments, circles) = scenario.shapes();
        let light_pos = scenario.lights.iter().map(|l| V2::new(l.x, l.y)).collect();
        let (near_segments, near_circles) = (
            Vec::with_capacity(segments.len()),
            Vec::with_capacity(circles.len()),
        );
        let (reach, beam, prox_axes, light_axes) = derived(&body);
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
            near_segments,
            near_circles,
            reach,
            gathered_at: V2::new(f64::NAN, f64::NAN),
            beam,
            prox_axes,
            light_axes,
            outline: Vec::new(),
        };
        w.random_start();
        w
    }

    /// A world read back from a saved state, checked, with everything it
    /// derives from its body derived again: a state edited or damaged on the
    /// way is refused, or cannot leave the sensors and their axes out of step.
    pub fn restored(mut self) -> Result<Self, crate::Error> {
        self.body.validate()?;
        let bad = |m: &str| Err(crate::Error::Invalid(format!("saved world: {m}")));
        let finite = |p: &Pose2| p.x.is_finite() && p.y.is_finite() && p.theta.is_finite();
        if !(finite(&self.pose) && finite(&self.odometry) && self.time.is_finite()) {
            return bad("pose, odometry and time must be finite");
        }
        if !(self.width.is_finite()
            && self.height.is_finite()
            && self.width > 0.0
            && self.height > 0.0)
        {
            return bad("the arena's width and height must be positive");
        }
        if self.light_pos.len() != self.lights.len() {
            return bad("one position per light");
        }
        (self.reach, self.beam, self.prox_axes, self.light_axes) = derived(&self.body);
        Ok(self)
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

    /// `clearance` at p, from the near lists when every obstacle that could
    /// touch the body at p is in them (p within reach of where they were gathered).
    fn clearance_for_move(&self, p: V2) -> f64 {
        let g = self.gathered_at;
        let moved = (p.x - g.x).hypot(p.y - g.y);
        // NaN (nothing gathered yet) falls through to the full scan too.
        if moved.is_nan() || moved + self.body.radius > self.reach {
            return self.clearance(p);
        }
        let s = self
            .near_segments
            .iter()
            .map(|&i| self.segments[i].distance(p))
            .fold(f64::INFINITY, f64::min);
        let c = self
            .near_circles
            .iter()
            .map(|&i| self.circles[i].distance(p))
            .fold(f64::INFINITY, f64::min);
        // Nothing gathered within reach: the true clearance exceeds the body radius.
        s.min(c).min(self.reach)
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

    /// A sensor's origin and axis in the world, given the pose's (sin, cos).
    #[inline]
    fn sensor_frame(&self, p: &crate::body::Pose, axis: V2, (s, c): (f64, f64)) -> (V2, V2) {
        let o = V2::new(
            self.pose.x + c * p.x - s * p.y,
            self.pose.y + s * p.x + c * p.y,
        );
        (o, V2::new(c * axis.x - s * axis.y, s * axis.x + c * axis.y))
    }

    /// Collect the obstacles within sensing reach of the robot's centre.
    fn gather_near(&mut self) {
        self.gather_near_at(V2::new(self.pose.x, self.pose.y));
    }

    /// Collect the obstacles within sensing reach of `p`.
    fn gather_near_at(&mut self, p: V2) {
        let reach = self.reach;
        self.gathered_at = p;
        self.near_segments.clear();
        self.near_circles.clear();
        for (i, s) in self.segments.iter().enumerate() {
            if s.distance(p) <= reach {
                self.near_segments.push(i);
            }
        }
        for (i, c) in self.circles.iter().enumerate() {
            if c.distance(p) <= reach {
                self.near_circles.push(i);
            }
        }
    }

    /// `ray` over the gathered obstacles only; beyond `reach` reads as nothing.
    fn ray_near(&self, o: V2, d: V2) -> f64 {
        let s = self
            .near_segments
            .iter()
            .filter_map(|&i| self.segments[i].ray(o, d))
            .fold(f64::INFINITY, f64::min);
        let c = self
            .near_circles
            .iter()
            .filter_map(|&i| self.circles[i].ray(o, d))
            .fold(f64::INFINITY, f64::min);
        s.min(c)
    }

    /// Distance seen by proximity sensor `i` over its cone (three rays: the
    /// axis and the two edges), m.
    pub fn range(&self, i: usize) -> f64 {
        let sc = self.pose.theta.sin_cos();
        let (o, axis) = self.sensor_frame(&self.body.proximity[i], self.prox_axes[i], sc);
        let [a, l, r] = self.cone(axis);
        self.ray(o, a).min(self.ray(o, l)).min(self.ray(o, r))
    }

    /// The three rays of a sensor's cone.
    #[inline]
    fn cone(&self, axis: V2) -> [V2; 3] {
        let (c, s) = self.beam;
        [
            axis,
            V2::new(axis.x * c - axis.y * s, axis.x * s + axis.y * c),
            V2::new(axis.x * c + axis.y * s, -axis.x * s + axis.y * c),
        ]
    }

    fn range_near(&self, i: usize, sc: (f64, f64)) -> f64 {
        let (o, axis) = self.sensor_frame(&self.body.proximity[i], self.prox_axes[i], sc);
        let [a, l, r] = self.cone(axis);
        self.ray_near(o, a)
            .min(self.ray_near(o, l))
            .min(self.ray_near(o, r))
    }

    /// Fill `frame` with the used sensors' readings; `collision` is left to the caller.
    pub fn sense(&mut self, frame: &mut SensorFrame) {
        frame.proximity.resize(self.body.used_proximity.len(), 0.0);
        self.gather_near();
        let sc = self.pose.theta.sin_cos();
        for k in 0..self.body.used_proximity.len() {
            let d_mm = self.range_near(self.body.used_proximity[k], sc) * 1000.0;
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
                let i = self.body.used_light[k];
                let (o, axis) =
                    self.sensor_frame(&self.body.light_sensors[i], self.light_axes[i], sc);
                let mut s = 0.0;
                for (l, pos) in self.lights.iter().zip(&self.light_pos) {
                    let (dx, dy) = (pos.x - o.x, pos.y - o.y);
                    let d = (dx * dx + dy * dy).sqrt();
                    let lobe = if d > 0.0 {
                        ((dx * axis.x + dy * axis.y) / d).max(0.0)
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
        if !self.body.shape.is_empty() {
            // A polygon: any motion, turning in place too, that would make the
            // outline overlap an obstacle is refused (the wheels stall).
            let blocked =
                self.clearance_for_move(p) < self.body.radius && self.outline_touches(next);
            if !blocked {
                self.pose = next;
            }
            return blocked;
        }
        let moved = (next.x - self.pose.x).abs() + (next.y - self.pose.y).abs() > 0.0;
        if moved && self.clearance_for_move(p) < self.body.radius {
            self.pose.theta = next.theta; // turning in place is still possible
            true
        } else {
            self.pose = next;
            false
        }
    }

    /// Does the body's outline (`Body::shape`) at `pose` touch an obstacle?
    fn outline_touches(&mut self, pose: Pose2) -> bool {
        let g = self.gathered_at;
        // The near lists hold every obstacle the outline could reach, or gather again.
        let moved = (pose.x - g.x).hypot(pose.y - g.y);
        // NaN: nothing gathered yet.
        if moved.is_nan() || moved + self.body.radius > self.reach {
            self.gather_near_at(V2::new(pose.x, pose.y));
        }
        let (s, c) = pose.theta.sin_cos();
        self.outline.clear();
        self.outline.extend(
            self.body
                .shape
                .iter()
                .map(|v| V2::new(pose.x + c * v[0] - s * v[1], pose.y + s * v[0] + c * v[1])),
        );
        let outline = &self.outline;
        let n = outline.len();
        let edges = (0..n).map(|i| Segment {
            a: outline[i],
            b: outline[(i + 1) % n],
        });
        let (segs, circs) = (&self.near_segments, &self.near_circles);
        segs.iter().any(|&i| {
            let o = &self.segments[i];
            convex_contains(outline, o.a) || edges.clone().any(|e| e.intersects(o))
        }) || circs.iter().any(|&i| {
            let o = &self.circles[i];
            convex_contains(outline, o.c) || edges.clone().any(|e| e.distance(o.c) <= o.r)
        })
    }

    /// Back off a body diameter, then turn in place through a random angle
    /// (`turn_random`), within one call and without sensing: the recovery of
    /// the `sim_step` benchmark's Braitenberg robot, kept so that its numbers
    /// stay comparable. Training gets free through core's `Trainer`, step by
    /// step (`training::Explorer`).
    pub fn free(&mut self) {
        let v = self.body.cruise_speed.abs().max(1e-3);
        let back = (2.0 * self.body.radius / (v * self.body.dt)).ceil() as usize;
        for _ in 0..back {
            self.drive(-v, -v);
        }
        self.turn_random();
    }

    /// Turn in place, counter-clockwise, through a random angle of 90 to 270
    /// degrees (turning is never blocked).
    pub fn turn_random(&mut self) {
        let v = self.body.cruise_speed.abs().max(1e-3);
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

/// Unit axes of sensor poses in the body frame.
/// What a world derives from its body: the range sensors' reach from the
/// centre, the beam's half-angle cos and sin, each sensor's axis.
fn derived(body: &Body) -> (f64, (f64, f64), Vec<V2>, Vec<V2>) {
    let (range_m, beam_deg) = match &body.range {
        RangeModel::Ir {
            table, beam_deg, ..
        } => (table.last().map_or(0.0, |r| r[0]) / 1000.0, *beam_deg),
        RangeModel::Sonar {
            max_mm, beam_deg, ..
        } => (max_mm / 1000.0, *beam_deg),
    };
    let offset = body
        .proximity
        .iter()
        .map(|p| p.x.hypot(p.y))
        .fold(body.radius, f64::max);
    let half = 0.5 * beam_deg.to_radians();
    (
        offset + range_m,
        (half.cos(), half.sin()),
        axes(&body.proximity),
        axes(&body.light_sensors),
    )
}

fn axes(poses: &[crate::body::Pose]) -> Vec<V2> {
    poses
        .iter()
        .map(|p| V2::angle(p.heading_deg.to_radians()))
        .collect()
}

fn not_gathered() -> V2 {
    V2::new(f64::NAN, f64::NAN)
}
