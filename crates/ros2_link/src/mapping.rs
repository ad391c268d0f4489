//! ROS 2 messages to the controller's inputs and back: a LaserScan binned
//! into proximity CSs (the nearest valid return per bin), a Range as one
//! CS, and the controller's wheel speeds as a `cmd_vel` Twist.

use crate::msgs::{LaserScan, Range, Twist};

/// Bins over a field of view centred ahead; bin 0 is the leftmost
/// (counter-clockwise-most), as the simulator's bodies order their sensors.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Bins {
    /// How many.
    pub n: usize,
    /// The whole field of view, rad.
    pub fov: f64,
}

impl Bins {
    /// Each bin's centre angle, rad (0 ahead, counter-clockwise positive).
    pub fn centres(&self) -> Vec<f64> {
        let w = self.fov / self.n as f64;
        (0..self.n)
            .map(|i| 0.5 * self.fov - (i as f64 + 0.5) * w)
            .collect()
    }

    /// The nearest valid return in each bin, m (`None`: no return in it).
    /// A return is valid when finite and within the scan's
    /// [range_min, range_max]; rays outside the field of view are ignored.
    pub fn nearest(&self, s: &LaserScan, out: &mut Vec<Option<f64>>) {
        out.clear();
        out.resize(self.n, None);
        let half = 0.5 * self.fov;
        let w = self.fov / self.n as f64;
        let (lo, hi) = (f64::from(s.range_min), f64::from(s.range_max));
        for (k, &r) in s.ranges.iter().enumerate() {
            let r = f64::from(r);
            if !(r.is_finite() && r >= lo && r <= hi) {
                continue;
            }
            let a = wrap(f64::from(s.angle_min) + k as f64 * f64::from(s.angle_increment));
            // A ray on the edge (to f32's precision) is in.
            if a.abs() > half + 1e-6 {
                continue;
            }
            let i = (((half - a) / w) as usize).min(self.n - 1);
            if out[i].is_none_or(|d| r < d) {
                out[i] = Some(r);
            }
        }
    }
}

/// An angle in (-pi, pi].
#[inline]
fn wrap(a: f64) -> f64 {
    if a > -std::f64::consts::PI && a <= std::f64::consts::PI {
        return a;
    }
    let t = std::f64::consts::TAU;
    let w = a.rem_euclid(t);
    if w > std::f64::consts::PI { w - t } else { w }
}

/// A Range message's distance, m: below its minimum reads as the minimum,
/// `+inf` or above its maximum as nothing (`None`), NaN as nothing.
pub fn range_of(r: &Range) -> Option<f64> {
    let d = f64::from(r.range);
    if d.is_nan() || d > f64::from(r.max_range) {
        None
    } else {
        Some(d.max(f64::from(r.min_range)).max(0.0))
    }
}

/// Wheel speeds to a Twist within the limits: forward speed (m/s) and turn
/// rate (rad/s) scaled down together, so the path's curvature is kept.
pub fn twist(left: f64, right: f64, track: f64, max_speed: f64, max_turn: f64) -> Twist {
    let (v, w) = (0.5 * (left + right), (right - left) / track);
    if !(v.is_finite() && w.is_finite()) {
        return Twist::default();
    }
    let mut k: f64 = 1.0;
    if v.abs() > max_speed {
        k = k.min(max_speed / v.abs());
    }
    if w.abs() > max_turn {
        k = k.min(max_turn / w.abs());
    }
    Twist::planar(v * k, w * k)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    fn scan(ranges: Vec<f32>) -> LaserScan {
        let n = ranges.len();
        LaserScan {
            angle_min: -PI as f32,
            angle_increment: (2.0 * PI / n as f64) as f32,
            range_min: 0.05,
            range_max: 4.0,
            ranges,
            ..LaserScan::default()
        }
    }

    #[test]
    fn a_scan_bins_left_to_right_with_the_nearest_valid_return() {
        // 8 rays at -180, -135, ..., 135 degrees.
        let s = scan(vec![0.1, 0.3, 1.0, f32::NAN, 2.0, 0.01, 3.0, 9.0]);
        let b = Bins { n: 2, fov: PI };
        let mut out = vec![];
        b.nearest(&s, &mut out);
        // Left bin (0 to 90 degrees, 0 itself to the right): 0.01 below
        // range_min at 45 (dropped), 3.0 at 90. Right bin: 2.0 at 0, NaN at
        // -45, 1.0 at -90. Rays behind are outside the field of view.
        assert_eq!(out, [Some(3.0), Some(1.0)]);
        assert!((b.centres()[0] - PI / 4.0).abs() < 1e-12);
        // All round in thirds (edges at 180, 60 and -60 degrees): 9.0 beyond
        // range_max is dropped; the ray straight behind is in bin 0.
        let wide = Bins {
            n: 3,
            fov: 2.0 * PI,
        };
        wide.nearest(&s, &mut out);
        let f = |v: f32| Some(f64::from(v));
        assert_eq!(out, [f(0.1), f(2.0), f(0.3)]);
        let empty = scan(vec![]);
        b.nearest(&empty, &mut out);
        assert_eq!(out, [None, None]);
    }

    #[test]
    fn twists_keep_the_curvature_when_limited() {
        let t = twist(0.1, 0.3, 0.4, 1.0, 10.0);
        assert!((t.linear[0] - 0.2).abs() < 1e-12 && (t.angular[2] - 0.5).abs() < 1e-12);
        let t = twist(0.8, 1.2, 0.4, 0.5, 10.0);
        // v 1.0, omega 1.0: both halved.
        assert!((t.linear[0] - 0.5).abs() < 1e-12 && (t.angular[2] - 0.5).abs() < 1e-12);
        let t = twist(-0.4, 0.4, 0.4, 0.5, 1.0);
        assert_eq!(t.linear[0], 0.0);
        assert!((t.angular[2] - 1.0).abs() < 1e-12);
        assert_eq!(twist(f64::NAN, 0.0, 0.4, 1.0, 1.0), Twist::default());
    }

    #[test]
    fn ranges_follow_rep_117() {
        let r = |d: f32| Range {
            range: d,
            min_range: 0.02,
            max_range: 2.0,
            ..Range::default()
        };
        assert_eq!(range_of(&r(0.5)), Some(0.5f32 as f64));
        assert_eq!(range_of(&r(f32::NEG_INFINITY)), Some(0.02f32 as f64));
        assert_eq!(range_of(&r(f32::INFINITY)), None);
        assert_eq!(range_of(&r(f32::NAN)), None);
    }
}
