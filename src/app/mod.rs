//! The application layer: the work both front-ends (the `ffpick` subcommands in `src/cli/` and
//! the TUI in `src/tui/`) do, written once. Capture a labelled sample in every mode
//! ([`capture`]), discard the newest one, add a campaign's picks, train and save a model
//! ([`train`]), save an edited profile ([`profile`]), start a campaign record ([`campaign`]). Each call takes the rig, the profile and
//! the [`Workspace`] and returns typed results and [`AppError`]s; the front-ends only turn
//! arguments or keys into these calls and render what comes back.

pub mod campaign;
pub mod capture;
pub mod doctor;
pub mod identify;
pub mod motion;
pub mod profile;
pub mod teach;
pub mod train;
pub mod vs_direct;

use crate::dataset::{CaptureError, DATASETS_DIR, Dataset, DatasetError};
use crate::estimate::EstimateError;
use crate::pipeline::PipelineError;
use crate::profile::{Profile, ProfileError};
use crate::records::{self, RecordError};
use crate::rig::RigError;
use crate::rigs::OpenRigError;
use std::path::{Path, PathBuf};

/// Everything an application call can fail with, by cause; the front-ends print it.
#[derive(Debug, thiserror::Error)]
pub enum AppError {
    #[error(transparent)]
    Dataset(#[from] DatasetError),
    #[error(transparent)]
    Capture(#[from] CaptureError),
    #[error(transparent)]
    Rig(#[from] RigError),
    #[error(transparent)]
    OpenRig(#[from] OpenRigError),
    #[error(transparent)]
    Profile(#[from] ProfileError),
    #[error(transparent)]
    Estimate(#[from] EstimateError),
    #[error(transparent)]
    Record(#[from] RecordError),
    #[error(transparent)]
    Pipeline(#[from] PipelineError),
    /// Every staged attempt of a sample lost its grasp before the end of the move-and-stop.
    #[error("{what} did not hold in {attempts} staged attempts")]
    NeverHeld { what: String, attempts: u64 },
    /// Samples of another kind of rig than the profile's would train its model.
    #[error(
        "dataset {dataset} holds samples {found}, the profile's rig is {want}: a model is trained \
         on its own rig's samples (pass --mixed-rigs to train on them anyway)"
    )]
    MixedRigs {
        dataset: String,
        found: String,
        want: &'static str,
    },
    #[error("nothing was discarded from dataset {0}, or every discard is undone")]
    NothingDiscarded(String),
    #[error("the dataset {0} is empty")]
    EmptyDataset(String),
    #[error("no estimation campaign for {object} in {root}")]
    NoCampaign { object: String, root: String },
    #[error(
        "estimation needs a model: train one on the Train pane (or with `ffpick train`), or run \
         5-DoF only"
    )]
    NoModel,
    #[error("{record}: task {task} has no attempt {attempt} with a move-and-stop")]
    NoSuchAttempt {
        record: String,
        task: u64,
        attempt: u32,
    },
    #[error(transparent)]
    File(#[from] crate::fsio::FileError),
    /// The front-end offers no such job (a test double, or a rig that cannot do it).
    #[error("{0} is not available here")]
    Unavailable(&'static str),
    /// A job panicked; the thread and the rig survived it.
    #[error("{what} failed unexpectedly: {reason} (see the log)")]
    Panicked { what: String, reason: String },
}

impl AppError {
    pub(crate) fn io(path: &Path, e: std::io::Error) -> AppError {
        AppError::File(crate::fsio::FileError::new(path, e))
    }
}

/// The folder the recordings live under (`recordings/datasets`, `recordings/campaigns`): the
/// working directory for the binary, a temporary one in tests.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Workspace {
    root: PathBuf,
}

impl Default for Workspace {
    fn default() -> Workspace {
        Workspace::at(".")
    }
}

impl Workspace {
    pub fn at(root: impl Into<PathBuf>) -> Workspace {
        Workspace { root: root.into() }
    }

    pub fn datasets(&self) -> PathBuf {
        self.root.join(DATASETS_DIR)
    }

    pub fn campaigns(&self) -> PathBuf {
        self.root.join(records::CAMPAIGNS_DIR)
    }

    /// The dataset `name` (the profile's when `None`), created empty if it does not exist.
    pub fn dataset(&self, profile: &Profile, name: Option<&str>) -> Result<Dataset, AppError> {
        self.dataset_named(name.unwrap_or(&profile.estimator().dataset))
    }

    /// The dataset `name`, created empty if it does not exist.
    pub fn dataset_named(&self, name: &str) -> Result<Dataset, AppError> {
        Ok(Dataset::create_or_open(self.datasets(), name)?)
    }

    /// An existing dataset `name` (the profile's when `None`).
    pub fn existing_dataset(
        &self,
        profile: &Profile,
        name: Option<&str>,
    ) -> Result<Dataset, AppError> {
        let name = name.unwrap_or(&profile.estimator().dataset);
        Ok(Dataset::open(self.datasets(), name)?)
    }
}
