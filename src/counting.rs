//! The seam between the pipeline and whatever counts held bolts from a move-and-stop trace
//! (the trained SVM of `estimate`, or a test double).

use crate::trace::Trace;
use serde::{Deserialize, Serialize};

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct CountEstimate {
    /// Estimated bolts held: 0, 1 or 2 (2 stands for "two or more").
    pub count: u32,
    /// One-vs-one votes for classes 0, 1, 2.
    pub votes: [u32; 3],
}

/// Pairwise decision values behind an estimate: `([a, b], f)` per one-vs-one machine, `f ≥ 0`
/// meaning `a` won.
pub type Decisions = Vec<([u32; 2], f64)>;

/// An estimate with what lies behind it.
#[derive(Debug, Clone, PartialEq)]
pub struct Decided {
    pub estimate: CountEstimate,
    /// The pairwise decision values; `None` from an estimator without them (never remeasured).
    pub decisions: Option<Decisions>,
    /// How far the trace moved the estimator from what it says for a sample unlike anything it
    /// was trained on (0 = no evidence either way); `None` from an estimator that cannot tell.
    pub evidence: Option<f64>,
}

/// Why an estimator gave no count, by cause (the pipeline ends the task with it).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum CountError {
    /// This trace cannot be counted (non-finite features or decision values).
    #[error("{0}")]
    Trace(String),
    /// The estimator cannot run at all (a model unfit for the profile, a labeller gone).
    #[error("{0}")]
    Estimator(String),
}

pub trait CountEstimator: Send + Sync {
    fn estimate(&self, trace: &Trace) -> Result<CountEstimate, CountError>;
    /// The estimate with its decision values and evidence, so a caller can tell how sure it is.
    fn decide(&self, trace: &Trace) -> Result<Decided, CountError> {
        Ok(Decided {
            estimate: self.estimate(trace)?,
            decisions: None,
            evidence: None,
        })
    }
    /// Content hash of the model, stored in campaign records.
    fn model_hash(&self) -> String;
}

/// Unsure: the votes split (no class won two machines), or one of the winner's machines decided
/// within `margin` of 0.
pub fn is_unsure(estimate: &CountEstimate, decisions: &Decisions, margin: f64) -> bool {
    let winner = estimate.count;
    estimate.votes[winner.min(2) as usize] < 2
        || decisions
            .iter()
            .any(|(pair, f)| pair.contains(&winner) && f.abs() < margin)
}

/// One estimate from two measurements: each machine decides on the mean of its two decision
/// values, then the votes are counted as for one (ties to the larger summed |decision|).
pub fn combine(a: &Decisions, b: &Decisions) -> CountEstimate {
    let mut votes = [0u32; 3];
    let mut strength = [0.0f64; 3];
    for ((pair, fa), (_, fb)) in a.iter().zip(b) {
        let f = (fa + fb) / 2.0;
        let w = if f >= 0.0 { pair[0] } else { pair[1] }.min(2) as usize;
        votes[w] += 1;
        strength[w] += f.abs();
    }
    let mut count = 0;
    for k in 1..3 {
        if votes[k] > votes[count] || (votes[k] == votes[count] && strength[k] > strength[count]) {
            count = k;
        }
    }
    CountEstimate {
        count: count as u32,
        votes,
    }
}

/// Both estimates of an attempt that was measured twice, and the rig time the second took.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Remeasure {
    pub first: CountEstimate,
    pub second: CountEstimate,
    pub time_s: f64,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn split_votes_or_a_close_winner_are_unsure_and_two_measurements_average() {
        let d = |f: [f64; 3]| -> Decisions { vec![([0, 1], f[0]), ([0, 2], f[1]), ([1, 2], f[2])] };
        let one = CountEstimate {
            count: 1,
            votes: [0, 2, 1],
        };
        assert!(!is_unsure(&one, &d([-1.0, 0.1, 0.9]), 0.25));
        assert!(is_unsure(&one, &d([-1.0, 0.1, 0.2]), 0.25));
        let split = CountEstimate {
            count: 0,
            votes: [1, 1, 1],
        };
        assert!(is_unsure(&split, &d([1.0, -1.0, 1.0]), 0.25));
        // 1 wins narrowly over 2 first, clearly loses the second time: the mean says 2.
        let c = combine(&d([-1.0, -1.0, 0.1]), &d([-1.0, -1.0, -0.9]));
        assert_eq!(
            c,
            CountEstimate {
                count: 2,
                votes: [0, 1, 2]
            }
        );
    }
}
