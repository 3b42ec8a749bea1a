//! The model file: JSON with one top-level key per line, written atomically, and checked for
//! internal consistency on load so a hand-edited or truncated file is refused, never run.

use super::{CLASSES, EstimateError, FeatureExtractor, MODEL_FORMAT, MODEL_VERSION, Model};
use std::path::Path;

/// Longest window a model may declare, samples (10 s at 2 kHz is 20 000; the profile allows
/// at most 10 s at 0.5 ms).
pub const MAX_WINDOW_LEN: usize = 1 << 16;
/// Highest sample rate a model may declare, Hz (the profile's 0.5 ms period).
pub const MAX_SAMPLE_RATE_HZ: f64 = 2000.0;

impl Model {
    /// The model as JSON, one top-level key per line (numbers kept compact).
    pub fn to_json_text(&self) -> Result<String, String> {
        let value = serde_json::to_value(self).map_err(|e| e.to_string())?;
        let mut text = String::from("{\n");
        if let serde_json::Value::Object(map) = &value {
            let n = map.len();
            for (i, (k, v)) in map.iter().enumerate() {
                let sep = if i + 1 < n { "," } else { "" };
                text.push_str(&format!(
                    "  {}: {v}{sep}\n",
                    serde_json::Value::from(k.as_str())
                ));
            }
        }
        text.push_str("}\n");
        Ok(text)
    }

    /// Write the model atomically (a temporary file, read back and compared, then renamed over
    /// `path`): a model that would not load back as itself is refused and `path` is untouched.
    pub fn save(&self, path: impl AsRef<Path>) -> Result<(), EstimateError> {
        super::model_history::save_verified(self, path.as_ref(), false).map(|_| ())
    }

    pub fn load(path: impl AsRef<Path>) -> Result<Model, EstimateError> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path).map_err(|e| EstimateError::Io {
            path: path.display().to_string(),
            reason: e.to_string(),
        })?;
        let mut model = Model::from_json(&text).map_err(|reason| EstimateError::Format {
            path: path.display().to_string(),
            reason,
        })?;
        model.source = Some(path.to_path_buf());
        Ok(model)
    }

    fn from_json(text: &str) -> Result<Model, String> {
        let value: serde_json::Value = serde_json::from_str(text).map_err(|e| e.to_string())?;
        let format = value.get("format").and_then(|v| v.as_str());
        if format != Some(MODEL_FORMAT) {
            return Err(format!("format is {format:?}, expected {MODEL_FORMAT:?}"));
        }
        let version = value.get("version").and_then(|v| v.as_u64());
        if version != Some(MODEL_VERSION as u64) {
            return Err(format!(
                "version {version:?}; this ffpick reads version {MODEL_VERSION} (retrain with \
                 `ffpick train`)"
            ));
        }
        let model: Model = serde_json::from_value(value).map_err(|e| e.to_string())?;
        model.check_shape()?;
        Ok(model)
    }

    /// Internal consistency, so a hand-edited file cannot panic or mispredict later. The sizes
    /// are bounded before anything is allocated from them (the FFT plan is `window_len` long).
    fn check_shape(&self) -> Result<(), String> {
        let f = &self.features;
        if !(8..=MAX_WINDOW_LEN).contains(&f.window_len) {
            return Err(format!(
                "features.window_len {} is outside 8..={MAX_WINDOW_LEN}",
                f.window_len
            ));
        }
        if !(f.sample_rate_hz.is_finite() && (1.0..=MAX_SAMPLE_RATE_HZ).contains(&f.sample_rate_hz))
        {
            return Err(format!(
                "features.sample_rate_hz {} is outside 1..={MAX_SAMPLE_RATE_HZ}",
                f.sample_rate_hz
            ));
        }
        if f.band_hz.iter().any(|b| !b.is_finite()) || f.band_hz[0] >= f.band_hz[1] {
            return Err(format!("features.band_hz {:?} is not a band", f.band_hz));
        }
        if f.channels.len() > crate::sensor::CHANNELS.len()
            || (1..f.channels.len()).any(|i| f.channels[..i].contains(&f.channels[i]))
        {
            return Err(format!(
                "features.channels {:?} repeats a channel",
                f.channels
            ));
        }
        let finite = |what: &str, v: &[f64]| -> Result<(), String> {
            match v.iter().find(|x| !x.is_finite()) {
                Some(x) => Err(format!("{what} holds a non-finite value {x}")),
                None => Ok(()),
            }
        };
        finite("scaler.mean", &self.scaler.mean)?;
        finite("scaler.std", &self.scaler.std)?;
        finite("svm.c", &[self.svm.c])?;
        for p in &self.svm.pairs {
            finite("svm.pairs.coef", &p.coef)?;
            finite("svm.pairs.rho", &[p.rho])?;
            for sv in &p.support {
                finite("svm.pairs.support", sv)?;
            }
        }
        let mut seen = Vec::new();
        for p in &self.svm.pairs {
            let mut k = p.classes;
            k.sort();
            if seen.contains(&k) {
                return Err(format!("class pair {:?} appears twice", p.classes));
            }
            seen.push(k);
        }
        let ex = FeatureExtractor::new(&self.features).map_err(|e| e.to_string())?;
        let d = ex.spec().n_features();
        if self.scaler.mean.len() != d || self.scaler.std.len() != d {
            return Err(format!(
                "scaler has {} features, spec {d}",
                self.scaler.dim()
            ));
        }
        if self.scaler.std.iter().any(|s| !(*s > 0.0 && s.is_finite())) {
            return Err("scaler has a non-positive standard deviation".into());
        }
        if self.svm.pairs.len() != CLASSES * (CLASSES - 1) / 2 {
            return Err(format!(
                "{} pairwise machines, expected 3",
                self.svm.pairs.len()
            ));
        }
        if !(self.svm.gamma > 0.0 && self.svm.gamma.is_finite()) {
            return Err(format!("gamma {} is not positive", self.svm.gamma));
        }
        for p in &self.svm.pairs {
            if p.classes.iter().any(|c| *c as usize >= CLASSES) || p.classes[0] == p.classes[1] {
                return Err(format!("bad class pair {:?}", p.classes));
            }
            if p.support.len() != p.coef.len() || p.support.iter().any(|s| s.len() != d) {
                return Err(format!(
                    "machine {:?} has malformed support vectors",
                    p.classes
                ));
            }
        }
        let _ = self.extractor.set(ex);
        Ok(())
    }
}
