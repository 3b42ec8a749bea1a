//! The COBOTTA rig's safety net around the b-CAP link: a watchdog thread independent of the
//! robot thread, the emergency halt over a fresh connection, and the check of reported poses.

use super::{Shared, lock};
use crate::hw::bcap::client::LinkWatch;
use crate::hw::signals;
use crate::pose::Pose;
use crate::safety::Limits;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::time::Duration;

/// Budget of an emergency halt (Robot_Halt on the session, else over a fresh connection): the
/// process must be able to end within a second of a fault or a stop request.
pub(super) const HALT_BUDGET: Duration = Duration::from_millis(600);
/// The link watchdog's poll period.
const LINK_POLL: Duration = Duration::from_millis(10);
/// A call this far past its deadline means the robot thread is stuck inside the client.
const OVERDUE_GRACE: Duration = Duration::from_millis(100);
/// On a stop request, a call running longer than this is cut rather than waited for.
const STOP_GRACE: Duration = Duration::from_millis(100);
/// A reported pose may sit this far outside the box (tracking error at its edge), mm.
const REPORTED_MARGIN_MM: f64 = 1.0;

/// Robot_Halt over a fresh connection, at most once per rig (both the robot thread and the link
/// watchdog may want it).
pub(super) struct FreshHalt {
    pub(super) addr: String,
    pub(super) controller_host: String,
    pub(super) timeout: Duration,
    pub(super) done: Mutex<bool>,
}

impl FreshHalt {
    pub(super) fn run(&self, budget: Duration) {
        let mut done = crate::sync::lock(&self.done);
        if *done {
            return;
        }
        *done = true;
        match crate::hw::cobotta::halt_on_fresh_connection(
            &self.addr,
            &self.controller_host,
            self.timeout,
            budget,
        ) {
            Ok(()) => tracing::warn!("COBOTTA: arm halted over a fresh connection"),
            Err(e) => tracing::error!(
                "COBOTTA: Robot_Halt over a fresh connection failed ({e}); the controller's \
                 400 ms WDT halts the arm"
            ),
        }
    }
}

/// The link watchdog, on its own thread: it sees a b-CAP call that overran its deadline, or that
/// still runs after a stop request, cuts the socket (which unblocks the robot thread) and halts
/// the arm over a fresh connection.
pub(super) struct LinkGuard {
    pub(super) watch: Arc<LinkWatch>,
    pub(super) halt: Arc<FreshHalt>,
    pub(super) shared: Arc<Mutex<Shared>>,
    pub(super) stop: Arc<AtomicBool>,
    /// The rig is being closed: a call still running is not waited for either.
    pub(super) closing: Arc<AtomicBool>,
    pub(super) done: Arc<AtomicBool>,
}

impl LinkGuard {
    pub(super) fn run(self) {
        while !self.done.load(Ordering::SeqCst) {
            let stopping = self.stop.load(Ordering::Relaxed)
                || self.closing.load(Ordering::SeqCst)
                || signals::stop_requested();
            let why = if let Some(late) = self.watch.overdue().filter(|d| *d > OVERDUE_GRACE) {
                Some(format!(
                    "link watchdog: a b-CAP call overran its deadline by {} ms; link cut, arm halted",
                    late.as_millis()
                ))
            } else if stopping && self.watch.busy_for().is_some_and(|d| d > STOP_GRACE) {
                Some("stopped by the operator during a b-CAP call; link cut, arm halted".into())
            } else {
                None
            };
            if let Some(why) = why {
                tracing::error!("COBOTTA: {why}");
                lock(&self.shared).fault.get_or_insert(why);
                self.watch.cut();
                self.halt.run(HALT_BUDGET);
                return;
            }
            std::thread::sleep(LINK_POLL);
        }
    }
}

/// A pose the controller reports must be finite and inside the box (with a small margin).
pub(super) fn check_reported(lim: &Limits, p: &Pose) -> Result<(), String> {
    let grown = Limits {
        workspace_min_mm: lim.workspace_min_mm.map(|v| v - REPORTED_MARGIN_MM),
        workspace_max_mm: lim.workspace_max_mm.map(|v| v + REPORTED_MARGIN_MM),
        ..lim.clone()
    };
    match grown.check_target(p) {
        Ok(()) => Ok(()),
        Err(_) => Err(format!(
            "reported pose {p} is not finite or outside the workspace box {:?}..{:?} mm; \
             refusing to move",
            lim.workspace_min_mm, lim.workspace_max_mm
        )),
    }
}
