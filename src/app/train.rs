//! Train a count model on a dataset and save it; load the model a profile names.

use super::{AppError, Workspace};
use crate::estimate::{LabelledTrace, Model, TrainReport, train};
use crate::profile::Profile;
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
    })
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
