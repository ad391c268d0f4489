//! The stalled-wheels collision UCS for a vehicle with inertia, sans-IO.
//!
//! A real rover reaches a new speed in a few tenths of a second (ArduPilot's
//! SITL rover in 0.5-0.8 s), so "moving at under a quarter of the speed
//! asked" is true at every start. Here the speed asked goes through a
//! first-order response, `de/dt = (c - e) / tau`, and the vehicle stalls when
//! its signed speed along the command stays under `ratio` of that expected
//! speed for `window` seconds. `tau` is given or learned from the vehicle's
//! own speed after each change of command (a blocked vehicle, whose speed
//! does not move at all, teaches nothing).

/// How the stall is judged.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StallSpec {
    /// Stalled below this fraction of the expected speed.
    pub ratio: f64,
    /// ... for at least this long, s (the settling time).
    pub window: f64,
    /// The vehicle's time constant, s; `None`: learned, from [`INITIAL_RESPONSE`].
    pub response: Option<f64>,
    /// Expected speeds under this are not judged (a stop, a turn in place).
    pub least: f64,
}

/// The time constant a learned response starts from, s.
pub const INITIAL_RESPONSE: f64 = 0.3;
/// The learned time constant's range, s: the upper bound keeps a vehicle
/// that pushes slowly against a wall from teaching that it is merely slow.
pub const RESPONSE_RANGE: (f64, f64) = (0.02, 1.0);

impl Default for StallSpec {
    /// A quarter of the expected forward speed for 0.3 s, the response learned.
    fn default() -> Self {
        Self {
            ratio: 0.25,
            window: 0.3,
            response: None,
            least: 0.05,
        }
    }
}

impl StallSpec {
    /// Check the values a user gives.
    pub fn check(&self) -> Result<(), String> {
        if !(self.ratio > 0.0 && self.ratio < 1.0) {
            return Err(format!("stall ratio {}: between 0 and 1", self.ratio));
        }
        if !(self.window >= 0.0 && self.window.is_finite()) {
            return Err(format!("stall window {} s: 0 or more", self.window));
        }
        if let Some(t) = self.response
            && !(t > 0.0 && t.is_finite())
        {
            return Err(format!("response time {t} s: more than 0"));
        }
        Ok(())
    }
}

/// One speed's stall detector (forward speed, or a turn rate).
#[derive(Debug, Clone)]
pub struct Stall {
    spec: StallSpec,
    commanded: f64,
    expected: f64,
    tau: f64,
    last: Option<f64>,
    below: f64,
}

impl Stall {
    /// A vehicle at rest.
    pub fn new(spec: StallSpec) -> Self {
        Self {
            spec,
            commanded: 0.0,
            expected: 0.0,
            tau: spec.response.unwrap_or(INITIAL_RESPONSE),
            last: None,
            below: 0.0,
        }
    }

    /// The speed just commanded (signed).
    pub fn command(&mut self, v: f64) {
        self.commanded = if v.is_finite() { v } else { 0.0 };
    }

    /// The time constant in use, s.
    pub fn response(&self) -> f64 {
        self.tau
    }

    /// `dt` seconds under the current command have passed and the vehicle
    /// reports `measured` (signed; `None`: no report): true while stalled.
    pub fn cycle(&mut self, measured: Option<f64>, dt: f64) -> bool {
        let dt = if dt.is_finite() { dt.max(0.0) } else { 0.0 };
        let measured = measured.filter(|v| v.is_finite());
        let c = self.commanded;
        if self.spec.response.is_none()
            && let (Some(v0), Some(v1)) = (self.last, measured)
            && dt > 0.0
        {
            // One step of a first-order response: (c - v1) = (c - v0) exp(-dt / tau).
            let (a, b) = (c - v0, c - v1);
            if a.abs() >= self.spec.least.max(0.2 * c.abs()) {
                let r = b / a;
                if r > 0.02 && r < 0.98 {
                    let (lo, hi) = RESPONSE_RANGE;
                    let t = (-dt / r.ln()).clamp(lo, hi);
                    self.tau = (0.8 * self.tau.ln() + 0.2 * t.ln()).exp().clamp(lo, hi);
                }
            }
        }
        self.last = measured;
        self.expected = c + (self.expected - c) * (-dt / self.tau).exp();
        let e = self.expected;
        let Some(v) = measured else {
            self.below = 0.0;
            return false;
        };
        if e.abs() < self.spec.least || c * e <= 0.0 {
            self.below = 0.0;
            return false;
        }
        if v * e.signum() < self.spec.ratio * e.abs() {
            self.below += dt;
        } else {
            self.below = 0.0;
        }
        self.below >= self.spec.window - 1e-9
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A vehicle whose speed follows the command with time constant `tau`
    /// (0: at once), `blocked` after `from` cycles; cycles of 0.1 s. Returns
    /// the cycles at which the detector said stalled.
    fn drive(
        tau: f64,
        spec: StallSpec,
        commands: &[f64],
        blocked_from: Option<usize>,
    ) -> Vec<usize> {
        let mut s = Stall::new(spec);
        let mut v = 0.0;
        let mut stalled = vec![];
        for (k, &c) in commands.iter().enumerate() {
            s.command(c);
            v = if tau == 0.0 {
                c
            } else {
                c + (v - c) * (-0.1f64 / tau).exp()
            };
            if blocked_from.is_some_and(|b| k >= b) {
                v = 0.0;
            }
            if s.cycle(Some(v), 0.1) {
                stalled.push(k);
            }
        }
        stalled
    }

    fn starts_and_stops() -> Vec<f64> {
        // Forward, back (the get-free manoeuvre's), turn in place, forward.
        [&[0.2; 20][..], &[-0.2; 20], &[0.0; 10], &[0.2; 20]].concat()
    }

    #[test]
    fn a_vehicle_with_inertia_is_not_stalled_at_a_start_or_a_reversal() {
        for tau in [0.0, 0.1, 0.3, 0.6, 1.0] {
            let hits = drive(tau, StallSpec::default(), &starts_and_stops(), None);
            assert!(hits.is_empty(), "tau {tau}: stalled at {hits:?}");
        }
    }

    #[test]
    fn the_old_test_fired_at_every_start_of_a_slow_vehicle() {
        // The test as it was: no response model, no window, speeds by magnitude.
        let old = StallSpec {
            window: 0.0,
            response: Some(1e-6),
            ..StallSpec::default()
        };
        let hits = drive(0.6, old, &starts_and_stops(), None);
        assert!(hits.contains(&0) && hits.contains(&50), "{hits:?}");
    }

    #[test]
    fn a_blocked_vehicle_is_stalled_within_a_second_whatever_it_learned() {
        for tau in [0.0, 0.3, 1.0] {
            let mut commands = starts_and_stops();
            commands.extend([0.2; 30]);
            let hits = drive(tau, StallSpec::default(), &commands, Some(70));
            assert!(
                hits.first().is_some_and(|&k| (70..80).contains(&k)),
                "tau {tau}: {hits:?}"
            );
            assert!(hits.iter().all(|&k| k >= 70));
            // Blocked from rest, too.
            let hits = drive(tau, StallSpec::default(), &[0.2; 20], Some(0));
            assert!(hits.first().is_some_and(|&k| k < 10), "tau {tau}: {hits:?}");
        }
    }

    #[test]
    fn still_reversing_is_not_moving_forward() {
        // Backing at 0.2 m/s, then asked forward: a vehicle that goes on
        // reversing is stalled though its speed's magnitude is full.
        let mut s = Stall::new(StallSpec::default());
        s.command(-0.2);
        for _ in 0..20 {
            assert!(!s.cycle(Some(-0.2), 0.1));
        }
        s.command(0.2);
        let hits: Vec<bool> = (0..10).map(|_| s.cycle(Some(-0.2), 0.1)).collect();
        assert!(hits.iter().any(|&h| h), "{hits:?}");
    }

    #[test]
    fn the_response_is_learned_from_the_vehicle_and_blocking_teaches_nothing() {
        let mut s = Stall::new(StallSpec::default());
        let mut v = 0.0;
        for c in [[0.2; 15], [-0.2; 15], [0.3; 15], [0.0; 15]].concat() {
            s.command(c);
            v = c + (v - c) * (-0.1f64 / 0.6).exp();
            s.cycle(Some(v), 0.1);
        }
        assert!((s.response() - 0.6).abs() < 0.05, "{}", s.response());
        let before = s.response();
        s.command(0.2);
        for _ in 0..50 {
            s.cycle(Some(0.0), 0.1);
        }
        assert_eq!(s.response(), before);
        // Given, it is kept.
        let mut g = Stall::new(StallSpec {
            response: Some(0.5),
            ..StallSpec::default()
        });
        g.command(0.2);
        g.cycle(Some(0.2), 0.1);
        assert_eq!(g.response(), 0.5);
    }

    #[test]
    fn no_report_and_bad_numbers_are_not_stalls() {
        let mut s = Stall::new(StallSpec::default());
        s.command(f64::NAN);
        assert!(!s.cycle(Some(0.0), 0.1));
        s.command(0.2);
        for _ in 0..10 {
            assert!(!s.cycle(None, 0.1));
            assert!(!s.cycle(Some(f64::INFINITY), f64::NAN));
        }
        assert!(StallSpec::default().check().is_ok());
        assert!(
            StallSpec {
                ratio: 1.5,
                ..StallSpec::default()
            }
            .check()
            .is_err()
        );
        assert!(
            StallSpec {
                response: Some(0.0),
                ..StallSpec::default()
            }
            .check()
            .is_err()
        );
    }
}
