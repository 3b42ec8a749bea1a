//! What the workers report, applied to the [`App`]: samples, datasets, models, campaign tasks,
//! job ends. The counterpart of `update` for events that do not come from keys.

use super::app::{App, Confirm, CountPrompt};
use super::event::{AppEvent, Job};
use super::spectrum::amplitude_spectrum;
use super::state::*;
use super::view::TaskLine;
use crate::grasp::l2_norm;

/// Apply one report from a worker.
pub fn apply_event(app: &mut App, ev: AppEvent) {
    match ev {
        AppEvent::Key(_) | AppEvent::Resize => {}
        AppEvent::Terminate => {
            tracing::warn!("ui: terminated by a signal; stopping the rig");
            app.confirm = None;
            app.input = None;
            if !app.quitting {
                app.quit();
            }
        }
        AppEvent::RigReady { describe } => {
            tracing::info!("ui: rig ready: {describe}");
            app.notice(format!("rig ready: {describe}"));
            app.rig = Some(describe);
        }
        AppEvent::Samples {
            samples,
            pose,
            health,
        } => apply_samples(app, samples, pose, health),
        AppEvent::JobEnded { job, error } => job_ended(app, job, error),
        ev @ (AppEvent::CampaignStarted { .. }
        | AppEvent::CampaignResumed { .. }
        | AppEvent::CampaignClock { .. }
        | AppEvent::Incomplete(_)
        | AppEvent::AttemptEnded { .. }
        | AppEvent::CampaignTask { .. }
        | AppEvent::CampaignFinished { .. }) => apply_campaign(app, ev),
        AppEvent::Cell(done) => {
            let o = super::cell_state::apply(&mut app.cell, done);
            app.apply_cell(o);
        }
        AppEvent::Phase(p) => app.live.phase = p,
        AppEvent::Dataset(d) => {
            tracing::info!("ui: dataset {} ({} samples)", d.name, d.total);
            app.capture.dataset = Some(d);
        }
        AppEvent::Captured(c) => {
            tracing::info!("ui: captured {} ({})", c.label, c.id);
            app.notice(format!("captured {} ({})", c.label, c.id));
            app.capture.spectra = (0..6)
                .map(|i| amplitude_spectrum(&c.trace.channel(i), c.trace.period_s))
                .collect();
            app.capture.last = Some(c);
        }
        AppEvent::PickProgress(p) => app.capture.picks = Some(p),
        AppEvent::ModelLoaded { hash, note } => {
            app.train.loaded = Some(hash);
            app.train.result = note;
        }
        AppEvent::Trained(t) => {
            app.notice(format!(
                "model trained: test {:.1} %, swapped into the pipeline",
                t.test_accuracy * 100.0
            ));
            app.train.loaded = Some(t.model_hash.clone());
            app.train.result = Some(t);
            app.train.runs += 1;
        }
        AppEvent::Tried(line) => {
            let text = format!(
                "{}, {:.1} s, {} att",
                line.outcome, line.time_s, line.attempts
            );
            tracing::info!("ui: tried a pick: {text}");
            app.notice(format!("pick: {text}"));
            app.live.last_try = Some(text);
        }
        AppEvent::ProfileSaved(p) => app.saved(*p),
        AppEvent::AskCount => app.count_prompt = Some(CountPrompt::Pick),
        AppEvent::AskBin { task, pipeline } => {
            app.count_prompt = Some(CountPrompt::Bin { task, pipeline })
        }
        AppEvent::ProfileExists(path) => app.confirm = Some(Confirm::Overwrite(path)),
        AppEvent::Notice(n) => {
            tracing::info!("ui: {n}");
            app.notice(n);
        }
        AppEvent::WorkerStopped => {
            app.capture.busy = false;
            app.live.trying = false;
            if app.quitting {
                app.exit = true;
            }
        }
    }
}

/// A batch of samples: the Live pane's history, and the rig time of a campaign's task in flight.
fn apply_samples(
    app: &mut App,
    samples: Vec<crate::sensor::Sample>,
    pose: crate::pose::Pose,
    health: crate::rig::LinkHealth,
) {
    let keep = (3.0 / app.profile.period_s()).round().max(10.0) as usize;
    app.live.received += samples.len() as u64;
    if app.campaign.active() {
        // Rig time of the task in flight: the sum of forward steps (a new task restarts
        // the sim's clock; a real rig's runs on).
        let mut prev = app.live.last.map(|s| s.t);
        for s in &samples {
            if let Some(p) = prev
                && (0.0..1.0).contains(&(s.t - p))
            {
                app.campaign.inflight_sim_s += s.t - p;
            }
            prev = Some(s.t);
        }
    }
    for s in samples {
        app.live.history.push_back(s);
    }
    while app.live.history.len() > keep {
        app.live.history.pop_front();
    }
    app.live.last = app.live.history.back().copied();
    app.live.pose = Some(pose);
    app.live.health = health;
}

/// A job ended: its pane is free again; its error, if any, is shown (and logged).
fn job_ended(app: &mut App, job: Job, error: Option<String>) {
    match job {
        Job::Capture | Job::Discard => {
            app.capture.busy = false;
            if job == Job::Discard && error.is_none() {
                // The trace shown was the sample discarded (the newest one).
                app.capture.last = None;
                app.capture.spectra.clear();
            }
            if app.count_prompt == Some(CountPrompt::Pick) {
                app.count_prompt = None;
            }
        }
        Job::Try => app.live.trying = false,
        Job::Train => {
            app.train.busy = false;
            app.train.error = error.clone();
        }
        Job::Campaign => {
            if app.campaign.active() {
                // Refused before it began (no model, …): back to idle, not "stopped".
                app.campaign.phase = if app.campaign.dir.is_none() {
                    CampaignPhase::Idle
                } else {
                    CampaignPhase::Finished { stopped: true }
                };
            }
        }
        Job::Rig => app.rig = Some(super::app::NO_RIG.to_string()),
        Job::Save | Job::Label => {}
        Job::Cell => app.cell.busy = false,
    }
    if let Some(e) = error {
        tracing::warn!("ui: {} failed: {e}", job.name());
        let retry = if job == Job::Rig {
            " — press o on the Live pane to try again"
        } else {
            ""
        };
        app.error(format!("{}: {e}{retry}", job.name()));
        super::cell::offer_retract(app, job, &e);
    }
}

/// What a campaign reports: start, resume, clock, tasks, attempts, end, and the records left
/// incomplete.
fn apply_campaign(app: &mut App, ev: AppEvent) {
    match ev {
        AppEvent::CampaignStarted {
            dir,
            trials,
            estimation,
        } => {
            let c = &mut app.campaign;
            if c.phase == CampaignPhase::Starting {
                c.phase = CampaignPhase::Running;
            }
            c.total = trials;
            c.estimation = estimation;
            c.push_log(format!("record: {}", dir.display()));
            c.dir = Some(dir.clone());
            app.notice(format!("campaign running; record {}", dir.display()));
        }
        AppEvent::AttemptEnded { start_xy, outcome } => app.live.map.push(start_xy, outcome),
        AppEvent::CampaignTask {
            index,
            outcome,
            wall_s,
        } => {
            let c = &mut app.campaign;
            c.tally.add(&outcome);
            let newest = outcome
                .attempts
                .iter()
                .rposition(|a| a.estimate.is_some() && a.true_held.is_none());
            if let Some(i) = newest {
                c.unlabelled = Some((u64::from(index), i as u32 + 1));
            }
            c.wall_s = wall_s;
            if u64::from(index) >= c.resumed {
                c.active_s = wall_s;
                c.sim_done_s += outcome.time_s;
                c.inflight_sim_s = 0.0;
            }
            c.push_log(task_log_line(&TaskLine::of(index, &outcome)));
        }
        AppEvent::CampaignResumed { done } => {
            app.campaign.resumed = done;
            app.campaign.push_log(format!("resumed after {done} tasks"));
        }
        AppEvent::CampaignClock { active_s } => app.campaign.active_s = active_s,
        AppEvent::Incomplete(list) => {
            let c = &mut app.campaign;
            // Keep the choice on the same record if it is still there.
            let chosen = c.resuming().map(|r| r.dir.clone());
            c.resume = chosen.and_then(|d| list.iter().position(|r| r.dir == d));
            c.incomplete = list;
        }
        AppEvent::CampaignFinished { dir, stopped } => {
            tracing::info!(
                "ui: campaign finished (stopped: {stopped}): {}",
                dir.display()
            );
            let c = &mut app.campaign;
            c.phase = CampaignPhase::Finished { stopped };
            c.push_log(format!(
                "{} after {} of {} tasks",
                if stopped { "stopped" } else { "finished" },
                c.tally.tasks(),
                c.total
            ));
            app.notice(format!("campaign record written to {}", dir.display()));
        }
        _ => {}
    }
}

/// The latest Eq. 6 norm and whether it exceeds the (edited) threshold.
pub fn live_l2(app: &App) -> Option<(f64, bool)> {
    let s = app.live.last.as_ref()?;
    let l2 = l2_norm(s);
    Some((l2, l2 > app.profile.grasp().l2_threshold))
}
