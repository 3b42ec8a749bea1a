//! Train a count model on a dataset and save it (the replaced model kept for a rollback); load
//! the model a profile names.

use super::{AppError, Workspace};
use crate::dataset::Dataset;
use crate::estimate::model_history::{self, RolledBack};
use crate::estimate::{LabelledTrace, Model, TrainReport, train};
use crate::profile::{Profile, RigKind};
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
    /// Where the model it replaced was kept (`None`: there was none, or it was the same).
    pub kept: Option<PathBuf>,
}

/// How to train: which dataset, whether to grid-search, where to write, and whether samples of
/// other rig kinds than the profile's may train its model.
#[derive(Debug, Clone, Copy, Default)]
pub struct TrainOptions<'a> {
    /// The profile's `estimator.dataset` when `None`.
    pub dataset: Option<&'a str>,
    pub search: bool,
    /// The profile's `estimator.model` when `None`.
    pub out: Option<&'a Path>,
    /// Train even when the samples come from another kind of rig than the profile's, or from
    /// several kinds (a sim model for a real cell is only made when asked for).
    pub mixed_rigs: bool,
}

/// Train on dataset `name` (the profile's when `None`) and write the model to `out` (the
/// profile's `estimator.model` when `None`); see [`train_with`].
pub fn train_and_save(
    ws: &Workspace,
    profile: &Profile,
    name: Option<&str>,
    search: bool,
    out: Option<&Path>,
) -> Result<Trained, AppError> {
    let opts = TrainOptions {
        dataset: name,
        search,
        out,
        mixed_rigs: false,
    };
    train_with(ws, profile, &opts)
}

/// Train on the dataset (every sample must load, see
/// [`Dataset::load_strict`](crate::dataset::Dataset::load_strict), and come from the profile's
/// kind of rig unless `mixed_rigs`) and write the model verified, keeping the one it replaces in
/// the model's `history/` ([`model_history`]).
pub fn train_with(
    ws: &Workspace,
    profile: &Profile,
    opts: &TrainOptions,
) -> Result<Trained, AppError> {
    let ds = ws.existing_dataset(profile, opts.dataset)?;
    if !opts.mixed_rigs {
        check_rig_kinds(&ds, profile.rig().kind)?;
    }
    let samples = ds.load_strict()?;
    let (model, report) = train(&samples, profile, opts.search)?;
    let path = model_path(profile, opts.out);
    let saved = model_history::save_verified(&model, &path, true)?;
    Ok(Trained {
        model,
        report,
        samples,
        path,
        dataset: ds.name().to_string(),
        kept: saved.kept,
    })
}

/// The model file `out`, else the profile's.
pub fn model_path(profile: &Profile, out: Option<&Path>) -> PathBuf {
    out.map_or_else(
        || PathBuf::from(&profile.estimator().model),
        Path::to_path_buf,
    )
}

/// Refuse a dataset recorded on another kind of rig than `want`, or on several.
fn check_rig_kinds(ds: &Dataset, want: RigKind) -> Result<(), AppError> {
    let kinds = ds.rig_kinds();
    if kinds.iter().all(|(k, _)| *k == Some(want)) {
        return Ok(());
    }
    let found: Vec<String> = kinds
        .iter()
        .map(|(k, n)| format!("{n} from {}", k.map_or("an unknown rig", |k| k.name())))
        .collect();
    Err(AppError::MixedRigs {
        dataset: ds.name().to_string(),
        found: found.join(", "),
        want: want.name(),
    })
}

/// Put the newest kept version of the model (`out`, else the profile's) back, byte for byte.
pub fn rollback(profile: &Profile, out: Option<&Path>) -> Result<RolledBack, AppError> {
    Ok(model_history::rollback(&model_path(profile, out))?)
}

/// For a real rig's profile, how to rehearse with the simulation's model instead of its own
/// (empty for a simulated rig): a real cell never falls back to it unless told.
pub fn own_model_hint(profile: &Profile) -> String {
    if profile.rig().kind == RigKind::Sim {
        return String::new();
    }
    let sim = format!(
        "recordings/models/{}-sim.model.json",
        profile.object().name.to_lowercase()
    );
    format!(
        "; a {} profile runs on its own cell's model, trained on its own samples (dataset {}); \
         to use the simulation's instead, say so: --set 'estimator.model=\"{sim}\"'",
        profile.rig().kind.name(),
        profile.estimator().dataset
    )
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
