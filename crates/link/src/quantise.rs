//! Wheel speeds (m/s) to a robot's integer speed units, with error diffusion:
//! each wheel's rounding remainder is carried into the next cycle, so that
//! over a few cycles the robot moves at the speed the controller asked for
//! even when that is a fraction of a unit. Both wheels are scaled down
//! together past the limit, keeping the curvature.

/// The quantiser.
#[derive(Debug, Clone)]
pub struct Quantiser {
    unit: f64,
    max: i32,
    residual: (f64, f64),
}

impl Quantiser {
    /// `unit`: m/s per unit; `max`: the largest magnitude sent, units.
    pub fn new(unit: f64, max: i32) -> Self {
        Self {
            unit,
            max: max.max(1),
            residual: (0.0, 0.0),
        }
    }

    /// Units to send for wheel speeds (m/s), advancing the remainders. A stop
    /// is exact and clears them; NaN or infinite speeds are a stop.
    pub fn units(&mut self, left: f64, right: f64) -> (i32, i32) {
        let (l, r) = self.scaled(left, right);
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
        let (l, r) = self.scaled(left, right);
        (l.round() as i32, r.round() as i32)
    }

    /// Forget the remainders.
    pub fn reset(&mut self) {
        self.residual = (0.0, 0.0);
    }

    fn scaled(&self, left: f64, right: f64) -> (f64, f64) {
        let finite = left.is_finite() && right.is_finite();
        let (l, r) = if finite {
            (left / self.unit, right / self.unit)
        } else {
            (0.0, 0.0)
        };
        let peak = l.abs().max(r.abs());
        let max = f64::from(self.max);
        if peak > max {
            (l * max / peak, r * max / peak)
        } else {
            (l, r)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fractions_of_a_unit_average_out_over_cycles() {
        let mut q = Quantiser::new(0.008, 127);
        let (mut sl, mut sr) = (0, 0);
        for _ in 0..100 {
            let (l, r) = q.units(0.04 - 0.013, 0.04 + 0.013);
            sl += l;
            sr += r;
        }
        // 27 and 53 mm/s are 3.375 and 6.625 units of 8 mm/s.
        assert!((f64::from(sl) / 100.0 - 3.375).abs() <= 0.01, "{sl}");
        assert!((f64::from(sr) / 100.0 - 6.625).abs() <= 0.01, "{sr}");
        assert_eq!(q.units(0.0, 0.0), (0, 0), "a stop is exact");
    }

    #[test]
    fn the_limit_keeps_the_curvature_and_nan_is_a_stop() {
        let mut q = Quantiser::new(0.008, 127);
        assert_eq!(q.units(2.0, 1.0), (127, 64));
        assert_eq!(q.units(f64::NAN, 1.0), (0, 0));
        assert_eq!(q.peek(0.08, -0.08), (10, -10));
    }
}
