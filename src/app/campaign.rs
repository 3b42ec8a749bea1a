//! What both front-ends need to start a campaign record and to name how a task ended.

use super::Workspace;
use crate::campaign::shard::Shard;
use crate::counting::CountEstimator;
use crate::pipeline::TaskEnd;
use crate::profile::Profile;
use crate::records::{self, Manifest, Start};
use std::path::PathBuf;

/// The start of a new campaign record for `profile`: its folder (`out`, or a generated name under
/// the workspace's campaigns) and its manifest, which names the model (if the campaign estimates)
/// and the rig as `rig` describes itself; a `shard` runs only its share of the tasks.
pub fn new_record<'a>(
    ws: &Workspace,
    profile: &'a Profile,
    model: Option<&dyn CountEstimator>,
    rig: String,
    out: Option<PathBuf>,
    shard: Option<Shard>,
) -> (PathBuf, Start<'a>) {
    let dir = out.unwrap_or_else(|| {
        let name = records::default_name(profile);
        ws.campaigns().join(match shard {
            Some(s) => format!("{name}-shard{}of{}", s.index, s.count),
            None => name,
        })
    });
    let mut manifest = Manifest::new(profile, model.map(|m| m.model_hash()), rig);
    manifest.shard = shard;
    (dir, Start::New { profile, manifest })
}

/// A campaign record that stopped before its last task (it can be resumed).
#[derive(Debug, Clone, PartialEq)]
pub struct Incomplete {
    pub dir: PathBuf,
    /// Tasks written so far, of `trials`.
    pub done: u64,
    pub trials: u32,
    pub seed: u64,
    pub estimation: bool,
}

/// The incomplete campaign records (not shards) under the workspace whose profile picks the same
/// object as `profile`, by folder name. Folders that do not open as records are passed over.
pub fn incomplete_records(ws: &Workspace, profile: &Profile) -> Vec<Incomplete> {
    let Ok(rd) = std::fs::read_dir(ws.campaigns()) else {
        return Vec::new();
    };
    let mut dirs: Vec<PathBuf> = rd.flatten().map(|e| e.path()).collect();
    dirs.sort();
    dirs.into_iter()
        .filter_map(|dir| records::open(&dir).ok())
        // Shards are carried on by `ffpick campaign --resume` and merged there.
        .filter(|r| r.manifest.shard.is_none())
        .filter(|r| !r.is_complete() && r.profile.object().name == profile.object().name)
        .map(|r| Incomplete {
            done: r.tasks.len() as u64,
            trials: r.manifest.trials,
            seed: r.manifest.seed,
            estimation: r.manifest.estimation,
            dir: r.dir,
        })
        .collect()
}

/// How a task ended, in a few words ("placed", "out of attempts", …).
pub fn end_name(end: &TaskEnd) -> &'static str {
    match end {
        TaskEnd::Placed => "placed",
        TaskEnd::AttemptsExhausted => "out of attempts",
        TaskEnd::BudgetExceeded => "out of time",
        TaskEnd::RigFault(_) => "rig fault",
    }
}
