//! The cell's safety keys in the TUI: halt now (any pane, any job) and retract, offered after a
//! rig job ends in a fault or a halt so the hand is brought out before anything else moves.

use super::action::{Command, Confirm};
use super::app::App;
use super::event::Job;

/// Halt the arm now (the rig watches the flag on its own cycle, so this does not wait for the
/// busy worker) and offer a retract.
pub fn halt_now(app: &mut App) {
    app.control.halt_now();
    tracing::warn!("ui: halt now");
    app.error("HALTED: the arm stopped at once; R retracts it");
}

/// Queue a retract for the rig worker (refused while another rig job runs).
pub fn retract(app: &mut App) {
    if app.rig_busy() {
        app.error("the rig is busy: halt it first (h), then retract (R)");
        return;
    }
    app.outbox.push(Command::Retract);
    app.notice("retracting: straight up to the approach height, then level…");
}

/// How the rig's errors begin ([`crate::rig::RigError`]'s messages): a job that failed with one
/// stopped the arm wherever it was.
const RIG_FAULTS: [&str; 7] = [
    "sensor link:",
    "sensor watchdog:",
    "robot:",
    "command refused:",
    "stopped by the operator",
    "halted by the operator",
    "simulation:",
];

/// A rig job that failed on the rig may have left the hand in the pile or tilted: ask to retract
/// before anything else moves. A job refused before it moved (no model, …) asks nothing.
pub fn offer_retract(app: &mut App, job: Job, error: &str) {
    let moving = matches!(job, Job::Capture | Job::Try | Job::Campaign);
    if moving && app.confirm.is_none() && RIG_FAULTS.iter().any(|f| error.starts_with(f)) {
        app.confirm = Some(Confirm::Retract);
    }
}
