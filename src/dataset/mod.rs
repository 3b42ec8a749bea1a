//! Datasets of labelled move-and-stop traces under `recordings/datasets/NAME/`.
//!
//! Each sample is one human-readable CSV (`0007-c1-p3.csv`: `#` label lines, then the trace's
//! `t_s,t11,t12,t21,t22,d1,d2` rows) and one JSON line in `manifest.jsonl`. Append-only and
//! crash-tolerant: the sample file is written to a temporary name, synced and renamed, then its
//! manifest line is appended and synced. A sample belongs to the dataset once its manifest line
//! is complete; a capture killed at any point leaves a dataset that loads (a torn last manifest
//! line is skipped and trimmed before the next append; an orphan sample file is ignored).

mod capture;
mod discard;
mod plan;
mod sample_file;
mod teach;

pub use crate::estimate::{LabelledTrace, Origin};
pub use capture::{CaptureError, capture_one, record_move_stop, technician_sample, wait_jaws};
pub use discard::{DISCARDED_DIR, Discarded, JOURNAL as DISCARD_JOURNAL};
pub use plan::{PickedPlan, Plan, PlanCell};
use sample_file::{check_sample_text, file_index, sample_text};
pub use teach::{
    AddReport, PickCapture, PickLabeller, add_counts_from_campaign, add_from_campaign,
    campaign_key, capture_from_picks,
};

use crate::profile::{Profile, RigKind};
use crate::rig::GraspPose;
use crate::trace::Trace;
use serde::{Deserialize, Serialize};
use std::fs::{File, OpenOptions};
use std::io::Write;
use std::path::{Path, PathBuf};

/// Where datasets live, relative to the project root.
pub const DATASETS_DIR: &str = "recordings/datasets";
pub const MANIFEST: &str = "manifest.jsonl";
/// Largest sample file read, bytes (a 10 s window at 2 kHz is about 1.5 MB of CSV).
pub const MAX_SAMPLE_BYTES: u64 = 16 << 20;
/// Largest manifest read, bytes (a million samples' lines).
pub const MAX_MANIFEST_BYTES: u64 = 256 << 20;

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum DatasetError {
    #[error("{path}: {reason}")]
    Io { path: String, reason: String },
    #[error(
        "dataset {name:?} not found in {root} (capture one with `ffpick capture --dataset {name}`)"
    )]
    NotFound { name: String, root: String },
    #[error("dataset name {0:?} must be a plain folder name")]
    BadName(String),
    #[error("count {0} is not a class (0, 1 or 2)")]
    BadCount(u32),
    #[error("{path}: {size} bytes is more than the {max} a {what} may have")]
    TooBig {
        path: String,
        what: &'static str,
        size: u64,
        max: u64,
    },
    /// A listed sample that cannot be used as it is; training refuses the dataset.
    #[error(
        "dataset {dataset}: sample {file}: {reason}; fix or remove the sample (nothing was changed)"
    )]
    Corrupt {
        dataset: String,
        file: String,
        reason: String,
    },
    #[error("{0}")]
    Invalid(String),
}

/// A manifest entry must name a plain file directly inside the dataset folder.
pub fn plain_file_name(name: &str) -> bool {
    !name.is_empty()
        && name.len() <= 255
        && !name.starts_with('.')
        && !name.contains(['/', '\\', '\0'])
        && name != MANIFEST
}

/// Read at most `max` bytes of a regular file (not a device, FIFO or symlink).
fn read_bounded(path: &Path, what: &'static str, max: u64) -> Result<Vec<u8>, DatasetError> {
    use std::io::Read;
    let meta = std::fs::symlink_metadata(path).map_err(io_err(path))?;
    if !meta.file_type().is_file() {
        return Err(DatasetError::Io {
            path: path.display().to_string(),
            reason: format!("the {what} is not a regular file"),
        });
    }
    let f = File::open(path).map_err(io_err(path))?;
    let mut bytes = Vec::new();
    // `take` bounds it even if the file grows while it is read.
    f.take(max + 1)
        .read_to_end(&mut bytes)
        .map_err(io_err(path))?;
    if bytes.len() as u64 > max {
        return Err(DatasetError::TooBig {
            path: path.display().to_string(),
            what,
            size: meta.len().max(bytes.len() as u64),
            max,
        });
    }
    Ok(bytes)
}

/// Labels of one sample (paper §III-E.3 plus provenance).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Labels {
    /// Bolts held: 0, 1 or 2.
    pub count: u32,
    /// Grasp pose number 1–4 (paper Fig. 8), if the sample was taken in a known pose.
    pub pose: Option<u8>,
    pub object: String,
    /// `Rig::describe()` of the rig that recorded it.
    pub rig: String,
    /// Wall-clock capture time, UTC (metadata only; nothing computes with it).
    pub timestamp: String,
    /// `Profile::hash()` of the profile used for the capture.
    pub profile_hash: String,
    /// Task seed given to the rig before the sample (simulated rigs), for regeneration.
    pub seed: Option<u64>,
    /// Bolts the rig reported holding after the move-and-stop (simulated rigs' ground truth).
    #[serde(default)]
    pub held: Option<u32>,
    /// Staged, placed or picked (absent in samples from before it was recorded: staged).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub origin: Option<Origin>,
    /// How the pick attempt ended (picked samples).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub outcome: Option<crate::pipeline::AttemptOutcome>,
    /// Where a sample added from a campaign came from: `campaign:KEY:task:N:attempt:A`
    /// ([`campaign_key`]); adding the same campaign twice skips what is already here.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub source: Option<String>,
    /// The kind of rig that recorded it (the profile's `rig.kind`); absent in samples from
    /// before it was recorded, whose kind [`Labels::rig_kind`] reads off `rig`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rig_kind: Option<RigKind>,
}

impl Labels {
    pub fn new(profile: &Profile, count: u32, pose: Option<GraspPose>, rig: &str) -> Labels {
        Labels {
            count,
            pose: pose.map(GraspPose::number),
            object: profile.object().name.clone(),
            rig: rig.to_string(),
            timestamp: String::new(),
            profile_hash: profile.hash(),
            seed: None,
            held: None,
            origin: None,
            outcome: None,
            source: None,
            rig_kind: Some(profile.rig().kind),
        }
    }

    /// The recording rig's kind: as recorded, else `sim` for a simulated rig's description
    /// (`sim M6 60 bolts seed 1`), else unknown.
    pub fn rig_kind(&self) -> Option<RigKind> {
        self.rig_kind
            .or_else(|| self.rig.starts_with("sim ").then_some(RigKind::Sim))
    }

    pub fn with_origin(mut self, origin: Origin) -> Labels {
        self.origin = Some(origin);
        self
    }

    pub fn origin(&self) -> Origin {
        self.origin.unwrap_or_default()
    }
}

/// One manifest line.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SampleMeta {
    /// Sample file name inside the dataset folder.
    pub file: String,
    #[serde(flatten)]
    pub labels: Labels,
}

impl SampleMeta {
    pub fn count(&self) -> u32 {
        self.labels.count
    }
    pub fn grasp_pose(&self) -> Option<GraspPose> {
        self.labels.pose.and_then(GraspPose::from_number)
    }
}

/// What `load` had to leave out, each with its reason (shown to the technician).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct LoadReport {
    pub skipped: Vec<String>,
}

#[derive(Debug, Clone)]
pub struct Dataset {
    name: String,
    dir: PathBuf,
    entries: Vec<SampleMeta>,
    /// Bytes of `manifest.jsonl` up to the end of its last complete line.
    valid_len: u64,
    /// Bytes after it (a line torn by an interrupted append).
    torn: u64,
    /// Manifest lines that did not parse, for `load`'s report.
    bad_lines: Vec<String>,
    next_index: u32,
}

fn io_err(path: &Path) -> impl Fn(std::io::Error) -> DatasetError + '_ {
    move |e| DatasetError::Io {
        path: path.display().to_string(),
        reason: e.to_string(),
    }
}

impl Dataset {
    /// Open `root/name`, creating an empty dataset if it does not exist.
    pub fn create_or_open(root: impl AsRef<Path>, name: &str) -> Result<Dataset, DatasetError> {
        let dir = Self::dir_for(root.as_ref(), name)?;
        std::fs::create_dir_all(&dir).map_err(io_err(&dir))?;
        let manifest = dir.join(MANIFEST);
        if !manifest.exists() {
            File::create(&manifest).map_err(io_err(&manifest))?;
        }
        Self::read(name, dir)
    }

    /// Open an existing dataset.
    pub fn open(root: impl AsRef<Path>, name: &str) -> Result<Dataset, DatasetError> {
        let root = root.as_ref();
        let dir = Self::dir_for(root, name)?;
        if !dir.join(MANIFEST).is_file() {
            return Err(DatasetError::NotFound {
                name: name.to_string(),
                root: root.display().to_string(),
            });
        }
        Self::read(name, dir)
    }

    fn dir_for(root: &Path, name: &str) -> Result<PathBuf, DatasetError> {
        let plain = !name.is_empty()
            && name != "."
            && name != ".."
            && !name.contains(['/', '\\'])
            && !name.starts_with('.');
        if !plain {
            return Err(DatasetError::BadName(name.to_string()));
        }
        Ok(root.join(name))
    }

    fn read(name: &str, dir: PathBuf) -> Result<Dataset, DatasetError> {
        let manifest = dir.join(MANIFEST);
        let bytes = read_bounded(&manifest, "manifest", MAX_MANIFEST_BYTES)?;
        let valid_len = bytes.iter().rposition(|b| *b == b'\n').map_or(0, |p| p + 1);
        let torn = (bytes.len() - valid_len) as u64;
        if torn > 0 {
            tracing::warn!(
                "{}: last manifest line is incomplete (interrupted capture); ignoring it",
                manifest.display()
            );
        }
        let mut entries = Vec::new();
        let mut bad_lines = Vec::new();
        let text = String::from_utf8_lossy(&bytes[..valid_len]);
        for (i, line) in text.lines().enumerate() {
            if line.trim().is_empty() {
                continue;
            }
            match serde_json::from_str::<SampleMeta>(line) {
                Ok(m) if !plain_file_name(&m.file) => bad_lines.push(format!(
                    "{MANIFEST} line {}: file {:?} is not a plain file name in the dataset folder",
                    i + 1,
                    m.file
                )),
                Ok(m) => entries.push(m),
                Err(e) => bad_lines.push(format!("{MANIFEST} line {}: {e}", i + 1)),
            }
        }
        // Number past everything on disk, so an orphan file is never overwritten.
        let mut next_index = entries
            .iter()
            .filter_map(|m| file_index(&m.file))
            .max()
            .map_or(1, |i| i + 1);
        // … and past the discarded ones, so an undone discard always gets its name back.
        for d in [dir.clone(), dir.join(DISCARDED_DIR)] {
            if let Ok(rd) = std::fs::read_dir(&d) {
                for e in rd.flatten() {
                    if let Some(i) = file_index(&e.file_name().to_string_lossy()) {
                        next_index = next_index.max(i + 1);
                    }
                }
            }
        }
        Ok(Dataset {
            name: name.to_string(),
            dir,
            entries,
            valid_len: valid_len as u64,
            torn,
            bad_lines,
            next_index,
        })
    }

    pub fn name(&self) -> &str {
        &self.name
    }

    pub fn dir(&self) -> &Path {
        &self.dir
    }

    /// Samples listed in the manifest, in capture order.
    pub fn entries(&self) -> &[SampleMeta] {
        &self.entries
    }

    pub fn len(&self) -> usize {
        self.entries.len()
    }

    pub fn is_empty(&self) -> bool {
        self.entries.is_empty()
    }

    /// The paper's plan with this dataset's progress.
    pub fn plan(&self) -> Plan {
        Plan::paper().with_progress(&self.entries)
    }

    /// Write one sample (file, then manifest line), each flushed to disk before returning.
    pub fn append(&mut self, trace: &Trace, labels: &Labels) -> Result<SampleMeta, DatasetError> {
        if labels.count > 2 {
            return Err(DatasetError::BadCount(labels.count));
        }
        let pose = labels.pose.map(|p| format!("-p{p}")).unwrap_or_default();
        let file = format!("{:04}-c{}{pose}.csv", self.next_index, labels.count);
        let path = self.dir.join(&file);
        let tmp = self.dir.join(format!(".{file}.tmp"));
        let text = sample_text(trace, labels);
        {
            let mut f = File::create(&tmp).map_err(io_err(&tmp))?;
            f.write_all(text.as_bytes()).map_err(io_err(&tmp))?;
            f.sync_all().map_err(io_err(&tmp))?;
        }
        std::fs::rename(&tmp, &path).map_err(io_err(&path))?;
        sync_dir(&self.dir);

        let meta = SampleMeta {
            file,
            labels: labels.clone(),
        };
        let line = serde_json::to_string(&meta).map_err(|e| DatasetError::Io {
            path: self.dir.join(MANIFEST).display().to_string(),
            reason: e.to_string(),
        })?;
        self.append_line(&line)?;
        self.next_index += 1;
        self.entries.push(meta.clone());
        Ok(meta)
    }

    /// Append one manifest line (and its newline) after the last complete one, trimming a torn
    /// tail first, synced.
    fn append_line(&mut self, line: &str) -> Result<(), DatasetError> {
        let manifest = self.dir.join(MANIFEST);
        let mut f = OpenOptions::new()
            .write(true)
            .open(&manifest)
            .map_err(io_err(&manifest))?;
        if self.torn > 0 {
            f.set_len(self.valid_len).map_err(io_err(&manifest))?;
            self.torn = 0;
        }
        let line = format!("{line}\n");
        use std::io::{Seek, SeekFrom};
        f.seek(SeekFrom::Start(self.valid_len))
            .map_err(io_err(&manifest))?;
        f.write_all(line.as_bytes()).map_err(io_err(&manifest))?;
        f.sync_data().map_err(io_err(&manifest))?;
        self.valid_len += line.len() as u64;
        Ok(())
    }

    /// Read every listed sample. Entries whose file is missing or unreadable are skipped and
    /// reported, so a damaged sample costs one sample, not the dataset.
    pub fn load(&self) -> Result<(Vec<LabelledTrace>, LoadReport), DatasetError> {
        let mut report = LoadReport {
            skipped: self.bad_lines.clone(),
        };
        if self.torn > 0 {
            report.skipped.push(format!(
                "{MANIFEST}: incomplete last line (interrupted capture)"
            ));
        }
        let mut out = Vec::with_capacity(self.entries.len());
        for m in &self.entries {
            let path = self.dir.join(&m.file);
            let text = match read_bounded(&path, "sample file", MAX_SAMPLE_BYTES).and_then(|b| {
                String::from_utf8(b).map_err(|e| io_err(&path)(std::io::Error::other(e)))
            }) {
                Ok(t) => t,
                Err(e) => {
                    report.skipped.push(format!("{}: {e}", m.file));
                    continue;
                }
            };
            match Trace::from_csv(&text) {
                Ok(trace) => out.push(labelled(trace, m)),
                Err(e) => report.skipped.push(format!("{}: {e}", m.file)),
            }
        }
        for s in &report.skipped {
            tracing::warn!("dataset {}: skipped {s}", self.name);
        }
        Ok((out, report))
    }

    /// Read every listed sample for training, refusing the dataset at the first sample that is
    /// missing, oversized, truncated, mislabelled or not finite, with its file named. Only a torn
    /// last manifest line (an interrupted capture) is tolerated. Reads only; changes nothing.
    pub fn load_strict(&self) -> Result<Vec<LabelledTrace>, DatasetError> {
        let corrupt = |file: &str, reason: String| DatasetError::Corrupt {
            dataset: self.name.clone(),
            file: file.to_string(),
            reason,
        };
        if let Some(line) = self.bad_lines.first() {
            return Err(corrupt(MANIFEST, line.clone()));
        }
        let mut out = Vec::with_capacity(self.entries.len());
        // Every bad sample is named, not just the first, so one look fixes the dataset.
        let mut bad: Vec<(&str, String)> = Vec::new();
        for m in &self.entries {
            let read = self.read_sample(&m.file).and_then(|text| {
                check_sample_text(&text, &m.labels)?;
                Trace::from_csv(&text).map_err(|e| e.to_string())
            });
            match read {
                Ok(trace) => out.push(labelled(trace, m)),
                Err(reason) => bad.push((&m.file, reason)),
            }
        }
        match bad.as_slice() {
            [] => Ok(out),
            [(file, reason)] => Err(corrupt(file, reason.clone())),
            [(first, reason), rest @ ..] => {
                let names: Vec<&str> = rest.iter().map(|(f, _)| *f).collect();
                Err(corrupt(
                    &format!("{first} (and {} more: {})", rest.len(), names.join(", ")),
                    reason.clone(),
                ))
            }
        }
    }

    /// A listed sample's text, refusing names that leave the folder and files over
    /// [`MAX_SAMPLE_BYTES`].
    fn read_sample(&self, file: &str) -> Result<String, String> {
        if file.is_empty() || file.contains(['/', '\\']) || file.starts_with('.') {
            return Err("not a plain file name inside the dataset folder".into());
        }
        // Bounded read of a regular file: a listed device or FIFO cannot grow memory.
        let bytes = read_bounded(&self.dir.join(file), "sample", MAX_SAMPLE_BYTES)
            .map_err(|e| e.to_string())?;
        String::from_utf8(bytes).map_err(|_| "not UTF-8 text".to_string())
    }

    /// How many samples each kind of rig recorded (`None`: unknown), in a fixed order.
    pub fn rig_kinds(&self) -> Vec<(Option<RigKind>, usize)> {
        let mut out: Vec<(Option<RigKind>, usize)> = Vec::new();
        for m in &self.entries {
            let k = m.labels.rig_kind();
            match out.iter_mut().find(|(have, _)| *have == k) {
                Some((_, n)) => *n += 1,
                None => out.push((k, 1)),
            }
        }
        out
    }

    /// Keys ([`Labels::source`]) of the samples already added from campaigns.
    pub fn sources(&self) -> std::collections::HashSet<&str> {
        self.entries
            .iter()
            .filter_map(|m| m.labels.source.as_deref())
            .collect()
    }
}

fn labelled(trace: Trace, m: &SampleMeta) -> LabelledTrace {
    LabelledTrace {
        trace,
        count: m.labels.count,
        pose: m.grasp_pose(),
        origin: m.labels.origin(),
        seed: m.labels.seed,
        file: m.file.clone(),
    }
}

fn sync_dir(dir: &Path) {
    // Makes the rename durable; not every platform allows it, and nothing depends on it failing.
    if let Ok(d) = File::open(dir) {
        let _ = d.sync_all();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bad_names_are_refused() {
        for n in ["", "..", "a/b", ".hidden"] {
            assert!(Dataset::dir_for(Path::new("/tmp"), n).is_err(), "{n}");
        }
    }
}
