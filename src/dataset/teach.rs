//! Samples from real picks: a capture mode that runs the profile's blind pick and keeps its
//! move-and-stop ([`capture_from_picks`]), and adding an estimation campaign's kept traces to a
//! dataset ([`add_from_campaign`]). Both append one sample at a time through [`Dataset::append`],
//! so an interruption costs at most the sample in flight.

use super::{CaptureError, Dataset, DatasetError, Labels, Origin, SampleMeta};
use crate::counting::{CountError, CountEstimate, CountEstimator};
use crate::pipeline::{AttemptOutcome, Event, PipelineError, run_task};
use crate::profile::Profile;
use crate::records::{self, traces};
use crate::rig::Rig;
use crate::rng::Rng;
use crate::trace::Trace;
use std::collections::HashSet;
use std::path::Path;
use std::sync::Mutex;
use std::sync::atomic::{AtomicBool, Ordering};

/// Asks the technician how many bolts are in the gripper (0, 1 or 2 = two or more) while the
/// hand holds still after the move-and-stop; `None` discards the sample.
pub type PickLabeller<'a> = dyn FnMut() -> Option<u32> + Send + 'a;

/// What [`capture_from_picks`] did.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct PickCapture {
    /// Samples appended.
    pub added: u32,
    /// Pick tasks run (each yields one sample per move-and-stop).
    pub tasks: u32,
    /// Move-and-stops the technician declined to label.
    pub unlabelled: u32,
}

/// Stream of the pick-capture task seeds under the profile's campaign seed, so they differ from
/// the campaign's own task seeds.
const PICK_SEEDS: u64 = 0x5049_4353; // "PICS"

/// Stands in for the count model during a pick capture: asks the technician (real rigs) while the
/// bolts are still held, then answers "0" so the pipeline drops them back into the bin.
struct Probe<'a, 'b> {
    labeller: Option<Mutex<&'a mut PickLabeller<'b>>>,
    answer: Mutex<Option<u32>>,
}

impl CountEstimator for Probe<'_, '_> {
    fn estimate(&self, _trace: &Trace) -> Result<CountEstimate, CountError> {
        if let Some(l) = &self.labeller {
            let mut ask = l
                .lock()
                .map_err(|_| CountError::Estimator("labeller poisoned".into()))?;
            let n = (ask)().map(|n| n.min(2));
            *self
                .answer
                .lock()
                .map_err(|_| CountError::Estimator("answer poisoned".into()))? = n;
        }
        Ok(CountEstimate {
            count: 0,
            votes: [2, 0, 0],
        })
    }
    fn model_hash(&self) -> String {
        "pick-capture".into()
    }
}

/// Blind picks with `profile`'s pipeline (estimation on) until `samples` move-and-stops have been
/// labelled and appended to `ds`, or `stop` is set. Each move-and-stop is labelled from the rig's
/// ground truth (bolts held at the end of the move, 2 standing for two or more) or, on a rig
/// without it, by `labeller`; every grasp is dropped back into the bin. Task seeds come from the
/// profile's campaign seed, skipping seeds the dataset's picked samples already used, so a rerun
/// continues instead of repeating. `on_sample` sees each appended sample.
pub fn capture_from_picks(
    rig: &mut dyn Rig,
    profile: &Profile,
    ds: &mut Dataset,
    samples: u32,
    labeller: Option<&mut PickLabeller<'_>>,
    stop: &AtomicBool,
    on_sample: &mut (dyn FnMut(&SampleMeta) + Send),
) -> Result<PickCapture, CaptureError> {
    let has_truth = rig.ground_truth().is_some();
    if !has_truth && labeller.is_none() {
        return Err(CaptureError::NeedsCount);
    }
    let profile = profile
        .edited(|raw| raw.campaign.estimation = true)
        .map_err(|e| CaptureError::Pipeline(e.to_string()))?;
    let probe = Probe {
        labeller: if has_truth {
            None
        } else {
            labeller.map(Mutex::new)
        },
        answer: Mutex::new(None),
    };
    let used: HashSet<u64> = ds
        .entries()
        .iter()
        .filter(|m| m.labels.origin == Some(Origin::Picked))
        .filter_map(|m| m.labels.seed)
        .collect();
    let rig_name = rig.describe();
    let mut report = PickCapture::default();
    let mut k = 0u64;
    while report.added < samples && !stop.load(Ordering::SeqCst) {
        let seed = Rng::derive(profile.campaign().seed ^ PICK_SEEDS, k);
        k += 1;
        if used.contains(&seed) {
            continue;
        }
        report.tasks += 1;
        let halt = AtomicBool::new(false);
        let mut pending: Option<(Trace, Option<u32>)> = None;
        let mut failure: Option<DatasetError> = None;
        let mut on_event = |e: &Event| {
            if stop.load(Ordering::SeqCst) {
                halt.store(true, Ordering::SeqCst);
            }
            match e {
                Event::MoveStopTrace {
                    trace, true_held, ..
                } => pending = Some((trace.clone(), *true_held)),
                Event::AttemptEnded { outcome, .. } => {
                    let Some((trace, held)) = pending.take() else {
                        return;
                    };
                    let answer = probe.answer.lock().ok().and_then(|mut a| a.take());
                    let Some(count) = held.map(|h| h.min(2)).or(answer) else {
                        report.unlabelled += 1;
                        return;
                    };
                    let labels = picked_labels(&profile, &rig_name, count, seed, held, *outcome);
                    match ds.append(&trace, &labels) {
                        Ok(meta) => {
                            report.added += 1;
                            on_sample(&meta);
                            if report.added >= samples {
                                halt.store(true, Ordering::SeqCst);
                            }
                        }
                        Err(err) => {
                            failure.get_or_insert(err);
                            halt.store(true, Ordering::SeqCst);
                        }
                    }
                }
                _ => {}
            }
        };
        let r = run_task(rig, &profile, Some(&probe), seed, &halt, &mut on_event);
        if let Some(e) = failure {
            return Err(CaptureError::Dataset(e));
        }
        match r {
            Ok(_) | Err(PipelineError::Stopped) => {}
            Err(e) => return Err(CaptureError::Pipeline(e.to_string())),
        }
    }
    Ok(report)
}

fn picked_labels(
    profile: &Profile,
    rig: &str,
    count: u32,
    seed: u64,
    held: Option<u32>,
    outcome: AttemptOutcome,
) -> Labels {
    let mut l = Labels::new(profile, count, None, rig).with_origin(Origin::Picked);
    l.seed = Some(seed);
    l.held = held;
    l.outcome = Some(outcome);
    l.timestamp = crate::clock::label_timestamp();
    l
}

/// What [`add_from_campaign`] did.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct AddReport {
    pub added: u32,
    /// Attempts already in the dataset (an earlier add of the same record).
    pub already: u32,
    /// Attempts with a move-and-stop but no label (real rig, not labelled by a technician).
    pub unlabelled: u32,
    /// Attempts with a move-and-stop but no kept trace (records from before traces were kept).
    pub missing: u32,
    /// Labelled attempts left out because their count was not asked for.
    pub other_count: u32,
}

/// Identifies a campaign record: the hash of its `manifest.json` (program version, seed, model,
/// profile and start time), so the key survives moving or renaming the folder.
pub fn campaign_key(record: &Path) -> Result<String, DatasetError> {
    let path = record.join(records::MANIFEST_FILE);
    let bytes = std::fs::read(&path).map_err(|e| DatasetError::Io {
        path: path.display().to_string(),
        reason: e.to_string(),
    })?;
    Ok(crate::hashing::fnv1a_hex(&bytes))
}

/// Append every labelled move-and-stop of the campaign record at `record` to `ds`, as picked
/// samples: labelled by the simulation's ground truth or, on a real rig, by the technician's
/// `traces/labels.jsonl`. Attempts already added (same record key, task and attempt) are skipped.
pub fn add_from_campaign(ds: &mut Dataset, record: &Path) -> Result<AddReport, DatasetError> {
    add_counts_from_campaign(ds, record, &[0, 1, 2])
}

/// [`add_from_campaign`] for the move-and-stops labelled with one of `counts` only (2 = two or
/// more). Picks seldom hold two bolts, so a long campaign is mined for its doubles without
/// filling the dataset with the singles that make up nearly all of its traces.
pub fn add_counts_from_campaign(
    ds: &mut Dataset,
    record: &Path,
    counts: &[u32],
) -> Result<AddReport, DatasetError> {
    let invalid = |e: records::RecordError| DatasetError::Invalid(e.to_string());
    let rec = records::open(record).map_err(invalid)?;
    let key = campaign_key(record)?;
    let technician = traces::read_labels(record).map_err(invalid)?;
    let object = &rec.profile.object().name;
    if let Some(m) = ds.entries().iter().find(|m| &m.labels.object != object) {
        return Err(DatasetError::Invalid(format!(
            "dataset {} holds {} samples ({}), the campaign {} picks {object}",
            ds.name(),
            m.labels.object,
            m.file,
            record.display()
        )));
    }
    let have: HashSet<String> = ds.sources().into_iter().map(str::to_string).collect();
    let mut report = AddReport::default();
    for task in &rec.tasks {
        for (i, a) in task.outcome.attempts.iter().enumerate() {
            if a.estimate.is_none() {
                continue;
            }
            let attempt = i as u32 + 1;
            let repeats: &[bool] = if a.remeasure.is_some() {
                &[false, true]
            } else {
                &[false]
            };
            for &repeat in repeats {
                let r = if repeat { ":r" } else { "" };
                let source = format!("campaign:{key}:task:{}:attempt:{attempt}{r}", task.index);
                if have.contains(&source) {
                    report.already += 1;
                    continue;
                }
                let Some(kept) =
                    traces::read_trace(record, task.index, attempt, repeat).map_err(invalid)?
                else {
                    report.missing += 1;
                    continue;
                };
                // Ground truth only where the task record has it (simulated rigs); each trace's
                // file states the count at the end of its own move.
                let truth = a.true_held.map(|h| kept.true_held.unwrap_or(h));
                let Some(count) = truth
                    .map(|h| h.min(2))
                    .or_else(|| technician.get(&(task.index, attempt)).copied())
                else {
                    report.unlabelled += 1;
                    continue;
                };
                if !counts.contains(&count) {
                    report.other_count += 1;
                    continue;
                }
                let mut l = Labels::new(&rec.profile, count, None, &rec.manifest.rig)
                    .with_origin(Origin::Picked);
                l.seed = Some(task.outcome.seed);
                l.held = truth;
                l.outcome = a.outcome;
                l.timestamp = rec.manifest.created_utc.clone();
                l.source = Some(source);
                ds.append(&kept.trace, &l)?;
                report.added += 1;
            }
        }
    }
    Ok(report)
}
