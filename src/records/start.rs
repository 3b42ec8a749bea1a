//! Starting a record: a new folder (claimed so two campaigns never share one), or a resume
//! that first checks the stored profile is the one the manifest names. Both take the record's
//! lock ([`crate::fsio::Lock`]) and hold it in the returned [`Writer`].

use super::{
    MANIFEST_FILE, Manifest, PROFILE_FILE, RecordError, TASKS_FILE, Writer, bad, io, open, traces,
    write_atomic,
};
use crate::clock::{unix_now, utc_timestamp};
use crate::fsio::{self, FileKind};
use crate::profile::Profile;
use std::path::{Path, PathBuf};

/// Create a new record folder, refusing one that already holds a campaign (or any other
/// `manifest.json`: an unrelated file is never overwritten) or that another process writes.
pub fn create(dir: &Path, profile: &Profile, manifest: &Manifest) -> Result<Writer, RecordError> {
    std::fs::create_dir_all(dir).map_err(|e| io(dir, e))?;
    let lock = fsio::Lock::try_acquire(dir, "campaign")?;
    let mpath = dir.join(MANIFEST_FILE);
    if dir.join(TASKS_FILE).exists() || mpath.exists() {
        let ours = fsio::read_text(&mpath, FileKind::RecordManifest)
            .is_ok_and(|t| serde_json::from_str::<Manifest>(&t).is_ok());
        return Err(RecordError::Invalid(if ours {
            format!(
                "{} already holds a campaign; use --resume to carry it on",
                dir.display()
            )
        } else {
            format!(
                "{} holds a {MANIFEST_FILE} that is not a campaign record's; not overwriting it \
                 (choose another --out)",
                dir.display()
            )
        }));
    }
    fsio::remove_stale_tmp(dir);
    write_atomic(&dir.join(PROFILE_FILE), profile.to_toml().as_bytes())?;
    let m = serde_json::to_string_pretty(manifest).map_err(|e| bad(dir, e))?;
    write_atomic(&mpath, format!("{m}\n").as_bytes())?;
    let mut w = Writer::append(dir)?;
    w.lock = Some(lock);
    Ok(w)
}

/// Lock a record for a resume and check that its stored profile is the one the manifest names:
/// same hash, trials and seed. An edited `profile.toml` would mix two campaigns in one record.
pub fn resume(dir: &Path) -> Result<Writer, RecordError> {
    let lock = fsio::Lock::try_acquire(dir, "campaign --resume")?;
    let rec = open(dir)?;
    let (m, c) = (&rec.manifest, rec.profile.campaign());
    let mut differs = Vec::new();
    if rec.profile.hash() != m.profile_hash {
        differs.push(format!(
            "its hash is {}, the manifest's {}",
            rec.profile.hash(),
            m.profile_hash
        ));
    }
    if c.trials != m.trials {
        differs.push(format!(
            "campaign.trials = {}, the manifest's {}",
            c.trials, m.trials
        ));
    }
    if c.seed != m.seed {
        differs.push(format!(
            "campaign.seed = {}, the manifest's {}",
            c.seed, m.seed
        ));
    }
    if c.estimation != m.estimation {
        differs.push(format!(
            "campaign.estimation = {}, the manifest's {}",
            c.estimation, m.estimation
        ));
    }
    if !differs.is_empty() {
        return Err(RecordError::Invalid(format!(
            "{}: not resuming: the stored profile is not the one this campaign started with \
             ({}); it was edited after the start",
            dir.join(PROFILE_FILE).display(),
            differs.join("; ")
        )));
    }
    fsio::remove_stale_tmp(dir);
    fsio::remove_stale_tmp(&dir.join(traces::TRACES_DIR));
    let mut w = Writer::append(dir)?;
    w.lock = Some(lock);
    Ok(w)
}

/// A new folder under `root` for `name`, claimed by creating it: two campaigns started in the
/// same second get `NAME` and `NAME-2`. On an error other than "exists" the plain name is
/// returned and [`create`] reports the error.
pub fn claim_dir(root: &Path, name: &str) -> PathBuf {
    let _ = std::fs::create_dir_all(root);
    for k in 1..1000u32 {
        let dir = if k == 1 {
            root.join(name)
        } else {
            root.join(format!("{name}-{k}"))
        };
        match std::fs::create_dir(&dir) {
            Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => continue,
            _ => return dir,
        }
    }
    root.join(name)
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
