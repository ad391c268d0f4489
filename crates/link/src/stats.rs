//! Per-cycle timing statistics and the run's summary.

use crate::robot::WireCounters;
use serde::Serialize;

/// Quantiles of a series of durations, s.
#[derive(Debug, Clone, Copy, Default, Serialize, PartialEq)]
pub struct Timing {
    /// Mean.
    pub mean: f64,
    /// Median.
    pub p50: f64,
    /// 99th percentile.
    pub p99: f64,
    /// Largest.
    pub max: f64,
}

/// A bounded record of durations (the most recent `CAP`), for quantiles.
#[derive(Debug, Clone, Default)]
pub struct Series {
    v: Vec<f64>,
    next: usize,
    sum: f64,
    n: u64,
    max: f64,
}

const CAP: usize = 100_000;

impl Series {
    /// Record one duration.
    pub fn push(&mut self, d: f64) {
        self.sum += d;
        self.n += 1;
        self.max = self.max.max(d);
        if self.v.len() < CAP {
            self.v.push(d);
        } else {
            self.v[self.next] = d;
            self.next = (self.next + 1) % CAP;
        }
    }

    /// The quantiles so far.
    pub fn timing(&self) -> Timing {
        if self.n == 0 {
            return Timing::default();
        }
        let mut s = self.v.clone();
        s.sort_by(f64::total_cmp);
        let q = |p: f64| s[((s.len() - 1) as f64 * p).round() as usize];
        Timing {
            mean: self.sum / self.n as f64,
            p50: q(0.5),
            p99: q(0.99),
            max: self.max,
        }
    }
}

/// What a run did, printed on exit and written by `--summary`.
#[derive(Debug, Clone, Serialize)]
pub struct Summary {
    /// The link binary.
    pub link: String,
    /// The behaviour.
    pub behaviour: String,
    /// Learning on.
    pub learning: bool,
    /// Control cycles run.
    pub cycles: u64,
    /// Cycle start to next cycle start, s.
    pub period: Timing,
    /// Time each cycle spent on the wire and in the controller, s.
    pub busy: Timing,
    /// Cycles whose frame carried a collision.
    pub collision_cycles: u64,
    /// Collision onsets (every cycle's frame, escapes included).
    pub collision_events: u64,
    /// Collision UCS events the controller learned from (onsets among the
    /// frames it was given): what `--collisions` and section 5 count.
    pub training_collisions: u64,
    /// Cycles in contact during explore's get-free manoeuvre (never training collisions).
    pub manoeuvre_contacts: u64,
    /// Wire counters.
    pub wire: WireCounters,
    /// (bytes out + bytes in) per cycle.
    pub bytes_per_cycle: f64,
    /// Why the loop ended.
    pub cause: String,
    /// The link's own notes (how the stop was confirmed, what was refused).
    pub notes: Vec<String>,
    /// The process's exit code.
    pub exit_code: i32,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quantiles_of_a_known_series() {
        let mut s = Series::default();
        for k in 1..=100 {
            s.push(k as f64);
        }
        let t = s.timing();
        assert_eq!((t.mean, t.p50, t.max), (50.5, 51.0, 100.0));
        assert_eq!(t.p99, 99.0);
        assert_eq!(Series::default().timing(), Timing::default());
    }
}
