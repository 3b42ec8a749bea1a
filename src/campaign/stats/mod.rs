//! Campaign statistics: the paper's Table II row, the in-pipeline estimation confusion matrix
//! (Fig. 15) and picks per hour. Computed from task outcomes alone, so a record re-summarises to
//! the same numbers.

pub mod intervals;

use crate::pipeline::{AttemptOutcome, RetryReason, TaskEnd, TaskOutcome};
use intervals::Interval;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// Tasks by how many bolts really landed in the output bin.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct Placed {
    pub one: u64,
    pub zero: u64,
    pub multiple: u64,
}

/// Rows: true count held (0, 1, 2+); columns: estimated count.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct Confusion(pub [[u64; 3]; 3]);

impl Confusion {
    pub fn total(&self) -> u64 {
        self.0.iter().flatten().sum()
    }
    pub fn correct(&self) -> u64 {
        (0..3).map(|i| self.0[i][i]).sum()
    }
    pub fn accuracy(&self) -> Option<f64> {
        let n = self.total();
        (n > 0).then(|| self.correct() as f64 / n as f64)
    }
}

/// Attempts by how they ended, in [`AttemptOutcome::ALL`] order.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct Outcomes(pub [u64; AttemptOutcome::ALL.len()]);

impl Outcomes {
    pub fn add(&mut self, o: AttemptOutcome) {
        self.0[Self::index(o)] += 1;
    }
    pub fn get(&self, o: AttemptOutcome) -> u64 {
        self.0[Self::index(o)]
    }
    fn index(o: AttemptOutcome) -> usize {
        AttemptOutcome::ALL
            .iter()
            .position(|&x| x == o)
            .expect("ALL lists every outcome")
    }
    pub fn total(&self) -> u64 {
        self.0.iter().sum()
    }
    /// Attempts whose tips reached the pile.
    pub fn with_contact(&self) -> u64 {
        self.total() - self.get(AttemptOutcome::NoContact)
    }
    /// Held after the lift per attempt with contact.
    pub fn hold_rate(&self) -> Option<f64> {
        let n = self.with_contact();
        (n > 0).then(|| self.get(AttemptOutcome::Held) as f64 / n as f64)
    }
}

#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct Summary {
    /// Tasks finished.
    pub trials: u64,
    /// Tasks with a count of what landed: the sim's truth, or a technician's count (real rigs).
    pub scored: u64,
    /// Real-rig tasks whose output bin the technician counted (scored, in `placed`).
    #[serde(default, skip_serializing_if = "is_zero")]
    pub verified: u64,
    /// Real-rig tasks without a technician's count (the answer skipped, or the pipeline's own
    /// reading accepted): not scored, so never a success.
    #[serde(default, skip_serializing_if = "is_zero")]
    pub unverified: u64,
    pub successes: u64,
    /// Fraction of scored tasks that placed exactly one bolt.
    pub success_rate: Option<f64>,
    /// Mean rig time per task, s.
    pub mean_task_time_s: f64,
    pub placed: Placed,
    /// In-pipeline estimation accuracy over every estimate made (with ground truth).
    pub estimation_accuracy: Option<f64>,
    pub confusion: Confusion,
    /// Successful tasks (placements, if unscored) per hour of task time.
    pub picks_per_hour: f64,
    pub mean_attempts: f64,
    pub ended_placed: u64,
    pub ended_attempts_exhausted: u64,
    pub ended_budget: u64,
    pub ended_rig_fault: u64,
    /// Every attempt by how it ended.
    #[serde(default)]
    pub outcomes: Outcomes,
    /// Attempts that held something after the lift, per attempt that touched the pile.
    #[serde(default)]
    pub hold_rate: Option<f64>,
    /// Move-and-stops repeated because the estimate was unsure (`estimator.remeasure`).
    #[serde(default)]
    pub remeasures: u64,
    /// Rig time the repeats took, s (return to the start, settle, second move-and-stop).
    #[serde(default)]
    pub remeasure_time_s: f64,
    /// Grasps dropped back because the jaws stood wider than `grasp.max_grip_width_mm` …
    #[serde(default)]
    pub too_wide: u64,
    /// … of which, by the ground truth after the lift, fewer than two bolts were held.
    #[serde(default)]
    pub too_wide_not_many: u64,
    /// Grasps dropped back because the estimator had no evidence for its count
    /// (`estimator.min_evidence`) …
    #[serde(default)]
    pub unfamiliar: u64,
    /// … of which, by the ground truth at the end of the move, exactly one bolt was held.
    #[serde(default)]
    pub unfamiliar_one: u64,
    /// Grasps dropped back because the sheets carried more than `grasp.max_load_bolts` …
    #[serde(default)]
    pub too_heavy: u64,
    /// … of which, by the ground truth after the lift, fewer than two bolts were held.
    #[serde(default)]
    pub too_heavy_not_many: u64,
    /// Weighings at check 2 with a sheet at an end of the sensor's d range (they read light).
    #[serde(default)]
    pub weighed_saturated: u64,
    /// Attempts whose first close met on air and closed again from the straddle width …
    #[serde(default)]
    pub straddled: u64,
    /// … of which the second close held something after the lift.
    #[serde(default)]
    pub straddled_held: u64,
    /// Attempts whose jaws shut on the check lift and closed once more where they had closed …
    #[serde(default)]
    pub regripped: u64,
    /// … of which that close held something after the lift.
    #[serde(default)]
    pub regripped_held: u64,
    /// Closes of the jaws, counting each straddle and regrip: what the hold rate per close is of.
    #[serde(default)]
    pub closes: u64,
    /// Per outcome, closes whose start the rig could see into (sim) …
    #[serde(default)]
    pub closes_seen: Outcomes,
    /// … of which a bolt's shaft lay between the fingertips …
    #[serde(default)]
    pub bolt_between: Outcomes,
    /// … with its axis above the lower fingertip bottom (so it could be pinched across its middle).
    #[serde(default)]
    pub bolt_above_tips: Outcomes,
    /// Seated attempts by how far the tips went down from the first contact to the seat
    /// (`Attempt::seat_depth_mm`), in `SEAT_DEPTH_EDGES_MM` bins …
    #[serde(default)]
    pub seats_by_depth: [u64; SEAT_DEPTH_BINS],
    /// … of which the close held something after the lift.
    #[serde(default)]
    pub seats_held_by_depth: [u64; SEAT_DEPTH_BINS],
    /// Bolts that came to lie outside both bins (sim), by how the attempt that spilled them
    /// ended (a retry reason, or "placed").
    #[serde(default)]
    pub dropped_outside: BTreeMap<String, u64>,
    /// Grips found empty over the output bin, so where the bolt fell was reckoned …
    #[serde(default)]
    pub landings: Landings,
    /// … of which the reckoned point lay near an output-bin wall (`landing_near_wall`).
    #[serde(default)]
    pub landings_near_a_wall: Landings,
    /// 95 % intervals of the headline figures.
    #[serde(default)]
    pub intervals: Intervals,
}

/// 95 % intervals: Wilson for the rates, the bootstrap (fixed seed) for the means. `None` where
/// the figure itself is undefined.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Intervals {
    pub success_rate: Option<Interval>,
    pub hold_rate: Option<Interval>,
    pub mean_task_time_s: Option<Interval>,
    pub mean_attempts: Option<Interval>,
}

fn is_zero(n: &u64) -> bool {
    *n == 0
}

/// Upper edges of the seat-depth bins but the last, mm: a seat this deep or deeper falls in the
/// next bin. The tips' way into the pile is the one reading before the close that tells holds
/// apart (sim, M6: seats of 7 mm or more held three in four, shallower ones about half).
pub const SEAT_DEPTH_EDGES_MM: [f64; SEAT_DEPTH_BINS - 1] = [1.0, 3.0, 5.0, 7.0];
/// Number of seat-depth bins.
pub const SEAT_DEPTH_BINS: usize = 5;

/// The bin of [`SEAT_DEPTH_EDGES_MM`] a seat `depth_mm` deep falls in.
pub fn seat_depth_bin(depth_mm: f64) -> usize {
    SEAT_DEPTH_EDGES_MM
        .iter()
        .take_while(|&&edge| depth_mm >= edge)
        .count()
}

/// Reckoned landings of bolts lost on the way, and how many the sim's truth contradicts.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct Landings {
    pub reckoned: u64,
    /// Those with ground truth (simulated rigs) …
    pub scored: u64,
    /// … that landed on the other side of the wall than reckoned.
    pub wrong: u64,
}

impl Landings {
    fn add(&mut self, wrong: Option<bool>) {
        self.reckoned += 1;
        if let Some(w) = wrong {
            self.scored += 1;
            self.wrong += u64::from(w);
        }
    }
}

pub fn summarize<'a>(outcomes: impl IntoIterator<Item = &'a TaskOutcome>) -> Summary {
    let mut t = Tally::default();
    for o in outcomes {
        t.add(o);
    }
    t.summary()
}

/// The running form of [`summarize`]: add tasks one at a time, read the [`Summary`] of those
/// so far at any point (the TUI's live Campaign pane), without keeping the tasks.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Tally {
    s: Summary,
    time_s: f64,
    attempts: u64,
    /// Per task, for the bootstrap intervals.
    task_times_s: Vec<f64>,
    task_attempts: Vec<f64>,
}

impl Tally {
    pub fn add(&mut self, o: &TaskOutcome) {
        let s = &mut self.s;
        s.trials += 1;
        self.time_s += o.time_s;
        self.attempts += o.attempts.len() as u64;
        self.task_times_s.push(o.time_s);
        self.task_attempts.push(o.attempts.len() as f64);
        match &o.end {
            TaskEnd::Placed => s.ended_placed += 1,
            TaskEnd::AttemptsExhausted => s.ended_attempts_exhausted += 1,
            TaskEnd::BudgetExceeded => s.ended_budget += 1,
            TaskEnd::RigFault(_) => s.ended_rig_fault += 1,
        }
        if o.placed_true.is_none() {
            match o.bin_check {
                Some(c) if c.verified => s.verified += 1,
                _ => s.unverified += 1,
            }
        }
        if let Some(n) = o.placed() {
            s.scored += 1;
            match n {
                0 => s.placed.zero += 1,
                1 => s.placed.one += 1,
                _ => s.placed.multiple += 1,
            }
        }
        // Bolts in the output bin by the truth before each attempt, to tell where a lost one went.
        let mut in_output_bin = 0;
        for a in &o.attempts {
            if let Some(out) = a.outcome {
                s.outcomes.add(out);
            }
            if a.fell_at_xy.is_some() {
                // A landing reckoned inside is placed; one reckoned outside is retried.
                let reckoned_in = a.retry.is_none();
                let wrong = a
                    .true_in_output_bin
                    .map(|n| (n > in_output_bin) != reckoned_in);
                s.landings.add(wrong);
                if a.landing_near_wall {
                    s.landings_near_a_wall.add(wrong);
                }
            }
            if let Some(n) = a.true_in_output_bin {
                in_output_bin = n;
            }
            if a.retry == Some(RetryReason::TooWide) {
                s.too_wide += 1;
                s.too_wide_not_many += u64::from(a.held_after_lift.is_some_and(|h| h < 2));
            }
            if a.retry == Some(RetryReason::TooHeavy) {
                s.too_heavy += 1;
                s.too_heavy_not_many += u64::from(a.held_after_lift.is_some_and(|h| h < 2));
            }
            s.weighed_saturated += u64::from(a.load_saturated);
            if a.dropped_outside > 0 {
                let how = a.retry.map_or("placed", RetryReason::name);
                *s.dropped_outside.entry(how.to_string()).or_default() +=
                    u64::from(a.dropped_outside);
            }
            if a.straddled {
                s.straddled += 1;
                s.straddled_held += u64::from(a.outcome == Some(AttemptOutcome::Held));
            }
            if a.regripped {
                s.regripped += 1;
                s.regripped_held += u64::from(a.outcome == Some(AttemptOutcome::Held));
            }
            if a.outcome.is_some_and(AttemptOutcome::closed) {
                s.closes += 1 + u64::from(a.straddled) + u64::from(a.regripped);
            }
            if let (Some(d), Some(out)) = (a.seat_depth_mm, a.outcome) {
                let bin = seat_depth_bin(d);
                s.seats_by_depth[bin] += 1;
                s.seats_held_by_depth[bin] += u64::from(out == AttemptOutcome::Held);
            }
            if a.retry == Some(RetryReason::Unfamiliar) {
                s.unfamiliar += 1;
                s.unfamiliar_one += u64::from(a.true_held == Some(1));
            }
            if let (Some(b), Some(out)) = (a.between_tips, a.outcome) {
                s.closes_seen.add(out);
                if b.bolts > 0 {
                    s.bolt_between.add(out);
                }
                if b.top_axis_mm.is_some_and(|z| z > 0.0) {
                    s.bolt_above_tips.add(out);
                }
            }
            if let Some(r) = &a.remeasure {
                s.remeasures += 1;
                s.remeasure_time_s += r.time_s;
            }
            if let (Some(e), Some(t)) = (a.estimate, a.true_held) {
                s.confusion.0[t.min(2) as usize][e.count.min(2) as usize] += 1;
            }
        }
    }

    /// Tasks added so far.
    pub fn tasks(&self) -> u64 {
        self.s.trials
    }

    pub fn summary(&self) -> Summary {
        let mut s = self.s.clone();
        s.successes = s.placed.one;
        if s.trials > 0 {
            s.mean_task_time_s = self.time_s / s.trials as f64;
            s.mean_attempts = self.attempts as f64 / s.trials as f64;
        }
        s.success_rate = (s.scored > 0).then(|| s.successes as f64 / s.scored as f64);
        s.estimation_accuracy = s.confusion.accuracy();
        s.hold_rate = s.outcomes.hold_rate();
        s.intervals = Intervals {
            success_rate: intervals::wilson(s.successes, s.scored),
            hold_rate: intervals::wilson(
                s.outcomes.get(AttemptOutcome::Held),
                s.outcomes.with_contact(),
            ),
            mean_task_time_s: intervals::bootstrap_mean(&self.task_times_s),
            mean_attempts: intervals::bootstrap_mean(&self.task_attempts),
        };
        let good = if s.scored > 0 {
            s.successes
        } else {
            s.ended_placed
        };
        if self.time_s > 0.0 {
            s.picks_per_hour = good as f64 * 3600.0 / self.time_s;
        }
        s
    }
}

mod render;
#[cfg(test)]
mod tests;
