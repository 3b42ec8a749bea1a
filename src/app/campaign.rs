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

/// How a task ended, in a few words ("placed", "out of attempts", …).
pub fn end_name(end: &TaskEnd) -> &'static str {
    match end {
        TaskEnd::Placed => "placed",
        TaskEnd::AttemptsExhausted => "out of attempts",
        TaskEnd::BudgetExceeded => "out of time",
        TaskEnd::RigFault(_) => "rig fault",
    }
}
