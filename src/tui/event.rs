//! Everything that reaches the UI thread arrives as one [`AppEvent`] on one channel: keys from the
//! input thread, samples and job results from the workers.

use super::view::{CapturedView, DatasetView, PickProgress, TaskLine, TrainView};
use crate::pipeline::{AttemptOutcome, TaskOutcome};
use crate::pose::Pose;
use crate::profile::Profile;
use crate::rig::LinkHealth;
use crate::sensor::Sample;
use crossterm::event::KeyEvent;
use std::path::PathBuf;

/// Which long job an event belongs to.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Job {
    Rig,
    Capture,
    Discard,
    Try,
    Train,
    Campaign,
    /// Writing the edited profile.
    Save,
    /// Writing a technician's count into a campaign record.
    Label,
    /// A jog, a teach point, the taught profile (the Cell overlay).
    Cell,
}

impl Job {
    pub fn name(self) -> &'static str {
        match self {
            Job::Rig => "rig",
            Job::Capture => "capture",
            Job::Discard => "discard",
            Job::Try => "pick",
            Job::Train => "training",
            Job::Campaign => "campaign",
            Job::Save => "save",
            Job::Label => "label",
            Job::Cell => "cell",
        }
    }
}

#[derive(Debug, Clone)]
pub enum AppEvent {
    Key(KeyEvent),
    Resize,
    /// SIGTERM or SIGHUP (the SSH session dropped): quit safely without asking.
    Terminate,
    /// The worker opened the rig.
    RigReady {
        describe: String,
    },
    /// A batch of samples (at most ~20 batches a second) with the hand pose and link state after it.
    Samples {
        samples: Vec<Sample>,
        pose: Pose,
        health: LinkHealth,
    },
    /// The pipeline (or a capture) entered a new state.
    Phase(String),
    /// A pick attempt ended (single pick or campaign): where it started and why it ended.
    AttemptEnded {
        start_xy: [f64; 2],
        outcome: AttemptOutcome,
    },
    Dataset(DatasetView),
    /// A Cell overlay job finished.
    Cell(super::cell_state::CellDone),
    Captured(CapturedView),
    /// A picked capture added a sample (`p` on the Capture pane).
    PickProgress(PickProgress),
    Trained(TrainView),
    /// The model the profile names was loaded at start-up: its hash, and what its training
    /// note says (`None`: it has none).
    ModelLoaded {
        hash: String,
        note: Option<TrainView>,
    },
    /// The single pick of `TryPick` ended.
    Tried(TaskLine),
    CampaignStarted {
        dir: PathBuf,
        trials: u32,
        estimation: bool,
    },
    /// Task `index` (0-based) of the campaign ended with `outcome`, as recorded.
    /// `wall_s`: wall-clock seconds since the campaign started, paused time excluded (for the
    /// ETA).
    CampaignTask {
        index: u32,
        outcome: Box<TaskOutcome>,
        wall_s: f64,
    },
    /// The campaign carries on a record that already held `done` tasks (sent after
    /// `CampaignStarted`, before those tasks are replayed as `CampaignTask`s).
    CampaignResumed {
        done: u64,
    },
    /// Seconds the campaign has run, paused time excluded (about once a second).
    CampaignClock {
        active_s: f64,
    },
    /// The incomplete records of this profile's object (at start-up and after each campaign).
    Incomplete(Vec<crate::app::campaign::Incomplete>),
    CampaignFinished {
        dir: PathBuf,
        stopped: bool,
    },
    /// A job ended (successfully or not); `error` is shown in the status bar.
    JobEnded {
        job: Job,
        error: Option<String>,
    },
    Notice(String),
    /// A picked capture waits for the technician's count (answered with `Command::PickCount`).
    AskCount,
    /// A real-rig campaign task ended: what landed in the output bin? (answered with
    /// `Command::BinAnswer`; the task is numbered from 0, `pipeline` is the pipeline's reading).
    AskBin {
        task: u64,
        pipeline: u32,
    },
    /// The edited profile was written and loads back as this (its `source` is the new file).
    ProfileSaved(Box<Profile>),
    /// The file to save to exists: ask before overwriting it.
    ProfileExists(PathBuf),
    /// The worker halted and shut the rig down; it is safe to leave.
    WorkerStopped,
}
