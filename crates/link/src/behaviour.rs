//! The behaviours every link offers, as sans-IO state machines over cycles:
//! `explore` (section 5's training protocol: core's `Trainer`, the one
//! implementation every door runs), `wander` (desired angular velocity 0)
//! and `goal X,Y` (reactive target reaching: the desired angular velocity
//! from the odometry's heading error).

use crate::robot::{Pose, Reading};
use std::str::FromStr;

/// Which behaviour.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Behaviour {
    /// Section 5's training protocol.
    Explore,
    /// Straight on unless the map deviates.
    Wander,
    /// Reach (x, y) in the odometry frame, m.
    Goal {
        /// x, m.
        x: f64,
        /// y, m.
        y: f64,
    },
}

impl FromStr for Behaviour {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "explore" => Ok(Behaviour::Explore),
            "wander" => Ok(Behaviour::Wander),
            _ => {
                let p = s
                    .strip_prefix("goal")
                    .map(|p| p.trim_start_matches([':', '=', ' ']))
                    .ok_or_else(|| {
                        format!("behaviour {s:?}: expected explore, wander or goal X,Y")
                    })?;
                let (x, y) = parse_point(p)?;
                Ok(Behaviour::Goal { x, y })
            }
        }
    }
}

/// `X,Y` in metres.
pub fn parse_point(s: &str) -> Result<(f64, f64), String> {
    let (x, y) = s
        .split_once(',')
        .ok_or_else(|| format!("goal {s:?}: expected X,Y in metres, e.g. 0.5,-0.2"))?;
    let f = |v: &str| {
        v.trim()
            .parse::<f64>()
            .ok()
            .filter(|v| v.is_finite())
            .ok_or_else(|| format!("goal {s:?}: {v:?} is not a number"))
    };
    Ok((f(x)?, f(y)?))
}

/// What to do this cycle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Plan {
    /// Step the controller toward `target_angle` and drive its wheel speeds.
    Control {
        /// Heading error to the target, rad.
        target_angle: f64,
    },
    /// Section 5's training protocol decides (the controller's trainer).
    Train,
    /// The behaviour is done (goal reached).
    Done,
}

/// A behaviour's state across cycles.
#[derive(Debug, Clone)]
pub struct State {
    behaviour: Behaviour,
    goal_tolerance: f64,
}

impl State {
    /// Start `behaviour`.
    pub fn new(behaviour: Behaviour, goal_tolerance: f64) -> Self {
        Self {
            behaviour,
            goal_tolerance,
        }
    }

    /// This cycle's plan from the frame just read.
    pub fn plan(&mut self, r: &Reading) -> Result<Plan, String> {
        match self.behaviour {
            Behaviour::Explore => Ok(Plan::Train),
            Behaviour::Wander => Ok(Plan::Control { target_angle: 0.0 }),
            Behaviour::Goal { x, y } => {
                let p: Pose = r
                    .pose
                    .ok_or("goal needs odometry, and this robot gives none")?;
                if (x - p.x).hypot(y - p.y) <= self.goal_tolerance {
                    return Ok(Plan::Done);
                }
                Ok(Plan::Control {
                    target_angle: heading_error(p, x, y),
                })
            }
        }
    }
}

/// Section 5's target angle from an odometry pose to a goal.
pub fn heading_error(p: Pose, x: f64, y: f64) -> f64 {
    operant_core::heading_error(p.x, p.y, p.theta, [x, y])
}

#[cfg(test)]
mod tests {
    use super::*;

    fn free() -> Reading {
        Reading::default()
    }

    #[test]
    fn explore_is_the_training_protocol_and_wander_steers_straight_on() {
        let mut s = State::new(Behaviour::Explore, 0.0);
        assert_eq!(s.plan(&free()).unwrap(), Plan::Train);
        let mut s = State::new(Behaviour::Wander, 0.0);
        assert_eq!(
            s.plan(&free()).unwrap(),
            Plan::Control { target_angle: 0.0 }
        );
    }

    #[test]
    fn goal_steers_by_the_heading_error_and_stops_within_tolerance() {
        let mut s = State::new(Behaviour::Goal { x: 1.0, y: 1.0 }, 0.05);
        let at = |x, y, theta| Reading {
            pose: Some(Pose { x, y, theta }),
            ..Reading::default()
        };
        let Plan::Control { target_angle, .. } = s.plan(&at(0.0, 0.0, 0.0)).unwrap() else {
            panic!()
        };
        assert!((target_angle - std::f64::consts::FRAC_PI_4).abs() < 1e-12);
        assert_eq!(s.plan(&at(0.98, 0.99, 0.0)).unwrap(), Plan::Done);
        assert!(s.plan(&free()).unwrap_err().contains("odometry"));
    }

    #[test]
    fn heading_error_wraps_into_minus_pi_to_pi() {
        // Facing -3 rad, the goal at bearing 3 rad: 6 rad to the left is
        // 2 pi - 6 = 0.28 rad to the right.
        let p = Pose {
            x: 0.0,
            y: 0.0,
            theta: -3.0,
        };
        let e = heading_error(p, 3.0f64.cos(), 3.0f64.sin());
        assert!(
            (e - (6.0 - 2.0 * std::f64::consts::PI)).abs() < 1e-12,
            "{e}"
        );
    }

    #[test]
    fn behaviours_parse_with_clear_errors() {
        assert_eq!("explore".parse::<Behaviour>(), Ok(Behaviour::Explore));
        assert_eq!(
            "goal 0.5,-0.2".parse::<Behaviour>(),
            Ok(Behaviour::Goal { x: 0.5, y: -0.2 })
        );
        assert_eq!(
            "goal:1,2".parse::<Behaviour>(),
            Ok(Behaviour::Goal { x: 1.0, y: 2.0 })
        );
        assert!(
            "fly"
                .parse::<Behaviour>()
                .unwrap_err()
                .contains("explore, wander or goal")
        );
        assert!("goal 1".parse::<Behaviour>().unwrap_err().contains("X,Y"));
        assert!(
            "goal 1,nan"
                .parse::<Behaviour>()
                .unwrap_err()
                .contains("not a number")
        );
    }
}
