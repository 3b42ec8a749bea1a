//! [`Services`] on the real library: the rig the profile names, the profile's dataset and model
//! (`dataset`, `estimate`), and campaigns written by `records` exactly as `ffpick campaign`
//! writes them.

use super::event::AppEvent;
use super::rig_handle::SharedRig;
use super::services::{CampaignCtx, Progress, Services};
use super::shared::RunControl;
use super::view::{
    CapturedView, DatasetView, PickProgress, PlanRow, TaskLine, TrainView, plan_rows,
};
use crate::app::train::{Trained, TrainingNote};
use crate::app::{self, AppError, Workspace, capture};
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

/// The sample just appended, read back for the Last trace (`None` if it does not read: the
/// capture goes on; the file is the dataset's own).
fn read_sample(dir: &std::path::Path, m: &dataset::SampleMeta) -> Option<CapturedView> {
    const MAX_BYTES: u64 = 16 << 20;
    let path = dir.join(&m.file);
    if std::fs::metadata(&path).ok()?.len() > MAX_BYTES {
        return None;
    }
    let trace = crate::trace::Trace::from_csv(&std::fs::read_to_string(&path).ok()?).ok()?;
    Some(CapturedView {
        label: format!("{} (picked)", label(m.count(), m.grasp_pose())),
        id: m.file.clone(),
        trace,
    })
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
    let hash = t.model.model_hash();
    let note = TrainingNote::read(&t.path, &hash);
    note_view(
        &t.path,
        hash,
        &t.report,
        note.as_ref(),
        t.samples.len(),
        &t.dataset,
    )
}

fn note_view(
    path: &std::path::Path,
    hash: String,
    r: &crate::estimate::TrainReport,
    note: Option<&TrainingNote>,
    samples: usize,
    dataset: &str,
) -> TrainView {
    TrainView {
        samples,
        test_accuracy: r.test_accuracy,
        cv_accuracy: r.cv_accuracy,
        confusion: r.confusion,
        c: r.c,
        gamma: r.gamma,
        model_path: path.display().to_string(),
        model_hash: hash,
        picked_accuracy: r.picked_accuracy,
        dataset: dataset.to_string(),
        trained_at: note.map_or_else(|| "-".into(), |n| n.trained_at.clone()),
    }
}

/// What the UI shows of a pipeline event of campaign task `task` (or of a single pick).
fn live_event(task: Option<u64>, e: &Event) -> Option<AppEvent> {
    match e {
        Event::PhaseEntered { attempt, phase, .. } => Some(AppEvent::Phase(match task {
            Some(i) => format!("task {i} attempt {attempt}: {}", phase.name()),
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
        progress: &mut Progress<'_>,
    ) -> Result<(String, DatasetView), AppError> {
        let mut ds = self.ws.dataset(profile, None)?;
        let stop = AtomicBool::new(false);
        let dir = ds.dir().to_path_buf();
        let mut done = PickProgress {
            of: samples,
            ..PickProgress::default()
        };
        let mut on_sample = |m: &dataset::SampleMeta| {
            done.added += 1;
            done.classes[m.count().min(2) as usize] += 1;
            progress(done, read_sample(&dir, m));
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
        let id = format!(
            "{} (moved to {}; u puts it back)",
            gone.meta.file,
            gone.moved_to.display()
        );
        Ok((id, view(&ds)))
    }

    fn undo_discard(&self, profile: &Profile) -> Result<(String, DatasetView), AppError> {
        let mut ds = self.ws.dataset(profile, None)?;
        let back = capture::undo_discard(&mut ds)?;
        let msg = format!("{} is back in dataset {}", back.file, ds.name());
        Ok((msg, view(&ds)))
    }

    fn rollback_model(
        &self,
        profile: &Profile,
    ) -> Result<(String, Arc<dyn CountEstimator>), AppError> {
        let r = app::train::rollback(profile, None)?;
        let model = app::train::load_model(profile)?.ok_or(AppError::NoModel)?;
        let msg = format!(
            "model {} rolled back to {} (hash {})",
            r.path.display(),
            r.restored_from.display(),
            model.content_hash()
        );
        Ok((msg, Arc::new(model)))
    }

    fn model_note(&self, profile: &Profile, hash: &str) -> Option<TrainView> {
        let path = std::path::Path::new(&profile.estimator().model);
        let n = TrainingNote::read(path, hash)?;
        Some(note_view(
            path,
            hash.to_string(),
            &n.report,
            Some(&n),
            n.samples,
            &n.dataset,
        ))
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

    fn incomplete(&self, profile: &Profile) -> Vec<app::campaign::Incomplete> {
        app::campaign::incomplete_records(&self.ws, profile)
    }

    fn campaign(&self, rig: SharedRig, ctx: &CampaignCtx) -> Result<(), AppError> {
        // A new record holds the profile as it is now; the campaign runs with exactly that. A
        // resumed one runs with the profile it holds.
        let before = match &ctx.resume {
            Some(dir) => Some(records::open(dir)?),
            None => None,
        };
        let profile = match &before {
            Some(r) => r.profile.clone(),
            None => ctx.profile.get().edited(|r| {
                r.campaign.trials = ctx.trials;
                r.campaign.estimation = ctx.estimation;
                r.campaign.seed = ctx.seed;
            })?,
        };
        let (trials, estimation) = (profile.campaign().trials, profile.campaign().estimation);
        let model = if estimation {
            Some(ctx.model.get().ok_or(AppError::NoModel)?)
        } else {
            None
        };
        let (dir, start) = match &ctx.resume {
            Some(dir) => (dir.clone(), records::Start::Resume),
            None => app::campaign::new_record(
                &self.ws,
                &profile,
                model.as_deref(),
                rig.describe(),
                None,
                None,
            ),
        };
        let _ = ctx.events.send(AppEvent::CampaignStarted {
            dir: dir.clone(),
            trials,
            estimation,
        });
        if let Some(r) = &before {
            let _ = ctx.events.send(AppEvent::CampaignResumed {
                done: r.tasks.len() as u64,
            });
            for t in &r.tasks {
                let _ = ctx.events.send(AppEvent::CampaignTask {
                    index: t.index as u32,
                    outcome: Box::new(t.outcome.clone()),
                    wall_s: 0.0,
                });
            }
        }
        let control = CampaignControl::new();
        if let Some(ask) = ctx.ask_bin.clone() {
            control.set_verifier(Box::new(move |i, o: &crate::pipeline::TaskOutcome| {
                ask(i, o.pipeline_placed())
            }));
        }
        {
            // Quit sets the runner's own stop flag before the rig tap refuses samples, so the
            // task in flight ends as "stopped" (dropped, resumable), not as a rig error.
            let c = control.clone();
            ctx.control.set_abort_hook(Some(Box::new(move || c.stop())));
        }
        let done = AtomicBool::new(false);
        // Wall time run, paused time excluded (the relay below counts the pauses).
        let paused = std::sync::Mutex::new(Duration::ZERO);
        let started = Instant::now();
        let active_s = || {
            let p = *crate::sync::lock(&paused);
            started.elapsed().saturating_sub(p).as_secs_f64()
        };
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
                const TICK: Duration = Duration::from_millis(20);
                let mut ticks = 0u32;
                while !done.load(Ordering::SeqCst) {
                    let is_paused = ctx.control.is_paused();
                    control.set_paused(is_paused);
                    if ctx.control.is_aborted() {
                        control.stop();
                    }
                    std::thread::sleep(TICK);
                    if is_paused {
                        *crate::sync::lock(&paused) += TICK;
                    }
                    ticks += 1;
                    if ticks.is_multiple_of(50) {
                        let _ = ctx.events.send(AppEvent::CampaignClock {
                            active_s: active_s(),
                        });
                    }
                }
            });
            let mut on_task = |rec: &TaskRecord| {
                let _ = ctx.events.send(AppEvent::CampaignTask {
                    index: rec.index as u32,
                    outcome: Box::new(rec.outcome.clone()),
                    wall_s: active_s(),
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
