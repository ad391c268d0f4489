//! Arenas as data: `scenarios/*.toml` with walls, circles, convex polygons and lights.

use crate::geometry::{Circle, Segment, V2};
use serde::{Deserialize, Serialize};

/// A round obstacle in a scenario file.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CircleSpec {
    /// Centre x, m.
    pub x: f64,
    /// Centre y, m.
    pub y: f64,
    /// Radius, m.
    pub r: f64,
}

/// A convex polygon obstacle: its corners in order.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PolygonSpec {
    /// Corners, m.
    pub points: Vec<[f64; 2]>,
}

/// A point light, static or moving along a closed path.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LightSpec {
    /// Position, m (the path's start when it moves).
    pub x: f64,
    /// Position, m.
    pub y: f64,
    /// Relative intensity (1 = a lamp the sensors saturate on at zero distance).
    #[serde(default = "one")]
    pub intensity: f64,
    /// Waypoints of a closed path, m; empty for a static light.
    #[serde(default)]
    pub path: Vec<[f64; 2]>,
    /// Speed along the path, m/s.
    #[serde(default)]
    pub speed: f64,
}

fn one() -> f64 {
    1.0
}

/// A whole arena.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scenario {
    /// Name.
    pub name: String,
    /// What it is for.
    #[serde(default)]
    pub description: String,
    /// Width of the walled rectangle, m (walls from (0, 0) to (width, height)).
    pub width: f64,
    /// Height, m.
    pub height: f64,
    /// Round obstacles.
    #[serde(default, rename = "circle")]
    pub circles: Vec<CircleSpec>,
    /// Convex polygon obstacles.
    #[serde(default, rename = "polygon")]
    pub polygons: Vec<PolygonSpec>,
    /// Lights.
    #[serde(default, rename = "light")]
    pub lights: Vec<LightSpec>,
}

/// The scenarios shipped under `scenarios/`, compiled in.
const BUILTIN: [(&str, &str); 7] = [
    (
        "khepera_cluttered",
        include_str!("../../../scenarios/khepera_cluttered.toml"),
    ),
    (
        "pioneer_lab",
        include_str!("../../../scenarios/pioneer_lab.toml"),
    ),
    (
        "epuck_boxes",
        include_str!("../../../scenarios/epuck_boxes.toml"),
    ),
    (
        "khepera_lights",
        include_str!("../../../scenarios/khepera_lights.toml"),
    ),
    (
        "khepera_light",
        include_str!("../../../scenarios/khepera_light.toml"),
    ),
    (
        "khepera_moving_light",
        include_str!("../../../scenarios/khepera_moving_light.toml"),
    ),
    (
        "khepera_enki_bench",
        include_str!("../../../scenarios/khepera_enki_bench.toml"),
    ),
];

impl Scenario {
    /// Parse a scenario file.
    pub fn from_toml(s: &str) -> Result<Self, crate::Error> {
        let sc: Scenario = toml::from_str(s).map_err(|e| crate::Error::Parse(e.to_string()))?;
        if !(sc.width > 0.0 && sc.height > 0.0) {
            return Err(crate::Error::Invalid(format!(
                "scenario {}: width and height must be positive",
                sc.name
            )));
        }
        if let Some(p) = sc.polygons.iter().find(|p| p.points.len() < 3) {
            return Err(crate::Error::Invalid(format!(
                "scenario {}: a polygon has {} corners",
                sc.name,
                p.points.len()
            )));
        }
        Ok(sc)
    }

    /// A built-in scenario by name, or else a scenario TOML file.
    pub fn named(name_or_file: &str) -> Result<Self, String> {
        if let Some(s) = Self::builtin(name_or_file) {
            return Ok(s);
        }
        let t = std::fs::read_to_string(name_or_file).map_err(|e| {
            format!(
                "scenario {name_or_file}: not a built-in ({}) and not a readable file: {e}",
                Self::builtin_names().collect::<Vec<_>>().join(", ")
            )
        })?;
        Self::from_toml(&t).map_err(|e| format!("{name_or_file}: {e}"))
    }

    /// A built-in scenario by name (the files under `scenarios/`).
    pub fn builtin(name: &str) -> Option<Self> {
        BUILTIN
            .iter()
            .find(|(n, _)| *n == name)
            .map(|(_, text)| Self::from_toml(text).expect("built-in scenario"))
    }

    /// Names of the scenarios shipped under `scenarios/`.
    pub fn builtin_names() -> impl Iterator<Item = &'static str> {
        BUILTIN.iter().map(|(n, _)| *n)
    }

    /// Walls and polygon edges as segments, circles as circles.
    pub fn shapes(&self) -> (Vec<Segment>, Vec<Circle>) {
        let (w, h) = (self.width, self.height);
        let corners = [
            V2::new(0.0, 0.0),
            V2::new(w, 0.0),
            V2::new(w, h),
            V2::new(0.0, h),
        ];
        let mut segs: Vec<Segment> = (0..4)
            .map(|i| Segment {
                a: corners[i],
                b: corners[(i + 1) % 4],
            })
            .collect();
        for p in &self.polygons {
            let n = p.points.len();
            for i in 0..n {
                let (a, b) = (p.points[i], p.points[(i + 1) % n]);
                segs.push(Segment {
                    a: V2::new(a[0], a[1]),
                    b: V2::new(b[0], b[1]),
                });
            }
        }
        let circles = self
            .circles
            .iter()
            .map(|c| Circle {
                c: V2::new(c.x, c.y),
                r: c.r,
            })
            .collect();
        (segs, circles)
    }
}
