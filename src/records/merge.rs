//! `ffpick campaign merge`: the shard records of one campaign (`--shard K/N`) joined into the
//! record the whole campaign would have written — the same profile, the manifest without the
//! shard, the task lines in index order (byte for byte the unsharded run's), every trace, and
//! the summary. Shards that are not one campaign, overlap, leave a gap or are unfinished are
//! refused, naming what is wrong.

use super::{
    MANIFEST_FILE, Manifest, PROFILE_FILE, Record, RecordError, TASKS_FILE, bad, io, open,
    write_atomic, write_summary,
};
use std::path::Path;

/// The first field in which two shards' manifests say they are different campaigns (the shard
/// itself and the start time may differ).
fn differing_field(a: &Manifest, b: &Manifest) -> Option<&'static str> {
    [
        ("profile hash", a.profile_hash != b.profile_hash),
        ("campaign seed", a.seed != b.seed),
        ("trials", a.trials != b.trials),
        ("condition (estimation)", a.estimation != b.estimation),
        ("model hash", a.model_hash != b.model_hash),
        ("program version", a.version != b.version),
        ("rig", a.rig != b.rig),
        ("profile source", a.profile_source != b.profile_source),
    ]
    .into_iter()
    .find_map(|(name, differs)| differs.then_some(name))
}

/// Check that `shards` are all the shards of one finished campaign; returns them in shard order.
fn check_shards(mut shards: Vec<Record>) -> Result<Vec<Record>, RecordError> {
    let invalid = |s: String| Err(RecordError::Invalid(s));
    if shards.is_empty() {
        return invalid("no shard records to merge".into());
    }
    for r in &shards {
        if r.manifest.shard.is_none() {
            return invalid(format!(
                "{} is a whole campaign, not a shard",
                r.dir.display()
            ));
        }
    }
    shards.sort_by_key(|r| r.manifest.shard.map(|s| s.index));
    let head = &shards[0];
    let count = head.manifest.shard.map_or(0, |s| s.count);
    for r in &shards[1..] {
        if let Some(field) = differing_field(&head.manifest, &r.manifest) {
            return invalid(format!(
                "{} and {} are shards of different campaigns: their {field} differs",
                head.dir.display(),
                r.dir.display()
            ));
        }
    }
    for (i, r) in shards.iter().enumerate() {
        let s = r.manifest.shard.expect("checked");
        if s.count != count {
            return invalid(format!(
                "{} is shard {}/{} but {} is of {count}",
                r.dir.display(),
                s.index,
                s.count,
                head.dir.display()
            ));
        }
        if i > 0 && shards[i - 1].manifest.shard.map(|p| p.index) == Some(s.index) {
            return invalid(format!(
                "{} and {} are both shard {}/{count}: they overlap",
                shards[i - 1].dir.display(),
                r.dir.display(),
                s.index
            ));
        }
        if !r.is_complete() {
            return invalid(format!(
                "{} has {} of its {} tasks; finish it with `ffpick campaign --resume {}`",
                r.dir.display(),
                r.tasks.len(),
                s.len(),
                r.dir.display()
            ));
        }
    }
    let have: Vec<u32> = shards
        .iter()
        .filter_map(|r| r.manifest.shard.map(|s| s.index))
        .collect();
    let missing: Vec<String> = (0..count)
        .filter(|k| !have.contains(k))
        .map(|k| format!("{k}/{count}"))
        .collect();
    if !missing.is_empty() {
        return invalid(format!("shard(s) {} missing", missing.join(", ")));
    }
    Ok(shards)
}

/// Merge the shard records in `dirs` into a new record at `out`.
pub fn merge(dirs: &[&Path], out: &Path) -> Result<Record, RecordError> {
    let shards = dirs
        .iter()
        .map(|d| open(d))
        .collect::<Result<Vec<_>, _>>()?;
    let shards = check_shards(shards)?;
    if out.join(TASKS_FILE).exists() || out.join(MANIFEST_FILE).exists() {
        return Err(RecordError::Invalid(format!(
            "{} already holds a record; merge into a new folder",
            out.display()
        )));
    }
    std::fs::create_dir_all(out).map_err(|e| io(out, e))?;
    let _lock = crate::fsio::Lock::try_acquire(out, "campaign merge")?;
    let head = &shards[0];
    let profile = crate::fsio::read(&head.dir.join(PROFILE_FILE), crate::fsio::FileKind::Profile)?;
    write_atomic(&out.join(PROFILE_FILE), &profile)?;
    let manifest = Manifest {
        shard: None,
        ..shards
            .iter()
            .map(|r| &r.manifest)
            .min_by_key(|m| m.created_unix_s)
            .expect("non-empty")
            .clone()
    };
    let text = serde_json::to_string_pretty(&manifest).map_err(|e| bad(out, e))?;
    write_atomic(&out.join(MANIFEST_FILE), format!("{text}\n").as_bytes())?;
    let mut tasks = String::new();
    for r in &shards {
        for line in &r.lines {
            tasks.push_str(line);
            tasks.push('\n');
        }
        copy_traces(&r.dir, out)?;
    }
    write_atomic(&out.join(TASKS_FILE), tasks.as_bytes())?;
    let merged = open(out)?;
    write_summary(out, &merged.summary(), merged.is_complete())?;
    Ok(merged)
}

fn copy_traces(shard: &Path, out: &Path) -> Result<(), RecordError> {
    let from = shard.join(super::traces::TRACES_DIR);
    let Ok(entries) = std::fs::read_dir(&from) else {
        return Ok(());
    };
    let to = out.join(super::traces::TRACES_DIR);
    std::fs::create_dir_all(&to).map_err(|e| io(&to, e))?;
    for e in entries {
        let e = e.map_err(|e| io(&from, e))?;
        if !e.file_type().is_ok_and(|t| t.is_file()) {
            continue;
        }
        let dest = to.join(e.file_name());
        if e.file_name() == super::traces::LABELS_FILE {
            // Each shard's technician labels, one after another.
            use std::io::Write;
            let bytes = crate::fsio::read(&e.path(), crate::fsio::FileKind::Labels)?;
            std::fs::OpenOptions::new()
                .create(true)
                .append(true)
                .open(&dest)
                .and_then(|mut f| f.write_all(&bytes))
                .map_err(|err| io(&dest, err))?;
        } else {
            std::fs::copy(e.path(), &dest).map_err(|err| io(&e.path(), err))?;
        }
    }
    Ok(())
}
