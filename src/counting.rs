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

pub trait CountEstimator: Send + Sync {
    fn estimate(&self, trace: &Trace) -> Result<CountEstimate, String>;
    /// Content hash of the model, stored in campaign records.
    fn model_hash(&self) -> String;
}
