//! Robot bodies as data: a differential drive and its sensors, read from
//! `bodies/*.toml`. Each preset file cites its sources.

use serde::{Deserialize, Serialize};
use std::sync::OnceLock;

/// Where a sensor sits on the body and where it looks.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Pose {
    /// Forward offset from the body centre, m.
    pub x: f64,
    /// Leftward offset, m.
    pub y: f64,
    /// Heading relative to the body, degrees, counter-clockwise (left) positive.
    pub heading_deg: f64,
}

/// How a range sensor turns the distance to the nearest surface into a reading.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "model", rename_all = "snake_case", deny_unknown_fields)]
pub enum RangeModel {
    /// Reflected IR: reading from a (distance mm, reading) table, linear in
    /// between; larger = closer; 0 beyond the table.
    Ir {
        /// (distance mm, reading) pairs, distance increasing.
        table: Vec<[f64; 2]>,
        /// Full cone width, degrees (three rays: centre and the two edges).
        beam_deg: f64,
        /// Standard deviation of additive reading noise.
        noise: f64,
    },
    /// Sonar: the range in mm, clamped to [min, max]; smaller = closer.
    Sonar {
        /// Minimum range, mm (a reading at it is a collision).
        min_mm: f64,
        /// Maximum range, mm (nothing in range).
        max_mm: f64,
        /// Range at and beyond which the CS is silent (the polarity's maximum),
        /// mm; the sensor's `max_mm` when absent. A 5 m sonar otherwise makes
        /// every wall in a room a CS, and the fear drive never rests.
        #[serde(default)]
        cs_max_mm: Option<f64>,
        /// Full cone width, degrees.
        beam_deg: f64,
        /// Standard deviation of additive noise, mm.
        noise: f64,
    },
}

/// Ambient light sensors: reading `dark - (dark - bright) * s`, where s sums,
/// over the lights, intensity x a cosine lobe x 1 / (1 + (d / d0)^2), clamped to 1.
/// Lower = brighter, as on the Khepera.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LightModel {
    /// Reading in darkness.
    pub dark: f64,
    /// Reading facing a light at zero distance.
    pub bright: f64,
    /// Distance at which a light's contribution halves, m.
    pub d0: f64,
    /// Standard deviation of additive noise.
    pub noise: f64,
}

/// What a link to a real robot of this body starts from (its `Defaults`):
/// section 5's explore protocol at the body's control period `dt`. Here so
/// that the body file is the one description of a platform.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Door {
    /// The longest backing of the get-free manoeuvre, m.
    pub escape_back: f64,
    /// Seconds a node stays on without a collision.
    pub node_time: f64,
    /// Wheel speed of the turns in place, in cruise speeds.
    pub turn_speed: f64,
}

/// A differential-drive robot and its sensors.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Body {
    /// Name, e.g. "khepera2".
    pub name: String,
    /// Body radius, m: the disc's, or with a `shape` the radius of a circle
    /// about the centre of rotation that holds the whole shape.
    pub radius: f64,
    /// The body's outline as a convex polygon (x forward, y left, m, about the
    /// centre of rotation), counter-clockwise; empty: a disc of `radius`.
    /// Contact is where this outline touches, so a box may be unable to turn.
    #[serde(default)]
    pub shape: Vec<[f64; 2]>,
    /// Distance between the wheels, m.
    pub wheel_base: f64,
    /// Largest wheel speed, m/s.
    pub max_wheel_speed: f64,
    /// Forward speed the controller holds, m/s.
    pub cruise_speed: f64,
    /// Control period, s.
    pub dt: f64,
    /// Range-sensor model shared by all proximity sensors.
    pub range: RangeModel,
    /// Proximity sensor poses.
    pub proximity: Vec<Pose>,
    /// Indices of the proximity sensors the controller uses (the paper: the 6 front ones).
    pub used_proximity: Vec<usize>,
    /// Light model, if the body has light sensors.
    pub light: Option<LightModel>,
    /// Light sensor poses.
    #[serde(default)]
    pub light_sensors: Vec<Pose>,
    /// Indices of the light sensors the controller uses.
    #[serde(default)]
    pub used_light: Vec<usize>,
    /// Wheel slip: standard deviation of the relative error of each wheel's travel.
    #[serde(default)]
    pub slip: f64,
    /// A real robot's link defaults, for the built-in platforms.
    #[serde(default)]
    pub door: Option<Door>,
}

/// A body file compiled in, parsed once per process: parsing TOML is half
/// of what making an FMU instance costs.
fn built_in(toml: &str) -> Body {
    Body::from_toml(toml).expect("built-in body")
}

impl Body {
    /// Parse a body file.
    pub fn from_toml(s: &str) -> Result<Self, crate::Error> {
        let b: Body = toml::from_str(s).map_err(|e| crate::Error::Parse(e.to_string()))?;
        b.validate()?;
        Ok(b)
    }

    /// The same body with every sensor it has in use (a robot's wire gives
    /// them all; a link picks its CSs).
    pub fn all_sensors(mut self) -> Self {
        self.used_proximity = (0..self.proximity.len()).collect();
        self.used_light = (0..self.light_sensors.len()).collect();
        self
    }

    /// The same body with its light CSs out of use: the single-drive avoidance
    /// network of the paper's Fig 2, as Figs 11 and 12 were trained.
    pub fn proximity_only(mut self) -> Self {
        self.used_light.clear();
        self
    }

    /// The built-in Khepera II (`bodies/khepera.toml`).
    pub fn khepera() -> Self {
        static B: OnceLock<Body> = OnceLock::new();
        B.get_or_init(|| built_in(include_str!("../../../bodies/khepera.toml")))
            .clone()
    }

    /// The built-in Pioneer 1 (`bodies/pioneer.toml`).
    pub fn pioneer() -> Self {
        static B: OnceLock<Body> = OnceLock::new();
        B.get_or_init(|| built_in(include_str!("../../../bodies/pioneer.toml")))
            .clone()
    }

    /// The built-in e-puck as Enki models it (`bodies/epuck.toml`).
    pub fn epuck() -> Self {
        static B: OnceLock<Body> = OnceLock::new();
        B.get_or_init(|| built_in(include_str!("../../../bodies/epuck.toml")))
            .clone()
    }

    pub(crate) fn validate(&self) -> Result<(), crate::Error> {
        let bad = |m: String| Err(crate::Error::Invalid(format!("body {}: {m}", self.name)));
        if !(self.radius > 0.0
            && self.wheel_base > 0.0
            && self.dt > 0.0
            && self.max_wheel_speed > 0.0)
        {
            return bad("radius, wheel_base, dt and max_wheel_speed must be positive".into());
        }
        if !self.shape.is_empty() {
            if self.shape.len() < 3 {
                return bad("a shape needs three or more vertices".into());
            }
            if let Some(v) = self
                .shape
                .iter()
                .find(|v| v[0].hypot(v[1]) > self.radius + 1e-9)
            {
                return bad(format!(
                    "shape vertex {v:?} lies outside radius {}",
                    self.radius
                ));
            }
            let n = self.shape.len();
            let convex_ccw = (0..n).all(|i| {
                let (a, b, c) = (
                    self.shape[i],
                    self.shape[(i + 1) % n],
                    self.shape[(i + 2) % n],
                );
                (b[0] - a[0]) * (c[1] - b[1]) - (b[1] - a[1]) * (c[0] - b[0]) > 0.0
            });
            if !convex_ccw {
                return bad("the shape must be convex and counter-clockwise".into());
            }
        }
        if let RangeModel::Sonar {
            min_mm,
            max_mm,
            cs_max_mm,
            ..
        } = &self.range
            && !(min_mm < max_mm && cs_max_mm.is_none_or(|c| c > *min_mm))
        {
            return bad("sonar needs min_mm < max_mm and cs_max_mm > min_mm".into());
        }
        if let Some(i) = self
            .used_proximity
            .iter()
            .find(|&&i| i >= self.proximity.len())
        {
            return bad(format!(
                "used_proximity names sensor {i} of {}",
                self.proximity.len()
            ));
        }
        if let Some(i) = self
            .used_light
            .iter()
            .find(|&&i| i >= self.light_sensors.len())
        {
            return bad(format!(
                "used_light names sensor {i} of {}",
                self.light_sensors.len()
            ));
        }
        if !self.used_light.is_empty() && self.light.is_none() {
            return bad("light sensors are used but there is no light model".into());
        }
        if let RangeModel::Ir { table, .. } = &self.range
            && (table.len() < 2 || table.windows(2).any(|w| w[1][0] <= w[0][0]))
        {
            return bad("the IR table needs two or more rows with increasing distance".into());
        }
        Ok(())
    }

    /// One body diameter, m: the disc's, or the shape's larger extent (length
    /// or width). The cell of the coverage measure and the trainer's back-off.
    pub fn diameter(&self) -> f64 {
        if self.shape.is_empty() {
            return 2.0 * self.radius;
        }
        let extent = |k: usize| {
            let (lo, hi) = self
                .shape
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
                    (lo.min(v[k]), hi.max(v[k]))
                });
            hi - lo
        };
        extent(0).max(extent(1))
    }

    /// Headings (degrees, left positive) of the proximity sensors the controller uses.
    pub fn used_headings(&self) -> Vec<f64> {
        self.used_proximity
            .iter()
            .map(|&i| self.proximity[i].heading_deg)
            .collect()
    }

    /// The controller's view of this body: CS polarities and wheel geometry.
    pub fn layout(&self) -> (operant_core::SensorLayout, operant_core::Wheels) {
        use operant_core::Polarity;
        let prox = match &self.range {
            RangeModel::Ir { table, .. } => {
                let full = table.iter().map(|r| r[1]).fold(0.0, f64::max);
                Polarity::Proximity { full_scale: full }
            }
            RangeModel::Sonar {
                max_mm, cs_max_mm, ..
            } => Polarity::Range {
                max: cs_max_mm.unwrap_or(*max_mm),
            },
        };
        let light = self.light.map(|l| Polarity::Range { max: l.dark });
        let layout = operant_core::SensorLayout {
            proximity: vec![prox; self.used_proximity.len()],
            light: light.map_or_else(Vec::new, |l| vec![l; self.used_light.len()]),
        };
        let wheels = operant_core::Wheels {
            base: self.wheel_base,
            cruise_speed: self.cruise_speed,
            max_speed: self.max_wheel_speed,
        };
        (layout, wheels)
    }
}
