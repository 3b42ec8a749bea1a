//! The seam between the UI workers and the rest of ffpick: opening a rig, capture and datasets,
//! training, campaigns. `RealServices` (in `tui::library_services`) wires the library;
//! tests plug in doubles, so the UI is tested without physics.

use super::event::AppEvent;
use super::rig_handle::SharedRig;
use super::shared::{LiveProfile, ModelSlot, RunControl};
use super::view::{CapturedView, DatasetView, PickProgress, TaskLine, TrainView};
use crate::app::AppError;
use crate::app::profile::Saved;
use crate::counting::CountEstimator;
use crate::dataset::PickLabeller;
use crate::profile::Profile;
use crate::rig::{GraspPose, Rig};
use std::path::Path;
use std::sync::Arc;
use std::sync::mpsc::Sender;

/// What a picked capture reports after each sample it adds.
pub type Progress<'a> = dyn FnMut(PickProgress, Option<CapturedView>) + Send + 'a;

/// What a campaign implementation gets besides the rig.
pub struct CampaignCtx {
    pub trials: u32,
    pub estimation: bool,
    /// The campaign seed of a new record (the profile's `campaign.seed` unless changed).
    pub seed: u64,
    /// Carry on this incomplete record instead (its own trials, seed and condition).
    pub resume: Option<std::path::PathBuf>,
    /// Read at every task start: edited gains apply from the next task (or cycle) on.
    pub profile: LiveProfile,
    pub model: ModelSlot,
    pub control: RunControl,
    /// For `CampaignStarted`, `CampaignTask`, `CampaignFinished`, `Phase` and `AttemptEnded`
    /// events.
    pub events: Sender<AppEvent>,
    /// A real rig: asks the technician what landed in the output bin after each task (task
    /// index from 0, the pipeline's own reading) and waits for the answer.
    pub ask_bin: Option<Arc<BinAsker>>,
}

/// See [`CampaignCtx::ask_bin`].
pub type BinAsker = dyn Fn(u64, u32) -> crate::bin_check::BinAnswer + Send + Sync;

pub trait Services: Send + Sync + 'static {
    fn open_rig(&self, profile: &Profile) -> Result<Box<dyn Rig>, AppError>;

    /// The dataset named by the profile, as plan progress (an absent dataset is empty).
    fn dataset(&self, profile: &Profile) -> Result<DatasetView, AppError>;

    /// Take one labelled move-and-stop sample and append it to the dataset.
    fn capture(
        &self,
        rig: &mut dyn Rig,
        profile: &Profile,
        count: u32,
        pose: Option<GraspPose>,
    ) -> Result<(CapturedView, DatasetView), AppError>;

    /// Remove the newest sample; returns its id and the dataset after.
    fn discard_last(&self, profile: &Profile) -> Result<(String, DatasetView), AppError>;

    /// Put the most recently discarded sample back; what came back and the dataset after.
    fn undo_discard(&self, _profile: &Profile) -> Result<(String, DatasetView), AppError> {
        Err(AppError::Unavailable("undoing a discard"))
    }

    /// Put the model file's previous version back and load it; what was done and the model.
    fn rollback_model(
        &self,
        _profile: &Profile,
    ) -> Result<(String, Arc<dyn CountEstimator>), AppError> {
        Err(AppError::Unavailable("model rollback"))
    }

    /// The model file the profile names, if there is one.
    fn load_model(&self, profile: &Profile) -> Result<Option<Arc<dyn CountEstimator>>, AppError>;

    /// What the model of hash `hash` that the profile names was trained from and how it scored,
    /// from its training note (`None`: no note for it).
    fn model_note(&self, _profile: &Profile, _hash: &str) -> Option<TrainView> {
        None
    }

    /// Retrain on the profile's dataset, write the model file, return it.
    fn train(&self, profile: &Profile) -> Result<(TrainView, Arc<dyn CountEstimator>), AppError>;

    /// Add the newest estimation campaign's labelled traces to the dataset (once), then
    /// [`Services::train`]; the message says what was added.
    fn train_from_last_campaign(
        &self,
        _profile: &Profile,
    ) -> Result<(TrainView, Arc<dyn CountEstimator>, String), AppError> {
        Err(AppError::Unavailable("training from campaigns"))
    }

    /// Capture `samples` picked samples from blind picks, each labelled by the rig's ground
    /// truth or, on a rig without it, by `ask` (the technician's count; `None` skips it).
    /// `progress` sees each sample as it is added, with its trace when it reads back.
    fn capture_picks(
        &self,
        _rig: &mut dyn Rig,
        _profile: &Profile,
        _samples: u32,
        _control: &RunControl,
        _ask: &mut PickLabeller<'_>,
        _progress: &mut Progress<'_>,
    ) -> Result<(String, DatasetView), AppError> {
        Err(AppError::Unavailable("capture from picks"))
    }

    /// One unrecorded pick (the pipeline's task) with `profile` as it is now; `seed` varies the
    /// start point. Uses the model if there is one.
    fn try_pick(
        &self,
        _rig: &mut dyn Rig,
        _profile: &Profile,
        _model: Option<Arc<dyn CountEstimator>>,
        _seed: u64,
        _control: &RunControl,
        _events: &Sender<AppEvent>,
    ) -> Result<TaskLine, AppError> {
        Err(AppError::Unavailable("single picks"))
    }

    /// The incomplete campaign records of this profile's object, for the Campaign pane.
    fn incomplete(&self, _profile: &Profile) -> Vec<crate::app::campaign::Incomplete> {
        Vec::new()
    }

    /// Run a campaign to its end, a stop, or an abort, writing its record.
    /// `rig` is a cloneable handle on the one rig, for the campaign runner's rig factory.
    fn campaign(&self, rig: SharedRig, ctx: &CampaignCtx) -> Result<(), AppError>;

    /// Record the technician's count of a campaign's move-and-stop (the library's unless a test
    /// replaces it).
    fn label_attempt(
        &self,
        record: &Path,
        task: u64,
        attempt: u32,
        count: u32,
    ) -> Result<(), AppError> {
        crate::app::capture::label_attempt(record, task, attempt, count)
    }

    /// Write the edited profile to `path` (asking first if it exists: [`Saved::Exists`]).
    /// The library's save unless a test replaces it.
    fn save_profile(
        &self,
        profile: &Profile,
        path: &Path,
        overwrite: bool,
    ) -> Result<Saved, AppError> {
        crate::app::profile::save(profile, path, overwrite)
    }
}
