//! Synthetic campaign tasks for the TUI tests (no physics): a task with given attempts.
#![allow(dead_code)]

use ffpick::counting::CountEstimate;
use ffpick::pipeline::{Attempt, AttemptOutcome, PhaseTimes, TaskEnd, TaskOutcome};

/// One attempt that started at `xy` and ended as `outcome`; `estimate` is (estimated, true).
pub fn attempt(xy: [f64; 2], outcome: AttemptOutcome, estimate: Option<(u32, u32)>) -> Attempt {
    let held = outcome == AttemptOutcome::Held;
    Attempt {
        start_xy: xy,
        contact_s: outcome.had_contact().then_some(1.0),
        converged: held,
        grasped: held,
        estimate: estimate.map(|(count, _)| CountEstimate {
            count,
            votes: [0; 3],
        }),
        true_held: estimate.map(|(_, t)| t),
        outcome: Some(outcome),
        held_after_lift: Some(u32::from(held)),
        ..Attempt::default()
    }
}

/// A task of `time_s` rig seconds that placed `placed` bolts (sim truth) after `attempts`.
pub fn task(time_s: f64, placed: u32, attempts: Vec<Attempt>) -> TaskOutcome {
    TaskOutcome {
        seed: 0,
        end: TaskEnd::Placed,
        time_s,
        phase_times: PhaseTimes::default(),
        attempts,
        placed_true: Some(placed),
        link: None,
        bin_check: None,
    }
}
