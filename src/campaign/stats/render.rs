//! The printed forms of a [`Summary`]: the `--json` line and the plain-text Table II row.

use super::intervals::Interval;
use super::{Intervals, Landings, Outcomes, Placed, SEAT_DEPTH_EDGES_MM, Summary};
use crate::pipeline::AttemptOutcome;
use serde::Serialize;

impl Outcomes {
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
    intervals: Intervals,
    /// Real rigs: tasks scored by the technician's count and tasks left unverified (absent for
    /// a simulated rig, whose every task has the sim's truth).
    #[serde(skip_serializing_if = "Option::is_none")]
    verified: Option<u64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    unverified: Option<u64>,
}

impl Landings {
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

impl Intervals {
    /// `  95 % intervals: success 97.5–100.0 %, time 9.8–10.9 s, …` (`None` with nothing to say).
    fn to_text(self) -> Option<String> {
        let pct = |i: Interval| format!("{:.1}–{:.1} %", i.lo * 100.0, i.hi * 100.0);
        let num = |i: Interval, unit: &str| format!("{:.2}–{:.2}{unit}", i.lo, i.hi);
        let parts: Vec<String> = [
            self.success_rate.map(|i| format!("success {}", pct(i))),
            self.mean_task_time_s
                .map(|i| format!("mean time {}", num(i, " s"))),
            self.mean_attempts
                .map(|i| format!("attempts {}", num(i, ""))),
            self.hold_rate
                .map(|i| format!("held after the lift {}", pct(i))),
        ]
        .into_iter()
        .flatten()
        .collect();
        (!parts.is_empty()).then(|| format!("  95 % intervals: {}\n", parts.join(", ")))
    }
}

impl Summary {
    /// The `--json` form as a value, with exactly the keys `trials`, `success_rate`,
    /// `mean_task_time_s`, `placed`, `estimation_accuracy`, `picks_per_hour`, `mean_attempts`,
    /// `hold_rate`, `attempt_outcomes`, `too_wide`, `unfamiliar`, `too_heavy` and `intervals`
    /// (each `{"lo", "hi"}` or null; a `serde_json::Value` sorts them).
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
            intervals: self.intervals,
            verified: self.real_rig().then_some(self.verified),
            unverified: self.real_rig().then_some(self.unverified),
        }
    }

    /// Some task had no sim truth: a real rig's campaign, scored by the technician.
    fn real_rig(&self) -> bool {
        self.verified + self.unverified > 0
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
        if let Some(line) = self.intervals.to_text() {
            out.push_str(&line);
        }
        if self.real_rig() {
            out.push_str(&format!(
                "  scored by the technician's count: {} of {} tasks; {} unverified (not in the \
                 success rate)\n",
                self.verified, self.trials, self.unverified
            ));
        }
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
        if self.seats_by_depth.iter().sum::<u64>() > 0 {
            out.push_str("  seated attempts by depth below the first contact:");
            let edges = SEAT_DEPTH_EDGES_MM;
            for (i, (&n, &held)) in self
                .seats_by_depth
                .iter()
                .zip(&self.seats_held_by_depth)
                .enumerate()
            {
                let range = match i {
                    0 => format!("< {}", edges[0]),
                    i if i == edges.len() => format!("≥ {}", edges[i - 1]),
                    i => format!("{}–{}", edges[i - 1], edges[i]),
                };
                let sep = if i == 0 { "" } else { " ·" };
                out.push_str(&format!("{sep} {range} mm {n}, {held} held"));
            }
            out.push('\n');
        }
        if self.straddled > 0 {
            out.push_str(&format!(
                "  closes on air spread and closed again: {} ({} held after the lift)\n",
                self.straddled, self.straddled_held
            ));
        }
        if self.regripped > 0 {
            out.push_str(&format!(
                "  shuts on the lift gone back down, spread and closed again: {} ({} held after the lift)\n",
                self.regripped, self.regripped_held
            ));
        }
        if self.straddled + self.regripped > 0 {
            // Each attempt may close more than once: say what one close holds, too.
            let held = self.outcomes.get(AttemptOutcome::Held);
            out.push_str(&format!(
                "  closes: {} ({} per close held after the lift)\n",
                self.closes,
                pct((self.closes > 0).then(|| held as f64 / self.closes as f64))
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
