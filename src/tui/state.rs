//! Per-pane state. Drawing reads these; only `update` and `apply_event` write them.

use super::binmap::BinMap;
use super::view::{CapturedView, DatasetView, PickProgress, TaskLine, TrainView};
use crate::app::campaign::Incomplete;
use crate::campaign::Tally;
use crate::pose::Pose;
use crate::profile::Profile;
use crate::profile::tunables::{Tunable, tunables};
use crate::rig::{GraspPose, LinkHealth};
use crate::sensor::Sample;
use std::collections::VecDeque;
use std::path::PathBuf;

/// Channels the Live chart can show: the six TK-01 channels, then the Eq. 6 l2 norm.
pub const CHART_CHANNELS: [&str; 7] = ["t11", "t12", "t21", "t22", "d1", "d2", "l2"];

#[derive(Debug, Clone, Default)]
pub struct LiveState {
    /// The last few seconds of samples, oldest first.
    pub history: VecDeque<Sample>,
    pub last: Option<Sample>,
    pub pose: Option<Pose>,
    pub health: LinkHealth,
    /// Pipeline (or capture) state as the worker last reported it.
    pub phase: String,
    /// Index into [`CHART_CHANNELS`].
    pub channel: usize,
    /// Samples received since start.
    pub received: u64,
    /// A single unrecorded pick is running.
    pub trying: bool,
    /// Outcome of the last one.
    pub last_try: Option<String>,
    /// The last attempts' start points by outcome, for the top view of the bin.
    pub map: BinMap,
}

#[derive(Debug, Clone, Default)]
pub struct GainsState {
    /// The tunable keys of the profile (gains first, then by section).
    pub keys: Vec<Tunable>,
    /// Each key's value when the TUI started: the centre of its soft band.
    pub reference: Vec<f64>,
    /// Each key's validated range, as `validate()` words it (refreshed after every change).
    pub rules: Vec<Option<String>>,
    /// Index into `keys`.
    pub selected: usize,
    /// Why the last edit was refused.
    pub refusal: Option<String>,
    /// Edits not yet saved to a file.
    pub unsaved: bool,
    pub saved_to: Option<PathBuf>,
}

impl GainsState {
    pub fn of(p: &Profile) -> GainsState {
        let keys = tunables(p);
        GainsState {
            reference: keys
                .iter()
                .map(|t| p.number(&t.key).unwrap_or(0.0))
                .collect(),
            rules: keys.iter().map(|t| p.rule_of(&t.key)).collect(),
            keys,
            ..GainsState::default()
        }
    }
}

#[derive(Debug, Clone, Default)]
pub struct CaptureState {
    pub dataset: Option<DatasetView>,
    pub last: Option<CapturedView>,
    /// Amplitude spectrum of each of the six channels of `last`.
    pub spectra: Vec<Vec<(f64, f64)>>,
    pub busy: bool,
    /// Trace channel shown (index into the six channels); default t21.
    pub channel: usize,
    /// The class and pose Space captures next (`None`: the plan's next cell).
    pub choice: Option<(u32, Option<GraspPose>)>,
    /// The running (or last) capture from blind picks.
    pub picks: Option<PickProgress>,
}

impl CaptureState {
    /// The first unfinished cell of the plan.
    pub fn next_step(&self) -> Option<(u32, Option<GraspPose>)> {
        let ds = self.dataset.as_ref()?;
        ds.rows
            .iter()
            .find(|r| !r.done())
            .map(|r| (r.count, r.pose))
    }

    /// The plan holds all the samples it wants of this class (and pose, for one bolt), or has
    /// no cell for it.
    pub fn cell_full(&self, count: u32, pose: Option<GraspPose>) -> bool {
        let Some(ds) = self.dataset.as_ref() else {
            return false;
        };
        let mut cells = ds
            .rows
            .iter()
            .filter(|r| r.count == count && (count != 1 || pose.is_none() || r.pose == pose));
        cells.all(|r| r.done())
    }

    pub fn progress(&self) -> (u32, u32) {
        self.dataset.as_ref().map_or((0, 0), |d| {
            (
                d.rows.iter().map(|r| r.have.min(r.want)).sum(),
                d.rows.iter().map(|r| r.want).sum(),
            )
        })
    }
}

#[derive(Debug, Clone, Default)]
pub struct TrainState {
    pub busy: bool,
    pub result: Option<TrainView>,
    pub error: Option<String>,
    /// Training runs finished in this session.
    pub runs: u32,
    /// The hash of the model in use (loaded at start-up or trained since).
    pub loaded: Option<String>,
}

#[derive(Debug, Clone, PartialEq, Eq)]
pub enum CampaignPhase {
    Idle,
    /// Asked the worker to start; waiting for it.
    Starting,
    Running,
    Paused,
    /// Stop requested; finishing the task in flight.
    Stopping,
    Finished {
        stopped: bool,
    },
}

#[derive(Debug, Clone)]
pub struct CampaignState {
    pub trials: u32,
    pub estimation: bool,
    pub phase: CampaignPhase,
    pub dir: Option<PathBuf>,
    /// Trials of the run in progress (or last run).
    pub total: u32,
    /// The record's statistics so far: the library's own accumulator, so the pane shows what
    /// `ffpick report` will print for the same tasks.
    pub tally: Tally,
    /// Newest last.
    pub log: VecDeque<String>,
    pub wall_s: f64,
    /// (task, attempt) of the newest move-and-stop without ground truth (a real rig's), for the
    /// technician to label.
    pub unlabelled: Option<(u64, u32)>,
    /// The seed of the next new campaign.
    pub seed: u64,
    /// This profile's incomplete records, and the one `s` resumes (`None`: a new campaign).
    pub incomplete: Vec<Incomplete>,
    pub resume: Option<usize>,
    /// Tasks the record held before this run (a resume): they do not count for the ETA.
    pub resumed: u64,
    /// Seconds run, paused time excluded, as the worker last said.
    pub active_s: f64,
    /// Rig seconds of the tasks finished in this run, and of the task in flight so far.
    pub sim_done_s: f64,
    pub inflight_sim_s: f64,
}

impl CampaignState {
    pub fn new(trials: u32, estimation: bool) -> CampaignState {
        CampaignState {
            trials,
            estimation,
            phase: CampaignPhase::Idle,
            dir: None,
            total: 0,
            tally: Tally::default(),
            log: VecDeque::new(),
            wall_s: 0.0,
            unlabelled: None,
            seed: 0,
            incomplete: Vec::new(),
            resume: None,
            resumed: 0,
            active_s: 0.0,
            sim_done_s: 0.0,
            inflight_sim_s: 0.0,
        }
    }

    /// The record `s` resumes, if one is chosen.
    pub fn resuming(&self) -> Option<&Incomplete> {
        self.resume.and_then(|i| self.incomplete.get(i))
    }

    /// Wall seconds left, paused time excluded: the rig time the remaining tasks need (the mean
    /// of this run's finished tasks, or before the first ends, the task in flight so far: then
    /// it is a lower bound, the `bool`) at the rate wall time has followed rig time so far.
    pub fn eta(&self) -> Option<(f64, bool)> {
        let done = self.tally.tasks().saturating_sub(self.resumed);
        let sim = self.sim_done_s + self.inflight_sim_s;
        if !self.active() || sim <= 0.0 || self.active_s <= 0.0 {
            return None;
        }
        let per_task = if done > 0 {
            self.sim_done_s / done as f64
        } else {
            self.inflight_sim_s
        };
        let left = u64::from(self.total).saturating_sub(self.tally.tasks()) as f64;
        let remaining = (left * per_task - self.inflight_sim_s).max(0.0);
        Some((remaining * self.active_s / sim, done == 0))
    }

    pub fn active(&self) -> bool {
        matches!(
            self.phase,
            CampaignPhase::Starting
                | CampaignPhase::Running
                | CampaignPhase::Paused
                | CampaignPhase::Stopping
        )
    }

    pub fn push_log(&mut self, line: String) {
        self.log.push_back(line);
        while self.log.len() > 200 {
            self.log.pop_front();
        }
    }
}

/// One line of the per-task log.
pub fn task_log_line(t: &TaskLine) -> String {
    let est: Vec<String> = t
        .estimates
        .iter()
        .map(|(e, truth)| match truth {
            Some(tr) => format!("{e}/{tr}"),
            None => format!("{e}/?"),
        })
        .collect();
    format!(
        "#{:<3} {:4} {:5.1} s {} att  {}  est/true {}",
        t.index,
        if t.success { "OK" } else { "FAIL" },
        t.time_s,
        t.attempts,
        t.outcome,
        if est.is_empty() {
            "-".to_string()
        } else {
            est.join(" ")
        },
    )
}
