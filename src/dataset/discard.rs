//! Taking the newest sample back out, and putting it back: a slip of the finger at capture costs
//! nothing, and neither does a discard pressed by mistake.
//!
//! A discard moves the sample file to `discarded/` and appends its exact manifest line to
//! `discarded/discarded.jsonl` (the journal) before the manifest is rewritten without it; an
//! undo moves the newest journalled file back, appends the same line to the manifest and drops
//! it from the journal — so discard then undo leaves the manifest byte for byte as it was.

use super::{Dataset, DatasetError, MANIFEST, SampleMeta, io_err};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// Where discarded sample files go, inside the dataset folder.
pub const DISCARDED_DIR: &str = "discarded";
/// The journal of discards, inside [`DISCARDED_DIR`], one JSON line per discard.
pub const JOURNAL: &str = "discarded.jsonl";

/// A sample taken out of the dataset.
#[derive(Debug, Clone, PartialEq)]
pub struct Discarded {
    pub meta: SampleMeta,
    /// Where its file went.
    pub moved_to: PathBuf,
}

/// One journal line: the manifest line as it was and where the file went (relative to the
/// dataset folder).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
struct Entry {
    line: String,
    moved_to: String,
}

impl Dataset {
    /// Remove the newest sample from the manifest (rewritten through a temporary file and a
    /// rename, so a crash leaves the old or the new manifest) and move its file to
    /// `discarded/` (never overwriting an earlier discard). `None` if the dataset is empty.
    pub fn discard_last(&mut self) -> Result<Option<Discarded>, DatasetError> {
        let Some(last) = self.entries.last().cloned() else {
            return Ok(None);
        };
        let manifest = self.dir.join(MANIFEST);
        let text = std::fs::read_to_string(&manifest).map_err(io_err(&manifest))?;
        let mut lines: Vec<&str> = text.lines().collect();
        // Drop everything from the last line that names the file (a torn tail goes with it).
        let at = lines
            .iter()
            .rposition(|l| serde_json::from_str::<SampleMeta>(l).is_ok_and(|m| m.file == last.file))
            .ok_or_else(|| DatasetError::Invalid(format!("{} is not in {MANIFEST}", last.file)))?;
        let bin = self.dir.join(DISCARDED_DIR);
        std::fs::create_dir_all(&bin).map_err(io_err(&bin))?;
        let mut name = last.file.clone();
        let mut k = 1;
        while bin.join(&name).exists() {
            name = format!("{}.{k}", last.file);
            k += 1;
        }
        let entry = Entry {
            line: lines[at].to_string(),
            moved_to: format!("{DISCARDED_DIR}/{name}"),
        };
        let mut journal = self.journal()?;
        journal.push(entry);
        self.write_journal(&journal)?;
        lines.truncate(at);
        let mut out = lines.join("\n");
        if !out.is_empty() {
            out.push('\n');
        }
        replace(&self.dir.join(format!(".{MANIFEST}.tmp")), &manifest, &out)?;
        let from = self.dir.join(&last.file);
        let to = bin.join(&name);
        std::fs::rename(&from, &to).map_err(io_err(&from))?;
        *self = Dataset::read(&self.name, self.dir.clone())?;
        Ok(Some(Discarded {
            meta: last,
            moved_to: to,
        }))
    }

    /// Put the most recently discarded sample back: its file into the dataset folder and its
    /// manifest line at the end of the manifest. `None` when nothing was discarded.
    pub fn undo_discard(&mut self) -> Result<Option<SampleMeta>, DatasetError> {
        let mut journal = self.journal()?;
        let Some(entry) = journal.pop() else {
            return Ok(None);
        };
        let journal_path = self.dir.join(DISCARDED_DIR).join(JOURNAL);
        let dataset = self.name.clone();
        let bad = |reason: String| DatasetError::Corrupt {
            dataset: dataset.clone(),
            file: format!("{DISCARDED_DIR}/{JOURNAL}"),
            reason,
        };
        let meta: SampleMeta =
            serde_json::from_str(&entry.line).map_err(|e| bad(format!("last line: {e}")))?;
        let kept = Path::new(&entry.moved_to);
        let plain_dest = super::plain_file_name(&meta.file);
        let in_bin = kept.parent() == Some(Path::new(DISCARDED_DIR))
            && kept
                .file_name()
                .is_some_and(|n| super::plain_file_name(&n.to_string_lossy()));
        if !plain_dest || !in_bin {
            return Err(bad(format!(
                "last line names {:?} and {:?}, not a sample and a file in {DISCARDED_DIR}/",
                meta.file, entry.moved_to
            )));
        }
        let dest = self.dir.join(&meta.file);
        if self.entries.iter().any(|m| m.file == meta.file) || dest.exists() {
            return Err(DatasetError::Invalid(format!(
                "dataset {}: {} is already back; nothing was changed",
                self.name, meta.file
            )));
        }
        let from = self.dir.join(kept);
        std::fs::rename(&from, &dest).map_err(io_err(&from))?;
        self.append_line(&entry.line)?;
        self.write_journal(&journal).map_err(|e| {
            bad(format!(
                "{e} ({} holds the undone line)",
                journal_path.display()
            ))
        })?;
        *self = Dataset::read(&self.name, self.dir.clone())?;
        Ok(Some(meta))
    }

    /// The discards not yet undone, oldest first.
    fn journal(&self) -> Result<Vec<Entry>, DatasetError> {
        let path = self.dir.join(DISCARDED_DIR).join(JOURNAL);
        if !path.exists() {
            return Ok(Vec::new());
        }
        let bytes = super::read_bounded(&path, "discard journal", super::MAX_MANIFEST_BYTES)?;
        let text = String::from_utf8_lossy(&bytes);
        text.lines()
            .filter(|l| !l.trim().is_empty())
            .enumerate()
            .map(|(i, l)| {
                serde_json::from_str(l).map_err(|e| DatasetError::Corrupt {
                    dataset: self.name.clone(),
                    file: format!("{DISCARDED_DIR}/{JOURNAL}"),
                    reason: format!("line {}: {e}", i + 1),
                })
            })
            .collect()
    }

    fn write_journal(&self, entries: &[Entry]) -> Result<(), DatasetError> {
        let path = self.dir.join(DISCARDED_DIR).join(JOURNAL);
        let mut out = String::new();
        for e in entries {
            let line =
                serde_json::to_string(e).map_err(|e| DatasetError::Invalid(e.to_string()))?;
            out.push_str(&line);
            out.push('\n');
        }
        replace(
            &self.dir.join(DISCARDED_DIR).join(".journal.tmp"),
            &path,
            &out,
        )
    }
}

/// Write `text` to `tmp`, then rename it over `path`.
fn replace(tmp: &Path, path: &Path, text: &str) -> Result<(), DatasetError> {
    std::fs::write(tmp, text).map_err(io_err(tmp))?;
    std::fs::rename(tmp, path).map_err(io_err(path))
}
