//! `update`: one user action applied to the [`App`]. First by mode (an open question, a text
//! field), then by what the action is about (navigation, gains, capture, training, campaign,
//! counts). One guard refuses every action that needs the rig while a job holds it, and says
//! what holds it. A new action is one arm in [`update`] and, if it moves the arm, one line in
//! `needs_rig`.

use super::app::{Action, App, Command, Confirm, CountPrompt, Input, InputTarget, Pane};
use super::app::{PICK_CAPTURE_SAMPLES, default_save_path};
use super::state::{CHART_CHANNELS, CampaignPhase};
use crate::rig::GraspPose;

/// Apply one user action.
pub fn update(app: &mut App, action: Action) {
    // Halt now goes through whatever question is open, straight to the rig's flag (the worker
    // may be busy): the arm stops at the rig's next cycle and a campaign stops.
    if matches!(action, Action::HaltNow) {
        app.control.halt_now();
        tracing::warn!("ui: halt now");
        return app.error("HALTED: the arm stopped at once; R retracts it");
    }
    if app.confirm.is_some() {
        return on_confirm(app, action);
    }
    if app.input.is_some() {
        return on_input(app, action);
    }
    if needs_rig(action)
        && let Some(holder) = app.rig_holder()
    {
        app.error(format!(
            "the rig is busy: {holder} (wait for it, or stop it)"
        ));
        return;
    }
    match action {
        Action::Up | Action::Down | Action::Edit | Action::Nudge(_) | Action::SaveProfile => {
            gains(app, action)
        }
        Action::CaptureNext | Action::CaptureDiscard | Action::CapturePicks => capture(app, action),
        Action::CaptureClass | Action::CapturePose => choose(app, action),
        Action::TryPick => try_pick(app),
        Action::OpenRig => open_rig(app),
        Action::Retrain | Action::RetrainFromCampaign => train(app, action),
        Action::CampaignSetTrials
        | Action::CampaignToggleEstimation
        | Action::CampaignStart
        | Action::CampaignPause
        | Action::CampaignStop
        | Action::CampaignSetSeed
        | Action::CampaignCycleResume
        | Action::LabelAttempt => campaign(app, action),
        Action::Count(answer) => count(app, answer),
        Action::Retract => app.retract(),
        Action::Cell(k) => {
            let busy = app.rig_busy();
            let o = super::cell_state::update(&mut app.cell, &app.profile, busy, k);
            app.apply_cell(o);
        }
        Action::Bin(answer) => bin(app, answer),
        Action::UndoDiscard => {
            app.capture.busy = true;
            app.outbox.push(Command::UndoDiscard);
        }
        Action::RollbackModel => rollback(app),
        _ => global(app, action),
    }
}

/// Actions that start a job on the rig (or change the dataset a rig job writes).
fn needs_rig(action: Action) -> bool {
    matches!(
        action,
        Action::CaptureNext
            | Action::CaptureDiscard
            | Action::UndoDiscard
            | Action::CapturePicks
            | Action::TryPick
            | Action::CampaignStart
    )
}

impl App {
    /// What holds the rig now, in words (`None`: it is free).
    pub fn rig_holder(&self) -> Option<&'static str> {
        if self.campaign.active() {
            Some("a campaign is running")
        } else if self.capture.busy {
            Some("a capture is running")
        } else if self.live.trying {
            Some("a pick is running")
        } else {
            None
        }
    }
}

/// A yes/no question is open: only its answer counts.
fn on_confirm(app: &mut App, action: Action) {
    let Action::Confirm(yes) = action else { return };
    let Some(c) = app.confirm.take() else { return };
    match (c, yes) {
        (Confirm::Overwrite(p), true) => app.save_to(p, true),
        (Confirm::QuitWhileBusy, true) => app.quit(),
        (Confirm::Retract, true) => app.retract(),
        (Confirm::WriteTaught(p), true) => {
            if let Some(c) = super::cell_state::confirm_write(&mut app.cell, p) {
                app.outbox.push(Command::Cell(c));
            }
        }
        (Confirm::BeyondPlan { count, pose }, true) => start_capture(app, count, pose),
        (Confirm::SoftRange { key, value, .. }, true) => {
            app.set_key(&key, value);
        }
        (Confirm::Discard(_), true) => {
            app.capture.busy = true;
            app.outbox.push(Command::DiscardLast);
        }
        (Confirm::ReplaceModel(_), true) => start_training(app, Command::Train),
        (_, false) => app.notice("cancelled"),
    }
}

/// A text field is open: it takes the keys until Enter or Esc.
fn on_input(app: &mut App, action: Action) {
    let Some(mut input) = app.input.take() else {
        return;
    };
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
        _ => app.input = Some(input),
    }
}

/// Keys that mean the same on every pane.
fn global(app: &mut App, action: Action) {
    let n = Pane::ALL.len();
    match action {
        Action::Quit if app.quitting => {}
        Action::Quit if app.rig_busy() => app.confirm = Some(Confirm::QuitWhileBusy),
        Action::Quit => app.quit(),
        Action::Cancel => {
            app.help = false;
            app.messages_view = None;
            app.messages.acknowledge();
        }
        Action::ToggleHelp => {
            app.help = !app.help;
            app.help_scroll = 0;
        }
        Action::ToggleMessages => {
            app.messages_view = match app.messages_view {
                Some(_) => None,
                // Reading the messages acknowledges the error banner.
                None => {
                    app.messages.acknowledge();
                    Some(0)
                }
            };
        }
        Action::Scroll(by) => scroll(app, by),
        Action::ClearMarks => {
            app.live.map.recent.clear();
            app.notice("bin map: attempt marks cleared");
        }
        Action::NextPane => app.pane = Pane::ALL[(app.pane.index() + 1) % n],
        Action::PrevPane => app.pane = Pane::ALL[(app.pane.index() + n - 1) % n],
        Action::Goto(p) => app.pane = p,
        Action::TogglePace => app.toggle_pace(),
        Action::CycleChannel => match app.pane {
            Pane::Capture => app.capture.channel = (app.capture.channel + 1) % 6,
            _ => app.live.channel = (app.live.channel + 1) % CHART_CHANNELS.len(),
        },
        // Answers and typing with nothing open to take them.
        _ => {}
    }
}

/// Scroll the open overlay, within its content.
fn scroll(app: &mut App, by: i16) {
    let step = |at: usize, len: usize| {
        at.saturating_add_signed(by as isize)
            .min(len.saturating_sub(1))
    };
    if let Some(at) = app.messages_view {
        app.messages_view = Some(step(at, app.messages.len()));
    } else if app.help {
        app.help_scroll = step(app.help_scroll, super::keymap::HELP.len());
    }
}

fn gains(app: &mut App, action: Action) {
    match action {
        Action::Up => app.gains.selected = app.gains.selected.saturating_sub(1),
        Action::Down => {
            app.gains.selected =
                (app.gains.selected + 1).min(app.gains.keys.len().saturating_sub(1))
        }
        Action::Edit => {
            if let Some(key) = app.selected_key().map(str::to_string) {
                let v = app.profile.number(&key).unwrap_or(0.0);
                app.input = Some(Input {
                    target: InputTarget::Key(key),
                    buffer: format!("{v}"),
                });
            }
        }
        Action::Nudge(dir) => app.nudge(dir),
        Action::SaveProfile => {
            app.input = Some(Input {
                target: InputTarget::SavePath,
                buffer: default_save_path(&app.profile.source).display().to_string(),
            });
        }
        _ => {}
    }
}

fn capture(app: &mut App, action: Action) {
    match action {
        Action::CaptureNext => {
            if app.capture.dataset.is_none() {
                app.error("the dataset is not loaded yet");
            } else if let Some((count, pose)) = app.capture.choice {
                if app.capture.cell_full(count, pose) {
                    app.confirm = Some(Confirm::BeyondPlan { count, pose });
                } else {
                    start_capture(app, count, pose);
                }
            } else if let Some((count, pose)) = app.capture.next_step() {
                start_capture(app, count, pose);
            } else {
                app.notice(
                    "the plan is complete: t on Train retrains; b (class) and o (pose) choose a \
                     sample to capture beyond it",
                );
            }
        }
        Action::CaptureDiscard => {
            if app.capture.dataset.as_ref().is_none_or(|d| d.total == 0) {
                app.error("nothing to discard");
            } else {
                let name = app.capture.dataset.as_ref().map(|d| d.name.clone());
                app.confirm = Some(Confirm::Discard(name.unwrap_or_default()));
            }
        }
        Action::CapturePicks => {
            app.capture.busy = true;
            app.capture.picks = Some(super::view::PickProgress {
                of: PICK_CAPTURE_SAMPLES,
                ..Default::default()
            });
            app.outbox.push(Command::CapturePicks {
                samples: PICK_CAPTURE_SAMPLES,
            });
            app.notice("capturing from blind picks…");
        }
        _ => {}
    }
}

fn start_capture(app: &mut App, count: u32, pose: Option<GraspPose>) {
    app.capture.busy = true;
    app.outbox.push(Command::Capture { count, pose });
    app.notice(format!(
        "capturing {}…",
        crate::app::capture::describe(count, pose)
    ));
}

/// Choose the class or the pose of the next capture.
fn choose(app: &mut App, action: Action) {
    let c = &mut app.capture;
    c.choice = match (action, c.choice) {
        (Action::CaptureClass, None) => Some((0, None)),
        (Action::CaptureClass, Some((0, _))) => Some((1, None)),
        (Action::CaptureClass, Some((1, p))) => Some((2, p)),
        (Action::CaptureClass, Some(_)) => None,
        (_, choice) => {
            let (count, pose) = choice.filter(|(n, _)| *n > 0).unwrap_or((1, None));
            let i = pose.map_or(0, |p| p.number() as usize);
            Some((count, GraspPose::ALL.get(i).copied()))
        }
    };
    let what = match c.choice {
        None => "the plan's next sample".to_string(),
        Some((n, p)) => crate::app::capture::describe(n, p),
    };
    app.notice(format!("Space captures {what}"));
}

/// Ask the rig worker to open the rig again, if it failed to open.
fn open_rig(app: &mut App) {
    if app.rig.as_deref() == Some(super::app::NO_RIG) {
        app.rig = None;
        app.outbox.push(Command::OpenRig);
        app.notice("opening the rig…");
    } else if app.rig.is_none() {
        app.error("the rig is being opened");
    } else {
        app.error("the rig is open");
    }
}

fn try_pick(app: &mut App) {
    app.live.trying = true;
    app.outbox.push(Command::TryPick);
    app.notice("one pick with the current gains…");
}

fn train(app: &mut App, action: Action) {
    if app.train.busy {
        app.notice("training is already running");
        return;
    }
    match action {
        Action::RetrainFromCampaign => start_training(app, Command::TrainFromCampaign),
        // Replacing the model the pipeline uses is asked first (the old one is kept).
        _ => {
            let model = app.profile.estimator().model.clone();
            app.confirm = Some(Confirm::ReplaceModel(model));
        }
    }
}

fn start_training(app: &mut App, cmd: Command) {
    let what = match cmd {
        Command::TrainFromCampaign => "adding the last campaign's picks, then training…",
        _ => "training in the background…",
    };
    app.train.busy = true;
    app.train.error = None;
    app.outbox.push(cmd);
    app.notice(what);
}

/// Put the model the last training replaced back.
fn rollback(app: &mut App) {
    if app.train.busy {
        app.notice("training is running");
        return;
    }
    app.train.busy = true;
    app.outbox.push(Command::RollbackModel);
    app.notice("putting the previous model back…");
}

/// The technician's count of the output bin after a real-rig campaign task.
fn bin(app: &mut App, answer: crate::bin_check::BinAnswer) {
    match app.count_prompt.take() {
        Some(CountPrompt::Bin { task, .. }) => {
            app.outbox.push(Command::BinAnswer(answer));
            app.notice(match answer {
                crate::bin_check::BinAnswer::Count(n) => format!("task {task}: {n} in the bin"),
                _ => format!("task {task}: unverified"),
            });
        }
        other => app.count_prompt = other,
    }
}

fn campaign(app: &mut App, action: Action) {
    let settings = matches!(
        action,
        Action::CampaignSetTrials
            | Action::CampaignToggleEstimation
            | Action::CampaignSetSeed
            | Action::CampaignCycleResume
    );
    if settings && app.campaign.active() {
        app.error("stop the campaign first");
        return;
    }
    match action {
        Action::CampaignSetTrials => {
            app.input = Some(Input {
                target: InputTarget::Trials,
                buffer: app.campaign.trials.to_string(),
            });
        }
        Action::CampaignToggleEstimation => app.campaign.estimation = !app.campaign.estimation,
        Action::CampaignSetSeed => {
            app.input = Some(Input {
                target: InputTarget::Seed,
                buffer: app.campaign.seed.to_string(),
            });
        }
        Action::CampaignCycleResume => {
            let c = &mut app.campaign;
            c.resume = match c.resume {
                None if !c.incomplete.is_empty() => Some(0),
                Some(i) if i + 1 < c.incomplete.len() => Some(i + 1),
                _ => None,
            };
            let what = match c.resuming() {
                Some(r) => format!(
                    "s resumes {} ({} of {} tasks done)",
                    r.dir.display(),
                    r.done,
                    r.trials
                ),
                None if c.incomplete.is_empty() => {
                    "no incomplete record of this object to resume".to_string()
                }
                None => "s starts a new campaign".to_string(),
            };
            app.notice(what);
        }
        Action::CampaignStart => start_campaign(app),
        Action::CampaignPause => pause_campaign(app),
        Action::CampaignStop => {
            if app.campaign.active() {
                app.control.stop();
                app.campaign.phase = CampaignPhase::Stopping;
                app.notice("stopping after the task in flight…");
            } else {
                app.notice("no campaign is running");
            }
        }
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
        _ => {}
    }
}

fn start_campaign(app: &mut App) {
    let c = &mut app.campaign;
    let resume = c.resuming().cloned();
    c.phase = CampaignPhase::Starting;
    c.total = resume.as_ref().map_or(c.trials, |r| r.trials);
    c.resumed = 0;
    c.active_s = 0.0;
    c.sim_done_s = 0.0;
    c.inflight_sim_s = 0.0;
    c.tally = crate::campaign::Tally::default();
    c.log.clear();
    c.wall_s = 0.0;
    c.dir = None;
    c.unlabelled = None;
    app.control.reset();
    app.outbox.push(Command::StartCampaign {
        trials: c.trials,
        estimation: c.estimation,
        seed: c.seed,
        resume: resume.as_ref().map(|r| r.dir.clone()),
    });
    let what = match &resume {
        Some(r) => format!("resuming {}…", r.dir.display()),
        None => format!(
            "starting a campaign of {} tasks, seed {}…",
            c.trials, c.seed
        ),
    };
    app.notice(what);
}

fn pause_campaign(app: &mut App) {
    match app.campaign.phase {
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
    }
}

/// The technician's answer to the open count question.
fn count(app: &mut App, answer: Option<u32>) {
    match app.count_prompt.take() {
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
        Some(p @ CountPrompt::Bin { .. }) => app.count_prompt = Some(p),
        None => {}
    }
}
