//! What the workers hand the UI to show: the capture checklist, the sample just taken, a training
//! result, a finished task. Plain data, built by the workers from library results and read by
//! the pane state and the drawing code; it depends on nothing else in the TUI.

use crate::app::campaign::end_name;
use crate::dataset::Plan;
use crate::pipeline::{TaskEnd, TaskOutcome};
use crate::rig::GraspPose;
use crate::trace::Trace;

/// One line of the capture checklist: a (count, pose) cell of the paper's plan.
#[derive(Debug, Clone, PartialEq)]
pub struct PlanRow {
    pub count: u32,
    /// Set for one-bolt rows (the paper spreads class 1 over poses 1–4).
    pub pose: Option<GraspPose>,
    pub have: u32,
    pub want: u32,
}

impl PlanRow {
    pub fn label(&self) -> String {
        match (self.count, self.pose) {
            (1, Some(p)) => format!("1 bolt, pose {} ({})", p.number(), p.describe()),
            (1, None) => "1 bolt".to_string(),
            (c, _) => format!("{c} bolts"),
        }
    }

    /// At most 26 characters, for the checklist.
    pub fn short_label(&self) -> String {
        match (self.count, self.pose) {
            (1, Some(p)) => {
                let (part, lie) = match p {
                    GraspPose::HeadHorizontal => ("head", "horiz"),
                    GraspPose::HeadVertical => ("head", "vert"),
                    GraspPose::ShaftHorizontal => ("shaft", "horiz"),
                    GraspPose::ShaftVertical => ("shaft", "vert"),
                };
                format!("1 bolt, pose {} {part} {lie}", p.number())
            }
            _ => self.label(),
        }
    }

    pub fn done(&self) -> bool {
        self.have >= self.want
    }
}

/// The checklist rows of a capture plan (the paper's: [`Plan::paper`]), one per cell.
pub fn plan_rows(plan: &Plan) -> Vec<PlanRow> {
    plan.cells
        .iter()
        .map(|c| PlanRow {
            count: c.count,
            pose: c.pose,
            have: c.done,
            want: c.target,
        })
        .collect()
}

/// What the dataset on disk holds, in plan form.
#[derive(Debug, Clone, PartialEq)]
pub struct DatasetView {
    pub name: String,
    pub rows: Vec<PlanRow>,
    /// Samples in the dataset (including any outside the plan).
    pub total: u32,
    /// Picked samples per class beside the staged plan (shown when the dataset has any).
    pub picked: Option<crate::dataset::PickedPlan>,
}

/// The sample just captured.
#[derive(Debug, Clone, PartialEq)]
pub struct CapturedView {
    /// "1 bolt, pose 2 (…)", as in the checklist.
    pub label: String,
    /// Where it was written (file or sample id).
    pub id: String,
    pub trace: Trace,
}

/// How far a capture from blind picks has come: picked samples added of those asked for, and
/// per class (0, 1, 2+) so far.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct PickProgress {
    pub added: u32,
    pub of: u32,
    pub classes: [u32; 3],
}

/// Result of one training run.
#[derive(Debug, Clone, PartialEq)]
pub struct TrainView {
    pub samples: usize,
    pub test_accuracy: f64,
    pub cv_accuracy: f64,
    /// Rows: true count 0, 1, 2; columns: predicted.
    pub confusion: [[u32; 3]; 3],
    pub c: f64,
    pub gamma: f64,
    pub model_path: String,
    pub model_hash: String,
    /// Accuracy on the held-out picked samples (`None`: the dataset has none held out).
    pub picked_accuracy: Option<f64>,
    /// The dataset it was trained on, and when (UTC), as its training note says.
    pub dataset: String,
    pub trained_at: String,
}

/// One finished campaign task.
#[derive(Debug, Clone, PartialEq)]
pub struct TaskLine {
    /// 0-based task index.
    pub index: u32,
    pub success: bool,
    /// Short outcome text ("placed 1", "timeout", …).
    pub outcome: String,
    /// Bolts that ended in the output bin.
    pub placed: u32,
    /// Simulated (or real) task time, s.
    pub time_s: f64,
    pub attempts: u32,
    /// Every in-pipeline count estimate of the task with the true count, if known.
    pub estimates: Vec<(u32, Option<u32>)>,
}

impl TaskLine {
    /// The line of task `index` (0-based) that ended with `o`.
    pub fn of(index: u32, o: &TaskOutcome) -> TaskLine {
        let check = o.bin_check.filter(|_| o.placed_true.is_none());
        let placed = o
            .placed_true
            .or(check.map(|c| c.placed))
            .unwrap_or(u32::from(o.end == TaskEnd::Placed));
        // A real rig's count: the technician's, or the pipeline's own reading (unverified).
        let by = match check {
            _ if o.placed_true.is_some() => "",
            Some(c) if c.verified => " (counted)",
            _ => " (unverified)",
        };
        TaskLine {
            index,
            success: o.success().unwrap_or(o.end == TaskEnd::Placed),
            outcome: match &o.end {
                TaskEnd::Placed => format!("placed {placed}{by}"),
                _ if check.is_some_and(|c| c.verified) => {
                    format!("{}, {placed} in the bin{by}", end_name(&o.end))
                }
                TaskEnd::RigFault(e) => format!("rig fault: {e}"),
                end => end_name(end).to_string(),
            },
            placed,
            time_s: o.time_s,
            attempts: o.attempts.len() as u32,
            estimates: o
                .attempts
                .iter()
                .filter_map(|a| a.estimate.map(|e| (e.count, a.true_held)))
                .collect(),
        }
    }
}
