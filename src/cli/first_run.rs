//! The terminal side of a step run: prompts on stderr, keys from stdin.

use ffpick::rigs::first_run::{StepGate, StepKey, StepStop};
use std::io::BufRead;
use std::sync::Arc;

/// A step gate whose stops are prompted on stderr and answered on stdin: Enter runs the phase,
/// `a` (or the end of the input) aborts.
pub fn step_gate(profile: &ffpick::profile::Profile) -> Arc<StepGate> {
    let (tx, rx) = std::sync::mpsc::channel();
    std::thread::spawn(move || {
        for line in std::io::stdin().lock().lines() {
            let key = match line {
                Ok(l) if l.trim().is_empty() => StepKey::Next,
                _ => StepKey::Abort,
            };
            if tx.send(key).is_err() || key == StepKey::Abort {
                return;
            }
        }
    });
    StepGate::new(profile, rx, |s: &StepStop| {
        eprintln!(
            "step: next {} from {}: {} — Enter runs it, a + Enter aborts and retracts",
            s.phase.name(),
            s.hand,
            s.next
        );
    })
}

/// After an aborted step run: open the rig again and retract the hand.
pub fn retract_after_abort(profile: &ffpick::profile::Profile) {
    let r = ffpick::rigs::open(profile)
        .map_err(ffpick::app::AppError::from)
        .and_then(|mut rig| {
            let m = ffpick::app::motion::retract(rig.as_mut(), profile);
            let _ = rig.shutdown();
            m
        });
    match r {
        Ok(m) => eprintln!("step: aborted; retracted to {}", m.to),
        Err(e) => eprintln!("step: aborted; retract failed: {e}"),
    }
}
