//! Taking the newest sample back out: a slip of the finger at capture costs nothing.

use super::{Dataset, DatasetError, MANIFEST, SampleMeta, io_err};

/// Where discarded sample files go, inside the dataset folder.
pub const DISCARDED_DIR: &str = "discarded";

impl Dataset {
    /// Remove the newest sample from the manifest (rewritten through a temporary file and a
    /// rename, so a crash leaves the old or the new manifest) and move its file to
    /// `discarded/` (never overwriting an earlier discard). `None` if the dataset is empty.
    pub fn discard_last(&mut self) -> Result<Option<SampleMeta>, DatasetError> {
        if self.entries.is_empty() {
            return Ok(None);
        }
        self.lock("discard")?;
        let Some(last) = self.entries.last().cloned() else {
            return Ok(None);
        };
        let manifest = self.dir.join(MANIFEST);
        let text = crate::fsio::read_text(&manifest, crate::fsio::FileKind::DatasetManifest)?;
        let mut lines: Vec<&str> = text.lines().collect();
        // Drop everything from the last line that names the file (a torn tail goes with it).
        let at = lines
            .iter()
            .rposition(|l| serde_json::from_str::<SampleMeta>(l).is_ok_and(|m| m.file == last.file))
            .ok_or_else(|| DatasetError::Invalid(format!("{} is not in {MANIFEST}", last.file)))?;
        lines.truncate(at);
        let mut out = lines.join("\n");
        if !out.is_empty() {
            out.push('\n');
        }
        let tmp = self.dir.join(format!(".{MANIFEST}.tmp"));
        std::fs::write(&tmp, out).map_err(io_err(&tmp))?;
        std::fs::rename(&tmp, &manifest).map_err(io_err(&manifest))?;
        self.move_to_discarded(&last.file)?;
        let lock = self.lock.take();
        *self = Dataset::read(&self.name, self.dir.clone())?;
        self.lock = lock;
        Ok(Some(last))
    }
}
