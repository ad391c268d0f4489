//! The FMU states one instance made (fmi2GetFMUstate, fmi2DeSerializeFMUstate).
//!
//! An importer's `fmi2FMUstate` is only ever followed after it is found here,
//! so a pointer this instance did not make, a freed one, or a state passed
//! where its address belongs is recognised and refused (or, for the last,
//! forgiven with a warning), never dereferenced blindly. Freed states are
//! kept (empty) for the last [`KEEP_FREED`] frees, so that a double free is
//! recognised rather than followed into memory the allocator has reused.

use std::collections::{HashMap, HashSet, VecDeque};
use std::ffi::c_void;
use std::ptr::NonNull;

/// How many freed states are remembered to recognise a double free.
pub const KEEP_FREED: usize = 256;

/// The first word of every state: odd, so it is never the address of a
/// state (which is aligned), and a state read as if it were a pointer to a
/// state pointer is seen as foreign rather than followed.
const TAG: usize = 0x0BE7_A5ED_5AFE_0001;

/// A saved state: the tag, then the bytes of `abi::pack`.
#[repr(C)]
struct Saved {
    tag: usize,
    bytes: Vec<u8>,
}

/// What a pointer is to this instance.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    /// NULL.
    Null,
    /// A state of this instance, not freed.
    Live,
    /// A state of this instance that was freed.
    Freed,
    /// Nothing this instance made (or freed too long ago to remember).
    Unknown,
}

/// The states of one instance; all freed with it (fmi2FreeInstance frees
/// "all the allocated memory ... allocated by the functions of the FMU").
/// Each is a raw allocation (`Box::into_raw`), so the pointer the importer
/// holds and the one kept here are the same, with the same provenance.
#[derive(Default)]
pub struct States {
    live: HashMap<usize, NonNull<Saved>>,
    freed: VecDeque<NonNull<Saved>>,
    freed_at: HashSet<usize>,
}

// SAFETY: the allocations are owned by this value alone (the importer's
// copies of the pointers are only ever compared, or read back through this
// value), so moving it to another thread moves their ownership with it.
unsafe impl Send for States {}

impl States {
    /// What `p` is.
    pub fn kind(&self, p: *const c_void) -> Kind {
        let a = p as usize;
        if a == 0 {
            Kind::Null
        } else if self.live.contains_key(&a) {
            Kind::Live
        } else if self.freed_at.contains(&a) {
            Kind::Freed
        } else {
            Kind::Unknown
        }
    }

    /// A new state holding `bytes`.
    pub fn make(&mut self, bytes: Vec<u8>) -> *mut c_void {
        let p = NonNull::from(Box::leak(Box::new(Saved { tag: TAG, bytes })));
        self.live.insert(p.as_ptr() as usize, p);
        p.as_ptr().cast()
    }

    /// The bytes of live state `p`.
    pub fn bytes(&self, p: *const c_void) -> Option<&[u8]> {
        self.live.get(&(p as usize)).map(|s| {
            // SAFETY: a live allocation of this value's, not aliased mutably
            // (only `replace` and `free` write it, through `&mut self`).
            let s = unsafe { s.as_ref() };
            debug_assert_eq!(s.tag, TAG);
            s.bytes.as_slice()
        })
    }

    /// Replace the bytes of live state `p`; false if it is not one.
    pub fn replace(&mut self, p: *const c_void, bytes: Vec<u8>) -> bool {
        match self.live.get_mut(&(p as usize)) {
            Some(s) => {
                // SAFETY: a live allocation of this value's; `&mut self`.
                unsafe { s.as_mut().bytes = bytes };
                true
            }
            None => false,
        }
    }

    /// Free live state `p` (its bytes at once; the husk is remembered);
    /// false if it is not one.
    pub fn free(&mut self, p: *const c_void) -> bool {
        let Some(mut s) = self.live.remove(&(p as usize)) else {
            return false;
        };
        // SAFETY: a live allocation of this value's; `&mut self`.
        unsafe { s.as_mut().bytes = Vec::new() };
        self.freed_at.insert(p as usize);
        self.freed.push_back(s);
        if self.freed.len() > KEEP_FREED
            && let Some(old) = self.freed.pop_front()
        {
            self.freed_at.remove(&(old.as_ptr() as usize));
            // SAFETY: made by `make` with Box, now in no map: its only free.
            drop(unsafe { Box::from_raw(old.as_ptr()) });
        }
        true
    }

    /// How many live states there are.
    #[cfg(test)]
    pub fn live(&self) -> usize {
        self.live.len()
    }
}

impl Drop for States {
    fn drop(&mut self) {
        for (_, p) in self.live.drain() {
            // SAFETY: made by `make` with Box; each pointer is in one place.
            drop(unsafe { Box::from_raw(p.as_ptr()) });
        }
        for p in self.freed.drain(..) {
            // SAFETY: as above.
            drop(unsafe { Box::from_raw(p.as_ptr()) });
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn states_are_told_apart_from_freed_foreign_and_null_pointers() {
        let mut s = States::default();
        let a = s.make(vec![1, 2, 3]);
        let b = s.make(vec![4]);
        assert_eq!(s.kind(a), Kind::Live);
        assert_eq!(s.bytes(a), Some(&[1u8, 2, 3][..]));
        assert!(s.replace(b, vec![5, 6]));
        assert_eq!(s.bytes(b), Some(&[5u8, 6][..]));
        let local = 7u64;
        assert_eq!(s.kind((&local as *const u64).cast()), Kind::Unknown);
        assert_eq!(s.kind(std::ptr::null()), Kind::Null);
        assert!(s.free(a));
        assert_eq!(s.kind(a), Kind::Freed);
        assert!(!s.free(a), "a double free is refused");
        assert_eq!(s.bytes(a), None);
        assert_eq!(s.live(), 1);
    }

    #[test]
    fn only_the_last_frees_are_remembered() {
        let mut s = States::default();
        let first = s.make(vec![0]);
        s.free(first);
        for _ in 0..KEEP_FREED {
            let p = s.make(vec![]);
            s.free(p);
        }
        assert_eq!(s.freed.len(), KEEP_FREED);
        assert_eq!(s.freed_at.len(), KEEP_FREED);
        // The first husk was dropped; its address may be reused, so it is
        // no longer claimed as freed (it is unknown or a new live state).
        assert_ne!(s.kind(first), Kind::Freed);
    }

    #[test]
    fn a_state_read_as_a_pointer_to_a_state_gives_the_odd_tag() {
        let mut s = States::default();
        let a = s.make(vec![9; 4]);
        // SAFETY: a points to a live Saved whose first field is a usize.
        let first = unsafe { *(a as *const usize) };
        assert_eq!(first, TAG);
        assert_eq!(s.kind(first as *const c_void), Kind::Unknown);
    }
}
