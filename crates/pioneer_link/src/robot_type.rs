//! Conversion factors per robot (docs/protocols.md section 2's table, from
//! ARIA's robot parameter files), picked by the SYNC2 subclass string or a flag.

use std::str::FromStr;

/// One robot's conversion factors and limits.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RobotType {
    /// Short name (`p1`, `p2dx`, `p3dx`).
    pub name: &'static str,
    /// SIP θ units to rad.
    pub angle_conv: f64,
    /// SIP x, y units to mm.
    pub dist_conv: f64,
    /// SIP wheel-velocity units to mm/s.
    pub vel_conv: f64,
    /// SIP sonar units to mm.
    pub range_conv: f64,
    /// VEL2 units: mm/s divided by this.
    pub vel2_divisor: f64,
    /// Largest wheel speed, mm/s.
    pub max_speed: f64,
    /// Largest turn rate, deg/s.
    pub max_rot: f64,
    /// Wheel base, m (for VEL + RVEL and the controller).
    pub wheel_base: f64,
    /// Sonar indices a SIP can carry (P1: 7; later Pioneers: 8 front and 8 rear).
    pub sonars: usize,
}

/// Pioneer 1 (PSOS).
pub const P1: RobotType = RobotType {
    name: "p1",
    angle_conv: 0.006_135_9,
    dist_conv: 0.050_66,
    vel_conv: 2.533_2,
    range_conv: 0.173_4,
    vel2_divisor: 4.0,
    max_speed: 400.0,
    max_rot: 100.0,
    wheel_base: 0.33,
    sonars: 7,
};

/// Pioneer 2-DX.
pub const P2DX: RobotType = RobotType {
    name: "p2dx",
    angle_conv: 0.001_534,
    dist_conv: 0.84,
    vel_conv: 1.0,
    range_conv: 0.268,
    vel2_divisor: 20.0,
    max_speed: 750.0,
    max_rot: 300.0,
    wheel_base: 0.33,
    sonars: 16,
};

/// Pioneer 3-DX (and the simulator's p3dx).
pub const P3DX: RobotType = RobotType {
    name: "p3dx",
    angle_conv: 0.001_534,
    dist_conv: 0.485,
    vel_conv: 1.0,
    range_conv: 1.0,
    vel2_divisor: 20.0,
    max_speed: 750.0,
    max_rot: 300.0,
    wheel_base: 0.33,
    sonars: 16,
};

impl RobotType {
    /// The table for a SYNC2 subclass string (case-insensitive).
    pub fn from_subclass(subclass: &str) -> Option<RobotType> {
        match subclass.to_ascii_lowercase().as_str() {
            "pion1m" | "pion1x" | "pioneer" | "p1" => Some(P1),
            "p2dx" | "p2de" | "p2dxe" => Some(P2DX),
            "p3dx" | "p3dx-sh" | "p3-dx" => Some(P3DX),
            _ => None,
        }
    }
}

impl FromStr for RobotType {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        Self::from_subclass(s).ok_or_else(|| format!("robot type {s:?}: p1, p2dx or p3dx"))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn subclasses_pick_the_table() {
        assert_eq!(RobotType::from_subclass("pion1m"), Some(P1));
        assert_eq!(RobotType::from_subclass("pion1x"), Some(P1));
        assert_eq!(RobotType::from_subclass("P2DE"), Some(P2DX));
        assert_eq!(RobotType::from_subclass("p3dx"), Some(P3DX));
        assert_eq!(RobotType::from_subclass("amigo"), None);
        // A Pioneer 1's empty sonar: about 20185 raw = 3.5 m.
        assert!((20185.0 * P1.range_conv - 3500.0).abs() < 1.0);
        assert!((P1.angle_conv - 2.0 * std::f64::consts::PI / 1024.0).abs() < 1e-6);
    }
}
