//! Train a count model on a dataset and save it; load the model a profile names.

use super::{AppError, Workspace};
use crate::estimate::{LabelledTrace, Model, TrainReport, train};
use crate::profile::Profile;
use std::path::{Path, PathBuf};

/// A trained and saved model.
#[derive(Debug, Clone)]
pub struct Trained {
    pub model: Model,
    pub report: TrainReport,
    /// The samples it was trained on (for plots).
    pub samples: Vec<LabelledTrace>,
    /// Where the model file was written.
    pub path: PathBuf,
    pub dataset: String,
}

/// Train on dataset `name` (the profile's when `None`; every sample must load, see
/// [`Dataset::load_strict`](crate::dataset::Dataset::load_strict)) and write the model to `out`
/// (the profile's `estimator.model` when `None`), creating its folder.
pub fn train_and_save(
    ws: &Workspace,
    profile: &Profile,
    name: Option<&str>,
    search: bool,
    out: Option<&Path>,
) -> Result<Trained, AppError> {
    let ds = ws.existing_dataset(profile, name)?;
    let samples = ds.load_strict()?;
    let (model, report) = train(&samples, profile, search)?;
    let path = out.map_or_else(
        || PathBuf::from(&profile.estimator().model),
        Path::to_path_buf,
    );
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(|e| AppError::io(dir, e))?;
    }
    model.save(&path)?;
    Ok(Trained {
        model,
        report,
        samples,
        path,
        dataset: ds.name().to_string(),
    })
}

/// The model file the profile names, checked against the profile; `None` if there is no file.
pub fn load_model(profile: &Profile) -> Result<Option<Model>, AppError> {
    let path = Path::new(&profile.estimator().model);
    if !path.exists() {
        return Ok(None);
    }
    let m = Model::load(path)?;
    m.check_compatible(profile)?;
    Ok(Some(m))
}
