//! Advisory locks: one writer at a time on a dataset or a campaign record.
//!
//! The lock is `flock(2)` on `DIR/.ffpick.lock`, taken without waiting: a second writer is
//! refused at once with the holder's pid and job (written into the lock file by the holder), not
//! queued behind a capture that may run for an hour. The kernel drops the lock when the holder's
//! process ends however it ends (kill -9 included), so a stale lock file locks nothing.
//!
//! [`Lock::shared`] lets values of one process share the lock of a folder (the TUI opens a
//! dataset per job, a test opens it twice); other processes are still refused.

use super::FileError;
use nix::fcntl::{Flock, FlockArg};
use std::fs::File;
use std::io::{Read, Seek, Write};
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex, Weak};

/// The locks this process holds, by canonical folder, for [`Lock::shared`].
static HELD: Mutex<Vec<(PathBuf, Weak<Lock>)>> = Mutex::new(Vec::new());

/// The lock file inside a locked folder.
pub const LOCK_FILE: &str = ".ffpick.lock";

/// Why a lock was not had.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum LockError {
    #[error("{} is being written by {holder}; try again when it has finished", dir.display())]
    Held { dir: PathBuf, holder: String },
    #[error(transparent)]
    File(#[from] FileError),
}

/// A held lock; released when dropped (or when the process ends).
#[derive(Debug)]
pub struct Lock {
    _file: Flock<File>,
    dir: PathBuf,
}

impl Lock {
    /// Lock `dir` (which must exist) for `job`, e.g. `"capture"`, or say who holds it.
    pub fn try_acquire(dir: &Path, job: &str) -> Result<Lock, LockError> {
        Lock::try_acquire_file(&dir.join(LOCK_FILE), dir, job)
    }

    /// Lock with the lock file `path` (for something that is not a folder, e.g. a symlink);
    /// `what` is named when refused.
    pub fn try_acquire_file(path: &Path, what: &Path, job: &str) -> Result<Lock, LockError> {
        let dir = what;
        let path = path.to_path_buf();
        let file = std::fs::OpenOptions::new()
            .read(true)
            .write(true)
            .create(true)
            .truncate(false)
            .open(&path)
            .map_err(FileError::at(&path))?;
        let mut file = match Flock::lock(file, FlockArg::LockExclusiveNonblock) {
            Ok(f) => f,
            Err((mut f, nix::errno::Errno::EWOULDBLOCK)) => {
                return Err(LockError::Held {
                    dir: dir.to_path_buf(),
                    holder: holder(&mut f),
                });
            }
            Err((_, e)) => return Err(FileError::new(&path, std::io::Error::from(e)).into()),
        };
        // Written over the old text, then cut to length: a reader never sees an empty file.
        let me = format!("ffpick {job} (pid {})\n", std::process::id());
        file.rewind()
            .and_then(|_| file.write_all(me.as_bytes()))
            .and_then(|_| file.set_len(me.len() as u64))
            .map_err(FileError::at(&path))?;
        Ok(Lock {
            _file: file,
            dir: dir.to_path_buf(),
        })
    }

    /// [`Lock::try_acquire`], or the lock this process already holds on `dir`.
    pub fn shared(dir: &Path, job: &str) -> Result<Arc<Lock>, LockError> {
        let key = dir.canonicalize().map_err(FileError::at(dir))?;
        let mut held = crate::sync::lock(&HELD);
        held.retain(|(_, w)| w.strong_count() > 0);
        if let Some(l) = held
            .iter()
            .find(|(k, _)| *k == key)
            .and_then(|(_, w)| w.upgrade())
        {
            return Ok(l);
        }
        let lock = Arc::new(Lock::try_acquire(dir, job)?);
        held.push((key, Arc::downgrade(&lock)));
        Ok(lock)
    }

    pub fn dir(&self) -> &Path {
        &self.dir
    }
}

/// The holder as it wrote itself into the lock file (bounded: a lock file is one short line).
fn holder(f: &mut File) -> String {
    let mut text = String::new();
    // The holder writes its line just after it has the lock: give it a moment.
    for _ in 0..20 {
        text.clear();
        let _ = f.rewind();
        let _ = Read::by_ref(f).take(256).read_to_string(&mut text);
        if text.ends_with('\n') {
            break;
        }
        std::thread::sleep(std::time::Duration::from_millis(5));
    }
    let text = text.trim();
    if text.is_empty() {
        "another ffpick process".into()
    } else {
        super::quote(text)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_second_lock_is_refused_naming_the_holder_and_freed_on_drop() {
        let dir = std::env::temp_dir().join(format!("ffpick-lock-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let first = Lock::try_acquire(&dir, "capture").unwrap();
        let e = Lock::try_acquire(&dir, "dataset add").unwrap_err();
        let want = format!("ffpick capture (pid {})", std::process::id());
        assert!(e.to_string().contains(&want), "{e}");
        drop(first);
        let a = Lock::shared(&dir, "dataset add").unwrap();
        let b = Lock::shared(&dir, "capture").unwrap();
        assert!(Arc::ptr_eq(&a, &b));
        assert!(Lock::try_acquire(&dir, "campaign").is_err());
        let _ = std::fs::remove_dir_all(&dir);
    }
}
