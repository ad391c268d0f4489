//! When a member's token goes, whether that member left or this one lost
//! its router. A client whose router dies hears every other member's token
//! go at once, and hears them again once it is connected to another
//! router; taking their robots in between would answer them from states
//! older than their owners' (two owners for a moment, the learning of one
//! lost). So a departure counts only when this member's own link to the
//! zenoh network stayed up around it ([`SETTLE`] either side), and
//! otherwise only if the member is still gone [`REJOIN`] after the link
//! came back.

use std::collections::HashMap;
use std::time::{Duration, Instant};

/// How long a departure waits, and how far from a change of this member's
/// own link it must be, to count at once.
pub const SETTLE: Duration = Duration::from_millis(300);

/// How long after this member's link came back a member heard gone around
/// the change must still be gone to count (the others reconnect too).
pub const REJOIN: Duration = Duration::from_millis(1500);

/// Departures heard and not yet counted, and this member's links to
/// routers.
#[derive(Debug)]
pub struct Departures {
    pending: HashMap<String, Instant>,
    routers: usize,
    changed: Option<Instant>,
}

impl Departures {
    /// A member joining with `routers` links to routers open.
    pub fn new(routers: usize) -> Self {
        Self {
            pending: HashMap::new(),
            routers,
            changed: None,
        }
    }

    /// `member`'s token went at `now`.
    pub fn gone(&mut self, member: &str, now: Instant) {
        self.pending.entry(member.to_string()).or_insert(now);
    }

    /// `member`'s token is there (again): a pending departure is void.
    pub fn back(&mut self, member: &str) {
        self.pending.remove(member);
    }

    /// A link of this member's to a router closed (`up` false) or opened at
    /// `now`. Any closing is a change (tokens routed through it go); an
    /// opening is one when it ends a time with no router.
    pub fn link(&mut self, up: bool, now: Instant) {
        if up {
            self.routers += 1;
            if self.routers == 1 {
                self.changed = Some(now);
            }
        } else {
            self.routers = self.routers.saturating_sub(1);
            self.changed = Some(now);
        }
    }

    /// Whether a link to a router is up now.
    pub fn attached(&self) -> bool {
        self.routers > 0
    }

    /// The departures that count at `now`, taken out of the pending ones.
    pub fn due(&mut self, now: Instant) -> Vec<String> {
        if !self.attached() {
            return Vec::new();
        }
        let changed = self.changed;
        let counts = |heard: Instant| match changed {
            // The link changed near the departure, or after it: the member
            // must still be gone a while after the link came back.
            Some(c) if c + SETTLE > heard => now >= c + REJOIN,
            _ => now >= heard + SETTLE,
        };
        let mut due: Vec<String> = self
            .pending
            .iter()
            .filter(|(_, heard)| counts(**heard))
            .map(|(m, _)| m.clone())
            .collect();
        due.sort();
        for m in &due {
            self.pending.remove(m);
        }
        due
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn at(base: Instant, ms: u64) -> Instant {
        base + Duration::from_millis(ms)
    }

    #[test]
    fn a_departure_on_a_steady_link_counts_after_settling() {
        let t = Instant::now();
        let mut d = Departures::new(1);
        d.gone("s2", at(t, 1000));
        assert!(d.due(at(t, 1299)).is_empty(), "not before SETTLE");
        assert_eq!(d.due(at(t, 1300)), ["s2"]);
        assert!(d.due(at(t, 5000)).is_empty(), "counted once");
    }

    #[test]
    fn departures_heard_as_this_members_router_dies_wait_for_the_rejoin() {
        // r1 dies: the tokens go, then the link closes (or the other way
        // round), and the link comes back through r2 0.2 s later.
        for (gone, closed) in [(1000, 1001), (1001, 1000)] {
            let t = Instant::now();
            let mut d = Departures::new(1);
            d.gone("s3", at(t, gone));
            d.link(false, at(t, closed));
            assert!(d.due(at(t, 1150)).is_empty(), "cut off: nothing counts");
            d.link(true, at(t, 1200));
            assert!(
                d.due(at(t, 1600)).is_empty(),
                "not at SETTLE: {gone} {closed}"
            );
            assert!(d.due(at(t, 2699)).is_empty(), "not before REJOIN");
            assert_eq!(d.due(at(t, 2700)), ["s3"], "still gone after REJOIN");
        }
    }

    #[test]
    fn a_member_heard_again_after_the_rejoin_never_departs() {
        let t = Instant::now();
        let mut d = Departures::new(1);
        d.link(false, at(t, 1000));
        d.gone("s3", at(t, 1000));
        d.gone("s1", at(t, 1000));
        d.link(true, at(t, 1200));
        d.back("s3");
        assert_eq!(d.due(at(t, 3000)), ["s1"]);
    }

    #[test]
    fn a_departure_long_after_the_link_came_back_counts_at_once() {
        let t = Instant::now();
        let mut d = Departures::new(1);
        d.link(false, at(t, 1000));
        d.link(true, at(t, 1200));
        d.gone("s2", at(t, 5000));
        assert_eq!(d.due(at(t, 5300)), ["s2"]);
    }

    #[test]
    fn a_second_router_opening_changes_nothing_and_one_closing_does() {
        let t = Instant::now();
        let mut d = Departures::new(1);
        d.link(true, at(t, 1000));
        d.gone("s2", at(t, 1000));
        assert_eq!(d.due(at(t, 1300)), ["s2"]);
        d.link(false, at(t, 2000));
        assert!(d.attached(), "one router left");
        d.gone("s3", at(t, 2000));
        assert!(d.due(at(t, 2300)).is_empty());
        assert_eq!(d.due(at(t, 3500)), ["s3"]);
    }

    #[test]
    fn nothing_counts_without_a_router() {
        let t = Instant::now();
        let mut d = Departures::new(0);
        d.gone("s2", at(t, 1000));
        assert!(d.due(at(t, 9000)).is_empty());
        d.link(true, at(t, 9000));
        assert!(
            d.due(at(t, 9300)).is_empty(),
            "the others may be reconnecting too"
        );
        assert_eq!(d.due(at(t, 10500)), ["s2"]);
    }
}
