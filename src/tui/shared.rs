//! Handles shared between the UI thread and the workers. The UI writes, a worker reads at the
//! start of every capture, task or cycle, so an edit reaches the running controller at once.

use crate::counting::CountEstimator;
use crate::profile::Profile;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::{Arc, Mutex, RwLock};

/// The profile as currently edited in the Gains pane. Cloning shares it.
#[derive(Clone)]
pub struct LiveProfile {
    inner: Arc<RwLock<Arc<Profile>>>,
    version: Arc<AtomicU64>,
}

impl LiveProfile {
    pub fn new(profile: Profile) -> LiveProfile {
        LiveProfile {
            inner: Arc::new(RwLock::new(Arc::new(profile))),
            version: Arc::new(AtomicU64::new(0)),
        }
    }

    /// The newest profile (cheap: an `Arc` clone).
    pub fn get(&self) -> Arc<Profile> {
        crate::sync::read(&self.inner).clone()
    }

    /// Publish a (validated) profile; bumps the version a worker can poll per cycle.
    pub fn set(&self, profile: Profile) {
        *crate::sync::write(&self.inner) = Arc::new(profile);
        self.version.fetch_add(1, Ordering::Release);
    }

    /// Increases on every `set`; a cycle loop re-reads the profile only when it changed.
    pub fn version(&self) -> u64 {
        self.version.load(Ordering::Acquire)
    }
}

/// The count estimator the pipeline uses; Train swaps a new one in.
#[derive(Clone, Default)]
pub struct ModelSlot {
    inner: Arc<Mutex<Option<Arc<dyn CountEstimator>>>>,
}

impl ModelSlot {
    pub fn get(&self) -> Option<Arc<dyn CountEstimator>> {
        crate::sync::lock(&self.inner).clone()
    }

    pub fn set(&self, model: Arc<dyn CountEstimator>) {
        *crate::sync::lock(&self.inner) = Some(model);
    }
}

/// Called on abort before the flags change, so a job's own stop flag (the campaign runner's)
/// is set first and the job ends the way it expects to.
pub type AbortHook = Box<dyn Fn() + Send + Sync>;

/// Pause and stop flags of a running job (campaign or capture) and the pace, set by the UI.
#[derive(Clone, Default)]
pub struct RunControl {
    paused: Arc<AtomicBool>,
    stop: Arc<AtomicBool>,
    /// Quit: abandon even the task in flight (the rig is halted right away).
    abort: Arc<AtomicBool>,
    /// Hand samples on no faster than rig time passes (watch a simulated pick at 1×).
    realtime: Arc<AtomicBool>,
    on_abort: Arc<Mutex<Option<AbortHook>>>,
    /// Halt now: the rig (its guard, and the COBOTTA's robot thread) watches it.
    halt: crate::halt::HaltFlag,
}

impl RunControl {
    /// Halt now, from the UI thread, whatever job holds the rig: the arm stops at the rig's next
    /// cycle and a running campaign stops (it can be resumed).
    pub fn halt_now(&self) {
        self.halt.request();
        self.stop();
    }
    /// The flag the rig watches ([`crate::rig::Rig::watch_halt`]).
    pub fn halt_flag(&self) -> &crate::halt::HaltFlag {
        &self.halt
    }
    pub fn pause(&self, on: bool) {
        self.paused.store(on, Ordering::SeqCst);
    }
    pub fn is_paused(&self) -> bool {
        self.paused.load(Ordering::SeqCst)
    }
    /// Stop after the task in flight.
    pub fn stop(&self) {
        self.stop.store(true, Ordering::SeqCst);
        self.paused.store(false, Ordering::SeqCst);
    }
    pub fn is_stopped(&self) -> bool {
        self.stop.load(Ordering::SeqCst) || self.is_aborted()
    }
    /// Stop now, mid-task.
    pub fn abort(&self) {
        if let Some(hook) = crate::sync::lock(&self.on_abort).as_ref() {
            hook();
        }
        self.abort.store(true, Ordering::SeqCst);
        self.stop();
    }

    /// Install (or with `None` remove) the hook `abort` calls first.
    pub fn set_abort_hook(&self, hook: Option<AbortHook>) {
        *crate::sync::lock(&self.on_abort) = hook;
    }
    pub fn is_aborted(&self) -> bool {
        self.abort.load(Ordering::SeqCst)
    }
    /// Pace the rig's samples to wall time (on) or run as fast as possible (off).
    pub fn set_realtime(&self, on: bool) {
        self.realtime.store(on, Ordering::SeqCst);
    }
    pub fn is_realtime(&self) -> bool {
        self.realtime.load(Ordering::SeqCst)
    }
    /// Clear the job flags before a new job (the pace is the operator's choice and stays).
    pub fn reset(&self) {
        self.paused.store(false, Ordering::SeqCst);
        self.stop.store(false, Ordering::SeqCst);
        self.abort.store(false, Ordering::SeqCst);
    }
}
