//! Campaign records under `recordings/campaigns/NAME/`:
//!
//! - `profile.toml` — the exact resolved profile (its `[campaign]` holds trials, seed, condition);
//! - `manifest.json` — program version, seed, model hash, profile hash, rig, start time;
//! - `tasks.jsonl` — one [`TaskRecord`] per finished task, in index order, appended and flushed;
//! - `summary.json` — the statistics, rewritten when a run ends (also when stopped);
//! - `traces/` — every move-and-stop trace of an estimation campaign, one CSV per attempt
//!   ([`traces`]), so a campaign can be added to a dataset.
//!
//! A crash can only leave a torn last line, which [`open`] drops, so resuming loses at most the
//! task that was being written. Task lines hold no wall-clock time: same seed ⇒ same bytes.

mod merge;
mod replay;
pub mod traces;

pub use merge::merge;

pub use replay::{Mismatch, ReplayVerdict, compare_line, replay};

use crate::campaign::shard::Shard;
use crate::campaign::{Summary, TaskRecord, TaskSink, summarize};
use crate::clock::{unix_now, utc_timestamp};
use crate::profile::{Profile, ProfileError};
use serde::{Deserialize, Serialize};
use std::fs::{File, OpenOptions};
use std::io::Write;
use std::path::{Path, PathBuf};

/// Where campaign records live, relative to the project root.
pub const CAMPAIGNS_DIR: &str = "recordings/campaigns";
pub const PROFILE_FILE: &str = "profile.toml";
pub const MANIFEST_FILE: &str = "manifest.json";
pub const TASKS_FILE: &str = "tasks.jsonl";
pub const SUMMARY_FILE: &str = "summary.json";

#[derive(Debug, thiserror::Error)]
pub enum RecordError {
    #[error("{path}: {reason}")]
    Io { path: String, reason: String },
    #[error("{path}:{line}: {reason}")]
    BadLine {
        path: String,
        line: usize,
        reason: String,
    },
    #[error(transparent)]
    Profile(#[from] ProfileError),
    #[error("{0}")]
    Invalid(String),
    #[error(transparent)]
    Campaign(#[from] crate::campaign::CampaignError),
}

fn io(path: &Path, e: impl std::fmt::Display) -> RecordError {
    RecordError::Io {
        path: path.display().to_string(),
        reason: e.to_string(),
    }
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Manifest {
    pub program: String,
    pub version: String,
    pub seed: u64,
    pub trials: u32,
    pub estimation: bool,
    /// Content hash of the count model (`None` for 5-DoF-only campaigns).
    pub model_hash: Option<String>,
    pub profile_hash: String,
    /// Where the profile was loaded from when the campaign was created.
    pub profile_source: String,
    pub rig: String,
    /// Wall-clock start, seconds since the Unix epoch, and the same in UTC.
    pub created_unix_s: u64,
    pub created_utc: String,
    /// The share of the campaign's tasks this record runs (`ffpick campaign --shard K/N`);
    /// absent for a whole campaign.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub shard: Option<Shard>,
}

impl Manifest {
    pub fn new(profile: &Profile, model_hash: Option<String>, rig: String) -> Manifest {
        let now = unix_now();
        let c = profile.campaign();
        Manifest {
            program: "ffpick".into(),
            version: env!("CARGO_PKG_VERSION").into(),
            seed: c.seed,
            trials: c.trials,
            estimation: c.estimation,
            model_hash,
            profile_hash: profile.hash(),
            profile_source: profile.source.display().to_string(),
            rig,
            created_unix_s: now,
            created_utc: utc_timestamp(now),
            shard: None,
        }
    }
}

/// The summary file: statistics plus whether the campaign ran to its end.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SummaryFile {
    pub complete: bool,
    pub finished_unix_s: u64,
    pub summary: Summary,
}

/// A record read back from disk.
#[derive(Debug, Clone)]
pub struct Record {
    pub dir: PathBuf,
    pub manifest: Manifest,
    pub profile: Profile,
    pub tasks: Vec<TaskRecord>,
    /// The task lines exactly as stored (for replay's byte-level comparison).
    pub lines: Vec<String>,
}

impl Record {
    pub fn summary(&self) -> Summary {
        summarize(self.tasks.iter().map(|t| &t.outcome))
    }

    /// [`Record::summary`] with the technician's labels of the move-and-stops
    /// (`traces/labels.jsonl`) standing in for the ground truth a real rig lacks, so they give
    /// the in-pipeline estimation accuracy. A record without labels sums up as `summary`.
    pub fn labelled_summary(&self) -> Result<Summary, RecordError> {
        let labels = traces::read_labels(&self.dir)?;
        if labels.is_empty() {
            return Ok(self.summary());
        }
        let mut outcomes: Vec<crate::pipeline::TaskOutcome> =
            self.tasks.iter().map(|t| t.outcome.clone()).collect();
        for (t, o) in self.tasks.iter().zip(&mut outcomes) {
            for (i, a) in o.attempts.iter_mut().enumerate() {
                if a.true_held.is_none() {
                    a.true_held = labels.get(&(t.index, i as u32 + 1)).copied();
                }
            }
        }
        Ok(summarize(&outcomes))
    }
    pub fn is_complete(&self) -> bool {
        self.tasks.len() as u64 >= self.manifest.task_count()
    }
}

impl Manifest {
    /// The first task index the record holds (0 but for a shard).
    pub fn first_task(&self) -> u64 {
        self.shard.map_or(0, |s| s.first)
    }
    /// One past the last task index the record is to hold.
    pub fn end_task(&self) -> u64 {
        self.shard.map_or(self.trials as u64, |s| s.end)
    }
    /// Tasks the record is to hold.
    pub fn task_count(&self) -> u64 {
        self.end_task() - self.first_task()
    }
}

/// Create a new record folder (refusing one that already holds tasks).
pub fn create(dir: &Path, profile: &Profile, manifest: &Manifest) -> Result<Writer, RecordError> {
    if dir.join(TASKS_FILE).exists() {
        return Err(RecordError::Invalid(format!(
            "{} already holds a campaign; use --resume to carry it on",
            dir.display()
        )));
    }
    std::fs::create_dir_all(dir).map_err(|e| io(dir, e))?;
    write_atomic(&dir.join(PROFILE_FILE), profile.to_toml().as_bytes())?;
    let m = serde_json::to_string_pretty(manifest).map_err(|e| io(dir, e))?;
    write_atomic(&dir.join(MANIFEST_FILE), format!("{m}\n").as_bytes())?;
    Writer::append(dir)
}

/// Read a record; a torn last task line is dropped, an unterminated but whole one is kept.
pub fn open(dir: &Path) -> Result<Record, RecordError> {
    let mpath = dir.join(MANIFEST_FILE);
    let text = std::fs::read_to_string(&mpath).map_err(|e| io(&mpath, e))?;
    let manifest: Manifest = serde_json::from_str(&text).map_err(|e| io(&mpath, e))?;
    let profile = Profile::load(dir.join(PROFILE_FILE))?;
    let tpath = dir.join(TASKS_FILE);
    let bytes = match std::fs::read(&tpath) {
        Ok(t) => t,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Vec::new(),
        Err(e) => return Err(io(&tpath, e)),
    };
    let (tasks, lines) = parse_tasks(&tpath, &bytes, manifest.first_task())?;
    if tasks.len() as u64 > manifest.task_count() {
        return Err(RecordError::Invalid(format!(
            "{}: {} task lines, but the campaign has {} trials{}; the record is not this \
             campaign's (or was edited)",
            tpath.display(),
            tasks.len(),
            manifest.trials,
            manifest.shard.map_or(String::new(), |s| format!(
                " and this shard {} of them",
                s.len()
            ))
        )));
    }
    Ok(Record {
        dir: dir.to_path_buf(),
        manifest,
        profile,
        tasks,
        lines,
    })
}

fn parse_tasks(
    path: &Path,
    bytes: &[u8],
    first: u64,
) -> Result<(Vec<TaskRecord>, Vec<String>), RecordError> {
    let mut tasks = Vec::new();
    let mut lines = Vec::new();
    let split = split_tasks(bytes, first);
    for (i, raw) in split.lines.iter().enumerate() {
        let bad = |reason: String| RecordError::BadLine {
            path: path.display().to_string(),
            line: i + 1,
            reason,
        };
        let line = std::str::from_utf8(raw).map_err(|e| bad(e.to_string()))?;
        let rec: TaskRecord = serde_json::from_str(line).map_err(|e| bad(e.to_string()))?;
        let expected = first + i as u64;
        if rec.index != expected {
            return Err(bad(format!(
                "task index {} where {expected} was expected",
                rec.index
            )));
        }
        tasks.push(rec);
        lines.push(line.to_string());
    }
    Ok((tasks, lines))
}

/// The task lines of a `tasks.jsonl`, split where a crash may have cut it.
struct Split<'a> {
    /// Every newline-terminated line, plus an unterminated last line that is a whole task.
    lines: Vec<&'a [u8]>,
    /// Bytes to keep: through the last newline, or through the whole unterminated task.
    keep: usize,
    /// The kept last line has no newline yet.
    needs_newline: bool,
}

/// A crash mid-write leaves at most one torn line (possibly cut inside a multi-byte character);
/// a crash between the JSON and its newline leaves a whole task without one, which is kept.
fn split_tasks(bytes: &[u8], first: u64) -> Split<'_> {
    let complete = bytes.iter().rposition(|b| *b == b'\n').map_or(0, |i| i + 1);
    let mut lines: Vec<&[u8]> = bytes[..complete]
        .split(|b| *b == b'\n')
        .filter(|l| !l.is_empty())
        .collect();
    let tail = &bytes[complete..];
    let whole = !tail.is_empty()
        && std::str::from_utf8(tail)
            .ok()
            .and_then(|t| serde_json::from_str::<TaskRecord>(t).ok())
            .is_some_and(|r| r.index == first + lines.len() as u64);
    if whole {
        lines.push(tail);
    }
    Split {
        lines,
        keep: if whole { bytes.len() } else { complete },
        needs_newline: whole,
    }
}

/// The first task index of the record in `dir` by its manifest (0 if it has none yet).
fn first_task(dir: &Path) -> u64 {
    traces::read_bounded(&dir.join(MANIFEST_FILE), 1 << 16)
        .ok()
        .and_then(|t| serde_json::from_str::<Manifest>(&t).ok())
        .map_or(0, |m| m.first_task())
}

/// Appends task lines, flushing each.
pub struct Writer {
    path: PathBuf,
    file: File,
}

impl Writer {
    /// Open `tasks.jsonl` for appending, first cutting off a torn last line if there is one.
    pub fn append(dir: &Path) -> Result<Writer, RecordError> {
        let path = dir.join(TASKS_FILE);
        let mut finish_line = false;
        if let Ok(bytes) = std::fs::read(&path) {
            let split = split_tasks(&bytes, first_task(dir));
            if split.keep < bytes.len() {
                tracing::warn!("{}: dropping a torn last line", path.display());
                let f = OpenOptions::new()
                    .write(true)
                    .open(&path)
                    .map_err(|e| io(&path, e))?;
                f.set_len(split.keep as u64).map_err(|e| io(&path, e))?;
            }
            finish_line = split.needs_newline;
        }
        let mut file = OpenOptions::new()
            .create(true)
            .append(true)
            .open(&path)
            .map_err(|e| io(&path, e))?;
        if finish_line {
            file.write_all(b"\n")
                .and_then(|_| file.sync_data())
                .map_err(|e| io(&path, e))?;
        }
        Ok(Writer { path, file })
    }

    pub fn write(&mut self, rec: &TaskRecord) -> Result<(), RecordError> {
        let line = serde_json::to_string(rec).map_err(|e| io(&self.path, e))?;
        self.file
            .write_all(format!("{line}\n").as_bytes())
            .and_then(|_| self.file.flush())
            .and_then(|_| self.file.sync_data())
            .map_err(|e| io(&self.path, e))
    }
}

impl TaskSink for Writer {
    fn task(&mut self, rec: &TaskRecord) -> Result<(), crate::campaign::SinkError> {
        Ok(self.write(rec)?)
    }
}

/// Write `summary.json` for the tasks now in the record.
pub fn write_summary(dir: &Path, summary: &Summary, complete: bool) -> Result<(), RecordError> {
    let file = SummaryFile {
        complete,
        finished_unix_s: unix_now(),
        summary: summary.clone(),
    };
    let text = serde_json::to_string_pretty(&file).map_err(|e| io(dir, e))?;
    write_atomic(&dir.join(SUMMARY_FILE), format!("{text}\n").as_bytes())
}

fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), RecordError> {
    let tmp = path.with_extension("tmp");
    std::fs::write(&tmp, bytes).map_err(|e| io(&tmp, e))?;
    std::fs::rename(&tmp, path).map_err(|e| io(path, e))
}

/// A default folder name: `m6-sim-est-s1-n200-20261212T171500Z`.
pub fn default_name(profile: &Profile) -> String {
    let stem = profile
        .source
        .file_stem()
        .and_then(|s| s.to_str())
        .unwrap_or("campaign")
        .to_string();
    let c = profile.campaign();
    let cond = if c.estimation { "est" } else { "5dof" };
    let when = utc_timestamp(unix_now()).replace(['-', ':'], "");
    format!("{stem}-{cond}-s{}-n{}-{when}", c.seed, c.trials)
}

/// The newest estimation campaign record under `root` (by its manifest's start time) whose
/// profile picks `object`; `None` if there is none. Folders without a readable manifest are not
/// records and are passed over.
pub fn latest_estimation(root: &Path, object: &str) -> Result<Option<PathBuf>, RecordError> {
    let rd = match std::fs::read_dir(root) {
        Ok(rd) => rd,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(None),
        Err(e) => return Err(io(root, e)),
    };
    let mut best: Option<(u64, PathBuf)> = None;
    for entry in rd.flatten() {
        let dir = entry.path();
        let Ok(text) = traces::read_bounded(&dir.join(MANIFEST_FILE), 1 << 16) else {
            continue;
        };
        let Ok(m) = serde_json::from_str::<Manifest>(&text) else {
            continue;
        };
        let same_object =
            Profile::load(dir.join(PROFILE_FILE)).is_ok_and(|p| p.object().name == object);
        if m.estimation && same_object && best.as_ref().is_none_or(|b| m.created_unix_s >= b.0) {
            best = Some((m.created_unix_s, dir));
        }
    }
    Ok(best.map(|b| b.1))
}

/// How [`run_campaign`] begins.
// Made once per campaign and consumed at once: the size of the manifest costs nothing.
#[allow(clippy::large_enum_variant)]
pub enum Start<'a> {
    /// A new record in an empty (or missing) folder.
    New {
        profile: &'a Profile,
        manifest: Manifest,
    },
    /// Carry on the record already in the folder.
    Resume,
}

/// A campaign written to a record folder: create or resume, run the missing tasks (appending each
/// as it finishes, in order), rewrite the summary. Returns the record as it now stands and
/// whether the run was stopped before the end.
#[allow(clippy::too_many_arguments)]
pub fn run_campaign(
    dir: &Path,
    start: Start<'_>,
    estimator: Option<&dyn crate::counting::CountEstimator>,
    rig_factory: &crate::campaign::RigFactory<'_>,
    jobs: usize,
    control: &crate::campaign::CampaignControl,
    on_task: &mut dyn FnMut(&TaskRecord),
    on_event: &(dyn Fn(u64, &crate::pipeline::Event) + Sync),
) -> Result<(Record, bool), RecordError> {
    let mut writer = match start {
        Start::New { profile, manifest } => create(dir, profile, &manifest)?,
        Start::Resume => Writer::append(dir)?,
    };
    let before = open(dir)?;
    let m = &before.manifest;
    if m.estimation && estimator.map(|e| e.model_hash()) != m.model_hash {
        return Err(RecordError::Invalid(format!(
            "{}: recorded with model {}, but the model now is {}",
            dir.display(),
            m.model_hash.as_deref().unwrap_or("(none)"),
            estimator
                .map(|e| e.model_hash())
                .unwrap_or_else(|| "(none)".into())
        )));
    }
    let opts = crate::campaign::Options {
        jobs,
        first: m.first_task() + before.tasks.len() as u64,
        end: Some(m.end_task()),
    };
    // A forced exit after a stop signal (see `hw::signals`) still leaves a summary that matches
    // the tasks on disk.
    let _summary_on_exit = {
        let dir = dir.to_path_buf();
        crate::hw::signals::on_exit(move || {
            if let Ok(r) = open(&dir) {
                let _ = write_summary(&dir, &r.summary(), r.is_complete());
            }
        })
    };
    let mut sink = crate::campaign::FnSink(|rec: &TaskRecord| {
        writer.write(rec)?;
        on_task(rec);
        Ok(())
    });
    // Traces are written as they arrive (before their task line), so every task in
    // `tasks.jsonl` has its traces on disk. A failed write stops the campaign.
    let trace_error = std::sync::Mutex::new(None::<RecordError>);
    let keep_traces = |index: u64, e: &crate::pipeline::Event| {
        if let crate::pipeline::Event::MoveStopTrace {
            attempt,
            trace,
            true_held,
            remeasure,
        } = e
            && let Err(err) =
                traces::write_trace(dir, index, *attempt, *remeasure, trace, *true_held)
        {
            crate::sync::lock(&trace_error).get_or_insert(err);
            control.stop();
        }
        on_event(index, e);
    };
    let result = crate::campaign::run(
        &before.profile,
        estimator,
        rig_factory,
        opts,
        control,
        &mut sink,
        &keep_traces,
    );
    // Whatever happened, the summary matches the tasks on disk.
    let after = open(dir)?;
    write_summary(dir, &after.summary(), after.is_complete())?;
    if let Some(e) = trace_error
        .into_inner()
        .unwrap_or_else(std::sync::PoisonError::into_inner)
    {
        return Err(e);
    }
    let end = result?;
    Ok((after, end.stopped))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn torn_tail_is_not_a_task() {
        for (text, keep) in [
            (&b"a\nb\nc"[..], 4),
            (b"a\n", 2),
            (b"abc", 0),
            (b"a\n\xE2\x82", 2),
        ] {
            let s = split_tasks(text, 0);
            assert_eq!((s.keep, s.needs_newline), (keep, false), "{text:?}");
        }
    }
}
