//! Saving a model so training cannot break the one in use: the new file is written to a
//! temporary name, read back and compared, and only then renamed over the old one, which is kept
//! numbered in `history/` beside it (`history/m6-sim.model.3.json`); [`rollback`] puts the newest
//! kept one back, byte for byte.

use super::{EstimateError, Model};
use std::path::{Path, PathBuf};

/// Folder beside a model file that holds its earlier versions.
pub const HISTORY_DIR: &str = "history";

/// What a save did.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Saved {
    pub path: PathBuf,
    /// Where the model it replaced was kept (`None`: there was none, or it was the same bytes).
    pub kept: Option<PathBuf>,
}

/// What a rollback did.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct RolledBack {
    pub path: PathBuf,
    /// The kept version now at `path` (moved, so it left the history).
    pub restored_from: PathBuf,
    /// Where the model it replaced was set aside (not numbered: a second rollback goes further
    /// back, not forth).
    pub set_aside: Option<PathBuf>,
}

fn io(path: &Path) -> impl Fn(std::io::Error) -> EstimateError + '_ {
    move |e| EstimateError::Io {
        path: path.display().to_string(),
        reason: e.to_string(),
    }
}

/// `m6-sim.model.json` → (`…/history`, `m6-sim.model`).
fn history_of(path: &Path) -> (PathBuf, String) {
    let dir = path.parent().unwrap_or(Path::new("")).join(HISTORY_DIR);
    let name = path
        .file_name()
        .map_or_else(String::new, |n| n.to_string_lossy().into_owned());
    let stem = name.strip_suffix(".json").unwrap_or(&name).to_string();
    (dir, stem)
}

/// The kept versions of the model at `path`, oldest first, with their numbers.
pub fn history(path: &Path) -> Result<Vec<(u32, PathBuf)>, EstimateError> {
    let (dir, stem) = history_of(path);
    let Ok(rd) = std::fs::read_dir(&dir) else {
        return Ok(Vec::new());
    };
    let prefix = format!("{stem}.");
    let mut out = Vec::new();
    for e in rd {
        let e = e.map_err(io(&dir))?;
        let name = e.file_name().to_string_lossy().into_owned();
        let n = name
            .strip_prefix(&prefix)
            .and_then(|r| r.strip_suffix(".json"))
            .and_then(|n| n.parse::<u32>().ok());
        if let Some(n) = n {
            out.push((n, e.path()));
        }
    }
    out.sort();
    Ok(out)
}

/// Write `model` to `path` through a temporary file that is read back and compared first; with
/// `keep`, the file it replaces is copied into the history under the next number.
pub fn save_verified(model: &Model, path: &Path, keep: bool) -> Result<Saved, EstimateError> {
    let text = model
        .to_json_text()
        .map_err(|reason| EstimateError::Format {
            path: path.display().to_string(),
            reason,
        })?;
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(io(dir))?;
    }
    let tmp = path.with_extension("json.tmp");
    write_synced(&tmp, text.as_bytes())?;
    let back = Model::load(&tmp);
    if !matches!(&back, Ok(m) if m == model) {
        let _ = std::fs::remove_file(&tmp);
        let why = match back {
            Err(e) => e.to_string(),
            Ok(_) => "it read back different from what was trained".into(),
        };
        return Err(EstimateError::Train(format!(
            "the new model would not load back ({why}); nothing was written, {} is untouched",
            path.display()
        )));
    }
    let mut kept = None;
    if keep
        && let Ok(old) = std::fs::read(path)
        && old != text.as_bytes()
    {
        let (dir, stem) = history_of(path);
        std::fs::create_dir_all(&dir).map_err(io(&dir))?;
        let n = history(path)?.last().map_or(1, |(n, _)| n + 1);
        let to = dir.join(format!("{stem}.{n}.json"));
        write_synced(&to, &old)?;
        kept = Some(to);
    }
    std::fs::rename(&tmp, path).map_err(io(path))?;
    Ok(Saved {
        path: path.to_path_buf(),
        kept,
    })
}

/// Put the newest kept version of the model at `path` back (refused when there is none or it
/// does not load); the model it replaces is set aside as `history/<stem>.rolled-back.<n>.json`.
pub fn rollback(path: &Path) -> Result<RolledBack, EstimateError> {
    let (dir, stem) = history_of(path);
    let Some((n, from)) = history(path)?.pop() else {
        return Err(EstimateError::Train(format!(
            "{} has no earlier version in {} to roll back to",
            path.display(),
            dir.display()
        )));
    };
    Model::load(&from)?;
    let mut set_aside = None;
    if let Ok(cur) = std::fs::read(path) {
        let mut to = dir.join(format!("{stem}.rolled-back.{n}.json"));
        let mut k = 1;
        while to.exists() {
            to = dir.join(format!("{stem}.rolled-back.{n}-{k}.json"));
            k += 1;
        }
        write_synced(&to, &cur)?;
        set_aside = Some(to);
    }
    std::fs::rename(&from, path).map_err(io(path))?;
    Ok(RolledBack {
        path: path.to_path_buf(),
        restored_from: from,
        set_aside,
    })
}

fn write_synced(path: &Path, bytes: &[u8]) -> Result<(), EstimateError> {
    use std::io::Write;
    let mut f = std::fs::File::create(path).map_err(io(path))?;
    f.write_all(bytes).map_err(io(path))?;
    f.sync_all().map_err(io(path))
}
