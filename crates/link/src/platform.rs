//! A built-in platform's facts as a link needs them, read from its body
//! file (`bodies/*.toml`: the one description that the simulator, the FMU
//! variants and the zenoh presets read too): the control period, the
//! wheels, the range sensors' limits and the explore protocol's `[door]`.
//! The links' defaults (`Defaults`, and flags such as `--max-range`,
//! `--cruise`, `--track`) come from here, so they follow the file.

use serde::Deserialize;
use std::sync::OnceLock;

/// What a link starts from.
#[derive(Debug, Clone, PartialEq, Deserialize)]
pub struct Platform {
    /// Control period, s.
    pub dt: f64,
    /// Distance between the wheels, m.
    pub wheel_base: f64,
    /// Forward speed the controller holds, m/s.
    pub cruise_speed: f64,
    /// Largest wheel speed, m/s.
    pub max_wheel_speed: f64,
    /// The range sensors (sonar bodies carry their limits here).
    pub range: Range,
    /// The explore protocol's settings.
    pub door: Door,
}

/// A body's range sensors, as far as a link reads them.
#[derive(Debug, Clone, PartialEq, Deserialize)]
pub struct Range {
    /// Nearest range a sonar reads, mm (a collision at or below it).
    pub min_mm: Option<f64>,
    /// Farthest range it reads, mm.
    pub max_mm: Option<f64>,
    /// The CSs' full scale, mm: nothing nearer is "nothing near".
    pub cs_max_mm: Option<f64>,
}

/// The body file's `[door]`.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
pub struct Door {
    /// The longest backing of the get-free manoeuvre, m.
    pub escape_back: f64,
    /// Seconds a node stays on without a collision.
    pub node_time: f64,
    /// Wheel speed of the turns in place, in cruise speeds.
    pub turn_speed: f64,
}

impl Platform {
    /// Read a body file (other keys are the simulator's).
    pub fn from_toml(body_toml: &str) -> Result<Self, String> {
        let p: Self = toml::from_str(body_toml).map_err(|e| format!("body file: {e}"))?;
        let ok = |v: f64| v.is_finite() && v > 0.0;
        let d = &p.door;
        let positive = [p.dt, p.wheel_base, p.cruise_speed, p.max_wheel_speed]
            .into_iter()
            .chain([d.escape_back, d.node_time, d.turn_speed])
            .all(ok);
        if !(positive && p.dt <= 60.0) {
            return Err("body file: dt, the wheels and [door] must be positive".into());
        }
        Ok(p)
    }

    /// The sonars' full scale, mm (the CS's, else the sensor's).
    pub fn range_full_scale_mm(&self) -> f64 {
        self.range
            .cs_max_mm
            .or(self.range.max_mm)
            .unwrap_or(f64::NAN)
    }

    /// The sonars' nearest reading, mm.
    pub fn range_min_mm(&self) -> f64 {
        self.range.min_mm.unwrap_or(0.0)
    }
}

/// The built-in Khepera II (`bodies/khepera.toml`).
pub fn khepera() -> &'static Platform {
    static P: OnceLock<Platform> = OnceLock::new();
    P.get_or_init(|| built_in(include_str!("../../../bodies/khepera.toml")))
}

/// The built-in Pioneer 1 (`bodies/pioneer.toml`), also the size of the
/// CAN and ROS 2 links' rovers.
pub fn pioneer() -> &'static Platform {
    static P: OnceLock<Platform> = OnceLock::new();
    P.get_or_init(|| built_in(include_str!("../../../bodies/pioneer.toml")))
}

fn built_in(toml: &str) -> Platform {
    Platform::from_toml(toml).expect("a built-in body file has what a link reads")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_built_in_files_read_and_a_file_without_a_door_is_refused() {
        assert_eq!(pioneer().range_full_scale_mm(), 500.0);
        assert_eq!(pioneer().range_min_mm(), 100.0);
        assert_eq!(khepera().door.escape_back, 0.07);
        let no_door = include_str!("../../../bodies/epuck.toml");
        assert!(Platform::from_toml(no_door).is_err());
    }
}
