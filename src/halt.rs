//! Halt now: one operator request that stops the arm at once from any thread, whatever job holds
//! the rig. A request is a counter bump, so every observer (the safety guard on the job's thread,
//! the COBOTTA's robot thread) acts on it once without racing the others to clear a flag.

use std::sync::Arc;
use std::sync::atomic::{AtomicU64, Ordering};

/// The shared request counter; cloning shares it.
#[derive(Debug, Clone, Default)]
pub struct HaltFlag(Arc<AtomicU64>);

impl HaltFlag {
    pub fn new() -> HaltFlag {
        HaltFlag::default()
    }

    /// Ask every observer to halt the arm now (safe from any thread, never blocks).
    pub fn request(&self) {
        self.0.fetch_add(1, Ordering::SeqCst);
    }

    /// Requests so far.
    pub fn count(&self) -> u64 {
        self.0.load(Ordering::SeqCst)
    }

    /// An observer that sees requests made from now on.
    pub fn watch(&self) -> HaltWatch {
        HaltWatch {
            seen: self.count(),
            flag: self.clone(),
        }
    }
}

/// One observer's view of a [`HaltFlag`].
#[derive(Debug, Clone)]
pub struct HaltWatch {
    flag: HaltFlag,
    seen: u64,
}

impl HaltWatch {
    /// True once for each batch of requests made since the last call.
    pub fn take(&mut self) -> bool {
        let now = self.flag.count();
        let new = now != self.seen;
        self.seen = now;
        new
    }

    pub fn flag(&self) -> &HaltFlag {
        &self.flag
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_observer_sees_a_request_once() {
        let f = HaltFlag::new();
        f.request();
        // Made before the watch: not seen.
        let (mut a, mut b) = (f.watch(), f.watch());
        assert!(!a.take());
        f.request();
        f.request();
        assert!(a.take());
        assert!(!a.take());
        assert!(b.take());
        assert_eq!(f.count(), 3);
    }
}
