//! The worker threads: one owns the rig (idle streaming, captures, campaigns), one trains. Both
//! report through the single event channel; the UI thread never waits on them except at quit.

use super::app::Command;
use super::event::{AppEvent, Job};
use super::repeats::Repeats;
use super::rig_handle::{SharedRig, TappedRig};
use super::services::{CampaignCtx, Services};
use super::shared::{LiveProfile, ModelSlot, RunControl};
use crate::app::AppError;
use crate::app::profile::Saved;
use crate::profile::Profile;
use crate::rig::{Arm, Rig, RigError, SensorStream};
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::{Path, PathBuf};
use std::sync::mpsc::{Receiver, RecvTimeoutError, Sender};
use std::sync::{Arc, Mutex};
use std::thread::JoinHandle;
use std::time::Duration;

/// Keeps single-pick seeds apart from campaign task seeds.
const TRY_SALT: u64 = 0x7472_7970_6963_6b00;
/// Idle polling period on a simulated rig: enough for the Live pane, cheap on a Pi.
const IDLE_POLL: Duration = Duration::from_millis(100);

/// Everything a worker shares with the UI.
#[derive(Clone)]
pub struct Shared {
    pub services: Arc<dyn Services>,
    pub profile: LiveProfile,
    pub model: ModelSlot,
    pub control: RunControl,
    pub events: Sender<AppEvent>,
}

/// Run `f`, turning a panic into an error (the thread and the rig survive it).
fn guarded<T>(what: &str, f: impl FnOnce() -> Result<T, AppError>) -> Result<T, AppError> {
    match catch_unwind(AssertUnwindSafe(f)) {
        Ok(r) => r,
        Err(p) => {
            let reason = p
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| p.downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "unknown".to_string());
            tracing::error!("{what} panicked: {reason}");
            Err(AppError::Panicked {
                what: what.to_string(),
                reason,
            })
        }
    }
}

/// The error text `JobEnded` carries: the UI shows it as is.
fn shown<T>(r: Result<T, AppError>) -> Result<T, String> {
    r.map_err(|e| e.to_string())
}

/// One job on the rig, the same for every command: announce `phase`, run `job` on a handle of
/// the rig (a panic becomes an error), show the samples it consumed, report idle, hand the
/// result to `done`, then `JobEnded`.
fn rig_job<T>(
    sh: &Shared,
    rig: Option<&SharedRig>,
    job: Job,
    phase: Option<String>,
    run: impl FnOnce(&mut SharedRig) -> Result<T, AppError>,
    done: impl FnOnce(T),
) {
    let error = match rig {
        None => Some("no rig (it failed to open; see the status above)".to_string()),
        Some(r) => {
            if let Some(p) = phase {
                let _ = sh.events.send(AppEvent::Phase(p));
            }
            let mut handle = r.clone();
            let res = guarded(job.name(), || run(&mut handle));
            r.lock().flush();
            let _ = sh.events.send(AppEvent::Phase("idle".into()));
            shown(res.map(done)).err()
        }
    };
    let _ = sh.events.send(AppEvent::JobEnded { job, error });
}

/// Start the rig worker. It opens the rig, reports the dataset and model, then serves commands.
pub fn spawn_rig_worker(
    sh: Shared,
    commands: Receiver<Command>,
) -> std::io::Result<JoinHandle<()>> {
    std::thread::Builder::new()
        .name("ffpick-rig".into())
        .spawn(move || rig_worker(sh, commands))
}

/// Open the rig of `profile` and say so (`RigReady`, or `JobEnded { job: Rig }` with the whole
/// reason); `None` when it failed (the Live pane's `o` asks again).
fn open_rig(sh: &Shared, profile: &Profile) -> Option<SharedRig> {
    match shown(guarded("opening the rig", || sh.services.open_rig(profile))) {
        Ok(mut r) => {
            r.watch_halt(sh.control.halt_flag());
            let _ = sh.events.send(AppEvent::RigReady {
                describe: r.describe(),
            });
            Some(SharedRig::new(TappedRig::new(
                r,
                sh.events.clone(),
                sh.control.clone(),
            )))
        }
        Err(e) => {
            let _ = sh.events.send(AppEvent::JobEnded {
                job: Job::Rig,
                error: Some(e),
            });
            None
        }
    }
}

/// The rig worker's state between commands.
struct RigWorker {
    sh: Shared,
    /// Shared with the count question of a picked capture, which waits on it for the answer.
    commands: Arc<Mutex<Receiver<Command>>>,
    /// `None` when it failed to open (every rig job then ends with that error).
    rig: Option<SharedRig>,
    /// A real sensor link streams continuously (reading it paces the loop); a simulated one
    /// is polled slowly while idle so that idling costs next to nothing.
    stream_idle: bool,
    /// Single picks so far, for their seeds.
    tries: u64,
    /// The idle sensor error repeating every poll, shown once with a count.
    repeats: Repeats,
}

fn rig_worker(sh: Shared, commands: Receiver<Command>) {
    let mut w = RigWorker::start(sh, commands);
    loop {
        let timeout = if w.stream_idle {
            Duration::ZERO
        } else {
            IDLE_POLL
        };
        let next = crate::sync::lock(&w.commands).recv_timeout(timeout);
        let cmd = match next {
            Ok(c) => c,
            Err(RecvTimeoutError::Timeout) => {
                if let Some(r) = w.rig.as_ref() {
                    idle_sample(&mut r.lock(), &w.sh, &mut w.repeats);
                }
                continue;
            }
            Err(RecvTimeoutError::Disconnected) => Command::Shutdown,
        };
        if cmd == Command::Shutdown {
            break;
        }
        w.handle(cmd);
        if w.sh.control.is_aborted() {
            break;
        }
    }
    w.shut_down();
}

impl RigWorker {
    fn send(&self, ev: AppEvent) {
        let _ = self.sh.events.send(ev);
    }

    /// Start-up: report the dataset and the model, open the rig (each failure is reported and
    /// the worker goes on without it).
    fn start(sh: Shared, commands: Receiver<Command>) -> RigWorker {
        let profile = sh.profile.get();
        let send = |ev: AppEvent| {
            let _ = sh.events.send(ev);
        };
        match shown(guarded("loading the dataset", || {
            sh.services.dataset(&profile)
        })) {
            Ok(d) => send(AppEvent::Dataset(d)),
            Err(e) => send(AppEvent::JobEnded {
                job: Job::Capture,
                error: Some(e),
            }),
        }
        match shown(guarded("loading the model", || {
            sh.services.load_model(&profile)
        })) {
            Ok(Some(m)) => {
                let hash = m.model_hash();
                send(AppEvent::Notice(format!("model {hash} loaded")));
                let note = sh.services.model_note(&profile, &hash);
                send(AppEvent::ModelLoaded { hash, note });
                sh.model.set(m);
            }
            Ok(None) => {}
            Err(e) => send(AppEvent::Notice(format!("no model yet: {e}"))),
        }
        let rig = open_rig(&sh, &profile);
        send(AppEvent::Incomplete(sh.services.incomplete(&profile)));
        send(AppEvent::Phase("idle".into()));
        RigWorker {
            stream_idle: profile.rig().kind == crate::profile::RigKind::Cobotta,
            sh,
            commands: Arc::new(Mutex::new(commands)),
            rig,
            tries: 0,
            repeats: Repeats::default(),
        }
    }

    /// One command, run to its end.
    fn handle(&mut self, cmd: Command) {
        let sh = &self.sh;
        let rig = self.rig.as_ref();
        let p = sh.profile.get();
        match cmd {
            // Handled by the loop; the file-jobs thread's commands are never routed here.
            Command::Shutdown
            | Command::Train
            | Command::RollbackModel
            | Command::TrainFromCampaign
            | Command::SaveProfile { .. }
            | Command::LabelAttempt { .. } => {}
            // An answer after its capture (or campaign task) ended; they wait for it while
            // they run.
            Command::PickCount(_) | Command::BinAnswer(_) => {}
            Command::CapturePicks { samples } => {
                let mut ask = || ask_count(sh, &self.commands);
                let events = sh.events.clone();
                let mut progress = move |p, c: Option<_>| {
                    let _ = events.send(AppEvent::PickProgress(p));
                    if let Some(c) = c {
                        let _ = events.send(AppEvent::Captured(c));
                    }
                };
                rig_job(
                    sh,
                    rig,
                    Job::Capture,
                    Some("capture: blind picks".into()),
                    |h| {
                        sh.services.capture_picks(
                            h,
                            &p,
                            samples,
                            &sh.control,
                            &mut ask,
                            &mut progress,
                        )
                    },
                    |(msg, d)| {
                        self.send(AppEvent::Notice(msg));
                        self.send(AppEvent::Dataset(d));
                    },
                );
            }
            Command::Cell(cmd) => rig_job(
                sh,
                rig,
                Job::Cell,
                Some("cell".into()),
                |h| super::cell::run(h, &p, cmd),
                |d| self.send(AppEvent::Cell(d)),
            ),
            Command::DiscardLast => self.discard(&p, false),
            Command::UndoDiscard => self.discard(&p, true),
            Command::Capture { count, pose } => rig_job(
                sh,
                rig,
                Job::Capture,
                Some(format!("capture: {count} bolt(s)")),
                |h| sh.services.capture(h, &p, count, pose),
                |(c, d)| {
                    self.send(AppEvent::Captured(c));
                    self.send(AppEvent::Dataset(d));
                },
            ),
            Command::OpenRig => {
                if self.rig.is_none() {
                    self.rig = open_rig(sh, &p);
                    self.send(AppEvent::Phase("idle".into()));
                }
            }
            Command::TryPick => {
                self.tries += 1;
                let seed = crate::rng::Rng::derive(p.campaign().seed ^ TRY_SALT, self.tries);
                rig_job(
                    sh,
                    rig,
                    Job::Try,
                    None,
                    |h| {
                        sh.services
                            .try_pick(h, &p, sh.model.get(), seed, &sh.control, &sh.events)
                    },
                    |line| self.send(AppEvent::Tried(line)),
                );
            }
            Command::StartCampaign {
                trials,
                estimation,
                seed,
                resume,
            } => {
                let ask_bin = (p.rig().kind != crate::profile::RigKind::Sim).then(|| {
                    let (sh, commands) = (sh.clone(), self.commands.clone());
                    Arc::new(move |task: u64, pipeline: u32| {
                        ask_bin(&sh, &commands, task, pipeline)
                    }) as Arc<super::services::BinAsker>
                });
                let ctx = CampaignCtx {
                    trials,
                    estimation,
                    seed,
                    resume,
                    profile: sh.profile.clone(),
                    model: sh.model.clone(),
                    control: sh.control.clone(),
                    events: sh.events.clone(),
                    ask_bin,
                };
                rig_job(
                    sh,
                    rig,
                    Job::Campaign,
                    None,
                    |h| sh.services.campaign(h.clone(), &ctx),
                    |()| {},
                );
                self.send(AppEvent::Incomplete(sh.services.incomplete(&p)));
            }
        }
    }

    /// Discard the newest sample, or with `undo` put the last discarded one back.
    fn discard(&self, p: &Profile, undo: bool) {
        let s = &self.sh.services;
        let r = shown(guarded("discarding", || {
            if undo {
                s.undo_discard(p)
            } else {
                s.discard_last(p)
            }
        }));
        let error = match r {
            Ok((id, d)) => {
                self.send(AppEvent::Notice(if undo {
                    id
                } else {
                    format!("discarded {id}")
                }));
                self.send(AppEvent::Dataset(d));
                None
            }
            Err(e) => Some(e),
        };
        self.send(AppEvent::JobEnded {
            job: Job::Discard,
            error,
        });
    }

    /// Shut-down: flush, halt, shut the rig down, then say so.
    fn shut_down(self) {
        if let Some(mut r) = self.rig {
            r.lock().flush();
            // Halt first so the arm stops even if the orderly shutdown fails.
            if let Err(e) = r.halt() {
                tracing::warn!("halt on quit: {e}");
            }
            if let Err(e) = r.shutdown() {
                tracing::warn!("shutdown on quit: {e}");
            }
        }
        tracing::info!("rig worker stopped");
        let _ = self.sh.events.send(AppEvent::WorkerStopped);
    }
}

/// Ask the UI for the technician's count and wait for the answer on the rig worker's own
/// command channel (the capture holds the worker; the UI sends no other rig command while it
/// runs). A quit answers "skip" so the capture ends at its next sample.
fn ask_count(sh: &Shared, commands: &Mutex<Receiver<Command>>) -> Option<u32> {
    let _ = sh.events.send(AppEvent::AskCount);
    let commands = crate::sync::lock(commands);
    loop {
        match commands.recv_timeout(IDLE_POLL) {
            Ok(Command::PickCount(n)) => return n.map(|n| n.min(2)),
            Ok(Command::Shutdown) | Err(RecvTimeoutError::Disconnected) => return None,
            Ok(other) => tracing::warn!("rig busy with a picked capture; dropped {other:?}"),
            Err(RecvTimeoutError::Timeout) if sh.control.is_aborted() => return None,
            Err(RecvTimeoutError::Timeout) => {}
        }
    }
}

/// Ask the UI what landed in the output bin after campaign task `task` and wait for the answer
/// on the rig worker's command channel (the campaign holds the worker, between two tasks). A
/// quit stops the campaign.
fn ask_bin(
    sh: &Shared,
    commands: &Mutex<Receiver<Command>>,
    task: u64,
    pipeline: u32,
) -> crate::bin_check::BinAnswer {
    use crate::bin_check::BinAnswer;
    let _ = sh.events.send(AppEvent::AskBin { task, pipeline });
    let commands = crate::sync::lock(commands);
    loop {
        match commands.recv_timeout(IDLE_POLL) {
            Ok(Command::BinAnswer(a)) => return a,
            Ok(Command::Shutdown) | Err(RecvTimeoutError::Disconnected) => return BinAnswer::Stop,
            Ok(other) => tracing::warn!("campaign waits for the bin count; dropped {other:?}"),
            Err(RecvTimeoutError::Timeout) if sh.control.is_aborted() => return BinAnswer::Stop,
            Err(RecvTimeoutError::Timeout) => {}
        }
    }
}

/// One idle sample; a failing read is reported once per run of the same error (it repeats
/// every [`IDLE_POLL`] while the fault lasts), with a count when it ends.
fn idle_sample(r: &mut TappedRig, sh: &Shared, repeats: &mut Repeats) {
    match r.next_sample() {
        Ok(_) => {
            if let Some(line) = repeats.end() {
                let _ = sh.events.send(AppEvent::Notice(line));
            }
            if !matches!(
                sh.profile.get().rig().kind,
                crate::profile::RigKind::Cobotta
            ) {
                r.flush();
            }
        }
        Err(RigError::Stopped) => {}
        Err(e) => {
            for line in repeats.line(&format!("sensor: {e}")) {
                let _ = sh.events.send(AppEvent::Notice(line));
            }
            std::thread::sleep(IDLE_POLL);
        }
    }
}

/// What the file-jobs thread is asked to do. Training and saving run here, not on the rig
/// worker, so neither waits for a running campaign.
#[derive(Debug, Clone, PartialEq)]
pub enum TrainRequest {
    /// Retrain on the dataset as it is.
    Dataset,
    /// Add the newest estimation campaign's picks to the dataset first.
    LastCampaign,
    /// Put the previous model back and swap it in.
    Rollback,
    /// Write the edited profile to `path`.
    SaveProfile {
        profile: Box<Profile>,
        path: PathBuf,
        overwrite: bool,
    },
    /// Write a technician's count into a campaign record.
    LabelAttempt {
        record: PathBuf,
        task: u64,
        attempt: u32,
        count: u32,
    },
}

impl From<()> for TrainRequest {
    fn from(_: ()) -> TrainRequest {
        TrainRequest::Dataset
    }
}

impl TrainRequest {
    /// The request for a command of this thread's, or the command back (the rig worker's).
    pub fn of(cmd: Command) -> Result<TrainRequest, Command> {
        match cmd {
            Command::Train => Ok(TrainRequest::Dataset),
            Command::TrainFromCampaign => Ok(TrainRequest::LastCampaign),
            Command::RollbackModel => Ok(TrainRequest::Rollback),
            Command::SaveProfile {
                profile,
                path,
                overwrite,
            } => Ok(TrainRequest::SaveProfile {
                profile,
                path,
                overwrite,
            }),
            Command::LabelAttempt {
                record,
                task,
                attempt,
                count,
            } => Ok(TrainRequest::LabelAttempt {
                record,
                task,
                attempt,
                count,
            }),
            other => Err(other),
        }
    }
}

/// Save `profile` to `path` through `services`: the events that report it (saved, or "exists,
/// ask first", then `JobEnded`).
pub fn save_profile_job(
    services: &dyn Services,
    profile: &Profile,
    path: &Path,
    overwrite: bool,
) -> Vec<AppEvent> {
    let r = guarded("saving", || services.save_profile(profile, path, overwrite));
    let mut out = Vec::new();
    let error = match shown(r) {
        Ok(Saved::Written(p)) => {
            out.push(AppEvent::ProfileSaved(p));
            None
        }
        Ok(Saved::Exists) => {
            out.push(AppEvent::ProfileExists(path.to_path_buf()));
            None
        }
        Err(e) => Some(format!("could not save {}: {e}", path.display())),
    };
    out.push(AppEvent::JobEnded {
        job: Job::Save,
        error,
    });
    out
}

/// Start the file-jobs thread: each training request retrains on the current dataset (after
/// adding the last campaign, if asked) and swaps the model; a save writes the profile.
pub fn spawn_trainer<T: Into<TrainRequest> + Send + 'static>(
    sh: Shared,
    requests: Receiver<T>,
) -> std::io::Result<JoinHandle<()>> {
    std::thread::Builder::new()
        .name("ffpick-train".into())
        .spawn(move || {
            while let Ok(req) = requests.recv() {
                let p = sh.profile.get();
                let res = match req.into() {
                    TrainRequest::SaveProfile {
                        profile,
                        path,
                        overwrite,
                    } => {
                        for ev in save_profile_job(&*sh.services, &profile, &path, overwrite) {
                            let _ = sh.events.send(ev);
                        }
                        continue;
                    }
                    TrainRequest::LabelAttempt {
                        record,
                        task,
                        attempt,
                        count,
                    } => {
                        let r = guarded("labelling", || {
                            sh.services.label_attempt(&record, task, attempt, count)
                        });
                        if r.is_ok() {
                            let _ = sh.events.send(AppEvent::Notice(format!(
                                "task {task} attempt {attempt}: {count} bolt(s), in {}",
                                record.display()
                            )));
                        }
                        let _ = sh.events.send(AppEvent::JobEnded {
                            job: Job::Label,
                            error: shown(r).err(),
                        });
                        continue;
                    }
                    TrainRequest::Rollback => {
                        let r = guarded("rolling back", || sh.services.rollback_model(&p));
                        let r = r.map(|(msg, model)| {
                            let hash = model.model_hash();
                            let note = sh.services.model_note(&p, &hash);
                            sh.model.set(model);
                            let _ = sh.events.send(AppEvent::ModelLoaded { hash, note });
                            let _ = sh.events.send(AppEvent::Notice(msg));
                        });
                        let _ = sh.events.send(AppEvent::JobEnded {
                            job: Job::Train,
                            error: shown(r).err(),
                        });
                        continue;
                    }
                    TrainRequest::Dataset => guarded("training", || sh.services.train(&p)),
                    TrainRequest::LastCampaign => guarded("training", || {
                        let (view, model, msg) = sh.services.train_from_last_campaign(&p)?;
                        let _ = sh.events.send(AppEvent::Notice(msg));
                        Ok((view, model))
                    }),
                };
                let error = match shown(res) {
                    Ok((view, model)) => {
                        sh.model.set(model);
                        let _ = sh.events.send(AppEvent::Trained(view));
                        None
                    }
                    Err(e) => Some(e),
                };
                let _ = sh.events.send(AppEvent::JobEnded {
                    job: Job::Train,
                    error,
                });
            }
        })
}
