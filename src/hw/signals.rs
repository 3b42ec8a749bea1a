//! Ctrl-C, SIGTERM and SIGHUP (a dropped SSH session) request a safe stop: the robot thread halts
//! the arm at once, and the next rig call returns [`crate::rig::RigError::Stopped`] so the caller
//! tears down in order and flushes its records.

use std::sync::OnceLock;
use std::sync::atomic::{AtomicBool, Ordering};

static STOP: AtomicBool = AtomicBool::new(false);
static INSTALLED: OnceLock<bool> = OnceLock::new();

/// Install the handler once per process; returns false if another handler owns the signals.
pub fn install() -> bool {
    *INSTALLED.get_or_init(|| match ctrlc::set_handler(request_stop) {
        Ok(()) => true,
        Err(e) => {
            tracing::warn!("no Ctrl-C/SIGHUP handler installed: {e}");
            false
        }
    })
}

pub fn request_stop() {
    STOP.store(true, Ordering::SeqCst);
}

pub fn stop_requested() -> bool {
    STOP.load(Ordering::SeqCst)
}

/// Clear a handled stop request (a new session may start).
pub fn clear() {
    STOP.store(false, Ordering::SeqCst);
}
