//! The vocabulary between keys, the UI state machine and the workers: panes, [`Action`]s (what a
//! key means), [`Command`]s (what the workers are asked), and the questions and inputs the UI
//! can have open.

use crate::profile::Profile;
use crate::rig::GraspPose;
use std::path::PathBuf;

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Pane {
    Live,
    Gains,
    Capture,
    Train,
    Campaign,
}

impl Pane {
    pub const ALL: [Pane; 5] = [
        Pane::Live,
        Pane::Gains,
        Pane::Capture,
        Pane::Train,
        Pane::Campaign,
    ];

    pub fn title(self) -> &'static str {
        match self {
            Pane::Live => "Live",
            Pane::Gains => "Gains",
            Pane::Capture => "Capture",
            Pane::Train => "Train",
            Pane::Campaign => "Campaign",
        }
    }

    pub fn index(self) -> usize {
        Pane::ALL.iter().position(|p| *p == self).unwrap_or(0)
    }
}

/// What a key means, independent of the terminal.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Action {
    Quit,
    /// Answer to the open yes/no question.
    Confirm(bool),
    NextPane,
    PrevPane,
    Goto(Pane),
    ToggleHelp,
    Up,
    Down,
    /// Start typing a value for the selected gain.
    Edit,
    /// Text input: a typed character, backspace, Enter, Esc.
    Char(char),
    Backspace,
    Submit,
    Cancel,
    /// Nudge the selected gain one step up (+1) or down (−1).
    Nudge(i8),
    SaveProfile,
    CycleChannel,
    CaptureNext,
    CapturePicks,
    RetrainFromCampaign,
    CaptureDiscard,
    Retrain,
    /// One unrecorded pick with the gains as they are now (teach: tune, try, watch).
    TryPick,
    CampaignSetTrials,
    CampaignToggleEstimation,
    CampaignStart,
    CampaignPause,
    CampaignStop,
    /// Simulated rig: 1× real time / as fast as possible.
    TogglePace,
    /// The technician's answer to the open count question (`None`: skip).
    Count(Option<u32>),
    /// Ask for the count of the newest unlabelled move-and-stop of the campaign.
    LabelAttempt,
    /// Stop the arm at once, whatever runs (the TUI stays open).
    HaltNow,
    /// Straight up to the approach height, then level the hand.
    Retract,
    /// A key of the Cell overlay (`a`).
    Cell(super::cell_state::CellKey),
    /// Put the most recently discarded sample back.
    UndoDiscard,
    /// Put the model file's previous version back (the one the last training replaced).
    RollbackModel,
    /// The technician's answer to the open output-bin question.
    Bin(crate::bin_check::BinAnswer),
    /// Open / close the Messages view (every status message, whole).
    ToggleMessages,
    /// Capture pane: the class Space captures next (plan → 0 → 1 → 2 → plan).
    CaptureClass,
    /// Capture pane: the pose Space captures next (none → 1 … 4 → none).
    CapturePose,
    /// Campaign pane: type the seed of the next new campaign.
    CampaignSetSeed,
    /// Campaign pane: new campaign, or resume one of the incomplete records (cycles).
    CampaignCycleResume,
    /// Clear the attempt marks off the Live pane's bin map.
    ClearMarks,
    /// Scroll the open overlay (help, messages) by this many lines.
    Scroll(i16),
    /// Try again to open the rig that failed to open (controller off, port missing, …).
    OpenRig,
}

/// What the rig line shows after the rig failed to open (the Live pane's `o` tries again).
pub const NO_RIG: &str = "no rig";

/// Picked samples per press of the Capture pane's pick key.
pub const PICK_CAPTURE_SAMPLES: u32 = 10;

/// A request for the rig worker or the training thread.
#[derive(Debug, Clone, PartialEq)]
pub enum Command {
    Capture {
        count: u32,
        pose: Option<GraspPose>,
    },
    DiscardLast,
    /// Put the most recently discarded sample back (the rig worker, like a discard).
    UndoDiscard,
    Train,
    /// Put the previous model back and swap it in (the file-jobs thread).
    RollbackModel,
    /// Add the newest estimation campaign to the dataset, then train (the training thread).
    TrainFromCampaign,
    /// Capture picked samples from blind picks (the rig worker).
    CapturePicks {
        samples: u32,
    },
    TryPick,
    /// A new campaign of `trials` tasks from `seed`, or (with `resume`) the rest of that record,
    /// which keeps its own settings.
    StartCampaign {
        trials: u32,
        estimation: bool,
        seed: u64,
        resume: Option<PathBuf>,
    },
    /// Write `profile` to `path` (the file-jobs thread); an existing file is only overwritten
    /// with `overwrite`, otherwise the answer is `ProfileExists` and the UI asks.
    SaveProfile {
        profile: Box<Profile>,
        path: PathBuf,
        overwrite: bool,
    },
    /// The technician's count for the picked capture waiting on it (the rig worker).
    PickCount(Option<u32>),
    /// Write the technician's count of a campaign's move-and-stop into its record (the
    /// file-jobs thread).
    LabelAttempt {
        record: PathBuf,
        task: u64,
        attempt: u32,
        count: u32,
    },
    /// Open the rig again after it failed to open (the rig worker); answered by `RigReady` or
    /// `JobEnded { job: Rig }` with the whole reason.
    OpenRig,
    /// Move, teach or write the taught profile (the rig worker).
    Cell(super::cell_state::CellCommand),
    /// The technician's answer for the campaign task waiting on it (the rig worker).
    BinAnswer(crate::bin_check::BinAnswer),
    /// Halt the rig, flush, shut down; the worker answers `WorkerStopped`.
    Shutdown,
}

#[derive(Debug, Clone, PartialEq)]
pub enum InputTarget {
    /// A tunable profile key (`section.name`).
    Key(String),
    SavePath,
    Trials,
    Seed,
}

#[derive(Debug, Clone, PartialEq)]
pub struct Input {
    pub target: InputTarget,
    pub buffer: String,
}

#[derive(Debug, Clone, PartialEq)]
pub enum Confirm {
    Overwrite(PathBuf),
    QuitWhileBusy,
    /// After a fault or a halt: retract before anything else moves?
    Retract,
    /// Write the taught profile (its diff is on the Cell overlay) to this file?
    WriteTaught(PathBuf),
    /// Discard the newest sample of this dataset?
    Discard(String),
    /// Train and replace the model file at this path (the old one is kept)?
    ReplaceModel(String),
    /// The chosen cell of the plan is full: capture one more beyond it?
    BeyondPlan {
        count: u32,
        pose: Option<GraspPose>,
    },
    /// A value far outside the key's plausible band: apply it anyway?
    SoftRange {
        key: String,
        value: f64,
        band: (f64, f64),
    },
}

impl Confirm {
    pub fn question(&self) -> String {
        match self {
            Confirm::Overwrite(p) => format!("{} exists. Overwrite it? (y/n)", p.display()),
            Confirm::QuitWhileBusy => {
                "A job is running. Abandon the task in flight and quit? (y/n)".to_string()
            }
            Confirm::WriteTaught(p) => {
                format!(
                    "Write the taught profile (diff on the Cell overlay) to {}? (y/n)",
                    p.display()
                )
            }
            Confirm::Retract => {
                "The hand stopped where it was. Retract it (straight up, then level)? (y/n)"
                    .to_string()
            }
            Confirm::Discard(ds) => format!(
                "Discard the newest sample of dataset {ds}? Its file moves to discarded/; u puts \
                 it back. (y/n)"
            ),
            Confirm::ReplaceModel(m) => format!(
                "Train and replace the model {m} that the pipeline uses? The old one is kept; b \
                 rolls back. (y/n)"
            ),
            Confirm::BeyondPlan { count, pose } => format!(
                "The plan already has all its samples of {}. Capture one more beyond the plan? \
                 (y/n)",
                crate::app::capture::describe(*count, *pose)
            ),
            Confirm::SoftRange { key, value, band } => format!(
                "{key} = {value} is far outside {} … {} (10× around the value the TUI started \
                 with). Use it? (y/n)",
                band.0, band.1
            ),
        }
    }
}

/// How many bolts are in the gripper? Answered with 0, 1 or 2 (two or more); Esc skips.
#[derive(Debug, Clone, PartialEq)]
pub enum CountPrompt {
    /// A picked capture on a rig without ground truth: the hand holds still after the
    /// move-and-stop until the answer comes.
    Pick,
    /// A move-and-stop of a campaign, labelled afterwards for `dataset add --from-campaign`.
    Attempt {
        record: PathBuf,
        task: u64,
        attempt: u32,
    },
    /// A real-rig campaign task ended: what landed in the output bin? Enter accepts the
    /// pipeline's reading (unverified), Esc skips; the campaign waits for the answer.
    Bin { task: u64, pipeline: u32 },
}

impl CountPrompt {
    pub fn question(&self) -> String {
        match self {
            CountPrompt::Pick => {
                "How many bolts are in the gripper? 0 / 1 / 2+ (Esc skips)".to_string()
            }
            CountPrompt::Attempt { task, attempt, .. } => format!(
                "Task {task} attempt {attempt}: how many bolts were in the gripper? 0 / 1 / 2+ \
                 (Esc skips)"
            ),
            CountPrompt::Bin { task, pipeline } => format!(
                "Task {task}: what landed in the output bin? 0 / 1 / 2+ (Enter: the pipeline's \
                 {pipeline}, unverified; Esc skips)"
            ),
        }
    }
}

#[derive(Debug, Clone, PartialEq)]
pub enum Status {
    Notice(String),
    Error(String),
}
