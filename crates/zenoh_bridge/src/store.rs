//! The fleet's shared states as a zenoh storage holds them: the newest copy
//! of each robot's (`SharedState::newest`), answering gets on
//! `<prefix>/<robot>/snapshot`. Every fleet service holds one, and so may a
//! router (`operant-zenoh store`), so that no single process holds a
//! robot's only copy.

use operant_zenoh_wire::messages::SharedState;
use std::collections::HashMap;

/// The newest shared state of each robot.
#[derive(Debug, Default)]
pub struct Store {
    states: HashMap<String, SharedState>,
}

impl Store {
    /// Keep `s` if it is newer than the copy held (more frames; of equal
    /// frames, released beats held): true if kept.
    pub fn insert(&mut self, s: SharedState) -> bool {
        let newer = self
            .states
            .get(&s.robot)
            .is_none_or(|old| (s.frames, s.released) > (old.frames, old.released));
        if newer {
            self.states.insert(s.robot.clone(), s);
        }
        newer
    }

    /// A robot's copy.
    pub fn get(&self, robot: &str) -> Option<&SharedState> {
        self.states.get(robot)
    }

    /// Every copy, for gets with wildcards.
    pub fn all(&self) -> impl Iterator<Item = &SharedState> {
        self.states.values()
    }

    /// How many robots' states are held.
    pub fn len(&self) -> usize {
        self.states.len()
    }

    /// Whether none is.
    pub fn is_empty(&self) -> bool {
        self.states.is_empty()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use operant_core::{Controller, Params};

    fn state(service: &str, frames: u64, released: bool) -> SharedState {
        let (l, w) = crate::service::preset("khepera6").unwrap();
        SharedState {
            robot: "r".into(),
            service: service.into(),
            frames,
            released,
            last_seq: None,
            state: Controller::new(Params::default(), l, w).unwrap().snapshot(),
        }
    }

    #[test]
    fn the_newest_copy_is_kept_whatever_order_the_copies_come_in() {
        let copies = [
            state("a", 10, false),
            state("a", 30, false),
            state("a", 30, true),
            state("b", 20, true),
        ];
        for order in [[0, 1, 2, 3], [3, 2, 1, 0], [2, 0, 3, 1]] {
            let mut s = Store::default();
            for i in order {
                s.insert(copies[i].clone());
            }
            let kept = s.get("r").unwrap();
            assert_eq!((kept.frames, kept.released), (30, true), "{order:?}");
            assert_eq!(s.len(), 1);
        }
        let mut s = Store::default();
        assert!(s.insert(state("a", 5, false)));
        assert!(
            !s.insert(state("b", 4, true)),
            "an older copy replaced a newer one"
        );
        let newest = SharedState::newest(copies.iter().cloned()).unwrap();
        assert_eq!((newest.frames, newest.released), (30, true));
    }
}
