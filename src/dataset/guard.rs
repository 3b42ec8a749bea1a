//! One writer at a time: the dataset's advisory lock, taken before the first write (or before a
//! whole `dataset add`), and the tidying a writer does once it holds it — leftover `.tmp` files
//! removed, orphan sample files (written, but killed before their manifest line) moved to
//! `discarded/`, never deleted.

use super::{DISCARDED_DIR, Dataset, DatasetError, io_err, sample_file::file_index};
use crate::fsio::{self, Lock};
use std::path::{Path, PathBuf};

impl Dataset {
    /// Take the dataset's write lock for `job` (kept while this value lives; a no-op when held)
    /// and re-read the dataset, since another writer may have changed it since it was opened.
    /// Refused at once, naming the holder, while another process writes it (values in this
    /// process share the lock: see [`Lock::shared`]).
    pub fn lock(&mut self, job: &str) -> Result<(), DatasetError> {
        if self.lock.is_some() {
            return Ok(());
        }
        let lock = Lock::shared(&self.dir, job)?;
        let mut fresh = Dataset::read(&self.name, self.dir.clone())?;
        fresh.tidy()?;
        fresh.lock = Some(lock);
        *self = fresh;
        Ok(())
    }

    /// Whether this value holds the write lock.
    pub fn is_locked(&self) -> bool {
        self.lock.is_some()
    }

    /// Remove leftover temporary files and move orphan samples aside (lock held).
    fn tidy(&mut self) -> Result<(), DatasetError> {
        fsio::remove_stale_tmp(&self.dir);
        let listed: std::collections::HashSet<&str> =
            self.entries.iter().map(|m| m.file.as_str()).collect();
        let mut orphans = Vec::new();
        if let Ok(rd) = std::fs::read_dir(&self.dir) {
            for e in rd.flatten() {
                let name = e.file_name().to_string_lossy().into_owned();
                let sample = !name.starts_with('.') && name.ends_with(".csv");
                if sample
                    && file_index(&name).is_some()
                    && !listed.contains(name.as_str())
                    && e.file_type().is_ok_and(|t| t.is_file())
                {
                    orphans.push(name);
                }
            }
        }
        orphans.sort();
        for name in orphans {
            let to = self.move_to_discarded(&name)?;
            tracing::warn!(
                "dataset {}: {name} was not in the manifest (an interrupted capture); moved to {}",
                self.name,
                to.display()
            );
        }
        Ok(())
    }

    /// Move `file` into `discarded/`, never overwriting an earlier one there.
    pub(super) fn move_to_discarded(&self, file: &str) -> Result<PathBuf, DatasetError> {
        let bin = self.dir.join(DISCARDED_DIR);
        std::fs::create_dir_all(&bin).map_err(io_err(&bin))?;
        let to = free_name(&bin, file);
        let from = self.dir.join(file);
        std::fs::rename(&from, &to).map_err(io_err(&from))?;
        Ok(to)
    }
}

fn free_name(bin: &Path, file: &str) -> PathBuf {
    let mut to = bin.join(file);
    let mut k = 1;
    while to.exists() {
        to = bin.join(format!("{file}.{k}"));
        k += 1;
    }
    to
}
