//! The UI's state ([`App`]) and the small edits on it that `update` (`tui::update`) and
//! `apply_event` share. Neither draws nor blocks nor touches a file; requests for the workers
//! (saving the profile included) go to `outbox`.

pub use super::action::*;
use super::messages::{Level, MessageLog};
use super::shared::{LiveProfile, RunControl};
use super::state::*;
use crate::profile::{Gain, Profile};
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
}

/// Nudge step of each gain (same unit as the gain).
pub fn nudge_step(g: Gain) -> f64 {
    match g {
        Gain::Kx | Gain::Ky => 0.005,
        Gain::Kz => 0.05,
        Gain::Krx => 0.05,
        Gain::Krz => 0.01,
        Gain::DRef => 0.05,
        Gain::GraspThreshold => 0.1,
    }
}

/// Round to a multiple of `step`, without binary noise (0.025, not 0.025000000000000001).
pub(crate) fn snap(v: f64, step: f64) -> f64 {
    let decimals = (-step.log10()).ceil().max(0.0) as i32 + 1;
    let scale = 10f64.powi(decimals);
    ((v / step).round() * step * scale).round() / scale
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
        let campaign = CampaignState::new(profile.campaign().trials, profile.campaign().estimation);
        App {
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
            gains: GainsState::default(),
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

    pub fn selected_gain(&self) -> Gain {
        Gain::ALL[self.gains.selected.min(Gain::ALL.len() - 1)]
    }

    /// Try a new gain value: validated by the profile, published to the workers at once.
    pub fn set_gain(&mut self, g: Gain, v: f64) -> bool {
        match self.profile.set_gain(g, v) {
            Ok(()) => {
                self.live_profile.set(self.profile.clone());
                self.gains.refusal = None;
                self.gains.unsaved = true;
                self.notice(format!("{} = {v} (in use from the next cycle)", g.key()));
                true
            }
            Err(e) => {
                let reason = e.to_string();
                self.error(format!("refused {} = {v}: {reason}", g.key()));
                self.gains.refusal = Some(reason);
                false
            }
        }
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

    /// The profile was written and loads back from its new file.
    pub(crate) fn saved(&mut self, profile: Profile) {
        let path = profile.source.clone();
        self.profile.source = path.clone();
        self.live_profile.set(self.profile.clone());
        self.gains.unsaved = self.profile.to_toml() != profile.to_toml();
        self.notice(format!("saved {}", path.display()));
        self.gains.saved_to = Some(path);
    }

    pub(crate) fn submit_input(&mut self, input: Input) {
        let text = input.buffer.trim().to_string();
        match input.target {
            InputTarget::Gain(g) => match text.parse::<f64>() {
                Ok(v) if v.is_finite() => {
                    if !self.set_gain(g, v) {
                        // Keep the field open so the value can be corrected.
                        self.input = Some(Input {
                            target: InputTarget::Gain(g),
                            buffer: text,
                        });
                    }
                }
                _ => {
                    let reason = format!("not a number: {text:?}");
                    self.error(format!("refused {}: {reason}", g.key()));
                    self.gains.refusal = Some(reason);
                    self.input = Some(Input {
                        target: InputTarget::Gain(g),
                        buffer: text,
                    });
                }
            },
            InputTarget::SavePath => {
                if text.is_empty() {
                    self.error("save: no file name");
                    return;
                }
                self.save_to(PathBuf::from(text), false);
            }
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
