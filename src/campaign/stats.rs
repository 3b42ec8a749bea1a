//! Campaign statistics: the paper's Table II row, the in-pipeline estimation confusion matrix
//! (Fig. 15) and picks per hour. Computed from task outcomes alone, so a record re-summarises to
//! the same numbers.

use crate::pipeline::{AttemptOutcome, RetryReason, TaskEnd, TaskOutcome};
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
    /// `{"held": n, …}` in [`AttemptOutcome::ALL`] order.
    fn to_json(self) -> serde_json::Map<String, serde_json::Value> {
        AttemptOutcome::ALL
            .iter()
            .map(|&o| {
                let key = serde_json::to_value(o).expect("unit variant");
                (
                    key.as_str().unwrap_or_default().to_string(),
                    self.get(o).into(),
                )
            })
            .collect()
    }
}

#[derive(Serialize)]
struct JsonSummary {
    trials: u64,
    success_rate: Option<f64>,
    mean_task_time_s: f64,
    placed: Placed,
    estimation_accuracy: Option<f64>,
    picks_per_hour: f64,
    mean_attempts: f64,
    hold_rate: Option<f64>,
    attempt_outcomes: serde_json::Map<String, serde_json::Value>,
    too_wide: u64,
    unfamiliar: u64,
    too_heavy: u64,
}

#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct Summary {
    /// Tasks finished.
    pub trials: u64,
    /// Tasks with ground truth (simulated rigs).
    pub scored: u64,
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
    /// Per outcome, closes whose start the rig could see into (sim) …
    #[serde(default)]
    pub closes_seen: Outcomes,
    /// … of which a bolt's shaft lay between the fingertips …
    #[serde(default)]
    pub bolt_between: Outcomes,
    /// … with its axis above the lower fingertip bottom (so it could be pinched across its middle).
    #[serde(default)]
    pub bolt_above_tips: Outcomes,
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

    fn to_text(self) -> String {
        if self.scored == 0 {
            self.reckoned.to_string()
        } else {
            format!(
                "{} ({} wrong by the sim's truth)",
                self.reckoned, self.wrong
            )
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
}

impl Tally {
    pub fn add(&mut self, o: &TaskOutcome) {
        let s = &mut self.s;
        s.trials += 1;
        self.time_s += o.time_s;
        self.attempts += o.attempts.len() as u64;
        match &o.end {
            TaskEnd::Placed => s.ended_placed += 1,
            TaskEnd::AttemptsExhausted => s.ended_attempts_exhausted += 1,
            TaskEnd::BudgetExceeded => s.ended_budget += 1,
            TaskEnd::RigFault(_) => s.ended_rig_fault += 1,
        }
        if let Some(n) = o.placed_true {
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

impl Summary {
    /// The `--json` form as a value, with exactly the keys `trials`, `success_rate`,
    /// `mean_task_time_s`, `placed`, `estimation_accuracy`, `picks_per_hour`, `mean_attempts`,
    /// `hold_rate` and `attempt_outcomes` (a `serde_json::Value` sorts them).
    pub fn to_json(&self) -> serde_json::Value {
        serde_json::to_value(self.json_form()).expect("plain numbers")
    }

    /// The line `ffpick report --json` prints: the keys of [`Summary::to_json`] in the order
    /// listed there.
    pub fn to_json_line(&self) -> String {
        serde_json::to_string(&self.json_form()).expect("plain numbers")
    }

    fn json_form(&self) -> JsonSummary {
        JsonSummary {
            trials: self.trials,
            success_rate: self.success_rate,
            mean_task_time_s: self.mean_task_time_s,
            placed: self.placed,
            estimation_accuracy: self.estimation_accuracy,
            picks_per_hour: self.picks_per_hour,
            mean_attempts: self.mean_attempts,
            hold_rate: self.hold_rate,
            attempt_outcomes: self.outcomes.to_json(),
            too_wide: self.too_wide,
            unfamiliar: self.unfamiliar,
            too_heavy: self.too_heavy,
        }
    }

    /// A Table II row plus the confusion matrix, as plain text.
    pub fn to_text(&self, label: &str) -> String {
        let pct = |v: Option<f64>| v.map_or("-".to_string(), |v| format!("{:.1} %", v * 100.0));
        let mut out = String::new();
        out.push_str(&format!("{label}\n"));
        out.push_str(
            "  tasks  mean time [s]  success rate  placed 1 / 0 / multiple  picks/h  attempts\n",
        );
        out.push_str(&format!(
            "  {:>5}  {:>13.1}  {:>12}  {:>8} / {} / {:<8}  {:>7.0}  {:>8.2}\n",
            self.trials,
            self.mean_task_time_s,
            pct(self.success_rate),
            self.placed.one,
            self.placed.zero,
            self.placed.multiple,
            self.picks_per_hour,
            self.mean_attempts,
        ));
        out.push_str(&format!(
            "  ended: {} placed, {} out of attempts, {} out of time, {} rig faults\n",
            self.ended_placed,
            self.ended_attempts_exhausted,
            self.ended_budget,
            self.ended_rig_fault
        ));
        if self.outcomes.total() > 0 {
            out.push_str(&format!(
                "  attempts: {} ({} with contact), held after the lift {}\n   ",
                self.outcomes.total(),
                self.outcomes.with_contact(),
                pct(self.hold_rate)
            ));
            for o in AttemptOutcome::ALL {
                out.push_str(&format!(
                    " {} [{}] {}",
                    o.name(),
                    o.letter(),
                    self.outcomes.get(o)
                ));
            }
            out.push('\n');
        }
        if self.closes_seen.total() > 0 {
            out.push_str(
                "  at the start of the close (sim): closes / a bolt between the tips / its axis above the tips\n   ",
            );
            for o in AttemptOutcome::ALL {
                if self.closes_seen.get(o) > 0 {
                    out.push_str(&format!(
                        " {} {}/{}/{}",
                        o.name(),
                        self.closes_seen.get(o),
                        self.bolt_between.get(o),
                        self.bolt_above_tips.get(o)
                    ));
                }
            }
            out.push('\n');
        }
        if self.straddled > 0 {
            out.push_str(&format!(
                "  closes on air spread and closed again: {} ({} held after the lift)\n",
                self.straddled, self.straddled_held
            ));
        }
        if self.too_wide > 0 {
            out.push_str(&format!(
                "  dropped back as too wide for one bolt: {} ({} held fewer than two)\n",
                self.too_wide, self.too_wide_not_many
            ));
        }
        if self.too_heavy > 0 {
            out.push_str(&format!(
                "  dropped back as heavier than one bolt: {} ({} held fewer than two)\n",
                self.too_heavy, self.too_heavy_not_many
            ));
        }
        if self.weighed_saturated > 0 {
            out.push_str(&format!(
                "  weighed with a sheet at the end of the sensor's d range (reads light): {}\n",
                self.weighed_saturated
            ));
        }
        let dropped: u64 = self.dropped_outside.values().sum();
        if dropped > 0 {
            let by: Vec<String> = self
                .dropped_outside
                .iter()
                .map(|(how, n)| format!("{how} {n}"))
                .collect();
            out.push_str(&format!(
                "  bolts spilled outside both bins (sim): {dropped} ({})\n",
                by.join(", ")
            ));
        }
        if self.landings.reckoned > 0 {
            out.push_str(&format!(
                "  grips found empty over the output bin, landing reckoned: {}; near a wall, so either side: {}\n",
                self.landings.to_text(),
                self.landings_near_a_wall.to_text()
            ));
        }
        if self.unfamiliar > 0 {
            out.push_str(&format!(
                "  dropped back as unlike the training set: {} ({} held exactly one)\n",
                self.unfamiliar, self.unfamiliar_one
            ));
        }
        if self.confusion.total() > 0 {
            out.push_str(&format!(
                "  estimation in the pipeline: {} of {} correct ({})\n",
                self.confusion.correct(),
                self.confusion.total(),
                pct(self.estimation_accuracy)
            ));
            out.push_str("    true \\ est      0      1     2+\n");
            for (i, row) in self.confusion.0.iter().enumerate() {
                let name = ["0", "1", "2+"][i];
                out.push_str(&format!(
                    "    {name:>10} {:>6} {:>6} {:>6}\n",
                    row[0], row[1], row[2]
                ));
            }
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::counting::CountEstimate;
    use crate::pipeline::{Attempt, PhaseTimes};

    fn outcome(time_s: f64, placed: u32, est: &[(u32, u32)]) -> TaskOutcome {
        TaskOutcome {
            seed: 0,
            end: TaskEnd::Placed,
            time_s,
            link: None,
            phase_times: PhaseTimes::default(),
            attempts: est
                .iter()
                .map(|&(e, t)| Attempt {
                    start_xy: [0.0, 0.0],
                    contact_s: None,
                    converged: true,
                    checks: None,
                    grasped: true,
                    estimate: Some(CountEstimate {
                        count: e,
                        votes: [0; 3],
                    }),
                    true_held: Some(t),
                    retry: None,
                    outcome: Some(AttemptOutcome::Held),
                    held_after_lift: Some(t),
                    close_sum_mm: Vec::new(),
                    remeasure: None,
                    emptied_at_xy: None,
                    fell_at_xy: None,
                    true_in_output_bin: None,
                    grip_width_mm: None,
                    between_tips: None,
                    evidence: None,
                    straddled: false,
                    load_bolts: None,
                    load_saturated: false,
                    dropped_outside: 0,
                    landing_near_wall: false,
                })
                .collect(),
            placed_true: Some(placed),
        }
    }

    #[test]
    fn table_row_and_confusion_by_hand() {
        let o = [
            outcome(10.0, 1, &[(1, 1)]),
            outcome(20.0, 1, &[(2, 2), (1, 1)]),
            outcome(30.0, 2, &[(1, 3)]),
            outcome(40.0, 0, &[(0, 1), (1, 0)]),
        ];
        let s = summarize(&o);
        assert_eq!(s.trials, 4);
        assert_eq!(
            s.placed,
            Placed {
                one: 2,
                zero: 1,
                multiple: 1
            }
        );
        assert_eq!(s.success_rate, Some(0.5));
        assert_eq!(s.mean_task_time_s, 25.0);
        // 2 successes in 100 s of task time.
        assert!((s.picks_per_hour - 72.0).abs() < 1e-9);
        assert_eq!(s.confusion.0, [[0, 1, 0], [1, 2, 0], [0, 1, 1]]);
        assert_eq!(s.estimation_accuracy, Some(0.5));
        let j = s.to_json();
        assert_eq!(j["placed"]["multiple"], 1);
        assert!(
            s.to_json_line().starts_with(r#"{"trials":4,"success_rate":0.5,"mean_task_time_s":25.0,"placed":{"one":2,"zero":1,"multiple":1},"estimation_accuracy":0.5,"picks_per_hour":72"#),
            "{}",
            s.to_json_line()
        );
    }

    #[test]
    fn tally_reads_the_same_summary_as_summarize_after_every_task() {
        let mut o = [
            outcome(10.0, 1, &[(1, 1)]),
            outcome(20.0, 1, &[(2, 2), (1, 1)]),
            outcome(30.0, 2, &[(1, 3)]),
        ];
        o[1].attempts[0].outcome = Some(AttemptOutcome::RodeOver);
        o[2].attempts[0].outcome = Some(AttemptOutcome::NoContact);
        let mut t = Tally::default();
        assert_eq!(t.summary(), summarize(&[]));
        for n in 1..=o.len() {
            t.add(&o[n - 1]);
            assert_eq!(t.tasks(), n as u64);
            assert_eq!(t.summary(), summarize(&o[..n]));
        }
        let s = t.summary();
        assert_eq!(s.outcomes.get(AttemptOutcome::Held), 2);
        assert_eq!(s.outcomes.get(AttemptOutcome::RodeOver), 1);
        assert_eq!(s.outcomes.with_contact(), 3);
        assert_eq!(s.hold_rate, Some(2.0 / 3.0));
    }

    #[test]
    fn what_lay_between_the_tips_is_counted_per_outcome() {
        use crate::rig::BetweenTips;
        let mut o = [outcome(10.0, 1, &[(1, 1), (1, 1), (1, 1), (1, 1)])];
        let a = &mut o[0].attempts;
        a[0].outcome = Some(AttemptOutcome::ClosedOnAir);
        a[0].between_tips = Some(BetweenTips {
            bolts: 2,
            top_axis_mm: Some(-1.5),
        });
        a[1].outcome = Some(AttemptOutcome::ClosedOnAir);
        a[1].between_tips = Some(BetweenTips::default());
        a[2].between_tips = Some(BetweenTips {
            bolts: 1,
            top_axis_mm: Some(0.4),
        });
        // A rig that cannot see (the arm) records nothing, and nothing is counted.
        a[3].between_tips = None;
        let s = summarize(&o);
        assert_eq!(s.closes_seen.get(AttemptOutcome::ClosedOnAir), 2);
        assert_eq!(s.bolt_between.get(AttemptOutcome::ClosedOnAir), 1);
        assert_eq!(s.bolt_above_tips.get(AttemptOutcome::ClosedOnAir), 0);
        assert_eq!(s.closes_seen.get(AttemptOutcome::Held), 1);
        assert_eq!(s.bolt_above_tips.get(AttemptOutcome::Held), 1);
        let text = s.to_text("sim");
        assert!(text.contains("closed on air 2/1/0 held 1/1/1"), "{text}");
    }

    #[test]
    fn too_wide_drop_backs_are_counted_with_the_singles_among_them() {
        let mut o = [
            outcome(10.0, 1, &[(1, 2), (1, 1), (1, 1)]),
            outcome(20.0, 1, &[(1, 3)]),
        ];
        o[0].attempts[0].retry = Some(RetryReason::TooWide);
        o[0].attempts[1].retry = Some(RetryReason::TooWide);
        o[0].attempts[2].retry = Some(RetryReason::CountNotOne);
        o[1].attempts[0].retry = Some(RetryReason::TooWide);
        let s = summarize(&o);
        assert_eq!((s.too_wide, s.too_wide_not_many), (3, 1));
        assert!(
            s.to_json_line()
                .ends_with(r#","too_wide":3,"unfamiliar":0,"too_heavy":0}"#)
        );
        assert!(
            s.to_text("M3")
                .contains("too wide for one bolt: 3 (1 held fewer than two)")
        );
        assert!(!summarize(&o[1..1]).to_text("M3").contains("too wide"));
    }

    #[test]
    fn reckoned_landings_are_checked_against_the_truth_in_the_output_bin() {
        let lost = |a: &mut Attempt, reckoned_in: bool, true_in: u32, near: bool| {
            a.fell_at_xy = Some([250.0, 40.0]);
            a.retry = (!reckoned_in).then_some(RetryReason::LostInTransport);
            a.true_in_output_bin = Some(true_in);
            a.landing_near_wall = near;
        };
        let mut o = [
            outcome(10.0, 1, &[(1, 1), (1, 1), (1, 1)]),
            outcome(10.0, 1, &[(1, 1), (1, 1)]),
        ];
        // Task 1: reckoned out and it landed in (wrong, near the wall), then reckoned out and
        // nothing more landed (right, near the wall), then reckoned in and in (right).
        lost(&mut o[0].attempts[0], false, 1, true);
        lost(&mut o[0].attempts[1], false, 1, true);
        lost(&mut o[0].attempts[2], true, 2, false);
        // Task 2 starts from an empty bin again: reckoned in, nothing landed (wrong).
        lost(&mut o[1].attempts[0], true, 0, false);
        let s = summarize(&o);
        let l = |reckoned, scored, wrong| Landings {
            reckoned,
            scored,
            wrong,
        };
        assert_eq!(s.landings, l(4, 4, 2));
        assert_eq!(s.landings_near_a_wall, l(2, 2, 1));
        assert!(
            s.to_text("M6").contains(
                "landing reckoned: 4 (2 wrong by the sim's truth); near a wall, so either side: 2 (1 wrong by the sim's truth)"
            ),
            "{}",
            s.to_text("M6")
        );
        // Without truth (the real rig) only the counts.
        o[1].attempts[0].true_in_output_bin = None;
        let text = summarize(&o[1..]).to_text("M6");
        assert!(
            text.contains("landing reckoned: 1; near a wall, so either side: 0\n"),
            "{text}"
        );
        assert!(!summarize(&o[..0]).to_text("M6").contains("reckoned"));
    }

    #[test]
    fn too_heavy_drop_backs_are_counted_with_the_singles_among_them() {
        let mut o = [outcome(10.0, 1, &[(1, 2), (1, 1), (1, 1)])];
        o[0].attempts[0].retry = Some(RetryReason::TooHeavy);
        o[0].attempts[1].retry = Some(RetryReason::TooHeavy);
        o[0].attempts[2].retry = Some(RetryReason::TooWide);
        let s = summarize(&o);
        assert_eq!((s.too_heavy, s.too_heavy_not_many), (2, 1));
        assert!(s.to_json_line().ends_with(r#","too_heavy":2}"#));
        assert!(
            s.to_text("M6")
                .contains("heavier than one bolt: 2 (1 held fewer than two)")
        );
        assert!(!summarize(&o[1..1]).to_text("M6").contains("heavier"));
    }

    #[test]
    fn weighings_with_a_sheet_at_the_end_of_its_range_are_counted() {
        let mut o = [outcome(10.0, 1, &[(1, 2), (1, 1), (1, 1)])];
        o[0].attempts[0].load_saturated = true;
        o[0].attempts[2].load_saturated = true;
        let s = summarize(&o);
        assert_eq!(s.weighed_saturated, 2);
        assert!(
            s.to_text("M6")
                .contains("end of the sensor's d range (reads light): 2")
        );
        assert!(!summarize(&o[1..1]).to_text("M6").contains("d range"));
    }

    #[test]
    fn bolts_spilled_outside_the_bins_are_counted_by_how_the_attempt_ended() {
        let mut o = [outcome(10.0, 1, &[(1, 2), (1, 1), (1, 1)])];
        o[0].attempts[0].retry = Some(RetryReason::CountNotOne);
        o[0].attempts[0].dropped_outside = 2;
        o[0].attempts[1].retry = Some(RetryReason::LostInMoveStop);
        o[0].attempts[1].dropped_outside = 1;
        o[0].attempts[2].dropped_outside = 1;
        let s = summarize(&o);
        assert_eq!(s.dropped_outside.values().sum::<u64>(), 4);
        assert!(s.to_text("M6").contains(
            "outside both bins (sim): 4 (count not one 2, lost in move-stop 1, placed 1)"
        ));
        assert!(!summarize(&o[1..1]).to_text("M6").contains("outside both"));
    }

    #[test]
    fn straddles_are_counted_with_the_holds_among_them() {
        let mut o = [outcome(10.0, 1, &[(1, 1), (1, 1), (1, 1)])];
        o[0].attempts[0].straddled = true;
        o[0].attempts[0].outcome = Some(AttemptOutcome::ClosedOnAir);
        o[0].attempts[1].straddled = true;
        let s = summarize(&o);
        assert_eq!((s.straddled, s.straddled_held), (2, 1));
        assert!(
            s.to_text("M3")
                .contains("closes on air spread and closed again: 2 (1 held after the lift)")
        );
        o[0].attempts[0].straddled = false;
        o[0].attempts[1].straddled = false;
        assert!(!summarize(&o).to_text("M3").contains("spread and closed"));
    }

    #[test]
    fn no_estimates_means_no_accuracy() {
        let s = summarize(&[outcome(5.0, 1, &[])]);
        assert_eq!(s.estimation_accuracy, None);
        assert!(s.to_json()["estimation_accuracy"].is_null());
    }
}
