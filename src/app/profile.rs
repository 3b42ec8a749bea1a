//! Saving an edited profile.

use super::AppError;
use crate::profile::Profile;
use std::path::Path;

/// What [`save`] did.
#[derive(Debug, Clone, PartialEq)]
pub enum Saved {
    /// Written and loaded back: the profile as it is now read from `path`.
    Written(Box<Profile>),
    /// `path` exists and `overwrite` was not given: nothing written.
    Exists,
}

/// Write `profile` to `path` as TOML under a header naming where it was edited from, then load
/// it back, so what is reported saved is a profile that validates.
pub fn save(profile: &Profile, path: &Path, overwrite: bool) -> Result<Saved, AppError> {
    if !overwrite && path.exists() {
        return Ok(Saved::Exists);
    }
    let text = format!(
        "# ffpick profile saved by the TUI (edited from {})\n{}",
        profile.source.display(),
        profile.to_toml()
    );
    std::fs::write(path, text).map_err(|e| AppError::io(path, e))?;
    Ok(Saved::Written(Box::new(Profile::load(path)?)))
}
