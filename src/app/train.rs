//! Train a count model on a dataset and save it (the replaced model kept for a rollback); load
//! the model a profile names.

use super::{AppError, Workspace};
use crate::dataset::Dataset;
use crate::estimate::model_history::{self, RolledBack};
use crate::estimate::{LabelledTrace, Model, TrainReport, train};
use crate::profile::{Profile, RigKind};
use serde::{Deserialize, Serialize};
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
    let note = TrainingNote {
        trained_at: crate::clock::label_timestamp(),
        dataset: ds.name().to_string(),
        samples: samples.len(),
        model_hash: crate::counting::CountEstimator::model_hash(&model),
        report: report.clone(),
    };
    note.save(&note_path(&path))?;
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

/// What a model file was trained from and how it scored, kept beside it (`<model>.train.json`)
/// so a front-end shows the model in use without retraining.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TrainingNote {
    /// When, UTC (`SOURCE_DATE_EPOCH` fixes it, as for labels).
    pub trained_at: String,
    pub dataset: String,
    pub samples: usize,
    /// The hash of the model it describes: a note beside another model is not read.
    pub model_hash: String,
    pub report: TrainReport,
}

/// Longest note read, bytes.
const MAX_NOTE_BYTES: u64 = 1 << 20;

/// Where the note of the model at `model` is kept.
pub fn note_path(model: &Path) -> PathBuf {
    model.with_extension("train.json")
}

impl TrainingNote {
    fn save(&self, path: &Path) -> Result<(), AppError> {
        let text = serde_json::to_string_pretty(self).map_err(|e| AppError::Io {
            path: path.display().to_string(),
            reason: e.to_string(),
        })?;
        std::fs::write(path, text + "\n").map_err(|e| AppError::io(path, e))
    }

    /// The note beside the model at `model`, if there is one for a model of hash `hash`.
    pub fn read(model: &Path, hash: &str) -> Option<TrainingNote> {
        let path = note_path(model);
        if std::fs::metadata(&path).ok()?.len() > MAX_NOTE_BYTES {
            return None;
        }
        let note: TrainingNote =
            serde_json::from_str(&std::fs::read_to_string(&path).ok()?).ok()?;
        (note.model_hash == hash).then_some(note)
    }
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_note_is_read_only_beside_the_model_it_describes() {
        let dir = std::env::temp_dir().join(format!("ffpick-note-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let model = dir.join("m.model.json");
        assert_eq!(note_path(&model), dir.join("m.model.train.json"));
        let report: TrainReport = serde_json::from_str(
            r#"{"test_accuracy":0.9,"cv_accuracy":0.8,"confusion":[[1,0,0],[0,1,0],[0,0,1]],
            "recall":[1,1,1],"c":10,"gamma":0.05,"band_hz":[2,20],"suggested_band_hz":[2,20],
            "n_train":3,"n_test":3,"cv_folds":5,"searched":false,"per_class":[2,2,2],
            "n_support":3,"picked_accuracy":0.75}"#,
        )
        .unwrap();
        let note = TrainingNote {
            trained_at: "2026-12-24T12:00:00Z".into(),
            dataset: "d".into(),
            samples: 6,
            model_hash: "abc".into(),
            report,
        };
        note.save(&note_path(&model)).unwrap();
        assert_eq!(TrainingNote::read(&model, "abc"), Some(note));
        assert_eq!(TrainingNote::read(&model, "other"), None);
        let _ = std::fs::remove_dir_all(&dir);
    }
}
