//! N-trial campaigns (paper §IV-D, Table II): independent tasks with seeds derived from
//! (campaign seed, task index), run on `jobs` rayon workers, each with its own rig, and handed to
//! a sink strictly in task-index order — so the record is the same for any number of workers and
//! an interrupted campaign resumes by skipping the tasks already written.

pub mod compare;
pub mod plot;
pub mod shard;
mod stats;

pub use stats::{Confusion, Intervals, Outcomes, Placed, Summary, Tally, intervals, summarize};

use crate::bin_check::{BinAnswer, BinCheck};
use crate::counting::CountEstimator;
use crate::pipeline::{Event, PipelineError, TaskOutcome, run_task};
use crate::profile::Profile;
use crate::rig::Rig;
use crate::rng::Rng;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::mpsc;

/// Start/pause/stop of a running campaign, shared with the TUI or the Ctrl-C handler.
/// Pause takes effect between tasks; stop within a sample (the task in flight is dropped).
/// On a real rig it also holds who is asked what landed in the output bin after each task.
#[derive(Default)]
pub struct CampaignControl {
    stop: AtomicBool,
    pause: AtomicBool,
    verifier: std::sync::Mutex<Option<Box<Verifier>>>,
}

/// Asked after each finished task (index from 0, its outcome) with the rig at rest, before the
/// next task starts: the technician's answer ([`crate::bin_check`]).
pub type Verifier = dyn Fn(u64, &TaskOutcome) -> BinAnswer + Send + Sync;

impl std::fmt::Debug for CampaignControl {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("CampaignControl")
            .field("stop", &self.stop)
            .field("pause", &self.pause)
            .finish_non_exhaustive()
    }
}

impl CampaignControl {
    pub fn new() -> Arc<CampaignControl> {
        Arc::new(CampaignControl::default())
    }
    pub fn stop(&self) {
        self.stop.store(true, Ordering::SeqCst);
    }
    pub fn is_stopped(&self) -> bool {
        self.stop.load(Ordering::SeqCst)
    }
    pub fn set_paused(&self, paused: bool) {
        self.pause.store(paused, Ordering::SeqCst);
    }
    pub fn is_paused(&self) -> bool {
        self.pause.load(Ordering::SeqCst)
    }
    /// The flag the pipeline polls every sample.
    pub fn stop_flag(&self) -> &AtomicBool {
        &self.stop
    }
    /// Ask `verifier` after every task from now on (real rigs).
    pub fn set_verifier(&self, verifier: Box<Verifier>) {
        *crate::sync::lock(&self.verifier) = Some(verifier);
    }
    /// The bin check of a finished task: `None` without a verifier, or when the answer was
    /// skipped; a stop answer also stops the campaign after this task.
    fn verify(&self, index: u64, outcome: &TaskOutcome) -> Option<BinCheck> {
        let v = crate::sync::lock(&self.verifier);
        let answer = v.as_ref()?(index, outcome);
        if answer == BinAnswer::Stop {
            self.stop();
        }
        answer.check(outcome.pipeline_placed())
    }
}

/// One line of a campaign record.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TaskRecord {
    pub index: u64,
    #[serde(flatten)]
    pub outcome: TaskOutcome,
}

/// The seed of task `index` of a campaign seeded `seed`.
pub fn task_seed(seed: u64, index: u64) -> u64 {
    Rng::derive(seed, index)
}

/// Makes one rig per worker.
pub type RigFactory<'a> = dyn Fn() -> Result<Box<dyn Rig>, RigFactoryError> + Sync + 'a;

/// Why a factory could not make a rig: the opener's own error (`rigs::factory` gives a
/// `rigs::OpenRigError`). Boxed so that the campaign runner, in the core, does not depend on the
/// rigs, simulation and hardware modules that open rigs.
pub type RigFactoryError = Box<dyn std::error::Error + Send + Sync>;

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Options {
    /// Parallel workers (each with its own rig).
    pub jobs: usize,
    /// First task index to run (tasks before it are already recorded).
    pub first: u64,
    /// One past the last task index to run (default: the profile's campaign.trials).
    pub end: Option<u64>,
}

impl Default for Options {
    fn default() -> Options {
        Options {
            jobs: 1,
            first: 0,
            end: None,
        }
    }
}

#[derive(Debug, thiserror::Error)]
pub enum CampaignError {
    #[error("task {index}: {error}")]
    Task { index: u64, error: PipelineError },
    #[error("cannot make a rig: {0}")]
    Rig(#[source] RigFactoryError),
    #[error("worker pool: {0}")]
    Pool(#[from] rayon::ThreadPoolBuildError),
    #[error("record: {0}")]
    Sink(#[source] SinkError),
}

/// Why a sink could not take a task (the sink's own error, e.g. a `records::RecordError`).
pub type SinkError = Box<dyn std::error::Error + Send + Sync>;

/// Receives finished tasks in index order.
pub trait TaskSink {
    fn task(&mut self, rec: &TaskRecord) -> Result<(), SinkError>;
}

impl TaskSink for Vec<TaskRecord> {
    fn task(&mut self, rec: &TaskRecord) -> Result<(), SinkError> {
        self.push(rec.clone());
        Ok(())
    }
}

/// A sink made of a closure.
pub struct FnSink<F>(pub F);

impl<F: FnMut(&TaskRecord) -> Result<(), SinkError>> TaskSink for FnSink<F> {
    fn task(&mut self, rec: &TaskRecord) -> Result<(), SinkError> {
        (self.0)(rec)
    }
}

/// How a run ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct RunEnd {
    /// One past the last task index handed to the sink.
    pub next: u64,
    /// True if stopped before the end.
    pub stopped: bool,
}

/// Run tasks `opts.first .. end` of the campaign described by `profile` (trials, seed and the
/// estimation switch come from its `[campaign]` section). `on_event` is called from the worker
/// threads with the task index.
pub fn run(
    profile: &Profile,
    estimator: Option<&dyn CountEstimator>,
    rig_factory: &RigFactory<'_>,
    opts: Options,
    control: &CampaignControl,
    sink: &mut dyn TaskSink,
    on_event: &(dyn Fn(u64, &Event) + Sync),
) -> Result<RunEnd, CampaignError> {
    let end = opts
        .end
        .unwrap_or(profile.campaign().trials as u64)
        .min(profile.campaign().trials as u64);
    if opts.first >= end {
        return Ok(RunEnd {
            next: opts.first.max(end),
            stopped: false,
        });
    }
    let jobs = opts.jobs.clamp(1, (end - opts.first) as usize);
    let seed = profile.campaign().seed;
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(jobs)
        .thread_name(|i| format!("campaign-{i}"))
        .build()?;
    let next_index = AtomicU64::new(opts.first);
    let (tx, rx) = mpsc::channel::<(u64, Result<TaskOutcome, CampaignError>)>();
    let mut failure: Option<CampaignError> = None;
    let mut want = opts.first;

    pool.in_place_scope(|s| {
        for _ in 0..jobs {
            let tx = tx.clone();
            let next_index = &next_index;
            s.spawn(move |_| {
                let mut rig = match rig_factory() {
                    Ok(r) => r,
                    Err(e) => {
                        let _ = tx.send((u64::MAX, Err(CampaignError::Rig(e))));
                        return;
                    }
                };
                loop {
                    while control.is_paused() && !control.is_stopped() {
                        // Pausing is an operator action on wall-clock time, not rig time.
                        std::thread::sleep(std::time::Duration::from_millis(20));
                    }
                    if control.is_stopped() {
                        break;
                    }
                    let index = next_index.fetch_add(1, Ordering::SeqCst);
                    if index >= end {
                        break;
                    }
                    let r = run_task(
                        rig.as_mut(),
                        profile,
                        estimator,
                        task_seed(seed, index),
                        control.stop_flag(),
                        &mut |e| on_event(index, e),
                    );
                    let r = r.map(|mut outcome| {
                        if !control.is_stopped() {
                            outcome.bin_check = control.verify(index, &outcome);
                        }
                        outcome
                    });
                    let r = r.map_err(|error| CampaignError::Task { index, error });
                    if tx.send((index, r)).is_err() {
                        break;
                    }
                }
                let _ = rig.halt();
            });
        }
        drop(tx);
        let mut pending = BTreeMap::new();
        for (index, r) in rx {
            match r {
                Ok(outcome) => {
                    pending.insert(index, outcome);
                }
                Err(CampaignError::Task {
                    error: PipelineError::Stopped,
                    ..
                }) => {}
                Err(e) => {
                    failure.get_or_insert(e);
                    control.stop();
                }
            }
            while failure.is_none() {
                let Some(outcome) = pending.remove(&want) else {
                    break;
                };
                let rec = TaskRecord {
                    index: want,
                    outcome,
                };
                if let Err(e) = sink.task(&rec) {
                    failure = Some(CampaignError::Sink(e));
                    control.stop();
                    break;
                }
                want += 1;
            }
        }
    });
    match failure {
        Some(e) => Err(e),
        None => Ok(RunEnd {
            next: want,
            stopped: want < end,
        }),
    }
}
