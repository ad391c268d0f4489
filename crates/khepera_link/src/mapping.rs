//! Between SI and the Khepera's units (PROTOCOLS.md section 1): speed 1 unit
//! = 1 pulse per 10 ms = 8 mm/s; odometry 0.08 mm per pulse; 53 mm wheel
//! base. Wheel speeds are quantised with error diffusion, so that over a few
//! cycles the robot moves at the speed the controller asked for even when
//! that is a fraction of a unit.

use operant_link::Pose;

/// m/s per speed unit.
pub const SPEED_UNIT: f64 = 0.008;
/// m per odometry pulse.
pub const PULSE: f64 = 0.000_08;
/// Wheel base, m.
pub const WHEEL_BASE: f64 = 0.053;

/// Quantises wheel speeds to units, carrying each wheel's remainder into the
/// next cycle; both wheels are scaled down together past `max` (keeping the curvature).
#[derive(Debug, Clone, Default)]
pub struct Quantiser {
    residual: (f64, f64),
    /// Largest magnitude in units.
    pub max: i32,
}

impl Quantiser {
    /// A quantiser limited to `max` units.
    pub fn new(max: i32) -> Self {
        Self {
            residual: (0.0, 0.0),
            max: max.max(1),
        }
    }

    /// Units to send for wheel speeds (m/s), advancing the remainders.
    pub fn units(&mut self, left: f64, right: f64) -> (i32, i32) {
        let (l, r) = scaled(left, right, self.max);
        if l == 0.0 && r == 0.0 {
            self.residual = (0.0, 0.0);
            return (0, 0);
        }
        let (el, er) = (l + self.residual.0, r + self.residual.1);
        let max = f64::from(self.max);
        let (ql, qr) = (el.round().clamp(-max, max), er.round().clamp(-max, max));
        self.residual = (el - ql, er - qr);
        (ql as i32, qr as i32)
    }

    /// Units without error diffusion (for `--dry-run` descriptions).
    pub fn peek(&self, left: f64, right: f64) -> (i32, i32) {
        let (l, r) = scaled(left, right, self.max);
        (l.round() as i32, r.round() as i32)
    }
}

fn scaled(left: f64, right: f64, max: i32) -> (f64, f64) {
    let f = |v: f64| if v.is_finite() { v / SPEED_UNIT } else { 0.0 };
    let (l, r) = (f(left), f(right));
    let peak = l.abs().max(r.abs());
    let max = f64::from(max);
    if peak > max {
        (l * max / peak, r * max / peak)
    } else {
        (l, r)
    }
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
        // PROTOCOLS.md: D,10,-10 is left +80 mm/s, right -80 mm/s: omega = -160/53.
        let mut q = Quantiser::new(127);
        assert_eq!(q.units(0.08, -0.08), (10, -10));
        let omega = (-10.0 - 10.0) * SPEED_UNIT / WHEEL_BASE;
        assert!((omega + 3.0189).abs() < 1e-3);
    }

    #[test]
    fn fractions_of_a_unit_average_out_over_cycles() {
        let mut q = Quantiser::new(127);
        let (mut sl, mut sr) = (0, 0);
        for _ in 0..100 {
            let (l, r) = q.units(0.04 - 0.013, 0.04 + 0.013);
            sl += l;
            sr += r;
        }
        // 27 and 53 mm/s are 3.375 and 6.625 units.
        assert!((f64::from(sl) / 100.0 - 3.375).abs() <= 0.01, "{sl}");
        assert!((f64::from(sr) / 100.0 - 6.625).abs() <= 0.01, "{sr}");
        assert_eq!(q.units(0.0, 0.0), (0, 0), "a stop is exact");
    }

    #[test]
    fn the_limit_keeps_the_curvature_and_nan_is_a_stop() {
        let mut q = Quantiser::new(127);
        assert_eq!(q.units(2.0, 1.0), (127, 64));
        assert_eq!(q.units(f64::NAN, f64::INFINITY), (0, 0));
    }

    #[test]
    fn odometry_follows_the_counters_and_their_wrap() {
        let mut o = Odometry::default();
        o.update(0, 0);
        // 100 mm straight: 1250 pulses (PROTOCOLS.md's H example).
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
