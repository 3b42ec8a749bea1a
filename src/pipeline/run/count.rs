//! Counting the held bolts (paper §III-E): the move-and-stop, the estimate (measured again when
//! unsure), and Eq. 6 once more on the still hand.

use super::{AttemptEnd, Halt, Runner, SETTLE_S};
use crate::counting::{CountEstimate, CountEstimator, Decisions};
use crate::movestop::move_and_stop;
use crate::pipeline::geometry::move_stop_start;
use crate::pipeline::{AttemptOutcome, Event, Phase, RetryReason};
use crate::rig::Rig;

impl Runner<'_> {
    /// Move and stop, estimate the count and check the grip: `Some(retry)` unless exactly one
    /// bolt is held.
    pub(super) fn count_held(
        &mut self,
        est: &dyn CountEstimator,
        outcome: AttemptOutcome,
    ) -> Result<Option<AttemptEnd>, Halt> {
        self.enter(Phase::MoveStop);
        let z = self.cmd.z;
        self.transit(move_stop_start(self.p, z))?;
        self.hold(SETTLE_S)?;
        let start = self.cmd;
        let (first, decisions, mut true_held) = self.measure(est, false)?;
        let evidence = self.current().evidence;
        let mut estimate = first;
        let unsure = match (self.p.estimator().remeasure_margin(), &decisions) {
            (Some(m), Some(d)) => crate::counting::is_unsure(&first, d, m),
            _ => false,
        };
        if unsure {
            // Once more from where the first move began, then decide on both.
            let t0 = self.now();
            self.line(start, self.p.move_stop().speed_mm_s)?;
            self.hold(SETTLE_S)?;
            let (second, again, held) = self.measure(est, true)?;
            true_held = held;
            if let (Some(a), Some(b)) = (&decisions, &again) {
                estimate = crate::counting::combine(a, b);
            }
            let time_s = self.now() - t0;
            self.current().remeasure = Some(crate::counting::Remeasure {
                first,
                second,
                time_s,
            });
        }
        // Eq. 6 once more, on the still hand: whatever the spectrum says, an empty grip
        // holds nothing.
        let after_move_stop = self.check(3)?;
        let a = self.current();
        a.estimate = Some(estimate);
        a.true_held = true_held;
        if let Some(c) = a.checks.as_mut() {
            c.after_move_stop = Some(after_move_stop);
        }
        self.m.emit(Event::Estimate { estimate });
        if after_move_stop <= self.p.grasp().l2_threshold {
            self.drop_back_into_the_pile(false)?;
            return self.end(outcome, RetryReason::LostInMoveStop).map(Some);
        }
        // Far from every training sample the machines fall back to their offsets, which vote
        // "1": a count with no evidence behind it must not be placed.
        if let (Some(min), Some(e)) = (self.p.estimator().min_evidence, evidence)
            && e < min
        {
            self.drop_back_into_the_pile(true)?;
            return self.end(outcome, RetryReason::Unfamiliar).map(Some);
        }
        if estimate.count != 1 {
            self.drop_back_into_the_pile(true)?;
            return self.end(outcome, RetryReason::CountNotOne).map(Some);
        }
        Ok(None)
    }

    /// One move-and-stop, its estimate (with decision values) and the bolts really held at its end
    /// (sim only); the trace goes to the listeners (and so into a campaign record).
    fn measure(
        &mut self,
        est: &dyn CountEstimator,
        remeasure: bool,
    ) -> Result<(CountEstimate, Option<Decisions>, Option<u32>), Halt> {
        let (trace, true_held) = self.move_and_stop()?;
        let d = est.decide(&trace).map_err(Halt::Estimator)?;
        // Kept only where it is used, so records of profiles without the bound stay as they were.
        if !remeasure && self.p.estimator().min_evidence.is_some() {
            self.current().evidence = d.evidence;
        }
        self.m.emit(Event::MoveStopTrace {
            attempt: self.attempt,
            trace,
            true_held,
            remeasure,
        });
        Ok((d.estimate, d.decisions, true_held))
    }

    /// One move-and-stop from where the hand is; its trace and the bolts really held at its end
    /// (sim only).
    fn move_and_stop(&mut self) -> Result<(crate::trace::Trace, Option<u32>), Halt> {
        let period = self.p.period_s();
        let cfg = self.p.move_stop().clone();
        let mut last = None;
        let (trace, end) = move_and_stop(&mut self.m, &cfg, self.cmd, period, &mut |s| {
            last = Some(*s)
        })?;
        self.cmd = end;
        if let Some(s) = last {
            self.last = s;
        }
        Ok((trace, self.m.ground_truth().map(|t| t.held)))
    }
}
