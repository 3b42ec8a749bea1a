//! Move-and-stop traces kept by estimation campaigns, so a campaign can become training data.
//!
//! Layout inside a campaign record: `traces/t00012-a2.csv` for task 12, attempt 2 (and
//! `t00012-a2r.csv` for its repeated move-and-stop under `estimator.remeasure`) — `#` lines
//! (`task`, `attempt`, `true_held` or `-`), then the trace in the dataset CSV form
//! (`t_s,t11,t12,t21,t22,d1,d2`). Each file is written to a temporary name and renamed, so a
//! file that exists is complete. One move-and-stop at 200 Hz is a few hundred rows of quantised
//! readings, ≈ 12 KB; a record holds at most `trials × max_attempts` of them, and a reader refuses
//! any file over [`MAX_TRACE_BYTES`].
//!
//! Files of a task that was interrupted (not in `tasks.jsonl`) are left behind and rewritten,
//! identically, when the campaign resumes; readers only look at tasks in `tasks.jsonl`.
//!
//! Real rigs have no ground truth: a technician's counts go in `traces/labels.jsonl`, one
//! [`TechnicianLabel`] per line (`{"task":12,"attempt":2,"count":1}`).

use super::{RecordError, bad, io};
use crate::fsio::{self, FileKind};
use crate::trace::Trace;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

pub const TRACES_DIR: &str = "traces";
pub const LABELS_FILE: &str = "labels.jsonl";
/// Largest trace file a reader accepts (≈ 80× a 200 Hz move-and-stop).
pub const MAX_TRACE_BYTES: u64 = FileKind::Trace.limit();
/// Largest technician label file a reader accepts.
pub const MAX_LABELS_BYTES: u64 = FileKind::Labels.limit();

/// A technician's count for one attempt of a real-rig campaign.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct TechnicianLabel {
    pub task: u64,
    pub attempt: u32,
    pub count: u32,
}

pub fn trace_file_name(task: u64, attempt: u32, remeasure: bool) -> String {
    let r = if remeasure { "r" } else { "" };
    format!("t{task:05}-a{attempt}{r}.csv")
}

pub fn trace_path(record: &Path, task: u64, attempt: u32, remeasure: bool) -> PathBuf {
    record
        .join(TRACES_DIR)
        .join(trace_file_name(task, attempt, remeasure))
}

/// A kept trace with the true count its file states (`None` on a real rig).
#[derive(Debug, Clone, PartialEq)]
pub struct KeptTrace {
    pub trace: Trace,
    pub true_held: Option<u32>,
}

/// Write one attempt's trace (atomically: temporary file, then rename).
pub fn write_trace(
    record: &Path,
    task: u64,
    attempt: u32,
    remeasure: bool,
    trace: &Trace,
    true_held: Option<u32>,
) -> Result<(), RecordError> {
    let dir = record.join(TRACES_DIR);
    std::fs::create_dir_all(&dir).map_err(|e| io(&dir, e))?;
    let name = trace_file_name(task, attempt, remeasure);
    let path = dir.join(&name);
    let tmp = dir.join(format!(".{name}.tmp"));
    let held = true_held.map_or("-".to_string(), |h| h.to_string());
    let text = format!(
        "# ffpick campaign trace\n# task: {task}\n# attempt: {attempt}\n# true_held: {held}\n{}",
        trace.to_csv()
    );
    std::fs::write(&tmp, text).map_err(|e| io(&tmp, e))?;
    std::fs::rename(&tmp, &path).map_err(|e| io(&path, e))
}

/// Read one attempt's trace; `None` if the record has none for it.
pub fn read_trace(
    record: &Path,
    task: u64,
    attempt: u32,
    remeasure: bool,
) -> Result<Option<KeptTrace>, RecordError> {
    let path = trace_path(record, task, attempt, remeasure);
    if !path.exists() {
        return Ok(None);
    }
    let text = fsio::read_text(&path, FileKind::Trace)?;
    let trace = Trace::from_csv(&text).map_err(|e| bad(&path, e))?;
    let true_held = text
        .lines()
        .take_while(|l| l.starts_with('#'))
        .find_map(|l| l.strip_prefix("# true_held:"))
        .and_then(|v| v.trim().parse().ok());
    Ok(Some(KeptTrace { trace, true_held }))
}

/// The technician's labels of a record, keyed by (task, attempt); empty without a label file.
/// A later line for the same attempt overrides an earlier one (a corrected label).
pub fn read_labels(record: &Path) -> Result<BTreeMap<(u64, u32), u32>, RecordError> {
    let path = record.join(TRACES_DIR).join(LABELS_FILE);
    if !path.exists() {
        return Ok(BTreeMap::new());
    }
    let text = fsio::read_text(&path, FileKind::Labels)?;
    let mut out = BTreeMap::new();
    for (i, line) in text.lines().enumerate() {
        if line.trim().is_empty() {
            continue;
        }
        let l: TechnicianLabel = serde_json::from_str(line).map_err(|e| RecordError::BadLine {
            path: path.display().to_string(),
            line: i + 1,
            reason: e.to_string(),
        })?;
        if l.count > 2 {
            return Err(RecordError::BadLine {
                path: path.display().to_string(),
                line: i + 1,
                reason: format!("count {} is not a class (0, 1 or 2)", l.count),
            });
        }
        out.insert((l.task, l.attempt), l.count);
    }
    Ok(out)
}

/// Append one technician label (flushed) to a record's label file.
pub fn append_label(record: &Path, label: TechnicianLabel) -> Result<(), RecordError> {
    use std::io::Write;
    if label.count > 2 {
        return Err(RecordError::Invalid(format!(
            "count {} is not a class (0, 1 or 2)",
            label.count
        )));
    }
    let dir = record.join(TRACES_DIR);
    std::fs::create_dir_all(&dir).map_err(|e| io(&dir, e))?;
    let path = dir.join(LABELS_FILE);
    let line = serde_json::to_string(&label).map_err(|e| bad(&path, e))?;
    let mut f = std::fs::OpenOptions::new()
        .create(true)
        .append(true)
        .open(&path)
        .map_err(|e| io(&path, e))?;
    f.write_all(format!("{line}\n").as_bytes())
        .and_then(|_| f.sync_data())
        .map_err(|e| io(&path, e))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn trace() -> Trace {
        Trace {
            period_s: 0.005,
            t: vec![0.0, 0.005, 0.01],
            rows: vec![[0.0, 0.0, -0.1, 0.2, 0.3, 0.3]; 3],
        }
    }

    #[test]
    fn traces_round_trip_and_oversized_files_are_refused() {
        let dir = std::env::temp_dir().join(format!("ffpick-traces-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        write_trace(&dir, 12, 2, false, &trace(), Some(1)).unwrap();
        write_trace(&dir, 12, 2, true, &trace(), None).unwrap();
        assert!(dir.join("traces/t00012-a2.csv").is_file());
        let kept = read_trace(&dir, 12, 2, false).unwrap().unwrap();
        assert_eq!((kept.trace.rows, kept.true_held), (trace().rows, Some(1)));
        assert_eq!(
            read_trace(&dir, 12, 2, true).unwrap().unwrap().true_held,
            None
        );
        assert_eq!(read_trace(&dir, 12, 3, false).unwrap(), None);
        let big = trace_path(&dir, 1, 1, false);
        std::fs::write(&big, vec![b'#'; MAX_TRACE_BYTES as usize + 1]).unwrap();
        let err = read_trace(&dir, 1, 1, false).unwrap_err().to_string();
        assert!(err.contains("t00001-a1.csv"), "{err}");
        append_label(
            &dir,
            TechnicianLabel {
                task: 3,
                attempt: 1,
                count: 2,
            },
        )
        .unwrap();
        append_label(
            &dir,
            TechnicianLabel {
                task: 3,
                attempt: 1,
                count: 1,
            },
        )
        .unwrap();
        assert_eq!(read_labels(&dir).unwrap().get(&(3, 1)), Some(&1));
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
