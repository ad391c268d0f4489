//! The only platform knowledge the network has: how many CSs of each kind,
//! each one's polarity and full scale (section 4.1), and the wheel geometry.

use crate::Error;
use serde::{Deserialize, Serialize};

/// How a raw reading codes nearness (eq 1's I_i).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "schemars", derive(schemars::JsonSchema))]
#[serde(tag = "polarity", rename_all = "snake_case")]
pub enum Polarity {
    /// Larger = closer or brighter (Khepera IR): I = reading / full_scale.
    Proximity {
        /// The reading of the nearest (brightest) stimulus.
        full_scale: f64,
    },
    /// Smaller = closer or brighter (sonar, Khepera ambient light): the reading
    /// is complemented against its maximum, I = (max - reading) / max.
    Range {
        /// The reading with nothing in range (darkness).
        max: f64,
    },
}

impl Polarity {
    /// I_i in [0, 1] from a finite raw reading; out-of-range readings are clamped.
    #[inline]
    pub fn input(&self, reading: f64) -> f64 {
        let (gain, offset) = self.affine();
        (offset + gain * reading).clamp(0.0, 1.0)
    }

    /// (gain, offset) with I = clamp(offset + gain * reading, 0, 1).
    #[inline]
    pub fn affine(&self) -> (f64, f64) {
        match *self {
            Polarity::Proximity { full_scale } => (1.0 / full_scale, 0.0),
            Polarity::Range { max } => (-1.0 / max, 1.0),
        }
    }

    fn scale(&self) -> f64 {
        match *self {
            Polarity::Proximity { full_scale } => full_scale,
            Polarity::Range { max } => max,
        }
    }
}

/// The CSs of one robot: proximity CSs (obstacles) and light CSs (food).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "schemars", derive(schemars::JsonSchema))]
pub struct SensorLayout {
    /// One entry per proximity CS, in the frame's `proximity` order.
    pub proximity: Vec<Polarity>,
    /// One entry per light CS, in the frame's `light` order.
    pub light: Vec<Polarity>,
}

/// Wheel geometry of a differential drive, and the cruise speed the paper's
/// robots held while the map chose the angular velocity.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "schemars", derive(schemars::JsonSchema))]
pub struct Wheels {
    /// Distance between the wheels, m.
    pub base: f64,
    /// Forward speed, m/s.
    pub cruise_speed: f64,
    /// Largest wheel speed, m/s: commands are scaled down to it, keeping the curvature.
    pub max_speed: f64,
}

impl SensorLayout {
    /// Khepera II (docs/protocols.md section 1): 8 IR proximity CSs (0..1023, larger =
    /// closer) and 8 ambient-light CSs (0..500, lower = brighter).
    pub fn khepera() -> Self {
        Self {
            proximity: vec![Polarity::Proximity { full_scale: 1023.0 }; 8],
            light: vec![Polarity::Range { max: 500.0 }; 8],
        }
    }

    /// Pioneer 1: 7 sonars, range polarity against 0.5 m (readings in mm;
    /// nearer than 0.5 m is an obstacle, the room beyond is not), as
    /// `bodies/pioneer.toml`'s `cs_max_mm`.
    pub fn pioneer() -> Self {
        Self {
            proximity: vec![Polarity::Range { max: 500.0 }; 7],
            light: Vec::new(),
        }
    }

    /// Total number of CSs (proximity first, then light).
    pub fn len(&self) -> usize {
        self.proximity.len() + self.light.len()
    }

    /// True when the layout has no CS at all.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Refuse layouts the model cannot use.
    pub fn validate(&self) -> Result<(), Error> {
        if self.is_empty() {
            return Err(Error::Layout("at least one CS is needed".into()));
        }
        if self.len() > 65_536 {
            return Err(Error::Layout(format!(
                "{} CSs is more than 65536",
                self.len()
            )));
        }
        for (kind, list) in [("proximity", &self.proximity), ("light", &self.light)] {
            for (i, p) in list.iter().enumerate() {
                let s = p.scale();
                if !(s.is_finite() && s > 0.0) {
                    return Err(Error::Layout(format!(
                        "{kind}[{i}]: full scale must be a positive finite number, got {s}"
                    )));
                }
            }
        }
        Ok(())
    }
}

impl Wheels {
    /// Khepera II: 53 mm wheel base, 4 cm/s cruise (the prototype's speed), 1 m/s max.
    pub fn khepera() -> Self {
        Self {
            base: 0.053,
            cruise_speed: 0.04,
            max_speed: 1.0,
        }
    }

    /// Pioneer 1: 330 mm wheel base, 200 mm/s cruise, 400 mm/s max.
    pub fn pioneer() -> Self {
        Self {
            base: 0.33,
            cruise_speed: 0.2,
            max_speed: 0.4,
        }
    }

    /// Refuse geometry that cannot produce wheel speeds.
    pub fn validate(&self) -> Result<(), Error> {
        let ok = |v: f64| v.is_finite() && v > 0.0;
        if !ok(self.base) || !ok(self.max_speed) || !self.cruise_speed.is_finite() {
            return Err(Error::Layout(format!(
                "wheels: base and max_speed must be positive and cruise_speed finite, got {self:?}"
            )));
        }
        Ok(())
    }

    /// Split forward speed v and angular velocity omega (counter-clockwise
    /// positive) into (left, right) wheel speeds, scaled to `max_speed`.
    #[inline]
    pub fn decompose(&self, v: f64, omega: f64) -> (f64, f64) {
        let half = 0.5 * omega * self.base;
        let (l, r) = (v - half, v + half);
        let peak = l.abs().max(r.abs());
        if peak > self.max_speed {
            let k = self.max_speed / peak;
            (l * k, r * k)
        } else {
            (l, r)
        }
    }
}
