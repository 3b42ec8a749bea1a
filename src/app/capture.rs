//! One labelled sample, the same from every front-end: staged on a simulated rig, placed by the
//! technician on the COBOTTA, or taken from blind picks. One seed scheme, one retry rule and one
//! `held` record, so the CLI and the TUI write the same bytes for the same dataset index.

use super::{AppError, Workspace, motion};
use crate::dataset::{self, CaptureError, Dataset, Labels, Origin, Plan, SampleMeta};
use crate::profile::{Profile, RigKind};
use crate::records;
use crate::rig::{GraspPose, Rig};
use crate::rng::Rng;
use crate::trace::Trace;
use std::path::{Path, PathBuf};

/// Staged attempts per sample before giving up: a grasp that slips out is retried with the next
/// seed (and, for two bolts, the next arrangement).
pub const STAGE_ATTEMPTS: u64 = 8;

/// How the profile's rig gets bolts between the fingers: a simulated rig stages them, on the
/// COBOTTA the technician places them.
pub fn origin_for(profile: &Profile) -> Origin {
    match profile.rig().kind {
        RigKind::Sim => Origin::Staged,
        RigKind::Cobotta => Origin::Placed,
    }
}

/// The seed of staged attempt `attempt` of the sample at dataset index `index`: fixed by the
/// sample's place in the dataset, so a fresh capture is reproducible.
pub fn stage_seed(profile: &Profile, index: u64, attempt: u64) -> u64 {
    let base = profile.rig().sim.as_ref().map_or(1, |s| s.seed);
    Rng::derive(base, index * STAGE_ATTEMPTS + attempt)
}

/// The (count, pose) of the next sample: as asked, or the plan's next cell (`None` once the
/// plan is complete). A one-bolt sample without a pose takes the emptiest pose.
pub fn next_request(
    plan: &Plan,
    count: Option<u32>,
    pose: Option<GraspPose>,
) -> Option<(u32, Option<GraspPose>)> {
    match count {
        Some(1) => Some((1, pose.or(plan.next_pose_for(1)))),
        Some(c) => Some((c, pose)),
        None => plan.next(),
    }
}

/// "1 bolt in pose 2 (head vertical)", for prompts and messages.
pub fn describe(count: u32, pose: Option<GraspPose>) -> String {
    match (count, pose) {
        (0, _) => "no bolt".into(),
        (1, Some(p)) => format!("1 bolt in pose {} ({})", p.number(), p.describe()),
        (1, None) => "1 bolt".into(),
        (n, _) => format!("{n} bolts"),
    }
}

/// A staged attempt that did not hold (it is retried).
#[derive(Debug, Clone, PartialEq)]
pub struct Retry {
    pub seed: u64,
    pub pose: Option<GraspPose>,
    pub error: CaptureError,
}

/// A sample written to the dataset.
#[derive(Debug, Clone, PartialEq)]
pub struct Captured {
    pub meta: SampleMeta,
    pub trace: Trace,
    /// The pose recorded (staged two-bolt samples record the arrangement they were staged in).
    pub pose: Option<GraspPose>,
}

/// Take one `count`-bolt sample and append it to `ds`. On a simulated rig the grasp is staged
/// (seeded by [`stage_seed`], retried up to [`STAGE_ATTEMPTS`] times when it does not hold;
/// `on_retry` sees each retry); on the COBOTTA the technician has placed the bolts between the
/// open fingers ([`open_for_placing`]). The rig's ground truth, if it has one, is recorded as
/// `held`.
pub fn capture_sample(
    rig: &mut dyn Rig,
    profile: &Profile,
    ds: &mut Dataset,
    count: u32,
    pose: Option<GraspPose>,
    on_retry: &mut dyn FnMut(&Retry),
) -> Result<Captured, AppError> {
    if count > 2 {
        return Err(CaptureError::BadCount(count).into());
    }
    let origin = origin_for(profile);
    let (trace, pose, seed) = match origin {
        Origin::Staged => staged(rig, profile, ds, count, pose, on_retry)?,
        _ => (placed(rig, profile)?, pose, None),
    };
    let mut labels = Labels::new(profile, count, pose, &rig.describe()).with_origin(origin);
    labels.seed = seed;
    labels.held = rig.ground_truth().map(|g| g.held);
    labels.timestamp = crate::clock::label_timestamp();
    let meta = ds.append(&trace, &labels)?;
    Ok(Captured { meta, trace, pose })
}

fn staged(
    rig: &mut dyn Rig,
    profile: &Profile,
    ds: &Dataset,
    count: u32,
    pose: Option<GraspPose>,
    on_retry: &mut dyn FnMut(&Retry),
) -> Result<(Trace, Option<GraspPose>, Option<u64>), AppError> {
    let index = ds.len() as u64;
    // Two-bolt samples cycle their arrangement over the four poses.
    let two_done = ds
        .plan()
        .cells
        .iter()
        .find(|c| c.count == 2)
        .map_or(0, |c| u64::from(c.done));
    for attempt in 0..STAGE_ATTEMPTS {
        let seed = stage_seed(profile, index, attempt);
        rig.begin_task(seed)?;
        let stage_pose = pose
            .or_else(|| (count == 2).then(|| GraspPose::ALL[((two_done + attempt) % 4) as usize]));
        match dataset::capture_one(rig, profile, count, stage_pose) {
            Ok(t) => return Ok((t, stage_pose.filter(|_| count > 0), Some(seed))),
            Err(error @ CaptureError::NotHeld { .. }) => on_retry(&Retry {
                seed,
                pose: stage_pose,
                error,
            }),
            Err(e) => return Err(e.into()),
        }
    }
    Err(AppError::NeverHeld {
        what: describe(count, pose),
        attempts: STAGE_ATTEMPTS,
    })
}

/// The technician's sample, its move-and-stop from [`motion::capture_start`] over the taught
/// pick bin: a hand left elsewhere (over the output bin after a pick) closes on what it was
/// given and goes there first, so the 100 mm move never starts from wherever the hand is.
fn placed(rig: &mut dyn Rig, profile: &Profile) -> Result<Trace, AppError> {
    if rig.pose().step_mm(&motion::capture_start(profile)) > AT_START_MM {
        motion::close(rig, profile)?;
        motion::to_capture_start(rig, profile)?;
    }
    Ok(dataset::technician_sample(rig, profile)?)
}

/// A hand this close to the capture start is there, mm (step metric).
const AT_START_MM: f64 = 1.0;

/// COBOTTA: go to the capture start over the pick bin and open the fingers for the technician
/// to place the next sample's bolts.
pub fn open_for_placing(rig: &mut dyn Rig, profile: &Profile) -> Result<(), AppError> {
    motion::to_capture_start(rig, profile)?;
    let g = profile.grasp();
    rig.open_to(g.open_width_mm, g.close_speed_mm_s)?;
    dataset::wait_jaws(rig, profile)?;
    Ok(())
}

/// Take the newest sample out of `ds` (its file is kept under `discarded/`, see
/// [`undo_discard`]).
pub fn discard_last(ds: &mut Dataset) -> Result<dataset::Discarded, AppError> {
    ds.discard_last()?
        .ok_or_else(|| AppError::EmptyDataset(ds.name().to_string()))
}

/// Put the most recently discarded sample of `ds` back.
pub fn undo_discard(ds: &mut Dataset) -> Result<SampleMeta, AppError> {
    ds.undo_discard()?
        .ok_or_else(|| AppError::NothingDiscarded(ds.name().to_string()))
}

/// What a discard says: which sample, where it went, how to undo it.
pub fn discard_message(ds: &Dataset, d: &dataset::Discarded) -> String {
    format!(
        "discarded {} ({} bolt(s)) from dataset {}: moved to {}; `ffpick dataset undo-discard \
         --dataset {}` puts it back",
        d.meta.file,
        d.meta.labels.count,
        ds.name(),
        d.moved_to.display(),
        ds.name()
    )
}

/// Picked samples from blind picks; without ground truth each sample needs the labeller (the
/// technician's count), or the capture is refused ([`CaptureError::NeedsCount`]).
pub use crate::dataset::capture_from_picks as capture_picks;

/// Add the labelled move-and-stops of a campaign record to a dataset, each once.
pub use crate::dataset::add_from_campaign as add_campaign;

/// [`add_campaign`] for the move-and-stops with one of the given counts only.
pub use crate::dataset::add_counts_from_campaign as add_campaign_counts;

/// The newest estimation campaign of the profile's object in the workspace.
pub fn latest_campaign(ws: &Workspace, profile: &Profile) -> Result<PathBuf, AppError> {
    let root = ws.campaigns();
    let object = &profile.object().name;
    records::latest_estimation(&root, object)?.ok_or_else(|| AppError::NoCampaign {
        object: object.clone(),
        root: root.display().to_string(),
    })
}

/// A move-and-stop of a campaign record that a technician can label.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Measured {
    pub task: u64,
    /// 1-based, as in the record's trace file names.
    pub attempt: u32,
    /// The count the pipeline estimated.
    pub estimated: u32,
}

/// The move-and-stops of the record at `record` that have a kept trace and neither ground truth
/// nor a technician's label yet (a real-rig campaign's attempts still to label).
pub fn unlabelled_attempts(record: &Path) -> Result<Vec<Measured>, AppError> {
    let rec = records::open(record)?;
    let labels = records::traces::read_labels(record)?;
    let mut out = Vec::new();
    for t in &rec.tasks {
        for (i, a) in t.outcome.attempts.iter().enumerate() {
            let attempt = i as u32 + 1;
            let Some(e) = a.estimate else { continue };
            if a.true_held.is_some() || labels.contains_key(&(t.index, attempt)) {
                continue;
            }
            if records::traces::read_trace(record, t.index, attempt, false)?.is_some() {
                out.push(Measured {
                    task: t.index,
                    attempt,
                    estimated: e.count,
                });
            }
        }
    }
    Ok(out)
}

/// Record the technician's count (0, 1 or 2 = two or more) for attempt `attempt` of task `task`
/// of the record at `record`, in its `traces/labels.jsonl`; `dataset add --from-campaign` adds
/// the attempt's trace with it. The attempt must exist and have run a move-and-stop.
pub fn label_attempt(record: &Path, task: u64, attempt: u32, count: u32) -> Result<(), AppError> {
    if count > 2 {
        return Err(CaptureError::BadCount(count).into());
    }
    let rec = records::open(record)?;
    let measured = rec
        .tasks
        .iter()
        .find(|t| t.index == task)
        .and_then(|t| t.outcome.attempts.get((attempt as usize).checked_sub(1)?))
        .is_some_and(|a| a.estimate.is_some());
    if !measured {
        return Err(AppError::NoSuchAttempt {
            record: record.display().to_string(),
            task,
            attempt,
        });
    }
    records::traces::append_label(
        record,
        records::traces::TechnicianLabel {
            task,
            attempt,
            count,
        },
    )?;
    Ok(())
}
