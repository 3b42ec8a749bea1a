//! Opens the rig a profile names — the physics simulation or the COBOTTA — behind the safety
//! guard, so every caller (CLI, TUI, campaigns, bench) gets the same checks on every rig.

use crate::profile::{Profile, RigKind};
use crate::rig::Rig;
use crate::safety::Guarded;

#[derive(Debug, thiserror::Error)]
pub enum OpenRigError {
    #[error("{file}: simulated rig: {source}")]
    Sim {
        file: String,
        source: crate::sim::SimError,
    },
    #[error("{file}: COBOTTA rig: {source}")]
    Cobotta {
        file: String,
        source: crate::hw::HwError,
    },
}

/// The rig of `profile.rig().kind`, guarded by the profile's safety limits.
pub fn open(profile: &Profile) -> Result<Box<dyn Rig>, OpenRigError> {
    let file = profile.source.display().to_string();
    Ok(match profile.rig().kind {
        RigKind::Sim => {
            let rig = crate::sim::SimRig::new(profile)
                .map_err(|source| OpenRigError::Sim { file, source })?;
            Box::new(Guarded::new(rig, profile))
        }
        RigKind::Cobotta => {
            let rig = crate::hw::CobottaRig::connect(profile)
                .map_err(|source| OpenRigError::Cobotta { file, source })?;
            Box::new(Guarded::new(rig, profile))
        }
    })
}

/// A factory for campaign workers: one rig per worker, each opened like [`open`].
pub fn factory(profile: &Profile) -> Box<crate::campaign::RigFactory<'static>> {
    let p = profile.clone();
    Box::new(move || open(&p).map_err(|e| e.to_string()))
}
