//! The pick → detect → estimate → place state machine on the rig traits (paper Fig. 1), the same
//! code for the simulation, the virtual COBOTTA and the real one.
//!
//! One task = pick until exactly one bolt is believed held, place it, done — or give up after
//! `campaign.max_attempts` picks or `campaign.task_budget_s` of rig time. Time is the sensor
//! stream: every step pulls samples from the rig, and the task's duration is rig sample time.
//! Ground truth (simulated rigs only) is copied into the outcome for scoring; no decision reads it.

mod geometry;
mod meter;
mod run;

pub use geometry::{clamp_to_bin, move_stop_overhang_mm, move_stop_start, random_start};
pub use run::run_task;

use crate::counting::CountEstimate;
use crate::grasp::GraspChecks;
use crate::pose::Pose;
use crate::rig::RigError;
use crate::sensor::Sample;
use serde::{Deserialize, Serialize};

/// Phases of one pick attempt, in the order they normally run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Phase {
    /// Open the jaws and move above the random start point.
    Approach,
    /// Blind descent: Eq. 3 lowers the hand until a fingertip touches the pile.
    Descent,
    /// Full 5-DoF feedback (Eqs. 1–5) until the fingers sit in the pile.
    Feedback,
    /// Close in force mode; grasp check 1 right after.
    Close,
    /// Lift clear of the pile; grasp check 2 before the move-and-stop.
    Lift,
    /// The move-and-stop excitation (estimation only).
    MoveStop,
    /// Carry the hand over the output bin.
    Transport,
    /// Open over the output bin.
    Place,
    /// Open over the pick bin to let go of a rejected grasp.
    DropBack,
}

impl Phase {
    pub const ALL: [Phase; 9] = [
        Phase::Approach,
        Phase::Descent,
        Phase::Feedback,
        Phase::Close,
        Phase::Lift,
        Phase::MoveStop,
        Phase::Transport,
        Phase::Place,
        Phase::DropBack,
    ];

    pub fn name(self) -> &'static str {
        match self {
            Phase::Approach => "approach",
            Phase::Descent => "descent",
            Phase::Feedback => "feedback",
            Phase::Close => "close",
            Phase::Lift => "lift",
            Phase::MoveStop => "move-stop",
            Phase::Transport => "transport",
            Phase::Place => "place",
            Phase::DropBack => "drop-back",
        }
    }
}

/// Why an attempt did not end in a placement.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RetryReason {
    /// The descent never touched anything before `control.feedback_timeout_s`.
    NoContact,
    /// Neither grasp check exceeded the Eq. 6 threshold.
    NotGrasped,
    /// The estimator said 0 or 2+.
    CountNotOne,
    /// The tips touched the pile but never sat in it before `control.feedback_timeout_s`.
    FeedbackTimeout,
    /// d1 + d2 rose during the close: the tips rode up over a bolt; reopened and seated again.
    RodeOver,
    /// Eq. 6 read the grip empty after the move-and-stop: the move shook the bolt out.
    LostInMoveStop,
    /// Eq. 6 read the grip empty over the output bin: nothing was left to place.
    LostInTransport,
    /// The jaws stood wider than `grasp.max_grip_width_mm`: more than one bolt between them.
    TooWide,
    /// The move-and-stop was unlike anything the estimator was trained on
    /// (`estimator.min_evidence`): its count was not believed.
    Unfamiliar,
    /// The sheets carried more than `grasp.max_load_bolts` bolts' weight at check 2.
    TooHeavy,
}

impl RetryReason {
    pub fn name(self) -> &'static str {
        match self {
            RetryReason::NoContact => "no contact",
            RetryReason::NotGrasped => "not grasped",
            RetryReason::CountNotOne => "count not one",
            RetryReason::FeedbackTimeout => "feedback timeout",
            RetryReason::RodeOver => "rode over",
            RetryReason::LostInMoveStop => "lost in move-stop",
            RetryReason::LostInTransport => "lost in transport",
            RetryReason::TooWide => "too wide",
            RetryReason::Unfamiliar => "unfamiliar",
            RetryReason::TooHeavy => "too heavy",
        }
    }
}

/// Why an attempt ended the way it did, from what the pipeline measured (plus, in the sim, what
/// the ground truth says is held after the lift, in [`Attempt::held_after_lift`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum AttemptOutcome {
    /// The descent touched nothing.
    NoContact,
    /// Contact, but Eqs. 1–5 never settled with both sheets loaded; both or neither loaded at the end.
    FeedbackTimeout,
    /// Timed out with exactly one sheet loaded: one tip on a bolt, the other in the air.
    OneFinger,
    /// d1 + d2 rose during the close: the tip edges rode up over a bolt.
    RodeOver,
    /// The jaws closed on nothing: the fingertips met during the close, or both Eq. 6 checks
    /// stayed low through the whole lift.
    ClosedOnAir,
    /// The jaws stopped on something with a gap between the tips, then shut on the check lift with
    /// Eq. 6 low: what they squeezed stayed in the pile (tip ends caught on it, or a bolt pinched
    /// above its middle by the tip edges).
    ShutOnLift,
    /// Check 1 (tips just clear of the pile) high, check 2 (after the lift) low: lost on the lift.
    SqueezedThenLost,
    /// Check 2 high: something is held after the lift.
    Held,
}

impl AttemptOutcome {
    pub const ALL: [AttemptOutcome; 8] = [
        AttemptOutcome::NoContact,
        AttemptOutcome::FeedbackTimeout,
        AttemptOutcome::OneFinger,
        AttemptOutcome::RodeOver,
        AttemptOutcome::ClosedOnAir,
        AttemptOutcome::ShutOnLift,
        AttemptOutcome::SqueezedThenLost,
        AttemptOutcome::Held,
    ];

    pub fn name(self) -> &'static str {
        match self {
            AttemptOutcome::NoContact => "no contact",
            AttemptOutcome::FeedbackTimeout => "feedback timeout",
            AttemptOutcome::OneFinger => "one finger",
            AttemptOutcome::RodeOver => "rode over",
            AttemptOutcome::ClosedOnAir => "closed on air",
            AttemptOutcome::ShutOnLift => "shut on the lift",
            AttemptOutcome::SqueezedThenLost => "squeezed, lost",
            AttemptOutcome::Held => "held",
        }
    }

    /// The jaws closed in this attempt (it got past the seating).
    pub fn closed(self) -> bool {
        !matches!(
            self,
            AttemptOutcome::NoContact | AttemptOutcome::FeedbackTimeout | AttemptOutcome::OneFinger
        )
    }

    /// One letter for plots and the bin map (never colour alone).
    pub fn letter(self) -> char {
        match self {
            AttemptOutcome::NoContact => 'N',
            AttemptOutcome::FeedbackTimeout => 'T',
            AttemptOutcome::OneFinger => '1',
            AttemptOutcome::RodeOver => 'R',
            AttemptOutcome::ClosedOnAir => 'A',
            AttemptOutcome::ShutOnLift => 'S',
            AttemptOutcome::SqueezedThenLost => 'L',
            AttemptOutcome::Held => 'H',
        }
    }

    /// The tips reached the pile (the denominator of the per-attempt hold rate).
    pub fn had_contact(self) -> bool {
        self != AttemptOutcome::NoContact
    }
}

/// Everything the pipeline reports while it runs (for the TUI's live view and for logs).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "event", rename_all = "snake_case")]
pub enum Event {
    TaskStarted {
        seed: u64,
    },
    AttemptStarted {
        attempt: u32,
        start: Pose,
    },
    PhaseEntered {
        attempt: u32,
        phase: Phase,
        t: f64,
    },
    /// The first fingertip contact of the descent.
    Contact {
        t: f64,
        pose: Pose,
    },
    /// The feedback settled (or timed out: `converged` false).
    Settled {
        converged: bool,
        pose: Pose,
    },
    /// One Eq. 6 check (`which` 1 = after closing, 2 = before the move-and-stop, 3 = after it).
    GraspCheck {
        which: u8,
        l2: f64,
        threshold: f64,
    },
    Estimate {
        estimate: CountEstimate,
    },
    /// The move-and-stop trace an estimate was made from, with the true count held at the end
    /// of the move (sim only). Sent once per move-and-stop, before [`Event::Estimate`], so
    /// campaign records and pick captures can keep it.
    MoveStopTrace {
        attempt: u32,
        trace: crate::trace::Trace,
        true_held: Option<u32>,
        /// The repeated move-and-stop of an unsure estimate (`estimator.remeasure`).
        #[serde(default, skip_serializing_if = "std::ops::Not::not")]
        remeasure: bool,
    },
    Retry {
        attempt: u32,
        reason: RetryReason,
    },
    Placed {
        attempt: u32,
    },
    /// An attempt's end class (before its retry or placement).
    AttemptEnded {
        attempt: u32,
        start_xy: [f64; 2],
        outcome: AttemptOutcome,
    },
    /// Every [`SAMPLE_EVENT_EVERY`]th sample, for live display.
    Sample {
        sample: Sample,
        pose: Pose,
    },
    TaskFinished {
        end: TaskEnd,
        time_s: f64,
    },
}

/// Sample events are sent at 1/N of the 200 Hz stream (20 Hz) to keep displays cheap.
pub const SAMPLE_EVENT_EVERY: u64 = 10;

/// How a task ended.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum TaskEnd {
    /// Something judged to be one bolt was opened over the output bin.
    Placed,
    /// `campaign.max_attempts` picks without a placement.
    AttemptsExhausted,
    /// `campaign.task_budget_s` of rig time ran out.
    BudgetExceeded,
    /// The rig refused a command or the simulation failed; the campaign goes on.
    RigFault(String),
}

/// One pick attempt as recorded.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct Attempt {
    /// Hand x, y of the random start point (base frame, mm).
    pub start_xy: [f64; 2],
    /// Rig time of the first contact since the task began, s.
    pub contact_s: Option<f64>,
    pub converged: bool,
    pub checks: Option<GraspChecks>,
    pub grasped: bool,
    pub estimate: Option<CountEstimate>,
    /// Bolts really held when the count was estimated (sim only; scoring only).
    pub true_held: Option<u32>,
    pub retry: Option<RetryReason>,
    /// How the attempt ended (absent in records written before it was recorded).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub outcome: Option<AttemptOutcome>,
    /// Both estimates when the move-and-stop was repeated (`estimator.remeasure`); `estimate`
    /// then holds the combined one.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub remeasure: Option<crate::counting::Remeasure>,
    /// Bolts really held when check 2 was read, after the lift (sim only; scoring only).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub held_after_lift: Option<u32>,
    /// d1 + d2 during the close, every [`CLOSE_TRACE_EVERY`]th sample, mm (at most
    /// [`CLOSE_TRACE_MAX`] values).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub close_sum_mm: Vec<f64>,
    /// Hand x, y (base frame, mm) where the grip went empty on the way to the output bin, when
    /// check 4 found it empty there.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub emptied_at_xy: Option<[f64; 2]>,
    /// Where a bolt let go there was as it fell past the output bin's rim (base frame, mm): the
    /// point that decided whether it counts as placed.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub fell_at_xy: Option<[f64; 2]>,
    /// Bolts really in the output bin once that bolt had landed: after the release over the bin,
    /// or after the drop-back of a retry (sim only; scoring only).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub true_in_output_bin: Option<u32>,
    /// `fell_at_xy` lies within the reckoning's error of an output-bin wall, so whether that
    /// bolt is in the bin cannot be told from the sheets.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub landing_near_wall: bool,
    /// Jaw width when check 1 was read, the tips lifted clear of the pile, mm: what the gripper
    /// closed on (absent when the jaws shut during the close, so no check 1 was read).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub grip_width_mm: Option<f64>,
    /// The estimator's evidence for the first move-and-stop, when `estimator.min_evidence` is set.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub evidence: Option<f64>,
    /// What lay between the fingertips as the close began (sim only; diagnosis only).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub between_tips: Option<crate::rig::BetweenTips>,
    /// The first close met on air and the tips were spread and closed again
    /// (`grasp.straddle_width_mm`); the outcome and `close_sum_mm` are the second close's.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub straddled: bool,
    /// The jaws shut on the check lift, went back down to where they had closed, spread and
    /// closed once more (`grasp.straddle_after_lift_shut`); the outcome is that close's.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub regripped: bool,
    /// How far above the height where the jaws closed they first shut on the check lift, mm
    /// (where the bolt slid out; absent when no lift shut).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub lift_shut_mm: Option<f64>,
    /// The weight the sheets carried at check 2, in bolts (`grasp.max_load_bolts` set).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub load_bolts: Option<f64>,
    /// A sheet read an end of the sensor's d range during that weighing, so `load_bolts` is
    /// not the weight: a sheet held at the floor reads less stretch than it bears.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub load_saturated: bool,
    /// Bolts that came to lie outside both bins during this attempt, on the table (sim only):
    /// what a drop-back or a bolt shaken loose spilled.
    #[serde(default, skip_serializing_if = "is_zero")]
    pub dropped_outside: u32,
    /// How far the hand went down from the first contact to where every residual settled, mm:
    /// the tips' way into the pile (absent when the feedback did not converge).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub seat_depth_mm: Option<f64>,
}

fn is_zero(n: &u32) -> bool {
    *n == 0
}

/// Decimation of [`Attempt::close_sum_mm`]: every 2nd sample (10 ms at 200 Hz).
pub const CLOSE_TRACE_EVERY: u64 = 2;
/// Bound of [`Attempt::close_sum_mm`]: 4 s of close at 10 ms.
pub const CLOSE_TRACE_MAX: usize = 400;

/// Rig time spent in each phase over the whole task, s.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct PhaseTimes {
    pub approach: f64,
    pub descent: f64,
    pub feedback: f64,
    pub close: f64,
    pub lift: f64,
    pub move_stop: f64,
    pub transport: f64,
    pub place: f64,
    pub drop_back: f64,
}

impl PhaseTimes {
    pub fn slot(&mut self, p: Phase) -> &mut f64 {
        match p {
            Phase::Approach => &mut self.approach,
            Phase::Descent => &mut self.descent,
            Phase::Feedback => &mut self.feedback,
            Phase::Close => &mut self.close,
            Phase::Lift => &mut self.lift,
            Phase::MoveStop => &mut self.move_stop,
            Phase::Transport => &mut self.transport,
            Phase::Place => &mut self.place,
            Phase::DropBack => &mut self.drop_back,
        }
    }

    pub fn total(&self) -> f64 {
        self.approach
            + self.descent
            + self.feedback
            + self.close
            + self.lift
            + self.move_stop
            + self.transport
            + self.place
            + self.drop_back
    }
}

/// The result of one task.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TaskOutcome {
    pub seed: u64,
    pub end: TaskEnd,
    /// Task time: rig sample time from the first sample to the end, s.
    pub time_s: f64,
    pub phase_times: PhaseTimes,
    pub attempts: Vec<Attempt>,
    /// Bolts that landed in the output bin during this task (sim only).
    pub placed_true: Option<u32>,
    /// Sensor-link counters and 200 Hz loop jitter at the end of the task (real links only; a
    /// simulated rig has none, so its records stay replayable byte for byte).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub link: Option<crate::rig::LinkHealth>,
    /// What the technician found in the output bin after the task (real rigs; absent when the
    /// answer was skipped or never asked, and on simulated rigs, which have `placed_true`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub bin_check: Option<crate::bin_check::BinCheck>,
}

impl TaskOutcome {
    pub fn retries(&self) -> u32 {
        (self.attempts.len() as u32).saturating_sub(1)
    }

    /// Success as the paper scores it: exactly one bolt placed. `None` when unscored (a real
    /// rig's task without a technician's count).
    pub fn success(&self) -> Option<bool> {
        self.placed().map(|n| n == 1)
    }

    /// Bolts that landed in the output bin: the sim's truth, else the technician's count (an
    /// unverified reading is not one).
    pub fn placed(&self) -> Option<u32> {
        self.placed_true
            .or_else(|| self.bin_check.filter(|c| c.verified).map(|c| c.placed))
    }

    /// What the pipeline believes it put in the output bin: one bolt when it placed, else none.
    pub fn pipeline_placed(&self) -> u32 {
        u32::from(self.end == TaskEnd::Placed)
    }
}

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PipelineError {
    #[error(transparent)]
    Rig(#[from] RigError),
    #[error("stopped")]
    Stopped,
    #[error("count estimator: {0}")]
    Estimator(crate::counting::CountError),
    #[error("the profile asks for estimation but no count estimator was given")]
    NoEstimator,
}
