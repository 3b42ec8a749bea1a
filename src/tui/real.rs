//! [`Services`] on the real library: the rig the profile names, the profile's dataset and model,
//! the campaign runner and its records.

use super::event::{CapturedView, DatasetView, TrainView};
use super::services::{CampaignCtx, Services};
use super::worker::SharedRig;
use crate::counting::CountEstimator;
use crate::profile::{Profile, RigKind};
use crate::rig::{GraspPose, Rig};
use std::sync::Arc;

#[derive(Debug, Default)]
pub struct RealServices;

fn missing(what: &str) -> String {
    format!("{what} is not built into this ffpick yet")
}

/// The rig the profile names: the rapier simulation or the COBOTTA over b-CAP.
pub fn open_rig(profile: &Profile) -> Result<Box<dyn Rig>, String> {
    match profile.rig().kind {
        RigKind::Sim => crate::sim::SimRig::new(profile)
            .map(|r| Box::new(r) as Box<dyn Rig>)
            .map_err(|e| e.to_string()),
        RigKind::Cobotta => crate::hw::cobotta_rig::CobottaRig::connect(profile)
            .map(|r| Box::new(r) as Box<dyn Rig>)
            .map_err(|e| e.to_string()),
    }
}

impl Services for RealServices {
    fn open_rig(&self, profile: &Profile) -> Result<Box<dyn Rig>, String> {
        open_rig(profile)
    }

    fn dataset(&self, _profile: &Profile) -> Result<DatasetView, String> {
        Err(missing("dataset capture"))
    }

    fn capture(
        &self,
        _rig: &mut dyn Rig,
        _profile: &Profile,
        _count: u32,
        _pose: Option<GraspPose>,
    ) -> Result<(CapturedView, DatasetView), String> {
        Err(missing("dataset capture"))
    }

    fn discard_last(&self, _profile: &Profile) -> Result<(String, DatasetView), String> {
        Err(missing("dataset capture"))
    }

    fn load_model(&self, _profile: &Profile) -> Result<Option<Arc<dyn CountEstimator>>, String> {
        Ok(None)
    }

    fn train(&self, _profile: &Profile) -> Result<(TrainView, Arc<dyn CountEstimator>), String> {
        Err(missing("training"))
    }

    fn campaign(&self, _rig: SharedRig, _ctx: &CampaignCtx) -> Result<(), String> {
        Err(missing("the campaign runner"))
    }
}
