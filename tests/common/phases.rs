//! Seconds a task spends in each phase of each attempt, from the pipeline's own events.

use ffpick::pipeline::{AttemptOutcome, Event, Phase, TaskOutcome, run_task};
use ffpick::profile::Profile;
use ffpick::rig::Rig;
use std::sync::atomic::AtomicBool;

/// One task's outcome and the phases it entered, in order.
pub struct PhaseLog {
    pub out: TaskOutcome,
    entered: Vec<(u32, Phase, f64)>,
}

impl PhaseLog {
    pub fn run(rig: &mut dyn Rig, p: &Profile, seed: u64) -> PhaseLog {
        let mut events = vec![];
        let out = run_task(rig, p, None, seed, &AtomicBool::new(false), &mut |e| {
            events.push(e.clone())
        })
        .unwrap();
        let entered = events
            .iter()
            .filter_map(|e| match e {
                Event::PhaseEntered { attempt, phase, t } => Some((*attempt, *phase, *t)),
                _ => None,
            })
            .collect();
        PhaseLog { out, entered }
    }

    /// Seconds attempt `attempt` (counted from 1) spent in `phase`: a phase lasts until the next
    /// one begins, or the task ends.
    pub fn seconds(&self, attempt: u32, phase: Phase) -> f64 {
        let e = &self.entered;
        e.iter()
            .enumerate()
            .filter(|(_, (a, ph, _))| *a == attempt && *ph == phase)
            .map(|(i, (_, _, t0))| e.get(i + 1).map_or(self.out.time_s, |n| n.2) - t0)
            .sum()
    }

    /// Per attempt, its outcome and the seconds it spent in `phases`.
    pub fn per_attempt(&self, phases: &[Phase]) -> Vec<(Option<AttemptOutcome>, Vec<f64>)> {
        (1..)
            .zip(&self.out.attempts)
            .map(|(n, a)| {
                (
                    a.outcome,
                    phases.iter().map(|&ph| self.seconds(n, ph)).collect(),
                )
            })
            .collect()
    }
}
