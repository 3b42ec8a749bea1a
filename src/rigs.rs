//! Opens the rig a profile names — the physics simulation or the COBOTTA — behind the safety
//! guard, so every caller (CLI, TUI, campaigns, bench, the virtual COBOTTA's backing rig) gets
//! the same checks on every rig. Nothing else constructs a rig that moves. [`kinematic`] is the
//! physics-free arm for tests and the virtual COBOTTA.

pub mod first_run;
pub mod kinematic;

use crate::profile::{Profile, RigKind};
use crate::rig::Rig;
use crate::safety::Guarded;
use crate::sim::SimRig;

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
        RigKind::Sim => Box::new(open_sim(profile)?),
        RigKind::Cobotta => {
            let rig = crate::hw::CobottaRig::connect(profile)
                .map_err(|source| OpenRigError::Cobotta { file, source })?;
            // The opening thread runs the pipeline on this rig: late, it skips frames and the
            // sensor watchdog trips (measured: docs/notebook/2026-12-24-cobotta-loop.md).
            let _ = crate::hw::realtime::raise_current_thread("pipeline");
            Box::new(Guarded::new(rig, profile))
        }
    })
}

/// The simulated rig of any profile (its `[rig.sim]` world), guarded; typed, so staging
/// helpers of the simulation stay reachable through [`Guarded::inner_mut`].
pub fn open_sim(profile: &Profile) -> Result<Guarded<SimRig>, OpenRigError> {
    let rig = SimRig::new(profile).map_err(|source| OpenRigError::Sim {
        file: profile.source.display().to_string(),
        source,
    })?;
    Ok(Guarded::new(rig, profile))
}

/// What backs the virtual COBOTTA's arm.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Backing {
    /// The physics simulation of the profile's `[rig.sim]`.
    Sim,
    /// A kinematic arm at the home pose: no bolts, no contacts.
    Kinematic,
}

/// The virtual COBOTTA's backing rig, guarded like any other: a client that slips a set-point
/// past its own guard is refused here as the real controller's limits would.
pub fn open_backing(profile: &Profile, backing: Backing) -> Result<Box<dyn Rig>, OpenRigError> {
    Ok(match backing {
        Backing::Sim => Box::new(open_sim(profile)?),
        Backing::Kinematic => {
            let rig = kinematic::KinematicRig::new(profile, kinematic::KinematicRig::home(profile));
            Box::new(Guarded::new(rig, profile))
        }
    })
}

/// A factory for campaign workers: one rig per worker, each opened like [`open`]; its error is
/// an [`OpenRigError`].
pub fn factory(profile: &Profile) -> Box<crate::campaign::RigFactory<'static>> {
    let p = profile.clone();
    Box::new(move || Ok(open(&p)?))
}
