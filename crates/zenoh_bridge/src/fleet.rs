//! Several services, one fleet: which live service owns a robot. Rendezvous
//! (highest-random-weight) hashing of the robot id over the services' fleet
//! ids, so every service that sees the same members picks the same owner,
//! and a service joining or leaving moves only its own share of the robots.

use std::collections::BTreeSet;

/// The live members as one service sees them (itself always among them).
#[derive(Debug, Clone)]
pub struct Fleet {
    me: String,
    live: BTreeSet<String>,
}

impl Fleet {
    /// A fleet of one: the service `me`.
    pub fn new(me: &str) -> Self {
        Self {
            me: me.to_string(),
            live: BTreeSet::from([me.to_string()]),
        }
    }

    /// This service's fleet id.
    pub fn me(&self) -> &str {
        &self.me
    }

    /// A member appeared (its liveliness token); true if it is new.
    pub fn join(&mut self, service: &str) -> bool {
        self.live.insert(service.to_string())
    }

    /// A member's token went (it stopped, died, or is cut off); true if it
    /// was a member. This service never leaves its own view.
    pub fn leave(&mut self, service: &str) -> bool {
        service != self.me && self.live.remove(service)
    }

    /// Whether `service` is a live member.
    pub fn is_live(&self, service: &str) -> bool {
        self.live.contains(service)
    }

    /// The live members.
    pub fn members(&self) -> impl Iterator<Item = &str> {
        self.live.iter().map(String::as_str)
    }

    /// The member that owns `robot`: the highest weight (ties, which need a
    /// 64-bit collision, to the smaller id).
    pub fn owner(&self, robot: &str) -> &str {
        self.live
            .iter()
            .map(|s| (weight(s, robot), s))
            .max_by(|a, b| a.0.cmp(&b.0).then(b.1.cmp(a.1)))
            .map_or(self.me.as_str(), |(_, s)| s.as_str())
    }

    /// Whether this service owns `robot`.
    pub fn owns(&self, robot: &str) -> bool {
        self.owner(robot) == self.me
    }
}

/// A service's weight for a robot: FNV-1a over both ids (a separator
/// between them), then SplitMix64's finaliser to spread FNV's low bits. The
/// same on every machine and in every process.
pub fn weight(service: &str, robot: &str) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in service.bytes().chain([0xff]).chain(robot.bytes()) {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    h = (h ^ (h >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    h = (h ^ (h >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    h ^ (h >> 31)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn fleet(me: &str, others: &[&str]) -> Fleet {
        let mut f = Fleet::new(me);
        for o in others {
            f.join(o);
        }
        f
    }

    fn robots(n: usize) -> Vec<String> {
        (0..n).map(|i| format!("robot-{i}")).collect()
    }

    #[test]
    fn every_member_with_the_same_view_picks_the_same_single_owner() {
        let ids = ["a", "b", "c"];
        let views: Vec<Fleet> = ids.iter().map(|me| fleet(me, &ids)).collect();
        for r in robots(1000) {
            let owners: Vec<&str> = views.iter().map(|f| f.owner(&r)).collect();
            assert!(owners.windows(2).all(|w| w[0] == w[1]), "{r}: {owners:?}");
            assert_eq!(views.iter().filter(|f| f.owns(&r)).count(), 1, "{r}");
        }
    }

    #[test]
    fn shares_are_even_and_a_joining_or_leaving_member_moves_only_its_share() {
        let rs = robots(3000);
        let three = fleet("a", &["b", "c"]);
        for s in ["a", "b", "c"] {
            let n = rs.iter().filter(|r| three.owner(r) == s).count();
            assert!((850..=1150).contains(&n), "{s} owns {n} of 3000");
        }
        let four = fleet("a", &["b", "c", "d"]);
        for r in &rs {
            let (before, after) = (three.owner(r), four.owner(r));
            // A robot moves only to the newcomer.
            assert!(before == after || after == "d", "{r}: {before} -> {after}");
        }
        let moved = rs.iter().filter(|r| four.owner(r) == "d").count();
        assert!((600..=900).contains(&moved), "{moved} of 3000 moved to d");
        let mut two = three.clone();
        assert!(two.leave("c"));
        for r in &rs {
            if three.owner(r) != "c" {
                assert_eq!(
                    two.owner(r),
                    three.owner(r),
                    "{r} moved though c did not own it"
                );
            }
        }
    }

    #[test]
    fn a_service_never_leaves_its_own_view_and_alone_owns_everything() {
        let mut f = fleet("a", &["b"]);
        assert!(!f.leave("a"));
        assert!(f.leave("b") && !f.leave("b"));
        assert!(robots(100).iter().all(|r| f.owns(r)));
        assert_eq!(f.members().collect::<Vec<_>>(), ["a"]);
    }

    #[test]
    fn weights_are_fixed_across_builds() {
        // A change here re-deals every robot of a running mixed-version fleet.
        // The value is FNV-1a + SplitMix64 computed apart (in Python).
        assert_eq!(weight("a", "r"), weight("a", "r"));
        assert_ne!(weight("a", "r"), weight("r", "a"));
        assert_ne!(weight("ab", "c"), weight("a", "bc"));
        assert_eq!(weight("service-1", "khepera-7"), 0xfeee_aa33_00a6_4189);
    }
}
