//! Two campaigns on the same tasks, compared pair by pair: McNemar's exact test for success and a
//! paired bootstrap for mean task time and attempts. Pairing cancels what a task's pile and start
//! point cost both runs alike, so it tells far smaller differences apart than two summaries do.

use super::TaskRecord;
use super::stats::intervals::{
    self, Interval, mcnemar_p, paired_bootstrap_diff, tasks_to_detect_mean, tasks_to_detect_success,
};
use serde::Serialize;

/// Differences a comparison says it could or could not detect, and sizes it plans for.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Targets {
    /// A success difference worth detecting, as a fraction (0.05 = 5 points).
    pub success: f64,
    /// A mean task-time difference worth detecting, s.
    pub time_s: f64,
    /// A mean attempts difference worth detecting.
    pub attempts: f64,
}

impl Default for Targets {
    fn default() -> Targets {
        Targets {
            success: 0.05,
            time_s: 0.5,
            attempts: 0.25,
        }
    }
}

/// Paired success: how many of the scored pairs each run got right, and where they disagree.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct PairedSuccess {
    pub pairs: u64,
    pub a: u64,
    pub b: u64,
    /// Pairs only A placed exactly one bolt in.
    pub only_a: u64,
    /// Pairs only B placed exactly one bolt in.
    pub only_b: u64,
    /// McNemar's exact two-sided p-value.
    pub p_value: f64,
    /// Roughly the pairs that would detect [`Targets::success`] at this disagreement rate.
    pub tasks_to_detect: Option<u64>,
}

/// A paired mean difference `b − a` with its 95 % bootstrap interval.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct PairedMean {
    pub mean_a: f64,
    pub mean_b: f64,
    pub diff: f64,
    pub interval: Interval,
    /// Roughly the pairs that would detect the target difference at this spread.
    pub tasks_to_detect: Option<u64>,
}

impl PairedMean {
    /// Whether the interval of the difference excludes zero.
    pub fn detected(&self) -> bool {
        !self.interval.contains(0.0)
    }
}

/// The whole comparison.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Comparison {
    pub tasks: u64,
    pub targets: Targets,
    /// `None` when no pair has ground truth on both sides (real rigs, unverified).
    pub success: Option<PairedSuccess>,
    pub time_s: PairedMean,
    pub attempts: PairedMean,
}

/// Why two records cannot be compared task by task.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum CompareError {
    #[error("no tasks to compare")]
    Empty,
    #[error(
        "A has {a} tasks and B {b}; they are compared over the first {n} only if their seeds agree — they do not at task {index}"
    )]
    Unpaired {
        a: usize,
        b: usize,
        n: usize,
        index: u64,
    },
}

/// Compare the first `min(len)` tasks of `a` and `b`, which must be the same tasks: the same
/// index and task seed in each pair (the same campaign seed; the caller checks the pile).
pub fn compare(
    a: &[TaskRecord],
    b: &[TaskRecord],
    targets: Targets,
) -> Result<Comparison, CompareError> {
    let n = a.len().min(b.len());
    if n == 0 {
        return Err(CompareError::Empty);
    }
    if let Some((x, _)) = a
        .iter()
        .zip(b)
        .find(|(x, y)| x.index != y.index || x.outcome.seed != y.outcome.seed)
    {
        return Err(CompareError::Unpaired {
            a: a.len(),
            b: b.len(),
            n,
            index: x.index,
        });
    }
    let (a, b) = (&a[..n], &b[..n]);
    let times = |r: &[TaskRecord]| r.iter().map(|t| t.outcome.time_s).collect::<Vec<_>>();
    let attempts = |r: &[TaskRecord]| {
        r.iter()
            .map(|t| t.outcome.attempts.len() as f64)
            .collect::<Vec<_>>()
    };
    Ok(Comparison {
        tasks: n as u64,
        targets,
        success: paired_success(a, b, targets.success),
        time_s: paired_mean(&times(a), &times(b), targets.time_s),
        attempts: paired_mean(&attempts(a), &attempts(b), targets.attempts),
    })
}

fn paired_success(a: &[TaskRecord], b: &[TaskRecord], target: f64) -> Option<PairedSuccess> {
    let pairs: Vec<(bool, bool)> = a
        .iter()
        .zip(b)
        .filter_map(|(x, y)| Some((x.outcome.success()?, y.outcome.success()?)))
        .collect();
    if pairs.is_empty() {
        return None;
    }
    let count = |f: &dyn Fn(&(bool, bool)) -> bool| pairs.iter().filter(|p| f(p)).count() as u64;
    let only_a = count(&|p| p.0 && !p.1);
    let only_b = count(&|p| p.1 && !p.0);
    let n = pairs.len() as u64;
    Some(PairedSuccess {
        pairs: n,
        a: count(&|p| p.0),
        b: count(&|p| p.1),
        only_a,
        only_b,
        p_value: mcnemar_p(only_a, only_b),
        tasks_to_detect: tasks_to_detect_success((only_a + only_b) as f64 / n as f64, target),
    })
}

fn paired_mean(a: &[f64], b: &[f64], target: f64) -> PairedMean {
    let (diff, interval) = paired_bootstrap_diff(a, b).expect("equal, non-empty");
    let diffs: Vec<f64> = a.iter().zip(b).map(|(x, y)| y - x).collect();
    let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
    PairedMean {
        mean_a: mean(a),
        mean_b: mean(b),
        diff,
        interval,
        tasks_to_detect: intervals::std_dev(&diffs).and_then(|sd| tasks_to_detect_mean(sd, target)),
    }
}

impl Comparison {
    /// Whether any figure differs detectably (at 95 %).
    pub fn any_difference(&self) -> bool {
        self.success.is_some_and(|s| s.p_value < 0.05)
            || self.time_s.detected()
            || self.attempts.detected()
    }

    /// The printed form: one block per figure, each with its verdict.
    pub fn to_text(&self) -> String {
        let mut out = format!(
            "{} paired tasks (A then B; differences are B − A)\n",
            self.tasks
        );
        match self.success {
            Some(s) => {
                let pct = |k: u64| 100.0 * k as f64 / s.pairs as f64;
                let verdict = if s.p_value < 0.05 {
                    "a detectable difference"
                } else {
                    "no detectable difference"
                };
                out.push_str(&format!(
                    "  success      A {:.1} %  B {:.1} %  ({:+.1} points; only A {}, only B {}; \
                     McNemar p = {:.3}): {verdict}\n",
                    pct(s.a),
                    pct(s.b),
                    pct(s.b) - pct(s.a),
                    s.only_a,
                    s.only_b,
                    s.p_value
                ));
                out.push_str(&format!(
                    "               {} to detect {:.0} points at this disagreement\n",
                    plan(s.tasks_to_detect),
                    self.targets.success * 100.0
                ));
            }
            None => out.push_str("  success      not scored on both sides (no ground truth)\n"),
        }
        for (name, m, unit, target) in [
            ("mean time", &self.time_s, " s", self.targets.time_s),
            ("attempts", &self.attempts, "", self.targets.attempts),
        ] {
            let verdict = if m.detected() {
                "a detectable difference"
            } else {
                "no detectable difference"
            };
            out.push_str(&format!(
                "  {name:<12} A {:.2}{unit}  B {:.2}{unit}  ({:+.2}{unit}, 95 % {:+.2} to {:+.2}): {verdict}\n",
                m.mean_a, m.mean_b, m.diff, m.interval.lo, m.interval.hi
            ));
            out.push_str(&format!(
                "               {} to detect {target}{unit} at this spread\n",
                plan(m.tasks_to_detect)
            ));
        }
        out
    }
}

fn plan(n: Option<u64>) -> String {
    n.map_or("cannot say how many tasks are needed".into(), |n| {
        format!("about {} tasks are needed", n.max(2))
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::pipeline::{Attempt, TaskEnd, TaskOutcome};

    fn task(index: u64, time_s: f64, placed: u32, attempts: usize) -> TaskRecord {
        TaskRecord {
            index,
            outcome: TaskOutcome {
                seed: 1000 + index,
                end: TaskEnd::Placed,
                time_s,
                link: None,
                bin_check: None,
                phase_times: Default::default(),
                attempts: vec![Attempt::default(); attempts],
                placed_true: Some(placed),
            },
        }
    }

    fn run(n: u64, slower_s: f64, fail_every: u64) -> Vec<TaskRecord> {
        (0..n)
            .map(|i| {
                let placed = u32::from(fail_every == 0 || i % fail_every != 0);
                task(
                    i,
                    8.0 + (i * 7 % 13) as f64 + slower_s,
                    placed,
                    1 + (i % 3) as usize,
                )
            })
            .collect()
    }

    #[test]
    fn a_run_against_itself_differs_in_nothing() {
        let a = run(60, 0.0, 0);
        let c = compare(&a, &a, Targets::default()).unwrap();
        assert!(!c.any_difference());
        assert_eq!(c.time_s.diff, 0.0);
        assert_eq!(c.success.unwrap().p_value, 1.0);
        let text = c.to_text();
        assert_eq!(
            text.matches("no detectable difference").count(),
            3,
            "{text}"
        );
    }

    #[test]
    fn a_slower_and_worse_run_is_found_and_the_sizes_are_planned() {
        let a = run(60, 0.0, 0);
        let b = run(60, 1.0, 5);
        let c = compare(&a, &b, Targets::default()).unwrap();
        let s = c.success.unwrap();
        assert_eq!((s.only_a, s.only_b), (12, 0));
        assert!(s.p_value < 0.001 && c.time_s.detected() && !c.attempts.detected());
        assert!((c.time_s.diff - 1.0).abs() < 1e-9);
        // A constant shift has no spread: no plan can be given for time.
        assert_eq!(c.time_s.tasks_to_detect, None);
        assert!(s.tasks_to_detect.is_some_and(|n| n > 0));
        assert!(
            c.to_text()
                .contains("(+1.00 s, 95 % +1.00 to +1.00): a detectable difference")
        );
    }

    #[test]
    fn records_of_other_tasks_are_refused() {
        let a = run(5, 0.0, 0);
        let mut b = run(5, 0.0, 0);
        b[3].outcome.seed += 1;
        assert_eq!(
            compare(&a, &b, Targets::default()),
            Err(CompareError::Unpaired {
                a: 5,
                b: 5,
                n: 5,
                index: 3
            })
        );
        assert_eq!(
            compare(&a, &[], Targets::default()),
            Err(CompareError::Empty)
        );
    }
}
