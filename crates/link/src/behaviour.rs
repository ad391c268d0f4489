//! The behaviours every link offers, as sans-IO state machines over cycles:
//! `explore` (section 5's training: each angular-map node driven in turn
//! until a collision, then a get-free manoeuvre and the next node),
//! `wander` (desired angular velocity 0) and `goal X,Y` (reactive target
//! reaching: the desired angular velocity from the odometry's heading error).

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

/// How explore gets free after a collision and when it hands over to the next node.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ExploreConfig {
    /// Cycles a node stays on without a collision.
    pub node_cycles: usize,
    /// Cycles backing off after a collision.
    pub back_cycles: usize,
    /// Cycles turning in place through 180 degrees (the turn is 90 to 270
    /// degrees, drawn from the seed, as in the simulator).
    pub half_turn_cycles: usize,
    /// Wheel speed while getting free, m/s.
    pub speed: f64,
    /// Seed of the turn angles.
    pub seed: u64,
}

/// What to do this cycle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Plan {
    /// Step the controller toward `target_angle`, or with node `node` turned
    /// on (explore), and drive its wheel speeds, unless `escape` is set: then
    /// the controller still learns from this frame but the wheels start the
    /// get-free manoeuvre (the frame was a collision).
    Control {
        /// Heading error to the target, rad.
        target_angle: f64,
        /// Section 5's turned-on node.
        node: Option<usize>,
        /// The wheels get free instead of following the controller.
        escape: Option<(f64, f64)>,
    },
    /// Getting free: these wheel speeds, the controller not stepped.
    Move(f64, f64),
    /// The behaviour is done (goal reached).
    Done,
}

/// A behaviour's state across cycles.
#[derive(Debug, Clone)]
pub struct State {
    behaviour: Behaviour,
    explore: ExploreConfig,
    nodes: usize,
    /// The node turned on now (explore).
    pub node: usize,
    on_node: usize,
    escape_left: usize,
    back_left: usize,
    turn_sign: f64,
    rng: u64,
    goal_tolerance: f64,
}

impl State {
    /// Start `behaviour` on a map of `nodes` nodes.
    pub fn new(
        behaviour: Behaviour,
        explore: ExploreConfig,
        nodes: usize,
        goal_tolerance: f64,
    ) -> Self {
        Self {
            behaviour,
            explore,
            nodes: nodes.max(1),
            node: 0,
            on_node: 0,
            escape_left: 0,
            back_left: 0,
            turn_sign: 1.0,
            rng: explore.seed ^ 0x9E37_79B9_7F4A_7C15,
            goal_tolerance,
        }
    }

    /// True while the get-free manoeuvre runs.
    pub fn escaping(&self) -> bool {
        self.escape_left > 0
    }

    fn uniform(&mut self) -> f64 {
        // splitmix64: deterministic, seeded by the caller.
        self.rng = self.rng.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.rng;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    }

    fn next_node(&mut self) {
        self.node = (self.node + 1) % self.nodes;
        self.on_node = 0;
    }

    fn escape_move(&mut self) -> (f64, f64) {
        let v = self.explore.speed;
        self.escape_left -= 1;
        if self.back_left > 0 {
            self.back_left -= 1;
            (-v, -v)
        } else {
            (-v * self.turn_sign, v * self.turn_sign)
        }
    }

    /// This cycle's plan from the frame just read.
    pub fn plan(&mut self, r: &Reading) -> Result<Plan, String> {
        match self.behaviour {
            Behaviour::Wander => Ok(Plan::Control {
                target_angle: 0.0,
                node: None,
                escape: None,
            }),
            Behaviour::Goal { x, y } => {
                let p: Pose = r
                    .pose
                    .ok_or("goal needs odometry, and this robot gives none")?;
                if (x - p.x).hypot(y - p.y) <= self.goal_tolerance {
                    return Ok(Plan::Done);
                }
                Ok(Plan::Control {
                    target_angle: heading_error(p, x, y),
                    node: None,
                    escape: None,
                })
            }
            Behaviour::Explore => {
                if self.escape_left > 0 {
                    let (l, r) = self.escape_move();
                    return Ok(Plan::Move(l, r));
                }
                let node = self.node;
                if r.collision {
                    // Back off, then turn in place 90 to 270 degrees.
                    let e = self.explore;
                    let turn = (self.uniform() + 0.5) * e.half_turn_cycles as f64;
                    self.turn_sign = if self.uniform() < 0.5 { 1.0 } else { -1.0 };
                    self.back_left = e.back_cycles;
                    self.escape_left = e.back_cycles + (turn.ceil() as usize).max(1);
                    let first = self.escape_move();
                    self.next_node();
                    return Ok(Plan::Control {
                        target_angle: 0.0,
                        node: Some(node),
                        escape: Some(first),
                    });
                }
                self.on_node += 1;
                if self.on_node >= self.explore.node_cycles.max(1) {
                    self.next_node();
                }
                Ok(Plan::Control {
                    target_angle: 0.0,
                    node: Some(node),
                    escape: None,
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

    fn cfg() -> ExploreConfig {
        ExploreConfig {
            node_cycles: 3,
            back_cycles: 2,
            half_turn_cycles: 4,
            speed: 0.04,
            seed: 7,
        }
    }

    fn free() -> Reading {
        Reading::default()
    }

    fn hit() -> Reading {
        Reading {
            collision: true,
            ..Reading::default()
        }
    }

    #[test]
    fn explore_turns_on_each_node_in_turn_and_hands_over_after_the_time_limit() {
        let mut s = State::new(Behaviour::Explore, cfg(), 5, 0.0);
        let nodes: Vec<_> = (0..7)
            .map(|_| match s.plan(&free()).unwrap() {
                Plan::Control { node, escape, .. } => {
                    assert!(escape.is_none());
                    node.unwrap()
                }
                p => panic!("{p:?}"),
            })
            .collect();
        assert_eq!(nodes, [0, 0, 0, 1, 1, 1, 2]);
    }

    #[test]
    fn a_collision_is_learned_from_then_the_robot_backs_off_turns_and_takes_the_next_node() {
        let mut s = State::new(Behaviour::Explore, cfg(), 5, 0.0);
        s.plan(&free()).unwrap();
        let Plan::Control {
            node: Some(0),
            escape: Some((l, r)),
            ..
        } = s.plan(&hit()).unwrap()
        else {
            panic!()
        };
        assert!(l < 0.0 && r < 0.0, "backs off first");
        let mut moves = vec![];
        while s.escaping() {
            match s.plan(&free()).unwrap() {
                Plan::Move(l, r) => moves.push((l, r)),
                p => panic!("{p:?}"),
            }
        }
        assert_eq!(moves[0], (-0.04, -0.04));
        let turns = &moves[1..];
        assert!(!turns.is_empty() && turns.len() <= 6, "{}", turns.len());
        assert!(
            turns.iter().all(|&(l, r)| l == -r && l != 0.0),
            "turns in place"
        );
        assert!(matches!(
            s.plan(&free()).unwrap(),
            Plan::Control { node: Some(1), .. }
        ));
    }

    #[test]
    fn the_same_seed_gives_the_same_escapes() {
        let run = |seed| {
            let mut s = State::new(Behaviour::Explore, ExploreConfig { seed, ..cfg() }, 5, 0.0);
            let mut out = vec![];
            for k in 0..200 {
                let r = if k % 9 == 0 { hit() } else { free() };
                out.push(format!("{:?}", s.plan(&r)));
            }
            out
        };
        assert_eq!(run(3), run(3));
        assert_ne!(run(3), run(4));
    }

    #[test]
    fn goal_steers_by_the_heading_error_and_stops_within_tolerance() {
        let mut s = State::new(Behaviour::Goal { x: 1.0, y: 1.0 }, cfg(), 5, 0.05);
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
