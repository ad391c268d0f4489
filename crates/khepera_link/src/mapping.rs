//! Between SI and the Khepera's units (docs/protocols.md section 1): speed 1 unit
//! = 1 pulse per 10 ms = 8 mm/s; odometry 0.08 mm per pulse; 53 mm wheel
//! base. Wheel speeds are quantised with error diffusion (operant-link's
//! `Quantiser`).

use operant_link::Pose;
use operant_link::quantise::Quantiser;

/// m/s per speed unit.
pub const SPEED_UNIT: f64 = 0.008;
/// m per odometry pulse.
pub const PULSE: f64 = 0.000_08;
/// Wheel base, m.
pub const WHEEL_BASE: f64 = 0.053;

/// The Khepera's quantiser: units of 8 mm/s, at most `max`.
pub fn quantiser(max: i32) -> Quantiser {
    Quantiser::new(SPEED_UNIT, max)
}

/// Wheel odometry from the position counters (H), wrapping at 32 bits.
#[derive(Debug, Clone, Default)]
pub struct Odometry {
    last: Option<(i32, i32)>,
    /// The pose so far, from where the counters were first read.
    pub pose: Pose,
}

impl Odometry {
    /// Integrate new counter values (exact arc per step).
    pub fn update(&mut self, left: i32, right: i32) -> Pose {
        if let Some((l0, r0)) = self.last {
            let dl = f64::from(left.wrapping_sub(l0)) * PULSE;
            let dr = f64::from(right.wrapping_sub(r0)) * PULSE;
            let ds = 0.5 * (dl + dr);
            let dth = (dr - dl) / WHEEL_BASE;
            let mid = self.pose.theta + 0.5 * dth;
            self.pose.x += ds * mid.cos();
            self.pose.y += ds * mid.sin();
            let th = self.pose.theta + dth;
            self.pose.theta = th.sin().atan2(th.cos());
        }
        self.last = Some((left, right));
        self.pose
    }
}

/// The stalled-wheels UCS: motion was asked for (at least `asked` units in
/// all) and the wheels report none.
pub fn stalled(commanded: (i32, i32), measured: (i32, i32), asked: i32) -> bool {
    commanded.0.abs() + commanded.1.abs() >= asked && measured.0 == 0 && measured.1 == 0
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_worked_example_turns_clockwise_at_three_radians_per_second() {
        // docs/protocols.md: D,10,-10 is left +80 mm/s, right -80 mm/s: omega = -160/53.
        let mut q = quantiser(127);
        assert_eq!(q.units(0.08, -0.08), (10, -10));
        let omega = (-10.0 - 10.0) * SPEED_UNIT / WHEEL_BASE;
        assert!((omega + 3.0189).abs() < 1e-3);
    }

    #[test]
    fn odometry_follows_the_counters_and_their_wrap() {
        let mut o = Odometry::default();
        o.update(0, 0);
        // 100 mm straight: 1250 pulses (docs/protocols.md's H example).
        let p = o.update(1250, 1250);
        assert!((p.x - 0.1).abs() < 1e-12 && p.y.abs() < 1e-12);
        let mut o = Odometry::default();
        o.update(i32::MAX - 100, i32::MAX - 100);
        let p = o.update(i32::MIN + 1149, i32::MIN + 1149);
        assert!((p.x - 0.1).abs() < 1e-12, "{p:?}");
        // Spinning in place: +-1250 pulses is 200 mm / 53 mm = 3.77 rad, wrapped.
        let mut o = Odometry::default();
        o.update(0, 0);
        let p = o.update(-1250, 1250);
        assert!(
            p.x.abs() < 1e-12
                && (p.theta - (0.2 / WHEEL_BASE - 2.0 * std::f64::consts::PI)).abs() < 1e-9
        );
    }

    #[test]
    fn stall_needs_asked_motion_and_no_measured_motion() {
        assert!(stalled((5, 5), (0, 0), 2));
        assert!(!stalled((5, 5), (1, 0), 2));
        assert!(!stalled((0, 1), (0, 0), 2));
    }
}
