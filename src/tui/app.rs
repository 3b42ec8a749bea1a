//! The UI state machine: keys become [`Action`]s, `update` applies them, `apply_event` applies what
//! the workers report. Neither draws nor blocks nor touches a file; requests for the workers
//! (saving the profile included) go to `outbox`.

pub use super::action::*;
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
fn snap(v: f64, step: f64) -> f64 {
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
        self.status = Some(Status::Notice(text.into()));
    }

    pub fn error(&mut self, text: impl Into<String>) {
        self.status = Some(Status::Error(text.into()));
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

    fn save_to(&mut self, path: PathBuf, overwrite: bool) {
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

    fn submit_input(&mut self, input: Input) {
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

/// Apply one user action.
pub fn update(app: &mut App, action: Action) {
    // Halt now goes through whatever question is open, straight to the rig's flag (the worker
    // may be busy): the arm stops at the rig's next cycle and a campaign stops.
    if matches!(action, Action::HaltNow) {
        app.control.halt_now();
        tracing::warn!("ui: halt now");
        return app.error("HALTED: the arm stopped at once; R retracts it");
    }
    if let Some(c) = app.confirm.take() {
        if let Action::Confirm(yes) = action {
            match (c, yes) {
                (Confirm::Overwrite(p), true) => app.save_to(p, true),
                (Confirm::QuitWhileBusy, true) => app.quit(),
                (Confirm::Retract, true) => app.retract(),
                (Confirm::WriteTaught(p), true) => {
                    if let Some(c) = super::cell_state::confirm_write(&mut app.cell, p) {
                        app.outbox.push(Command::Cell(c));
                    }
                }
                (_, false) => app.notice("cancelled"),
            }
        } else {
            app.confirm = Some(c);
        }
        return;
    }
    if let Some(mut input) = app.input.take() {
        match action {
            Action::Char(ch) => {
                if input.buffer.len() < 200 {
                    input.buffer.push(ch);
                }
                app.input = Some(input);
            }
            Action::Backspace => {
                input.buffer.pop();
                app.input = Some(input);
            }
            Action::Submit => app.submit_input(input),
            Action::Cancel => {
                app.gains.refusal = None;
                app.notice("edit cancelled");
            }
            Action::Quit => app.input = Some(input),
            _ => app.input = Some(input),
        }
        return;
    }
    match action {
        Action::Quit => {
            if app.quitting {
                return;
            }
            if app.rig_busy() {
                app.confirm = Some(Confirm::QuitWhileBusy);
            } else {
                app.quit();
            }
        }
        Action::Confirm(_) | Action::Char(_) | Action::Backspace | Action::Submit => {}
        Action::Cancel => app.help = false,
        Action::ToggleHelp => app.help = !app.help,
        Action::NextPane => app.pane = Pane::ALL[(app.pane.index() + 1) % Pane::ALL.len()],
        Action::PrevPane => {
            app.pane = Pane::ALL[(app.pane.index() + Pane::ALL.len() - 1) % Pane::ALL.len()]
        }
        Action::Goto(p) => app.pane = p,
        Action::TogglePace => app.toggle_pace(),
        Action::Up => app.gains.selected = app.gains.selected.saturating_sub(1),
        Action::Down => app.gains.selected = (app.gains.selected + 1).min(Gain::ALL.len() - 1),
        Action::Edit => {
            let g = app.selected_gain();
            app.input = Some(Input {
                target: InputTarget::Gain(g),
                buffer: format!("{}", app.profile.gain(g)),
            });
        }
        Action::Nudge(dir) => {
            let g = app.selected_gain();
            let step = nudge_step(g);
            let v = snap(app.profile.gain(g) + dir as f64 * step, step);
            app.set_gain(g, v);
        }
        Action::SaveProfile => {
            app.input = Some(Input {
                target: InputTarget::SavePath,
                buffer: default_save_path(&app.profile.source).display().to_string(),
            });
        }
        Action::CycleChannel => match app.pane {
            Pane::Capture => app.capture.channel = (app.capture.channel + 1) % 6,
            _ => app.live.channel = (app.live.channel + 1) % CHART_CHANNELS.len(),
        },
        Action::CaptureNext => {
            if app.rig_busy() {
                app.error("the rig is busy (capture or campaign running)");
            } else if app.capture.dataset.is_none() {
                app.error("the dataset is not loaded yet");
            } else if let Some((count, pose)) = app.capture.next_step() {
                app.capture.busy = true;
                app.outbox.push(Command::Capture { count, pose });
                app.notice("capturing…");
            } else {
                app.notice("the plan is complete; press t on the Train pane to retrain");
            }
        }
        Action::CaptureDiscard => {
            if app.rig_busy() {
                app.error("the rig is busy (capture or campaign running)");
            } else if app.capture.dataset.as_ref().is_none_or(|d| d.total == 0) {
                app.error("nothing to discard");
            } else {
                app.capture.busy = true;
                app.outbox.push(Command::DiscardLast);
            }
        }
        Action::TryPick => {
            if app.rig_busy() {
                app.error("the rig is busy (capture, pick or campaign running)");
            } else {
                app.live.trying = true;
                app.outbox.push(Command::TryPick);
                app.notice("one pick with the current gains…");
            }
        }
        Action::CapturePicks => {
            if app.rig_busy() {
                app.error("the rig is busy (capture or campaign running)");
            } else {
                app.capture.busy = true;
                app.outbox.push(Command::CapturePicks {
                    samples: PICK_CAPTURE_SAMPLES,
                });
                app.notice("capturing from blind picks…");
            }
        }
        Action::RetrainFromCampaign => {
            if app.train.busy {
                app.notice("training is already running");
            } else {
                app.train.busy = true;
                app.train.error = None;
                app.outbox.push(Command::TrainFromCampaign);
                app.notice("adding the last campaign's picks, then training…");
            }
        }
        Action::Retrain => {
            if app.train.busy {
                app.notice("training is already running");
            } else {
                app.train.busy = true;
                app.train.error = None;
                app.outbox.push(Command::Train);
                app.notice("training in the background…");
            }
        }
        Action::CampaignSetTrials => {
            if app.campaign.active() {
                app.error("stop the campaign first");
            } else {
                app.input = Some(Input {
                    target: InputTarget::Trials,
                    buffer: app.campaign.trials.to_string(),
                });
            }
        }
        Action::CampaignToggleEstimation => {
            if app.campaign.active() {
                app.error("stop the campaign first");
            } else {
                app.campaign.estimation = !app.campaign.estimation;
            }
        }
        Action::CampaignStart => {
            if app.campaign.active() {
                app.notice("the campaign is already running");
            } else if app.rig_busy() {
                app.error("the rig is busy (capture running)");
            } else {
                let c = &mut app.campaign;
                c.phase = CampaignPhase::Starting;
                c.total = c.trials;
                c.tally = crate::campaign::Tally::default();
                c.log.clear();
                c.wall_s = 0.0;
                c.dir = None;
                c.unlabelled = None;
                app.control.reset();
                app.outbox.push(Command::StartCampaign {
                    trials: c.trials,
                    estimation: c.estimation,
                });
                app.notice("starting the campaign…");
            }
        }
        Action::CampaignPause => match app.campaign.phase {
            CampaignPhase::Running | CampaignPhase::Starting => {
                app.control.pause(true);
                app.campaign.phase = CampaignPhase::Paused;
                app.notice("paused after the task in flight");
            }
            CampaignPhase::Paused => {
                app.control.pause(false);
                app.campaign.phase = CampaignPhase::Running;
                app.notice("resumed");
            }
            _ => app.notice("no campaign is running"),
        },
        Action::Count(answer) => match app.count_prompt.take() {
            Some(CountPrompt::Pick) => app.outbox.push(Command::PickCount(answer)),
            Some(CountPrompt::Attempt {
                record,
                task,
                attempt,
            }) => match answer {
                Some(count) => {
                    app.campaign.unlabelled = None;
                    app.outbox.push(Command::LabelAttempt {
                        record,
                        task,
                        attempt,
                        count,
                    });
                }
                None => app.notice("not labelled"),
            },
            None => {}
        },
        Action::LabelAttempt => match (&app.campaign.dir, app.campaign.unlabelled) {
            (Some(dir), Some((task, attempt))) => {
                app.count_prompt = Some(CountPrompt::Attempt {
                    record: dir.clone(),
                    task,
                    attempt,
                });
            }
            _ => app.notice("no move-and-stop to label (the rig's ground truth labels them)"),
        },
        Action::HaltNow => {}
        Action::Retract => app.retract(),
        Action::Cell(k) => {
            let busy = app.rig_busy();
            let o = super::cell_state::update(&mut app.cell, &app.profile, busy, k);
            app.apply_cell(o);
        }
        Action::CampaignStop => {
            if app.campaign.active() {
                app.control.stop();
                app.campaign.phase = CampaignPhase::Stopping;
                app.notice("stopping after the task in flight…");
            } else {
                app.notice("no campaign is running");
            }
        }
    }
}
