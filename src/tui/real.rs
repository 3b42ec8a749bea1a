//! [`Services`] on the real library: the rig the profile names, the profile's dataset and model
//! (`dataset`, `estimate`), and campaigns written by `records` exactly as `ffpick campaign`
//! writes them.

use super::event::AppEvent;
use super::rig_handle::SharedRig;
use super::services::{CampaignCtx, Services};
use super::shared::RunControl;
use super::view::{CapturedView, DatasetView, PlanRow, TaskLine, TrainView, plan_rows};
use crate::app::{self, AppError, Workspace, capture, train::Trained};
use crate::campaign::{CampaignControl, RigFactory, RigFactoryError, TaskRecord};
use crate::counting::CountEstimator;
use crate::dataset::{self, Dataset};
use crate::pipeline::{Event, run_task};
use crate::profile::Profile;
use crate::records;
use crate::rig::{GraspPose, Rig};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::Sender;
use std::time::{Duration, Instant};

/// The library behind the TUI, on the recordings under one [`Workspace`] (the working
/// directory when the binary runs).
#[derive(Debug, Default)]
pub struct RealServices {
    ws: Workspace,
}

impl RealServices {
    pub fn at(ws: Workspace) -> RealServices {
        RealServices { ws }
    }
}

fn view(ds: &Dataset) -> DatasetView {
    DatasetView {
        name: ds.name().to_string(),
        rows: plan_rows(&ds.plan()),
        total: ds.len() as u32,
        picked: Some(dataset::PickedPlan::of(ds.entries())).filter(|p| p.picked != [0; 3]),
    }
}

fn label(count: u32, pose: Option<GraspPose>) -> String {
    PlanRow {
        count,
        pose: if count == 1 { pose } else { None },
        have: 0,
        want: 0,
    }
    .label()
}

fn train_view(t: &Trained) -> TrainView {
    TrainView {
        samples: t.samples.len(),
        test_accuracy: t.report.test_accuracy,
        cv_accuracy: t.report.cv_accuracy,
        confusion: t.report.confusion,
        c: t.report.c,
        gamma: t.report.gamma,
        model_path: t.path.display().to_string(),
        model_hash: t.model.model_hash(),
    }
}

/// What the UI shows of a pipeline event of campaign task `task` (or of a single pick).
fn live_event(task: Option<u64>, e: &Event) -> Option<AppEvent> {
    match e {
        Event::PhaseEntered { attempt, phase, .. } => Some(AppEvent::Phase(match task {
            Some(i) => format!("task {} attempt {attempt}: {}", i + 1, phase.name()),
            None => format!("pick attempt {attempt}: {}", phase.name()),
        })),
        Event::AttemptEnded {
            start_xy, outcome, ..
        } => Some(AppEvent::AttemptEnded {
            start_xy: *start_xy,
            outcome: *outcome,
        }),
        _ => None,
    }
}

/// A rig factory that hands out the one shared rig.
struct OneRig(SharedRig);

impl OneRig {
    fn factory(&self) -> Result<Box<dyn Rig>, RigFactoryError> {
        Ok(Box::new(self.0.clone()))
    }
}

impl Services for RealServices {
    fn open_rig(&self, profile: &Profile) -> Result<Box<dyn Rig>, AppError> {
        Ok(crate::rigs::open(profile)?)
    }

    fn dataset(&self, profile: &Profile) -> Result<DatasetView, AppError> {
        self.ws.dataset(profile, None).map(|d| view(&d))
    }

    fn capture(
        &self,
        rig: &mut dyn Rig,
        profile: &Profile,
        count: u32,
        pose: Option<GraspPose>,
    ) -> Result<(CapturedView, DatasetView), AppError> {
        let mut ds = self.ws.dataset(profile, None)?;
        let c = capture::capture_sample(rig, profile, &mut ds, count, pose, &mut |r| {
            tracing::info!(
                "capture: seed {} did not hold ({}); retrying",
                r.seed,
                r.error
            );
        })?;
        Ok((
            CapturedView {
                label: label(count, c.pose),
                id: c.meta.file,
                trace: c.trace,
            },
            view(&ds),
        ))
    }

    fn train_from_last_campaign(
        &self,
        profile: &Profile,
    ) -> Result<(TrainView, Arc<dyn CountEstimator>, String), AppError> {
        let dir = capture::latest_campaign(&self.ws, profile)?;
        let mut ds = self.ws.dataset(profile, None)?;
        let r = capture::add_campaign(&mut ds, &dir)?;
        let (view, model) = self.train(profile)?;
        let msg = format!(
            "{}: {} picked samples added ({} already there, {} unlabelled)",
            dir.display(),
            r.added,
            r.already,
            r.unlabelled
        );
        Ok((view, model, msg))
    }

    fn capture_picks(
        &self,
        rig: &mut dyn Rig,
        profile: &Profile,
        samples: u32,
        control: &RunControl,
        ask: &mut dataset::PickLabeller<'_>,
    ) -> Result<(String, DatasetView), AppError> {
        let mut ds = self.ws.dataset(profile, None)?;
        let stop = AtomicBool::new(false);
        let mut on_sample = |_: &dataset::SampleMeta| {
            if control.is_stopped() {
                stop.store(true, Ordering::SeqCst);
            }
        };
        let r = capture::capture_picks(
            rig,
            profile,
            &mut ds,
            samples,
            Some(ask),
            &stop,
            &mut on_sample,
        )?;
        let msg = format!(
            "{} picked samples from {} picks; class 2 needs {} more staged 2-bolt samples",
            r.added,
            r.tasks,
            dataset::PickedPlan::of(ds.entries()).staged_two_needed()
        );
        Ok((msg, view(&ds)))
    }

    fn discard_last(&self, profile: &Profile) -> Result<(String, DatasetView), AppError> {
        let mut ds = self.ws.dataset(profile, None)?;
        let gone = capture::discard_last(&mut ds)?;
        Ok((gone.file, view(&ds)))
    }

    fn load_model(&self, profile: &Profile) -> Result<Option<Arc<dyn CountEstimator>>, AppError> {
        Ok(app::train::load_model(profile)?.map(|m| Arc::new(m) as Arc<dyn CountEstimator>))
    }

    fn train(&self, profile: &Profile) -> Result<(TrainView, Arc<dyn CountEstimator>), AppError> {
        let t = app::train::train_and_save(&self.ws, profile, None, false, None)?;
        Ok((train_view(&t), Arc::new(t.model)))
    }

    fn try_pick(
        &self,
        rig: &mut dyn Rig,
        profile: &Profile,
        model: Option<Arc<dyn CountEstimator>>,
        seed: u64,
        control: &RunControl,
        events: &Sender<AppEvent>,
    ) -> Result<TaskLine, AppError> {
        let profile = profile.edited(|r| r.campaign.estimation = model.is_some())?;
        let stop = Arc::new(AtomicBool::new(false));
        {
            let s = stop.clone();
            control.set_abort_hook(Some(Box::new(move || s.store(true, Ordering::SeqCst))));
        }
        let events = events.clone();
        let outcome = run_task(rig, &profile, model.as_deref(), seed, &stop, &mut |e| {
            if let Some(ev) = live_event(None, e) {
                let _ = events.send(ev);
            }
        });
        control.set_abort_hook(None);
        Ok(TaskLine::of(0, &outcome?))
    }

    fn campaign(&self, rig: SharedRig, ctx: &CampaignCtx) -> Result<(), AppError> {
        // The record holds the profile as it is now; the campaign runs with exactly that.
        let profile = ctx.profile.get().edited(|r| {
            r.campaign.trials = ctx.trials;
            r.campaign.estimation = ctx.estimation;
        })?;
        let model = if ctx.estimation {
            Some(ctx.model.get().ok_or(AppError::NoModel)?)
        } else {
            None
        };
        let (dir, start) = app::campaign::new_record(
            &self.ws,
            &profile,
            model.as_deref(),
            rig.describe(),
            None,
            None,
        );
        let _ = ctx.events.send(AppEvent::CampaignStarted {
            dir: dir.clone(),
            trials: ctx.trials,
            estimation: ctx.estimation,
        });
        let control = CampaignControl::new();
        {
            // Quit sets the runner's own stop flag before the rig tap refuses samples, so the
            // task in flight ends as "stopped" (dropped, resumable), not as a rig error.
            let c = control.clone();
            ctx.control.set_abort_hook(Some(Box::new(move || c.stop())));
        }
        let done = AtomicBool::new(false);
        let started = Instant::now();
        let one = OneRig(rig);
        let factory = |/* one per worker */| one.factory();
        let factory: &RigFactory<'_> = &factory;
        let events = ctx.events.clone();
        let on_event = move |index: u64, e: &Event| {
            if let Some(ev) = live_event(Some(index), e) {
                let _ = events.send(ev);
            }
        };
        let result = std::thread::scope(|s| {
            // Relay the UI's pause and quit to the runner (stop-after-task is done in on_task).
            s.spawn(|| {
                while !done.load(Ordering::SeqCst) {
                    control.set_paused(ctx.control.is_paused());
                    if ctx.control.is_aborted() {
                        control.stop();
                    }
                    std::thread::sleep(Duration::from_millis(20));
                }
            });
            let mut on_task = |rec: &TaskRecord| {
                let _ = ctx.events.send(AppEvent::CampaignTask {
                    index: rec.index as u32,
                    outcome: Box::new(rec.outcome.clone()),
                    wall_s: started.elapsed().as_secs_f64(),
                });
                if ctx.control.is_stopped() {
                    control.stop();
                }
            };
            let r = records::run_campaign(
                &dir,
                start,
                model.as_deref(),
                factory,
                1,
                &control,
                &mut on_task,
                &on_event,
            );
            done.store(true, Ordering::SeqCst);
            r
        });
        ctx.control.set_abort_hook(None);
        match result {
            Ok((_record, stopped)) => {
                let _ = ctx.events.send(AppEvent::CampaignFinished { dir, stopped });
                Ok(())
            }
            Err(e) => Err(e.into()),
        }
    }
}
