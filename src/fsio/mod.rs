//! Reading and guarding the files a user can hand us: one bounded reader for every outside file,
//! one path-plus-`io::Error` type, advisory locks ([`lock`]) and the clean-up of leftovers.
//!
//! [`read`] opens the path (following links) without blocking, refuses anything that is not a
//! regular file with its kind named (a FIFO, a device, a directory, a socket), and reads at most
//! the limit of the [`FileKind`], saying so when the file is longer. So `/dev/zero`, a FIFO with
//! no writer, or a 10 GB file each cost one `open`, one `fstat` and at most the limit in memory.

pub mod lock;

pub use lock::{Lock, LockError};

use std::io::Read;
use std::os::unix::fs::{FileTypeExt, OpenOptionsExt};
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// The kinds of outside file, each with the most bytes a reader takes of it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FileKind {
    /// A profile TOML (shipped ones are ≈ 20 KB).
    Profile,
    /// A count model JSON (≈ 100 KB for a few hundred support vectors).
    Model,
    /// A trace CSV given to `estimate --trace` or kept by a campaign (≈ 12 KB at 200 Hz).
    Trace,
    /// A dataset sample CSV (a 10 s window at 2 kHz is about 1.5 MB).
    Sample,
    /// A dataset's `manifest.jsonl` (a million samples' lines).
    DatasetManifest,
    /// A campaign record's `manifest.json` (≈ 500 bytes).
    RecordManifest,
    /// A campaign record's `tasks.jsonl` (≈ 2 KB a task).
    Tasks,
    /// A campaign record's `traces/labels.jsonl` (≈ 40 bytes a label).
    Labels,
    /// The training note beside a model (`<model>.train.json`, ≈ 1 KB).
    TrainingNote,
    /// A campaign record's `summary.json` (≈ 5 KB).
    Summary,
}

impl FileKind {
    /// The most bytes read of a file of this kind.
    pub const fn limit(self) -> u64 {
        match self {
            FileKind::Profile => 1 << 20,
            FileKind::Model => 64 << 20,
            FileKind::Trace => 1 << 20,
            FileKind::Sample => 16 << 20,
            FileKind::DatasetManifest => 256 << 20,
            FileKind::RecordManifest => 64 << 10,
            FileKind::Tasks => 256 << 20,
            FileKind::Labels => 4 << 20,
            FileKind::TrainingNote => 1 << 20,
            FileKind::Summary => 1 << 20,
        }
    }

    /// What the file is called in messages.
    pub const fn name(self) -> &'static str {
        match self {
            FileKind::Profile => "profile",
            FileKind::Model => "model",
            FileKind::Trace => "trace",
            FileKind::Sample => "sample",
            FileKind::DatasetManifest => "dataset manifest",
            FileKind::RecordManifest => "record manifest",
            FileKind::Tasks => "task file",
            FileKind::Labels => "label file",
            FileKind::TrainingNote => "training note",
            FileKind::Summary => "record summary",
        }
    }
}

/// A file operation that failed: the path and the operating system's (or the reader's) reason.
/// Cloneable and comparable (by path, kind and message) so the error enums that carry it stay so.
/// The reason is part of the message and not a `source()`, so a chain printer (anyhow's `{:#}`)
/// does not say it twice.
#[derive(Debug, Clone, thiserror::Error)]
#[error("{}: {error}", path.display())]
pub struct FileError {
    pub path: PathBuf,
    pub error: Arc<std::io::Error>,
}

impl PartialEq for FileError {
    fn eq(&self, other: &FileError) -> bool {
        self.path == other.path
            && self.error.kind() == other.error.kind()
            && self.error.to_string() == other.error.to_string()
    }
}

impl FileError {
    pub fn new(path: impl Into<PathBuf>, error: std::io::Error) -> FileError {
        FileError {
            path: path.into(),
            error: Arc::new(error),
        }
    }

    /// A refusal of ours (not the operating system's), as an `InvalidData` error.
    pub fn refused(path: impl Into<PathBuf>, reason: impl Into<String>) -> FileError {
        let reason: String = reason.into();
        FileError::new(
            path,
            std::io::Error::new(std::io::ErrorKind::InvalidData, reason),
        )
    }

    /// The file does not exist.
    pub fn is_not_found(&self) -> bool {
        self.error.kind() == std::io::ErrorKind::NotFound
    }

    /// A closure for `map_err` that names `path`.
    pub fn at(path: &Path) -> impl Fn(std::io::Error) -> FileError + '_ {
        move |e| FileError::new(path, e)
    }
}

/// What a non-regular file is, for the refusal.
fn kind_of(ft: std::fs::FileType) -> &'static str {
    if ft.is_dir() {
        "a directory"
    } else if ft.is_fifo() {
        "a FIFO"
    } else if ft.is_char_device() {
        "a character device"
    } else if ft.is_block_device() {
        "a block device"
    } else if ft.is_socket() {
        "a socket"
    } else {
        "not a plain file"
    }
}

/// Read at most `kind.limit()` bytes of the regular file at `path` (links followed).
pub fn read(path: &Path, kind: FileKind) -> Result<Vec<u8>, FileError> {
    read_limited(path, kind, kind.limit())
}

/// [`read`] as UTF-8 text.
pub fn read_text(path: &Path, kind: FileKind) -> Result<String, FileError> {
    let bytes = read(path, kind)?;
    String::from_utf8(bytes).map_err(|e| {
        FileError::refused(path, format!("the {} is not UTF-8 text: {e}", kind.name()))
    })
}

/// [`read`] with a limit of the caller's (tests, or a kind read in part).
pub fn read_limited(path: &Path, kind: FileKind, limit: u64) -> Result<Vec<u8>, FileError> {
    let not_regular = |ft| {
        FileError::refused(
            path,
            format!("{} is {}, not a regular file", kind.name(), kind_of(ft)),
        )
    };
    // O_NONBLOCK: opening a FIFO with no writer returns at once instead of waiting for one.
    let file = match std::fs::OpenOptions::new()
        .read(true)
        .custom_flags(nix::libc::O_NONBLOCK)
        .open(path)
    {
        Ok(f) => f,
        Err(e) => {
            // A socket cannot be opened at all (ENXIO); name it rather than the errno.
            return Err(match std::fs::metadata(path) {
                Ok(m) if !m.is_file() => not_regular(m.file_type()),
                _ => FileError::new(path, e),
            });
        }
    };
    let meta = file.metadata().map_err(FileError::at(path))?;
    if !meta.is_file() {
        return Err(not_regular(meta.file_type()));
    }
    let too_big = |size: u64| {
        FileError::refused(
            path,
            format!(
                "{size} bytes is more than the {limit} a {} may have",
                kind.name()
            ),
        )
    };
    if meta.len() > limit {
        return Err(too_big(meta.len()));
    }
    let mut bytes = Vec::with_capacity(meta.len() as usize);
    // `take` bounds it even if the file grows while it is read.
    file.take(limit + 1)
        .read_to_end(&mut bytes)
        .map_err(FileError::at(path))?;
    if bytes.len() as u64 > limit {
        return Err(too_big(bytes.len() as u64));
    }
    Ok(bytes)
}

/// Longest piece of user input quoted in a message, characters.
pub const QUOTE_CHARS: usize = 200;

/// `text` cut to [`QUOTE_CHARS`] characters, with how much was left out.
pub fn quote(text: &str) -> String {
    let mut chars = text.char_indices();
    match chars.nth(QUOTE_CHARS) {
        None => text.to_string(),
        Some((at, _)) => format!("{}… ({} more bytes)", &text[..at], text.len() - at),
    }
}

/// Remove the `.NAME.tmp` files a killed or failed write left in `dir` (not recursive). Returns
/// how many went. Only called by a writer holding the folder's [`Lock`], so no live write's
/// temporary file is taken.
pub fn remove_stale_tmp(dir: &Path) -> usize {
    let Ok(rd) = std::fs::read_dir(dir) else {
        return 0;
    };
    let mut n = 0;
    for e in rd.flatten() {
        let name = e.file_name();
        let name = name.to_string_lossy();
        let is_tmp = name.ends_with(".tmp");
        if is_tmp
            && e.file_type().is_ok_and(|t| t.is_file())
            && std::fs::remove_file(e.path()).is_ok()
        {
            tracing::info!("{}: removed a leftover temporary file", e.path().display());
            n += 1;
        }
    }
    n
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quote_cuts_long_input_and_keeps_short() {
        assert_eq!(quote("abc"), "abc");
        let long = "é".repeat(300);
        let q = quote(&long);
        assert!(q.starts_with(&"é".repeat(QUOTE_CHARS)));
        assert!(q.ends_with("… (200 more bytes)"), "{q}");
    }

    #[test]
    fn devices_and_directories_are_named() {
        let e = read(Path::new("/dev/zero"), FileKind::Profile).unwrap_err();
        assert!(
            e.to_string()
                .contains("a character device, not a regular file"),
            "{e}"
        );
        let e = read(Path::new("/"), FileKind::Model).unwrap_err();
        assert!(e.to_string().contains("model is a directory"), "{e}");
    }
}
