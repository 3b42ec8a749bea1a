//! The UI's state ([`App`]) and the small edits on it that `update` (`tui::update`) and
//! `apply_event` share. Neither draws nor blocks nor touches a file; requests for the workers
//! (saving the profile included) go to `outbox`.

pub use super::action::*;
use super::messages::{Level, MessageLog};
use super::shared::{LiveProfile, RunControl};
use super::state::*;
use crate::profile::Profile;
use std::path::{Path, PathBuf};

pub struct App {
    /// The profile as edited (validated after every change).
    pub profile: Profile,
    /// The same profile shared with the workers.
    pub live_profile: LiveProfile,
    pub control: RunControl,
    pub pane: Pane,
    pub help: bool,
    pub input: Option<Input>,
    pub confirm: Option<Confirm>,
    /// The count question open, if any (it takes the keys 0, 1, 2 and Esc).
    pub count_prompt: Option<CountPrompt>,
    pub status: Option<Status>,
    /// Every status message, whole; the unacknowledged error banner.
    pub messages: MessageLog,
    /// The Messages view is open, scrolled this many messages down from the newest.
    pub messages_view: Option<usize>,
    /// Lines the help overlay is scrolled down.
    pub help_scroll: usize,
    /// The rig's description once the worker has opened it.
    pub rig: Option<String>,
    pub live: LiveState,
    pub gains: GainsState,
    pub capture: CaptureState,
    pub train: TrainState,
    pub campaign: CampaignState,
    /// Samples are paced to wall time (mirrored in `control` for the rig worker).
    pub realtime: bool,
    pub outbox: Vec<Command>,
    /// `q` was pressed: waiting for the worker to shut the rig down.
    pub quitting: bool,
    /// The run loop may leave.
    pub exit: bool,
    /// The Cell overlay: jog, teach.
    pub cell: super::cell_state::CellState,
}

/// Where Save proposes to write: `<stem>-tuned.toml` beside the source.
pub fn default_save_path(source: &Path) -> PathBuf {
    let stem = source
        .file_stem()
        .and_then(|s| s.to_str())
        .unwrap_or("profile");
    let stem = stem.strip_suffix("-tuned").unwrap_or(stem);
    source.with_file_name(format!("{stem}-tuned.toml"))
}

impl App {
    pub fn new(profile: Profile) -> App {
        let mut campaign =
            CampaignState::new(profile.campaign().trials, profile.campaign().estimation);
        campaign.seed = profile.campaign().seed;
        App {
            gains: GainsState::of(&profile),
            live_profile: LiveProfile::new(profile.clone()),
            profile,
            control: RunControl::default(),
            pane: Pane::Live,
            help: false,
            input: None,
            confirm: None,
            count_prompt: None,
            status: None,
            messages: MessageLog::default(),
            messages_view: None,
            help_scroll: 0,
            rig: None,
            live: LiveState::default(),
            capture: CaptureState {
                channel: 2,
                ..CaptureState::default()
            },
            train: TrainState::default(),
            campaign,
            realtime: false,
            outbox: Vec::new(),
            quitting: false,
            exit: false,
            cell: Default::default(),
        }
    }

    /// Queue a retract for the rig worker (refused while another rig job runs).
    pub fn retract(&mut self) {
        if self.rig_busy() {
            return self.error("the rig is busy: halt it first (h), then retract (R)");
        }
        self.outbox
            .push(Command::Cell(super::cell_state::CellCommand::Retract));
        self.notice("retracting: straight up to the approach height, then level…");
    }

    /// What the Cell overlay asks for: a worker command, a message, a question, a new profile.
    pub fn apply_cell(&mut self, o: super::cell_state::CellOutcome) {
        if let Some(c) = o.command {
            self.outbox.push(Command::Cell(c));
        }
        if let Some(p) = o.profile {
            self.profile = p.clone();
            self.live_profile.set(p);
            self.gains.unsaved = true;
        }
        if let Some(out) = o.confirm_write {
            self.confirm = Some(Confirm::WriteTaught(out));
        }
        if let Some(n) = o.notice {
            self.notice(n);
        }
        if let Some(e) = o.error {
            self.error(e);
        }
    }

    pub fn notice(&mut self, text: impl Into<String>) {
        let text = text.into();
        self.messages.push(Level::Info, text.clone());
        self.status = Some(Status::Notice(text));
    }

    pub fn error(&mut self, text: impl Into<String>) {
        let text = text.into();
        self.messages.push(Level::Error, text.clone());
        self.status = Some(Status::Error(text));
    }

    /// A capture or campaign holds the rig.
    pub fn rig_busy(&self) -> bool {
        self.capture.busy || self.live.trying || self.campaign.active()
    }

    pub(crate) fn quit(&mut self) {
        // The abort below ends a picked capture that waits for a count.
        self.count_prompt = None;
        self.quitting = true;
        self.control.abort();
        self.outbox.push(Command::Shutdown);
        self.notice("stopping the rig…");
    }

    pub(crate) fn save_to(&mut self, path: PathBuf, overwrite: bool) {
        self.notice(format!("saving {}…", path.display()));
        self.outbox.push(Command::SaveProfile {
            profile: Box::new(self.profile.clone()),
            path,
            overwrite,
        });
    }

    /// The profile was written and loads back from its new file, which the TUI edits from now
    /// on (it says so: the values in use do not change).
    pub(crate) fn saved(&mut self, profile: Profile) {
        let path = profile.source.clone();
        let from = std::mem::replace(&mut self.profile.source, path.clone());
        self.live_profile.set(self.profile.clone());
        self.gains.unsaved = self.profile.to_toml() != profile.to_toml();
        tracing::info!(
            "gains: saved {} (edited from {})",
            path.display(),
            from.display()
        );
        self.notice(format!(
            "saved {} (edited from {}); the TUI edits {} from now on",
            path.display(),
            from.display(),
            path.display()
        ));
        self.gains.saved_to = Some(path);
    }

    pub(crate) fn submit_input(&mut self, input: Input) {
        let text = input.buffer.trim().to_string();
        match input.target {
            InputTarget::Key(key) => self.submit_value(key, &text),
            InputTarget::SavePath => {
                if text.is_empty() {
                    self.error("save: no file name");
                    return;
                }
                self.save_to(PathBuf::from(text), false);
            }
            InputTarget::Seed => match text.parse::<u64>() {
                Ok(s) => {
                    self.campaign.seed = s;
                    self.notice(format!("campaign: seed {s} for the next new campaign"));
                }
                Err(_) => self.error(format!("a seed is a whole number ≥ 0, not {text:?}")),
            },
            InputTarget::Trials => match text.parse::<u32>() {
                Ok(n) if (1..=100_000).contains(&n) => {
                    self.campaign.trials = n;
                    self.notice(format!("campaign: {n} tasks"));
                }
                _ => self.error(format!(
                    "trials must be a whole number 1–100000, not {text:?}"
                )),
            },
        }
    }
}
